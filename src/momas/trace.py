"""Trace files: one tab-separated row per accepted move (row 0: the initial state).

Columns: iteration, Q1..Qn (deg; mm for prismatic joints), X_Base, Y_Base (mm), Theta_Base (deg, or the original program's
units in thesis-compatible mode), X_E, Y_E, Z_E (mm, world frame), Error_mm. Normal mode writes
full-precision numbers; thesis-compatible mode prints them as the thesis did: 4 decimals (2 for the
base coordinates), trailing zeros dropped. With a moving target, three more columns X_T, Y_T, Z_T
give the round's target (mm). docs/spec.md section 8 says "truncated", but the published
Annex B trace is rounded: of its 286 numbers, 41 match rounding only and none truncation only
(tests/test_trace.py checks every published cell), so this rounds.
"""

from __future__ import annotations

from pathlib import Path

from momas.control.task import TaskResult
from momas.io_atomic import write_text_atomic


TARGET_COLUMNS = ["X_T", "Y_T", "Z_T"]  # the round's target (mm), only when the target moves


def trace_header(n_joints: int, moving_target: bool = False) -> list[str]:
    return ["iteration", *(f"Q{k + 1}" for k in range(n_joints)), "X_Base", "Y_Base", "Theta_Base",
            "X_E", "Y_E", "Z_E", "Error_mm", *(TARGET_COLUMNS if moving_target else [])]


def thesis_number(value: float, decimals: int) -> str:
    """`value` rounded to `decimals` places with trailing zeros dropped, as the thesis printed it."""
    text = f"{value:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def surface_values(result: TaskResult) -> list[list[float]]:
    """The trace's numbers in surface units, one list per row: the columns of trace_header after
    `iteration` (each joint in its unit: deg, mm if prismatic; the heading in the mode's unit)."""
    mode, joints = result.task.mode, result.task.model.joints
    return [[*(spec.to_surface(q) for q, spec in zip(row.state_key[3:], joints)), row.state_key[0], row.state_key[1],
             mode.heading_from_rad(row.state_key[2]), *row.effector_mm, row.error_mm, *(row.target_mm or ())]
            for row in result.trace]


def trace_rows(result: TaskResult) -> list[list[str]]:
    """The trace as rows of strings (without the header)."""
    mode = result.task.mode
    rows = []
    for row, values in zip(result.trace, surface_values(result)):
        key = row.state_key
        if mode.thesis:
            n = len(key) - 3
            decimals = [4] * n + [2, 2] + [4] * (len(values) - n - 2)
            cells = [thesis_number(v, d) for v, d in zip(values, decimals)]
        else:
            cells = [repr(float(v)) for v in values]
        rows.append([str(row.iteration), *cells])
    return rows


def trace_text(result: TaskResult) -> str:
    lines = ["\t".join(trace_header(result.task.model.n_joints, result.task.trajectory is not None))]
    lines.extend("\t".join(cells) for cells in trace_rows(result))
    return "\n".join(lines) + "\n"


def write_trace(result: TaskResult, path: str | Path) -> None:
    """Write the trace TSV to `path` atomically (no half-written file on error)."""
    write_text_atomic(path, trace_text(result))
