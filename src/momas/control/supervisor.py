"""The supervisor agent: the Contract-Net manager of a task.

Per round r it sends INFORM (the current state, f_obj and the parts known to be broken) to every
contractor; in round 1 it also
sends the CFP carrying the target and the task's terms (control/contract_terms.py), which stands for the whole task when the target is static
(SYSTEM.md section 2). It waits for a PROPOSE or REFUSE from each contractor, or for the deadline
(the runtime calls `on_deadline`; a missing answer counts as no proposal), accepts the single best
proposal (smallest f_obj; ties to the first in roster order joint1..jointn, base), rejects the
others, has the virtual robot execute the move, and starts the next round, until the error is
below the tolerance ("reached"), no agent improves ("stalled"), the round limit
("max_iterations") or a stop requested by the operator (`request_stop`: "stopped"). It then sends End (CANCEL) to every contractor. No I/O, no clock.

Faults: a part (joint1..jointn, base) broken from the start, or injected during the run with
`inject_fault` (applied when the next round opens; safe to call from another thread), stops
moving on the virtual robot. Unless the fault is silent, the robot reports it: the part is listed
in the INFORM's "failed" field and its agent REFUSEs from then on.
"""

from __future__ import annotations

import math

from momas.acl.message import END, ACLMessage, Performative
from momas.control.agents import IMPROVEMENT_MM
from momas.control.contract_terms import contract_terms
from collections import deque

from momas.control.moves import BASE_AGENT, SUPERVISOR, joint_agent_name
from momas.control.task import Task, TaskResult, TraceRow
from momas.control.virtual_robot import VirtualRobot
from momas.robot.incremental import IncrementalKinematics
from momas.robot.workspace import reach_radius_mm, vertical_reach_mm

_ANSWERS = (Performative.PROPOSE, Performative.REFUSE)


class Supervisor:
    """Runs one task over a roster of contractor names (in tie-breaking order)."""

    name = SUPERVISOR

    def __init__(self, task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics,
                 conversation_id: str, deadline_s: float | None = None, robot=None):
        self.task = task
        self.roster = roster
        self._roster_set = frozenset(roster)
        self.kinematics = kinematics
        self.conversation_id = conversation_id
        self.deadline_s = deadline_s
        initially_broken = frozenset(
            {joint_agent_name(j) for j in task.failed_joints} | ({BASE_AGENT} if task.base_failed else set()))
        # The robot that executes accepted moves: anything with key, execute(agent, move) and
        # break_part(part) (a simulator backend, say); the kinematic virtual robot by default.
        self.robot = robot if robot is not None else VirtualRobot(task.initial.key(), task.steps)
        for part in initially_broken:
            self.robot.break_part(part)
        self.known_failed: tuple[str, ...] = tuple(n for n in roster if n in initially_broken)
        self._pending_faults: deque[tuple[str, bool]] = deque()
        self._stop_requested = False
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
        """A working base can go anywhere on the floor: the height decides (see workspace.py).
        A fixed base also bounds the distance from the base origin."""
        model, (x, y, z) = self.task.model, self.task.target_mm
        low, high = vertical_reach_mm(model)
        if not max(low, 0.0) <= z <= high:
            return False
        if model.base.mobile:
            return True
        initial = self.task.initial
        return math.hypot(x - initial.base_x_mm, y - initial.base_y_mm, z) <= reach_radius_mm(model)

    def inject_fault(self, part: str, silent: bool = False) -> None:
        """Break `part` (an agent name of the roster) from the next round on."""
        if part not in self._roster_set:
            raise ValueError(f"part: must be one of {', '.join(self.roster)}, got {part!r}")
        self._pending_faults.append((part, silent))

    def request_stop(self) -> None:
        """Stop the task when the next round would open (status "stopped"); safe from another thread."""
        self._stop_requested = True

    def _apply_pending_faults(self) -> None:
        while self._pending_faults:
            part, silent = self._pending_faults.popleft()
            self.robot.break_part(part)
            if not silent and part not in self.known_failed:
                self.known_failed = tuple(n for n in self.roster if n in self.known_failed or n == part)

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
        if self._stop_requested:
            return self._finish("stopped")
        self._apply_pending_faults()
        self.rounds += 1
        self._call_id = call = f"round-{self.rounds}"
        out = [ACLMessage(Performative.INFORM, SUPERVISOR, self.roster, self.conversation_id,
                          {"round": self.rounds, "state": self.robot.key, "f_obj_mm": self._f_obj_mm,
                           "failed": self.known_failed},
                          reply_with=call, reply_by_s=self.deadline_s)]
        if self.rounds == 1:
            out.append(ACLMessage(Performative.CFP, SUPERVISOR, self.roster, self.conversation_id,
                                  {"round": 1, "target_mm": self.task.target_mm, "standing": True,
                                   "task": contract_terms(self.task)},
                                  reply_with=call, reply_by_s=self.deadline_s))
        return out

    def _finish(self, status: str) -> list[ACLMessage]:
        self.status = status
        return [ACLMessage(END, SUPERVISOR, self.roster, self.conversation_id, {"status": status})]
