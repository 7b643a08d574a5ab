"""The trace of a task as the supervisor records it: every row, or, for a long run, only what the
result needs, with every row streamed to listeners as it is recorded.

`TraceLog(keep_all=True)` (the default) keeps every TraceRow in `rows`: the web app, the figures,
the experiments read them. `TraceLog(keep_all=False)` keeps the first row (the initial state) and
the last one (the final state), and counts them all (`count`): memory stays flat however long the
run (`momas run` without --trace). Listeners (callables taking a TraceRow) see every row when it
is recorded, in order: a trace file written as the run goes (momas.trace.TraceFile).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from momas.control.task import TraceRow


class TraceLog:
    """Where the supervisor appends its trace rows (row 0: the initial state)."""

    def __init__(self, keep_all: bool = True, listeners: Iterable[Callable[[TraceRow], None]] = ()):
        self.keep_all = keep_all
        self.rows: list[TraceRow] = []
        self._listeners = tuple(listeners)
        self._count = 0
        # The plain list's append when there is nothing else to do: the round loop pays nothing more.
        self.append: Callable[[TraceRow], None] = (
            self.rows.append if keep_all and not self._listeners else self._append)

    def _append(self, row: TraceRow) -> None:
        self._count += 1
        if self.keep_all or len(self.rows) < 2:
            self.rows.append(row)
        else:
            self.rows[1] = row
        for listener in self._listeners:
            listener(row)

    @property
    def listeners(self) -> tuple[Callable[[TraceRow], None], ...]:
        return self._listeners

    @property
    def count(self) -> int:
        """How many rows were recorded (kept or not)."""
        return len(self.rows) if self.keep_all else self._count

    @property
    def complete(self) -> bool:
        """Every row recorded is in `rows`."""
        return self.keep_all or self._count == len(self.rows)

    def replay(self, rows: Iterable[TraceRow]) -> None:
        """Record `rows` (a finished run's trace, from a runtime that kept it whole)."""
        for row in rows:
            self.append(row)
