"""The supervisor agent: the Contract-Net manager of a task.

Per round r it sends INFORM (the current state, f_obj and the parts known to be broken) to every
contractor; in round 1 it also sends the CFP carrying the target and the task's terms
(control/contract_terms.py), which stands for the whole task when the target is static
(SYSTEM.md section 2). It waits for a PROPOSE or REFUSE from each contractor, or for the deadline
(the runtime calls `on_deadline`; a missing answer counts as no proposal), accepts the single best
proposal (smallest f_obj; ties to the first in roster order joint1..jointn, base), rejects the
others, has the virtual robot execute the move, and starts the next round, until the error is
below the tolerance ("reached"), no agent improves ("stalled"), the round limit
("max_iterations") or a stop requested by the operator (`request_stop`: "stopped"). It then sends
End (CANCEL) to every contractor and system agent. No I/O, no clock.

Faults: a part (joint1..jointn, base) broken from the start, or injected during the run with
`inject_fault` (applied when the next round opens; safe to call from another thread), stops
moving on the virtual robot. Unless the fault is silent, the robot reports it: the part is listed
in the INFORM's "failed" field and its agent REFUSEs from then on. A silent fault is noticed from
the state feedback: when an accepted move leaves the state unchanged, the supervisor marks that
part as failed (listed in the next INFORM, recorded in `detected_faults`), so that its agent stops
proposing. Faults can be scheduled for a round (Task.fault_round).

Beyond the thesis (off by default): adaptive footsteps (control/step_policy.py: the INFORM then
carries the steps, and a round without improvement may be repeated with smaller steps), escapes
from local minima and from descents that crawl (control/escape.py), a moving target (the
supervisor REQUESTs the round's target from the target-localisation agent, then sends INFORM and
a non-standing CFP every round; the task ends after the trajectory's rounds with status
"tracked"), and orientation targets (the CFP carries the target rotation; f_obj becomes the
weighted pose error).
"""

from __future__ import annotations

import math
import random
from collections import deque

