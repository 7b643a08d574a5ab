"""A task run through momas.api.run_task in a thread under a paused RunControl, step by step (the
run-control tests: test_run_control.py, test_web_spade_controls.py)."""

from __future__ import annotations

import threading

from momas.api import TaskRequest, resolve, run_task
from momas.control.contract_terms import contractor_roster
from momas.result import result_json
from momas.runtime.options import RuntimeOptions
from momas.runtime.run_control import RunControl
from web_helpers import wait_for


class ControlledRun:
    """`request` run on `runtime` in a thread with a paused RunControl (held at round 1); `rounds`:
    the rounds whose INFORM the observer saw (before any agent had it)."""

    def __init__(self, request: TaskRequest, runtime: str):
        task = resolve(request)
        self.control = RunControl(contractor_roster(task.model))
        self.control.pause()  # held at round 1
        self.rounds: list[int] = []
        self.result = self.error = None
        options = RuntimeOptions(deadline_ms=20_000)  # a loaded machine must not lose an agent
        self._thread = threading.Thread(target=self._run, args=(task, runtime, options), daemon=True)
        self._thread.start()

    def _run(self, task, runtime, options) -> None:
        try:
            self.result = run_task(task, runtime, self._observe, options, control=self.control)
        except BaseException as exc:  # the test says so
            self.error = exc

    def _observe(self, message) -> None:
        if message.performative.value == "inform" and message.sender == "supervisor":
            self.rounds.append(message.content["round"])

    def held_at(self, round_no: int) -> None:
        """Wait until the task is held at round `round_no` (its INFORM seen, nothing after it)."""
        wait_for(lambda: self.control.held and self.rounds[-1:] == [round_no], f"held at round {round_no}",
                 timeout_s=120)

    def step(self) -> int:
        """One more round; returns the round it is then held at."""
        after = self.rounds[-1]
        self.control.step()
        self.held_at(after + 1)
        return after + 1

    def end(self) -> dict:
        self._thread.join(120)
        assert self.error is None, self.error
        return result_json(self.result)

    def step_to(self, round_no: int) -> None:
        """Single rounds until held at round `round_no`."""
        self.held_at(1)
        while self.rounds[-1] < round_no:
            self.step()
