"""The operator's controls of one running task: pause, resume, step (one round), pace, stop, break a part.

One `RunControl` per task, given to `momas.api.run_task(control=...)` and from there to the task's
supervisor (`Supervisor(control=...)`): the same object and the same code on every runtime.

- Stop and faults go to the supervisor (`Supervisor.request_stop`, `Supervisor.inject_fault`),
  which applies them when its next round opens; asked before the supervisor exists (a spade task
  still logging in), they are kept and handed to it when it is built (`attach`).
- Pace and pause are waits at the round boundary, made by the runtime that delivers the
  supervisor's messages: `before_round` before the observer sees the supervisor's INFORM that
  opens a round (`opens_round`), `at_round` right after, before any agent has it. The direct
  runtime waits in the task's own thread (`observing` wraps its observer); the spade runtime
  awaits `before_round_async` / `at_round_async` on SPADE's event loop, which goes on serving the
  other tasks meanwhile.

A paused task is held at the round it just opened (the observer has seen its INFORM: the round and
the state it starts from) before its agents are asked; `step` lets exactly one more round open,
then holds again; `resume` goes on at the pace; `stop` (and `release`, at a server's shutdown)
never holds or paces again. Every method is safe from any thread (and `stop` from a signal
handler: the lock is reentrant). Pacing and pausing never change the result, only when the rounds
happen.
"""

from __future__ import annotations

import asyncio
import math
import threading
import time
from collections.abc import Callable

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.system_agents import SYSTEM_AGENTS
from momas.errors import must_be

_INFORM = Performative.INFORM
_GO = None  # a wait's decision: go on (else the seconds to wait, math.inf: until something changes)


def opens_round(message: ACLMessage) -> bool:
    """The supervisor's INFORM that opens a round (its number and the state the round starts from):
    to the contractors (an INFORM to system agents alone briefs a restarted one again)."""
    return message.performative is _INFORM and message.sender == SUPERVISOR \
        and not all(name in SYSTEM_AGENTS for name in message.receivers)


