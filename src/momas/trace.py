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

from momas.control.task import Task, TaskResult, TraceRow
from momas.io_atomic import AtomicFile, write_text_atomic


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
    return [row_values(result.task, row) for row in result.trace]


def row_values(task: Task, row: TraceRow) -> list[float]:
    """One row's numbers in surface units (the columns of trace_header after `iteration`)."""
    state = row.state
    return [*(spec.to_surface(q) for q, spec in zip(state.q, task.model.joints)), state.base_x_mm,
            state.base_y_mm, task.mode.heading_from_rad(state.base_theta_rad), *row.effector_mm, row.error_mm,
            *(row.target_mm or ())]


def row_cells(task: Task, row: TraceRow) -> list[str]:
    """One row of the trace file as strings: the iteration, then the numbers as the mode prints them."""
    values = row_values(task, row)
    if task.mode.thesis:
        n = len(row.state.q)
        decimals = [4] * n + [2, 2] + [4] * (len(values) - n - 2)
        cells = [thesis_number(v, d) for v, d in zip(values, decimals)]
    else:
        cells = [repr(float(v)) for v in values]
    return [str(row.round), *cells]


def trace_rows(result: TaskResult) -> list[list[str]]:
    """The trace as rows of strings (without the header)."""
    return [row_cells(result.task, row) for row in result.trace]


def header_line(task: Task) -> str:
    return "\t".join(trace_header(task.model.n_joints, task.trajectory is not None))


def trace_text(result: TaskResult) -> str:
    lines = [header_line(result.task)]
    lines.extend("\t".join(cells) for cells in trace_rows(result))
    return "\n".join(lines) + "\n"


class TraceFile:
    """A trace file written row by row as the run records them (a TraceLog listener,
    control/trace_log.py): the same bytes as write_trace, without holding the rows. The file
    appears under `path` at `commit()`, whole, or not at all (`discard()`)."""

    def __init__(self, path: str | Path, task: Task):
        self._task = task
        self._out = AtomicFile(path)
        self._error: OSError | None = None  # a failed write (a full disk): raised by commit()
        self._out.file.write(header_line(task) + "\n")

    def __call__(self, row: TraceRow) -> None:
        if self._error is None:
            try:
                self._out.file.write("\t".join(row_cells(self._task, row)) + "\n")
            except OSError as exc:  # the run goes on; the file is not made
                self._error = exc

    def commit(self) -> None:
        """Make the file, or raise the OSError of a write that failed (the file is then discarded)."""
        if self._error is not None:
            self._out.discard()
            raise self._error
        self._out.commit()

    def discard(self) -> None:
        self._out.discard()


def write_trace(result: TaskResult, path: str | Path) -> None:
    """Write the trace TSV to `path` atomically (no half-written file on error)."""
    write_text_atomic(path, trace_text(result))