from momas.acl.message import END, ACLMessage, Performative
from momas.control.agents import IMPROVEMENT_MM
from momas.control.contract_terms import contract_terms
from momas.control.escape import STAGNATION_RATIO, STAGNATION_ROUNDS, perturbed_key
from momas.control.moves import BASE_AGENT, SUPERVISOR, joint_agent_name
from momas.control.step_policy import step_policy
from momas.control.system_agents import PERCEPTION, TARGET_LOCALISATION, system_terms
from momas.control.task import FaultEvent, Task, TaskResult, TraceRow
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
        faulty = frozenset(
            {joint_agent_name(j) for j in task.failed_joints} | ({BASE_AGENT} if task.base_failed else set()))
        self._scheduled_faults = tuple(n for n in roster if n in faulty) if task.fault_round is not None else ()
        initially_broken = faulty if task.fault_round is None else frozenset()
        # The robot that executes accepted moves: anything with key, execute(agent, move) and
        # break_part(part) (a simulator backend, say); the kinematic virtual robot by default.
        self.robot = robot if robot is not None else VirtualRobot(task.initial.key(), task.steps)
        for part in initially_broken:
            self.robot.break_part(part)
        self.known_failed: tuple[str, ...] = tuple(
            n for n in roster if n in initially_broken and not task.silent_fault)
        self._pending_faults: deque[tuple[str, bool, str]] = deque()  # (part, silent, source)
        self.detected_faults: list[tuple[str, int]] = []
        self.fault_events: list[FaultEvent] = [
            FaultEvent(n, 0, task.silent_fault, "start") for n in roster if n in initially_broken]
        self.policy = step_policy(task.step_policy, task.steps, task.min_steps or task.steps, roster)
        self._adaptive = self.policy.adaptive
        self._fault_round = task.fault_round
        self._obstacles = bool(task.obstacles)
        self.target_mm = task.target_mm
        self._moving = task.trajectory is not None
        self.tracking_errors_mm: list[float] = []
        self._escapes_left = task.escapes
        self._rng = random.Random(task.seed)
        self._best: tuple[float, tuple[float, ...]] | None = None  # (f_obj, state) of the best minimum
        self._watch: tuple[int, float] = (STAGNATION_ROUNDS, math.inf)  # (round of the next check, f_obj)
        self.escapes = {"tried": 0, "improved": 0, "backtracked": 0} if task.escapes else None
        self._cfp_extra = {} if task.target_rotation is None else {
            "target_rotation": task.target_rotation,
            "orientation_weight_mm_per_deg": task.orientation_weight_mm_per_deg}
        self._inform_receivers = roster
        # The system agents' terms (they may run in another process): in every REQUEST to target
        # localisation (a restarted one answers at once), in the round-1 INFORM for perception.
        self.system_terms = system_terms(task)
        self._end_receivers = (*roster, *self.system_terms)
        self._detour_mm = 0.0  # with obstacles: the base's detour around what it has sensed
        if task.obstacles:  # the perception agent reads the state from the round's INFORM
            self._inform_receivers = (*roster, PERCEPTION)
            self._cfp_extra["footprint_mm"] = task.model.base.footprint_mm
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
        orientation = None
        if self.task.target_rotation is not None:
            orientation = self._evaluate(self.robot.key).orientation_error_deg
        return TaskResult(self.task, self.status or "running", self.rounds, self.trace, runtime,
                          list(self.silent_agents), detected_faults=list(self.detected_faults),
                          fault_events=list(self.fault_events),
                          tracking_errors_mm=list(self.tracking_errors_mm),
                          escapes=dict(self.escapes) if self.escapes is not None else None,
                          orientation_error_deg=orientation)

    def start(self) -> list[ACLMessage]:
        """Check reachability, record the initial state and open the first round."""
        if self._moving:
            self.target_mm = self.task.trajectory.target_mm(0)
        self._record(0)
        if not self.task.base_failed and not self.target_reachable():
            return self._finish("unreachable")
        return self._next_round()

    def target_reachable(self) -> bool:
        """A working base can go anywhere on the floor: the height decides (see workspace.py).
        A fixed base also bounds the distance from the base origin."""
        model, (x, y, z) = self.task.model, self.target_mm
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
        self._pending_faults.append((part, silent, "operator"))

    def request_stop(self) -> None:
        """Stop the task when the next round would open (status "stopped"); safe from another thread."""
        self._stop_requested = True

    def _apply_pending_faults(self) -> None:
        while self._pending_faults:
            part, silent, source = self._pending_faults.popleft()
            if part not in self.robot.broken:
                self.fault_events.append(FaultEvent(part, self.rounds + 1, silent, source))
            self.robot.break_part(part)
            if not silent and part not in self.known_failed:
                self.known_failed = tuple(n for n in self.roster if n in self.known_failed or n == part)

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        """Collect one contractor's answer; close the round when everyone has answered."""
        if message.performative not in _ANSWERS:
            if message.performative is Performative.INFORM and message.sender == TARGET_LOCALISATION \
                    and message.in_reply_to == self._call_id and self.round_open:
                self.target_mm = tuple(message.content["target_mm"])
                self._f_obj_mm = self._evaluate(self.robot.key).distance_mm
                return self._call_for_proposals()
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
        answers, self._answers = self._answers, {}
        if best is None:
            if self.policy.after_round(answers, self._f_obj_mm, False) or self._moving:
                self._track()
                return self._next_round()
            if self._escape():
                return self._next_round()
            return self._finish("stalled")
        move = best.content["move"]
        out = [ACLMessage(Performative.ACCEPT_PROPOSAL, SUPERVISOR, (best.sender,), self.conversation_id,
                          {"round": round_no, "move": move}, in_reply_to=call)]
        others = tuple(name for name in self.roster if name != best.sender)
        if others:
            out.append(ACLMessage(Performative.REJECT_PROPOSAL, SUPERVISOR, others, self.conversation_id,
                                  {"round": round_no}, in_reply_to=call))
        before, f_before_mm = self.robot.key, self._f_obj_mm
        if self._obstacles and "detour_mm" in best.content:
            self._detour_mm = best.content["detour_mm"]
        # The move is executed with the steps the agent was sent (the task's, under the fixed policy).
        after = self.robot.execute(best.sender, move, self.policy.steps_of(best.sender))
        if after == before:
            self._mark_failed(best.sender, round_no)  # the state feedback shows that nothing moved
        else:
            self._record(round_no)
        if self._adaptive:
            self.policy.after_round(answers, f_before_mm, True)
        if self._moving:
            self._track()
        elif self._escapes_left and self.rounds >= self._watch[0] and self._stagnating():
            self._escape()
        out.extend(self._next_round())
        return out

    def _stagnating(self) -> bool:
        """f_obj fell by less than 1 - STAGNATION_RATIO since the last check (see escape.py)."""
        stagnant = self._f_obj_mm > STAGNATION_RATIO * self._watch[1]
        self._watch = (self.rounds + STAGNATION_ROUNDS, self._f_obj_mm)
        return stagnant

    def _evaluate(self, key: tuple[float, ...]):
        """The chain pass of `key` for the current target (with the orientation term if any)."""
        task = self.task
        if task.target_rotation is None:
            return self.kinematics.chain_pass(key, self.target_mm)
        return self.kinematics.pose_pass(key, self.target_mm, task.target_rotation, task.orientation_weight_mm_per_deg)

    def _record(self, iteration: int) -> None:
        key = self.robot.key
        if self.task.target_rotation is None:
            chain = self.kinematics.chain_pass(key, self.target_mm)
            error_mm = chain.distance_mm
        else:
            chain = self._evaluate(key)
            error_mm = chain.position_error_mm
        self._f_obj_mm = chain.distance_mm + self._detour_mm
        self.trace.append(TraceRow(iteration, key, chain.effector_mm, error_mm,
                                   self.target_mm if self._moving else None))

    def _track(self) -> None:
        """Record the round's tracking error (moving target): the position error after the round."""
        self.tracking_errors_mm.append(self._evaluate(self.robot.key).position_error_mm)

    def _mark_failed(self, part: str, round_no: int) -> None:
        """A part that did not execute its accepted move is broken: list it and stop accepting it."""
        if part not in self.known_failed:
            self.known_failed = tuple(n for n in self.roster if n in self.known_failed or n == part)
            self.detected_faults.append((part, round_no))

    def _escape(self) -> bool:
        """At a local minimum: remember it, restart from a perturbed configuration (see escape.py)."""
        if self._escapes_left <= 0 or self._f_obj_mm < self.task.tolerance_mm or not hasattr(self.robot, "jump"):
            return False  # (a simulator backend cannot be set to a configuration)
        if self._best is None or self._f_obj_mm < self._best[0] - IMPROVEMENT_MM:
            if self._best is not None:
                self.escapes["improved"] += 1  # type: ignore[index]
            self._best = (self._f_obj_mm, self.robot.key)
        self._escapes_left -= 1
        self.escapes["tried"] += 1  # type: ignore[index]
        self.robot.jump(perturbed_key(self.robot.key, self.task.model, self.robot.broken, self._rng))
        self.policy.reset()
        self._record(self.rounds)
        self._watch = (self.rounds + STAGNATION_ROUNDS, self._f_obj_mm)
        return True

    def _backtrack(self) -> None:
        """At the end of the escapes: go back to the best minimum if the last one is worse."""
        if self._best is None:
            return
        if self._f_obj_mm < self._best[0] - IMPROVEMENT_MM:
            self.escapes["improved"] += 1  # type: ignore[index]
        elif self._f_obj_mm > self._best[0]:
            self.robot.jump(self._best[1])
            self.escapes["backtracked"] += 1  # type: ignore[index]
            self._record(self.rounds)

    def _next_round(self) -> list[ACLMessage]:
        if self._moving:
            if self.rounds >= min(self.task.trajectory.rounds, self.task.max_rounds):
                return self._finish("tracked" if self.rounds >= self.task.trajectory.rounds else "max_iterations")
        elif self._f_obj_mm < self.task.tolerance_mm:
            return self._finish("reached")
        if self.rounds >= self.task.max_rounds:
            return self._finish("max_iterations")
        if self._stop_requested:
            return self._finish("stopped")
        if self.rounds + 1 == self._fault_round:
            self._pending_faults.extend((part, self.task.silent_fault, "scheduled") for part in self._scheduled_faults)
        self._apply_pending_faults()
        self.rounds += 1
        self._call_id = call = f"round-{self.rounds}"
        if self._moving:
            return [ACLMessage(Performative.REQUEST, SUPERVISOR, (TARGET_LOCALISATION,), self.conversation_id,
                               {"round": self.rounds, "query": "target_mm",
                                "task": self.system_terms[TARGET_LOCALISATION]}, reply_with=call)]
        return self._call_for_proposals()

    def _call_for_proposals(self) -> list[ACLMessage]:
        """The round's INFORM, and the CFP (once if it stands for the task, every round if the target moves)."""
        call = self._call_id
        content = {"round": self.rounds, "state": self.robot.key, "f_obj_mm": self._f_obj_mm,
                   "failed": self.known_failed}
        if self._adaptive:
            content["steps"] = self.policy.content()
        if self._obstacles:
            content["detour_mm"] = self._detour_mm
            if self.rounds == 1:
                content["task"] = self.system_terms[PERCEPTION]
        out = [ACLMessage(Performative.INFORM, SUPERVISOR, self._inform_receivers, self.conversation_id, content,
                          reply_with=call, reply_by_s=self.deadline_s)]
        if self.rounds == 1 or self._moving:
            out.append(ACLMessage(Performative.CFP, SUPERVISOR, self.roster, self.conversation_id,
                                  {"round": self.rounds, "target_mm": self.target_mm, "standing": not self._moving,
                                   **self._cfp_extra, **({"task": contract_terms(self.task)} if self.rounds == 1 else {})},
                                  reply_with=call, reply_by_s=self.deadline_s))
        return out

    def _finish(self, status: str) -> list[ACLMessage]:
        if status in ("stalled", "max_iterations"):
            self._backtrack()
        self.status = status
        return [ACLMessage(END, SUPERVISOR, self._end_receivers, self.conversation_id, {"status": status})]
