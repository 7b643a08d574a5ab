"""The simulator controls of a web task: pace, pause, single rounds, between the supervisor's rounds.

The task's worker thread (the direct runtime's round loop) calls `pace` before the observer sees
the supervisor's INFORM that opens a round, and `hold` right after: a paused task is held at the
round it just opened (the header's round; the 3-D view shows the state that round starts from, the
INFORM's state) before its agents are asked. `step` lets exactly one more round open, then holds
again; `resume` goes on at the pace; `release` (Stop, server shutdown) never holds or paces again.
The browser's requests call these from the server's threads: one condition variable. Pacing and
pausing never change the result, only when the rounds happen.
"""

from __future__ import annotations

import threading
import time


class RoundGate:
    """Pace (rounds per second, None: full speed), pause, single steps of one task."""

    def __init__(self, rounds_per_s: float | None):
        self._cond = threading.Condition()
        self._rounds_per_s = rounds_per_s
        self._paused = False
        self._steps = 0  # rounds let through while paused
        self._released = False
        self._held = False  # the worker is waiting in `hold`
        self._next_s: float | None = None  # monotonic time the next round may open

    @property
    def rounds_per_s(self) -> float | None:
        return self._rounds_per_s

    @property
    def paused(self) -> bool:
        return self._paused

    @property
    def held(self) -> bool:
        """True while the worker waits at a paused round (the round count cannot change)."""
        return self._held

    def set_pace(self, rounds_per_s: float | None) -> None:
        """Change the pace from the next round on (a long wait in progress is cut short)."""
        with self._cond:
            self._rounds_per_s = rounds_per_s
            self._next_s = None
            self._cond.notify_all()

    def pause(self) -> None:
        with self._cond:
            self._paused, self._steps = True, 0

    def resume(self) -> None:
        with self._cond:
            self._paused, self._steps, self._next_s = False, 0, None
            self._cond.notify_all()

    def step(self) -> None:
        """Let one more round open, then hold again (the task must be paused)."""
        with self._cond:
            self._steps += 1
            self._cond.notify_all()

    def release(self) -> None:
        """Never wait again (the task is stopping, or the server shuts down)."""
        with self._cond:
            self._released = True
            self._cond.notify_all()

    def pace(self) -> None:
        """Wait until the next round may open at the pace (a pace change applies at once)."""
        with self._cond:
            while not self._released and self._rounds_per_s:
                now_s = time.monotonic()
                if self._next_s is None:
                    self._next_s = now_s
                if now_s >= self._next_s:
                    self._next_s = max(self._next_s + 1.0 / self._rounds_per_s, now_s)
                    return
                self._cond.wait(self._next_s - now_s)

    def hold(self, on_hold=None) -> None:
        """While paused, wait for a step, resume or release; a step lets this round go (used up).
        `on_hold()` is called once when the worker starts waiting (the round it is held at is open)."""
        with self._cond:
            while self._paused and not self._steps and not self._released:
                if not self._held and on_hold is not None:
                    on_hold()
                self._held = True
                self._cond.wait()
            self._held = False
            if self._paused and self._steps:
                self._steps -= 1
