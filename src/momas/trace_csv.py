"""The trace as CSV (`momas run --trace-csv PATH`, `momas.run(..., outputs=[TraceCsvSink(path)])`):
the TSV trace's columns and numbers (momas.trace: the header, each row as the mode prints it),
comma-separated as RFC 4180 says (the csv module), for a spreadsheet or `pandas.read_csv`.

An output sink (momas.outputs): written row by row as the run records them; the file appears under
its path whole at the end, or not at all (a failed run, a full disk: InvalidInput "trace_csv: ...").
"""

from __future__ import annotations

import csv
from pathlib import Path

from momas.control.task import Task, TraceRow
from momas.io_atomic import AtomicFile, check_output_path, output_error, sweep_stale_temp_files
from momas.outputs import OutputSink
from momas.trace import row_cells, trace_header


class TraceCsvSink(OutputSink):
    """The trace as CSV at `path` (see the module docstring)."""

    field = "trace_csv"

    def __init__(self, path: str | Path):
        self.path = path
        self._out: AtomicFile | None = None
        self._error: OSError | None = None  # a failed write: raised by commit()

    def check(self, task: Task) -> None:
        check_output_path(self.field, self.path)
        sweep_stale_temp_files(Path(self.path).resolve().parent, Path(self.path).name)
        try:
            self._out = AtomicFile(self.path)
        except OSError as exc:
            raise output_error(self.field, self.path, exc) from None
        self._task = task
        self._writer = csv.writer(self._out.file, lineterminator="\n")
        self._write(trace_header(task.model.n_joints, task.trajectory is not None))
        self.on_row = self._row

    def _row(self, row: TraceRow) -> None:
        self._write(row_cells(self._task, row))

    def _write(self, cells: list[str]) -> None:
        if self._error is None:
            try:
                self._writer.writerow(cells)
            except OSError as exc:  # the run goes on; the file is not made
                self._error = exc

    def commit(self) -> None:
        if self._out is None:
            return
        try:
            if self._error is not None:
                raise self._error
            self._out.commit()
        except OSError as exc:
            self._out.discard()
            raise output_error(self.field, self.path, exc) from None

    def discard(self) -> None:
        if self._out is not None:
            self._out.discard()
