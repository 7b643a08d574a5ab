"""The report's figures (matplotlib, Agg; no display needed), each saved as a PNG.

Every figure has a title, axis labels with units and a legend. Errors are in mm (log scale where
the fault cases span several decades), iterations as the sweep's mode counts them, joint angles
in deg, base coordinates in mm (heading in deg, or thesis units in thesis-compatible mode).
"""

from __future__ import annotations

import csv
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
    """Render `fig` to PNG and write it to `path` atomically."""
    FigureCanvasAgg(fig)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    write_bytes_atomic(path, buffer.getvalue())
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


def read_trace(path: Path) -> dict[str, np.ndarray]:
    """A trace TSV as columns of floats keyed by the header names."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle, delimiter="\t"))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def trace_figures(trace: dict[str, np.ndarray], title: str, theta_unit: str, target_mm: Sequence[float],
                  stem: Path) -> list[Path]:
    """Joint angles, base coordinates and error vs iteration, and the effector's 3-D path."""
    it = trace["iteration"]
    paths = []

    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    for name in (column for column in trace if column[:1] == "Q" and column[1:].isdigit()):
        ax.plot(it, trace[name], label=name.lower())
    ax.set(title=f"{title}: joint angles", xlabel="iteration (accepted move)", ylabel="joint angle (deg)")
    ax.grid(alpha=0.3)
    ax.legend(ncol=3, fontsize=8)
    paths.append(save(fig, stem.with_name(stem.name + "_joints.png")))

    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(it, trace["X_Base"], label="x (mm)")
    ax.plot(it, trace["Y_Base"], label="y (mm)")
    ax.set(title=f"{title}: base situation", xlabel="iteration (accepted move)", ylabel="base position (mm)")
    ax.grid(alpha=0.3)
    twin = ax.twinx()
    unit = "thesis units: rad" if theta_unit == "thesis" else "deg"
    twin.plot(it, trace["Theta_Base"], color="tab:green", linestyle="--", label=f"theta ({unit})")
    twin.set_ylabel(f"base heading theta ({unit})")
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], fontsize=8, loc="center right")
    paths.append(save(fig, stem.with_name(stem.name + "_base.png")))

    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(it, trace["Error_mm"], label="distance effector-target")
    ax.set_yscale("log")
    ax.set(title=f"{title}: error", xlabel="iteration (accepted move)", ylabel="error (mm, log scale)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(save(fig, stem.with_name(stem.name + "_error_vs_iteration.png")))

    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot(trace["X_E"], trace["Y_E"], trace["Z_E"], label="effector path")
    ax.scatter(*[[v] for v in (trace["X_E"][0], trace["Y_E"][0], trace["Z_E"][0])], color="tab:blue", marker="o",
               label="start")
    ax.scatter(*[[v] for v in target_mm], color="tab:red", marker="x", s=80, label="target")
    ax.set(title=f"{title}: 3-D path of the effector", xlabel="x (mm)", ylabel="y (mm)", zlabel="z (mm)")
    ax.legend(fontsize=8)
    paths.append(save(fig, stem.with_name(stem.name + "_path3d.png")))
    return paths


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
