"""Where the supervisor's target comes from, round by round: a part of the supervisor
(control/round_extension.py).

- `StaticTarget` (the thesis): the operator's target, sent once; the round-1 CFP stands for the
  whole task (docs/spec.md section 2). The task ends "reached" when f_obj is below the tolerance,
  "stalled" when no agent can improve.
- `MovingTarget` (beyond the thesis): each round opens with a REQUEST to the target-localisation
  agent (control/system_agents.py), whose INFORM gives the round's target; the supervisor then
  sends INFORM and a CFP that is not standing (`standing` False: it holds for its round only). A
  round without improvement does not stall the task, which ends "tracked" after the trajectory's
  rounds; the position error after every round is recorded (`tracking_errors_mm`).

Both have the same interface: `target_mm` (the current target, world frame, mm), `trace_target_mm`
(what a trace row records of it: None for a static target), `standing`, `status(rounds, f_obj_mm)`
(the end status before a round opens, or None), `request(round_no, call, conversation_id)` (the
message that opens a round, or None) and `take(message)` (the INFORM with the round's target: True
if it was one). The moving target's `round_closed` hook records the tracking error and keeps the
task going.
"""

from __future__ import annotations

from typing import Any

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.round_extension import RoundExtension
from momas.control.system_agents import TARGET_LOCALISATION
from momas.control.trajectory import Trajectory

Target = tuple[float, float, float]


class StaticTarget(RoundExtension):
    """The operator's target, for the whole task; reached below `tolerance_mm`."""

    standing = True
    trace_target_mm = None

    def __init__(self, target_mm: Target, tolerance_mm: float):
        self.target_mm = target_mm
        self.tolerance_mm = tolerance_mm

    def status(self, rounds: int, f_obj_mm: float) -> str | None:
        return "reached" if f_obj_mm < self.tolerance_mm else None

    def request(self, round_no: int, call: str, conversation_id: str) -> ACLMessage | None:
        return None  # the target is known: the round opens with the INFORM

    def take(self, message: ACLMessage) -> bool:
        return False


class MovingTarget(RoundExtension):
    """A target read from the target-localisation agent every round (`terms`: its task terms)."""

    standing = False

    def __init__(self, trajectory: Trajectory, terms: dict[str, Any]):
        self.trajectory = trajectory
        self.terms = terms
        self.target_mm: Target = trajectory.target_mm(0)
        self.tracking_errors_mm: list[float] = []  # per round: the position error after the round (mm)

    @property
    def trace_target_mm(self) -> Target:
        return self.target_mm

    def status(self, rounds: int, f_obj_mm: float) -> str | None:
        return "tracked" if rounds >= self.trajectory.rounds else None

    def request(self, round_no: int, call: str, conversation_id: str) -> ACLMessage | None:
        """The REQUEST for round `round_no`'s target; it carries the agent's terms, so that a
        restarted target-localisation agent answers at once."""
        return ACLMessage(Performative.REQUEST, SUPERVISOR, (TARGET_LOCALISATION,), conversation_id,
                          {"round": round_no, "query": "target_mm", "task": self.terms}, reply_with=call)

    def take(self, message: ACLMessage) -> bool:
        if message.performative is not Performative.INFORM or message.sender != TARGET_LOCALISATION:
            return False
        x, y, z = message.content["target_mm"]
        self.target_mm = (x, y, z)
        return True

    def round_closed(self, run, moved: bool, settled: bool) -> bool:
        """Record the round's tracking error (the position error after it); a round without
        improvement does not stall the task: the target moves."""
        self.tracking_errors_mm.append(run.evaluated().position_error_mm)
        return True

    def result_fields(self, run) -> dict[str, Any]:
        return {"tracking_errors_mm": list(self.tracking_errors_mm)}


TargetSource = StaticTarget | MovingTarget


def target_source(task, system_terms: dict[str, dict[str, Any]]) -> TargetSource:
    """The target source of `task` (a Task); `system_terms`: control/system_agents.system_terms."""
    if task.trajectory is None:
        return StaticTarget(task.target_mm, task.tolerance_mm)
    return MovingTarget(task.trajectory, system_terms[TARGET_LOCALISATION])
