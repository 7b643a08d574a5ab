"""The report's figures of a whole sweep (matplotlib, Agg; no display needed), each saved as a PNG
and an SVG;
the figures of one run are momas.present.run_figures.

Every figure has a title, axis labels with units and a legend. Errors are in mm (log scale where
the fault cases span several decades), iterations as the sweep's mode counts them, footsteps in
deg and mm (base rotation in deg, or thesis units in thesis-compatible mode).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from momas.experiments.fault_cases import FAULTS
from momas.experiments.runs import AGENTS
from momas.io_atomic import write_bytes_atomic
from momas.experiments.tables import Run, Triple, method_key, triple_label

DPI = 110


def steps_axis_label(theta_unit: str) -> str:
    rotation = "thesis units: rad" if theta_unit == "thesis" else "deg"
    return f"footsteps J,T,R (joint deg, base translation mm, base rotation {rotation})"


def save(fig: Figure, path: Path) -> Path:
    """Render `fig` to PNG and write it to `path` atomically, and as SVG beside it (the same name,
    .svg; without a date: the same figure gives the same bytes). Returns the PNG's path."""
    FigureCanvasAgg(fig)
    for target, options in ((path, {"format": "png", "dpi": DPI}),
                            (path.with_suffix(".svg"), {"format": "svg", "metadata": {"Date": None}})):
        buffer = io.BytesIO()
        fig.savefig(buffer, **options)
        write_bytes_atomic(target, buffer.getvalue())
    return path


def _grouped_bars(ax, categories: Sequence[str], series: dict[str, Sequence[float]], ylabel: str, log: bool) -> None:
    width = 0.8 / max(len(series), 1)
    x = np.arange(len(categories))
    for i, (label, values) in enumerate(series.items()):
        ax.bar(x + (i - (len(series) - 1) / 2) * width, values, width, label=label)
    ax.set_xticks(x, categories, rotation=90, fontsize=8)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)


def _matrix(runs: list[Run], triples: list[Triple], key, groups: Sequence, value) -> dict:
    lookup = {(r.steps, key(r)): r for r in runs if r.method == AGENTS}
    return {g: [value(lookup[(t, g)]) if (t, g) in lookup else np.nan for t in triples] for g in groups}


def combination_bars(runs: list[Run], triples: list[Triple], title: str, key, groups: Sequence, labels: dict,
                     iterations_label: str, path: Path) -> Path:
    """Final error and iterations for every step triple, one bar per group (fault case or scenario)."""
    fig = Figure(figsize=(12, 7.5), layout="constrained")
    ax_error, ax_iter = fig.subplots(2, 1, sharex=True)
    categories = [triple_label(t) for t in triples]
    errors = _matrix(runs, triples, key, groups, lambda r: r.error_mm)
    iterations = _matrix(runs, triples, key, groups, lambda r: r.iterations)
    _grouped_bars(ax_error, categories, {labels[g]: v for g, v in errors.items()}, "final error (mm, log scale)", True)
    _grouped_bars(ax_iter, categories, {labels[g]: v for g, v in iterations.items()}, iterations_label, False)
    ax_iter.set_xlabel(steps_axis_label(runs[0].theta_unit if runs else "deg"))
    ax_error.set_title(title)
    return save(fig, path)


def combination_means_figure(runs: list[Run], triples: list[Triple], faults: Sequence[str],
                             iterations_label: str, path: Path) -> Path:
    """Mean final error and mean iterations per step triple over the scenarios, per fault case."""
    def mean_of(value):
        out = {}
        for f in faults:
            out[FAULTS[f].title] = [
                np.mean([value(r) for r in runs if r.method == AGENTS and r.steps == t and r.fault == f] or [np.nan])
                for t in triples]
        return out

    fig = Figure(figsize=(12, 7.5), layout="constrained")
    ax_error, ax_iter = fig.subplots(2, 1, sharex=True)
    categories = [triple_label(t) for t in triples]
    _grouped_bars(ax_error, categories, mean_of(lambda r: r.error_mm), "mean final error (mm, log scale)", True)
    _grouped_bars(ax_iter, categories, mean_of(lambda r: r.iterations), f"mean {iterations_label}", False)
    ax_iter.set_xlabel(steps_axis_label(runs[0].theta_unit if runs else "deg"))
    ax_error.set_title("Mean final error and mean iterations per step combination (over the scenarios)")
    return save(fig, path)


def random_distributions(runs: list[Run], faults: Sequence[str], iterations_label: str, path: Path) -> Path:
    """Random targets: final error and iteration distributions per method / step triple and fault case."""
    keys = sorted({method_key(r) for r in runs if r.scenario is None})
    fig = Figure(figsize=(12, 4 + 0.25 * len(keys)), layout="constrained")
    ax_error, ax_iter = fig.subplots(1, 2)
    for ax, value, label, log in ((ax_error, lambda r: max(r.error_mm, 1e-6),
                                   "final error (mm, log scale; below 1e-6 shown at 1e-6)", True),
                                  (ax_iter, lambda r: r.iterations,
                                   f"{iterations_label}; classical: solver iterations", False)):
        width = 0.8 / max(len(faults), 1)
        for i, fault in enumerate(faults):
            data = [[value(r) for r in runs if r.scenario is None and method_key(r) == k and r.fault == fault] or [np.nan]
                    for k in keys]
            positions = np.arange(len(keys)) + (i - (len(faults) - 1) / 2) * width
            parts = ax.boxplot(data, positions=positions, widths=width * 0.9, vert=False, patch_artist=True,
                               manage_ticks=False)
            for box in parts["boxes"]:
                box.set_facecolor(f"C{i}")
            ax.plot([], [], color=f"C{i}", linewidth=6, label=FAULTS[fault].title)
        ax.set_yticks(np.arange(len(keys)), keys, fontsize=8)
        ax.set_xlabel(label)
        if log:
            ax.set_xscale("log")
        ax.grid(axis="x", alpha=0.3)
        ax.legend(fontsize=8)
    ax_error.set_title("Random targets: final error")
    ax_iter.set_title("Random targets: iterations")
    return save(fig, path)
