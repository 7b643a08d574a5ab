"""The figures of one run (matplotlib, no display): joints, base and error vs iteration, and the
effector's 3-D path. Drawn from the columns of a trace (momas.trace: the header names, surface
units), whether the run is in memory (the web app: `trace_columns`) or a trace file a sweep wrote
(the report: `read_trace`).

Units: iterations are the trace's accepted moves (row 0: the initial state); each joint in its own
unit from the robot's joint spec (revolute in deg on the left axis, prismatic in mm on a right axis);
base x, y and the effector in mm, world frame; the base heading in deg, or in the original program's
units in thesis-compatible mode (`theta_unit` "thesis": rad).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from momas.control.task import TaskResult
from momas.trace import TARGET_COLUMNS, surface_values, trace_header

RUN_FIGURES = {
    "joints": "joints vs iteration",
    "base": "base x, y and heading vs iteration",
    "error": "error vs iteration",
    "path3d": "3-D path of the effector",
}
DPI = 110


@dataclass(frozen=True)
class RunColumns:
    """A run's trace as columns of floats keyed by the trace header's names (Q1..Qn, X_Base, ...),
    with what the header does not say: each joint's unit ("deg" | "mm"), the heading's unit
    ("deg" | "thesis") and the (initial) target in mm."""

    columns: dict[str, np.ndarray]
    joint_units: tuple[str, ...]
    theta_unit: str
    target_mm: tuple[float, float, float]


def trace_columns(result: TaskResult) -> RunColumns:
    """The columns of `result`'s trace, in the units of its trace file (momas.trace)."""
    task = result.task
    names = trace_header(task.model.n_joints, task.trajectory is not None)
    data = np.array([[row.round, *values] for row, values in zip(result.trace, surface_values(result))])
    return RunColumns({name: data[:, i] for i, name in enumerate(names)},
                      tuple(spec.surface_unit for spec in task.model.joints), task.mode.theta_unit,
                      tuple(task.target_mm))


def read_trace(path: Path, joint_units: Sequence[str], theta_unit: str, target_mm: Sequence[float]) -> RunColumns:
    """A trace TSV written by `momas run --trace` or `momas sweep`, as columns of floats."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle, delimiter="\t"))
    data = np.array(rows[1:], dtype=float)
    return RunColumns({name: data[:, i] for i, name in enumerate(rows[0])}, tuple(joint_units), theta_unit,
                      tuple(float(v) for v in target_mm))


def theta_label(theta_unit: str) -> str:
    return "thesis units: rad" if theta_unit == "thesis" else "deg"


def run_figure(run: RunColumns, name: str, title: str) -> Figure:
    """The figure `name` (a key of RUN_FIGURES) of `run`, titled "`title`: what it shows"."""
    draw = {"joints": _joints, "base": _base, "error": _error, "path3d": _path3d}[name]
    figure = Figure(figsize=(7, 6) if name == "path3d" else (8, 4.5), dpi=DPI, layout="constrained")
    draw(figure, run, f"{title}: {RUN_FIGURES[name]}")
    return figure


FIGURE_FORMATS = ("png", "svg")


def figure_bytes(figure: Figure, fmt: str = "png") -> bytes:
    """`figure` as a PNG or an SVG file (a key of FIGURE_FORMATS; the SVG without a date: the same
    figure gives the same bytes)."""
    out = io.BytesIO()
    figure.savefig(out, format=fmt, dpi=DPI, metadata={"Date": None} if fmt == "svg" else None)
    return out.getvalue()


def _joints(figure: Figure, run: RunColumns, title: str) -> None:
    ax = figure.subplots()
    it = run.columns["iteration"]
    revolute = [k for k, unit in enumerate(run.joint_units) if unit == "deg"]
    prismatic = [k for k, unit in enumerate(run.joint_units) if unit == "mm"]
    axes = []
    for joints, unit, what, axis in ((revolute, "deg", "joint angle", ax),
                                     (prismatic, "mm", "joint position", ax.twinx() if revolute and prismatic else ax)):
        for k in joints:
            axis.plot(it, run.columns[f"Q{k + 1}"], label=f"q{k + 1} ({unit})", color=f"C{k}",
                      linestyle="-" if unit == "deg" else "--")
        if joints:
            axis.set_ylabel(f"{what} ({unit})")
            axes.append(axis)
    ax.set(title=title, xlabel="iteration (accepted move)")
    ax.grid(alpha=0.3)
    lines = [line for axis in axes for line in axis.get_lines()]
    ax.legend(lines, [line.get_label() for line in lines], ncol=3, fontsize=8)


def _base(figure: Figure, run: RunColumns, title: str) -> None:
    ax = figure.subplots()
    it, c = run.columns["iteration"], run.columns
    ax.plot(it, c["X_Base"], label="x (mm)")
    ax.plot(it, c["Y_Base"], label="y (mm)")
    ax.set(title=title, xlabel="iteration (accepted move)", ylabel="base position (mm)")
    ax.grid(alpha=0.3)
    twin = ax.twinx()
    unit = theta_label(run.theta_unit)
    twin.plot(it, c["Theta_Base"], color="tab:green", linestyle="--", label=f"theta ({unit})")
    twin.set_ylabel(f"base heading theta ({unit})")
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], fontsize=8, loc="center right")


def _error(figure: Figure, run: RunColumns, title: str) -> None:
    ax = figure.subplots()
    ax.plot(run.columns["iteration"], run.columns["Error_mm"], label="distance effector-target")
    if np.all(run.columns["Error_mm"] > 0):
        ax.set_yscale("log")
    ax.set(title=title, xlabel="iteration (accepted move)",
           ylabel="error (mm, log scale)" if ax.get_yscale() == "log" else "error (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _path3d(figure: Figure, run: RunColumns, title: str) -> None:
    ax = figure.add_subplot(projection="3d")
    c = run.columns
    ax.plot(c["X_E"], c["Y_E"], c["Z_E"], label="effector path")
    ax.plot(c["X_Base"], c["Y_Base"], np.zeros_like(c["X_Base"]), color="#9ca3af", label="base path (floor)")
    ax.scatter([c["X_E"][0]], [c["Y_E"][0]], [c["Z_E"][0]], color="tab:blue", marker="o", label="start")
    if all(name in c for name in TARGET_COLUMNS):
        ax.plot(*(c[name] for name in TARGET_COLUMNS), color="tab:red", linestyle=":", label="target path")
    else:
        ax.scatter(*[[v] for v in run.target_mm], color="tab:red", marker="x", s=80, label="target")
    ax.set(title=title, xlabel="x (mm)", ylabel="y (mm)", zlabel="z (mm)")
    ax.legend(fontsize=8)


def run_title(task) -> str:
    """A task's figure title: its scenario, or its target."""
    return (f"Scenario {task.scenario}" if task.scenario is not None
            else "Target (" + ", ".join(f"{v:g}" for v in task.target_mm) + ") mm")


def result_figure_png(result: TaskResult, name: str, fmt: str = "png") -> bytes:
    """The figure `name` of a finished task as PNG (or `fmt`: FIGURE_FORMATS) bytes, titled by its
    scenario or its target."""
    return figure_bytes(run_figure(trace_columns(result), name, run_title(result.task)), fmt)