class RunControl:
    """Pace (rounds per second, None: full speed), pause, single rounds, stop and faults of one task.

    roster: the task's contractor names (control.contract_terms.contractor_roster), which a fault
    may name; on_hold(): called once each time the task comes to be held at a paused round (with
    the control's lock held: it must not call the control)."""

    def __init__(self, roster: tuple[str, ...], rounds_per_s: float | None = None,
                 on_hold: Callable[[], None] | None = None):
        self.roster = tuple(roster)
        self.on_hold = on_hold
        self._cond = threading.Condition(threading.RLock())
        self._rounds_per_s = rounds_per_s
        self._paused = False
        self._steps = 0  # rounds let through while paused
        self._released = False
        self._held = False  # the runtime is waiting in `at_round`
        self._next_s: float | None = None  # monotonic time the next round may open
        self._waiters: list[tuple[asyncio.AbstractEventLoop, asyncio.Future]] = []  # the async waits
        self._supervisor = None
        self._stop_status: str | None = None  # asked before the supervisor was attached
        self._faults: list[tuple[str, bool]] = []  # likewise

    @property
    def rounds_per_s(self) -> float | None:
        return self._rounds_per_s

    @property
    def paused(self) -> bool:
        return self._paused

    @property
    def held(self) -> bool:
        """True while the runtime waits at a paused round (the round count cannot change)."""
        return self._held

    # The operator's side.

    def pause(self) -> None:
        """Hold the task at the next round it opens."""
        with self._cond:
            self._paused, self._steps = True, 0

    def resume(self) -> None:
        with self._cond:
            self._paused, self._steps, self._next_s = False, 0, None
            self._notify()

    def step(self) -> None:
        """Let one more round open, then hold again (meant for a paused task)."""
        with self._cond:
            self._steps += 1
            self._notify()

    def set_pace(self, rounds_per_s: float | None) -> None:
        """Change the pace from the next round on (a long wait in progress is cut short)."""
        with self._cond:
            self._rounds_per_s = rounds_per_s
            self._next_s = None
            self._notify()

    def release(self) -> None:
        """Never wait again (the task is stopping, or the server shuts down)."""
        with self._cond:
            self._released = True
            self._notify()

    def stop(self, status: str = "stopped") -> None:
        """End the task when its next round would open, with `status` ("stopped": the operator's;
        "interrupted": a signal's), and never wait again."""
        with self._cond:
            if self._supervisor is not None:
                self._supervisor.request_stop(status)
            else:
                self._stop_status = status
            self._released = True
            self._notify()

    def break_part(self, part: str, silent: bool = False) -> None:
        """Break `part` (a name of the roster: joint1..jointn, base) from the next round on
        (InvalidInput "part: ..." for another name)."""
        if part not in self.roster:
            raise must_be("part", f"one of {', '.join(self.roster)}", f"{part!r}")
        with self._cond:
            if self._supervisor is not None:
                self._supervisor.inject_fault(part, silent)
            else:
                self._faults.append((part, silent))

    def attach(self, supervisor) -> None:
        """The task's supervisor is built (its constructor calls this): the stop and the faults
        asked so far go to it, and from now on at once."""
        with self._cond:
            self._supervisor = supervisor
            for part, silent in self._faults:
                supervisor.inject_fault(part, silent)
            self._faults.clear()
            if self._stop_status is not None:
                supervisor.request_stop(self._stop_status)

    # The runtime's side: the waits at the round boundary.

    def before_round(self) -> None:
        """Wait until the next round may open at the pace (a pace change applies at once)."""
        self._wait(self._pace_decision)

    def at_round(self) -> None:
        """While paused, wait for a step, a resume or a stop; a step lets this round go (used up)."""
        self._wait(self._hold_decision)

    async def before_round_async(self) -> None:
        """`before_round` for a runtime on an event loop: the loop goes on meanwhile."""
        await self._wait_async(self._pace_decision)

    async def at_round_async(self) -> None:
        """`at_round` for a runtime on an event loop: the loop goes on meanwhile."""
        await self._wait_async(self._hold_decision)

    def observing(self, observer: Callable[[ACLMessage], None] | None) -> Callable[[ACLMessage], None]:
        """`observer` (or none) with the round boundary's waits around the INFORM that opens a
        round, for a runtime that calls its observer in the task's own thread before it delivers
        each message (the direct runtime)."""
        def observe(message: ACLMessage) -> None:
            opens = opens_round(message)
            if opens:
                self.before_round()
            if observer is not None:
                observer(message)
            if opens:
                self.at_round()
        return observe

    def _pace_decision(self) -> float | None:
        """With the lock held: go on (None), or the seconds to wait for the pace."""
        if self._released or not self._rounds_per_s:
            return _GO
        now_s = time.monotonic()
        if self._next_s is None:
            self._next_s = now_s
        if now_s >= self._next_s:
            self._next_s = max(self._next_s + 1.0 / self._rounds_per_s, now_s)
            return _GO
        return self._next_s - now_s

    def _hold_decision(self) -> float | None:
        """With the lock held: go on (None, using up a step), or wait until something changes (inf)."""
        if self._paused and not self._steps and not self._released:
            if not self._held and self.on_hold is not None:
                self.on_hold()
            self._held = True
            return math.inf
        self._held = False
        if self._paused and self._steps:
            self._steps -= 1
        return _GO

    def _wait(self, decision: Callable[[], float | None]) -> None:
        with self._cond:
            while (wait_s := decision()) is not _GO:
                self._cond.wait(None if wait_s == math.inf else wait_s)

    async def _wait_async(self, decision: Callable[[], float | None]) -> None:
        loop = asyncio.get_running_loop()
        while True:
            with self._cond:
                wait_s = decision()
                if wait_s is _GO:
                    return
                woken = loop.create_future()
                waiter = (loop, woken)
                self._waiters.append(waiter)
            try:
                await asyncio.wait_for(woken, None if wait_s == math.inf else wait_s)
            except asyncio.TimeoutError:
                pass
            finally:
                with self._cond:
                    self._waiters.remove(waiter)

    def _notify(self) -> None:
        """With the lock held: wake every wait, in threads and on event loops, to decide again."""
        self._cond.notify_all()
        for loop, woken in self._waiters:
            loop.call_soon_threadsafe(_wake, woken)


def _wake(woken: asyncio.Future) -> None:
    if not woken.done():
        woken.set_result(None)
