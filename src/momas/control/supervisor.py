"""The supervisor agent: the Contract-Net manager of a task.

Per round r it sends INFORM (the current state and f_obj) to every contractor; in round 1 it also
sends the CFP carrying the target, which stands for the whole task when the target is static
(SYSTEM.md section 2). It waits for a PROPOSE or REFUSE from each contractor, or for the deadline
(the runtime calls `on_deadline`; a missing answer counts as no proposal), accepts the single best
proposal (smallest f_obj; ties to the first in roster order joint1..jointn, base), rejects the
others, has the virtual robot execute the move, and starts the next round, until the error is
below the tolerance ("reached"), no agent improves ("stalled") or the round limit
("max_iterations"). It then sends End (CANCEL) to every contractor. No I/O, no clock.
"""

from __future__ import annotations

from momas.acl.message import END, ACLMessage, Performative
from momas.control.agents import IMPROVEMENT_MM
from momas.control.moves import SUPERVISOR
from momas.control.task import Task, TaskResult, TraceRow
from momas.control.virtual_robot import VirtualRobot
from momas.robot.incremental import IncrementalKinematics
from momas.robot.workspace import vertical_reach_mm

_ANSWERS = (Performative.PROPOSE, Performative.REFUSE)


class Supervisor:
    """Runs one task over a roster of contractor names (in tie-breaking order)."""

    name = SUPERVISOR

    def __init__(self, task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics,
                 conversation_id: str, deadline_s: float | None = None):
        self.task = task
        self.roster = roster
        self._roster_set = frozenset(roster)
        self.kinematics = kinematics
        self.conversation_id = conversation_id
        self.deadline_s = deadline_s
        self.robot = VirtualRobot(task.initial.key(), task.steps, task.failed_joints, task.base_failed)
        self.rounds = 0
        self.trace: list[TraceRow] = []
        self.status: str | None = None
        self.silent_agents: list[str] = []  # contractors that missed a deadline, in order of loss
        self.ignored: list[ACLMessage] = []  # answers from outside the roster or for another round
        self._answers: dict[str, ACLMessage] = {}
        self._call_id: str | None = None
        self._f_obj_mm = 0.0

    @property
    def finished(self) -> bool:
        return self.status is not None

    @property
    def round_open(self) -> bool:
        return self._call_id is not None

    def result(self, runtime: str) -> TaskResult:
        return TaskResult(self.task, self.status or "running", self.rounds, self.trace, runtime,
                          list(self.silent_agents))

    def start(self) -> list[ACLMessage]:
        """Check reachability, record the initial state and open the first round."""
        self._record(0)
        if not self.task.base_failed and not self.target_reachable():
            return self._finish("unreachable")
        return self._next_round()

    def target_reachable(self) -> bool:
        """A working base can go anywhere on the floor: the height decides (see workspace.py)."""
        low, high = vertical_reach_mm(self.task.model)
        return max(low, 0.0) <= self.task.target_mm[2] <= high

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        """Collect one contractor's answer; close the round when everyone has answered."""
        if message.performative not in _ANSWERS:
            return []
        if message.sender not in self._roster_set or message.in_reply_to != self._call_id:
            self.ignored.append(message)
            return []
        self._answers[message.sender] = message
        if len(self._answers) == len(self.roster):
            return self._close_round()
        return []

    def on_deadline(self) -> list[ACLMessage]:
        """The reply-by deadline passed: decide with the answers that arrived."""
        if not self.round_open:
            return []
        for name in self.roster:
            if name not in self._answers and name not in self.silent_agents:
                self.silent_agents.append(name)
        return self._close_round()

    def _close_round(self) -> list[ACLMessage]:
        round_no = self.rounds
        call = self._call_id
        self._call_id = None
        best = None
        bar = self._f_obj_mm - IMPROVEMENT_MM
        for name in self.roster:
            answer = self._answers.get(name)
            if answer is not None and answer.performative is Performative.PROPOSE:
                f = answer.content["f_obj_mm"]
                if f < bar:
                    best, bar = answer, f - IMPROVEMENT_MM
        self._answers = {}
        if best is None:
            return self._finish("stalled")
        move = best.content["move"]
        out = [ACLMessage(Performative.ACCEPT_PROPOSAL, SUPERVISOR, (best.sender,), self.conversation_id,
                          {"round": round_no, "move": move}, in_reply_to=call)]
        others = tuple(name for name in self.roster if name != best.sender)
        if others:
            out.append(ACLMessage(Performative.REJECT_PROPOSAL, SUPERVISOR, others, self.conversation_id,
                                  {"round": round_no}, in_reply_to=call))
        self.robot.execute(best.sender, move)
        self._record(round_no)
        out.extend(self._next_round())
        return out

    def _record(self, iteration: int) -> None:
        chain = self.kinematics.chain_pass(self.robot.key, self.task.target_mm)
        self._f_obj_mm = chain.distance_mm
        self.trace.append(TraceRow(iteration, self.robot.key, chain.effector_mm, chain.distance_mm))

    def _next_round(self) -> list[ACLMessage]:
        if self._f_obj_mm < self.task.tolerance_mm:
            return self._finish("reached")
        if self.rounds >= self.task.max_rounds:
            return self._finish("max_iterations")
        self.rounds += 1
        self._call_id = call = f"round-{self.rounds}"
        out = [ACLMessage(Performative.INFORM, SUPERVISOR, self.roster, self.conversation_id,
                          {"round": self.rounds, "state": self.robot.key, "f_obj_mm": self._f_obj_mm},
                          reply_with=call, reply_by_s=self.deadline_s)]
        if self.rounds == 1:
            out.append(ACLMessage(Performative.CFP, SUPERVISOR, self.roster, self.conversation_id,
                                  {"round": 1, "target_mm": self.task.target_mm, "standing": True},
                                  reply_with=call, reply_by_s=self.deadline_s))
        return out

    def _finish(self, status: str) -> list[ACLMessage]:
        self.status = status
        return [ACLMessage(END, SUPERVISOR, self.roster, self.conversation_id, {"status": status})]
