"""The supervisor agent: the Contract-Net manager of a task.

The core is JADE's ContractNetInitiator: `start` opens round 1; per round r it sends INFORM (the
current state, f_obj and the parts known to be broken) to every contractor, and in round 1 the CFP
carrying the target and the task's terms (control/contract_terms.py), which stands for the whole
task when the target is static (docs/spec.md section 2). `handle` collects a PROPOSE or REFUSE from
each contractor; when all have answered, or the reply-by deadline passed (the runtime calls
`on_deadline`; a missing answer counts as no proposal), the round closes: the single best proposal
(smallest f_obj; ties to the first in roster order joint1..jointn, base) gets ACCEPT_PROPOSAL, the
other contractors that PROPOSEd get REJECT_PROPOSAL (FIPA Contract-Net: not those that REFUSEd nor
the silent ones), the robot executes the move, and the next round opens, until the error is below
the tolerance ("reached"), no agent improves ("stalled"), the round limit ("max_iterations") or a
stop requested by the operator (`request_stop`: "stopped") or by a signal ("interrupted"). It then sends End (CANCEL) to every
contractor and system agent. `phase` (control/round_phase.py) says where the round stands. No I/O,
no clock.

Everything beyond that core is a part chosen when the supervisor is built (the registry
control/round_extensions.py), each implementing the hooks of control/round_extension.py: where the
target comes from (static, or moving: REQUESTed from the target-localisation agent every round),
the objective (position or pose, shared with the agents), the step policy, and the features the
task asks for (obstacle awareness, 3-D obstacles, composed rounds, escapes). The core names none
of them: it calls the hooks the parts fill in, in the registry's order.

Faults: a part (joint1..jointn, base) broken from the start, or injected during the run with
`inject_fault` (applied when the next round opens; safe to call from another thread), stops
moving on the robot. Unless the fault is silent, the robot reports it: the part is listed
in the INFORM's "failed" field and its agent REFUSEs from then on. A silent fault is noticed from
the state feedback: when an accepted move leaves the state unchanged, the supervisor marks that
part as failed (listed in the next INFORM, recorded in `detected_faults`), so that its agent stops
proposing. Faults can be scheduled for a round (Task.fault_round). Every fault applied, whatever
its source, is in `fault_events`. The operator's run control (momas.runtime.run_control: pause,
step, pace, stop, faults; the web app's) is attached to the supervisor that runs the task, on every
runtime: its stop and faults come in through `request_stop` and `inject_fault`.
"""

from __future__ import annotations

import math
from collections import deque

from momas.acl.message import END, ACLMessage, Performative
from momas.control.agents import IMPROVEMENT_MM
from momas.control.contract_terms import contract_terms
from momas.control.moves import BASE_AGENT, SUPERVISOR, joint_agent_name, state_slice
from momas.control.robot_backend import RobotBackend
from momas.control.round_extensions import RoundExtensions, round_extensions
from momas.control.round_phase import RoundPhase
from momas.control.hooks import hooks
from momas.control.step_policy import sized
from momas.control.system_agents import system_terms
from momas.control.task import FaultEvent, LostAgent, Task, TaskResult, TraceRow
from momas.control.trace_log import TraceLog
from momas.control.virtual_robot import VirtualRobot
from momas.errors import must_be
from momas.robot.incremental import IncrementalKinematics
from momas.robot.workspace import reach_radius_mm, vertical_reach_mm

_ANSWERS = (Performative.PROPOSE, Performative.REFUSE)
_PROPOSE = Performative.PROPOSE
_IDLE, _AWAITING_TARGET, _AWAITING_PROPOSALS, _FINISHED = (
    RoundPhase.IDLE, RoundPhase.AWAITING_TARGET, RoundPhase.AWAITING_PROPOSALS, RoundPhase.FINISHED)


class Supervisor:
    """Runs one task over a roster of contractor names (in tie-breaking order).

    robot: the backend that executes the accepted moves (default: the kinematic virtual robot);
    extensions: its parts (default: those the task asks for, control/round_extensions.py); trace: where the trace rows
    go (default: a TraceLog keeping every row; control/trace_log.py); control: the operator's
    controls of the task (runtime/run_control.py: pause, step, pace, stop, faults), attached here;
    the runtime that runs the supervisor makes its waits (None: no pause nor pace)."""

    name = SUPERVISOR
    control = None  # the run control, if the task has one (see __init__)

    def __init__(self, task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics,
                 conversation_id: str, deadline_s: float | None = None, robot: RobotBackend | None = None,
                 extensions: RoundExtensions | None = None, trace: TraceLog | None = None,
                 control=None):
        self.task = task
        self.roster = roster
        self._roster_set = frozenset(roster)
        self.kinematics = kinematics
        self.conversation_id = conversation_id
        self.deadline_s = deadline_s
        faulty = frozenset(
            {joint_agent_name(j) for j in task.broken_joints} | ({BASE_AGENT} if task.base_broken else set()))
        self._scheduled_faults = tuple(n for n in roster if n in faulty) if task.fault_round is not None else ()
        initially_broken = faulty if task.fault_round is None else frozenset()
        self.robot: RobotBackend = robot if robot is not None else VirtualRobot(task.initial.key(), task.steps)
        for part in initially_broken:
            self.robot.break_part(part)
        self.known_broken: tuple[str, ...] = tuple(
            n for n in roster if n in initially_broken and not task.silent_fault)
        self._pending_faults: deque[tuple[str, bool, str]] = deque()  # (part, silent, source)
        self.detected_faults: list[tuple[str, int]] = []
        self.fault_events: list[FaultEvent] = [
            FaultEvent(n, 0, task.silent_fault, "start") for n in roster if n in initially_broken]
        self._fault_round = task.fault_round
        # The system agents' terms (they may run in another process): carried by the parts'
        # messages (the moving target's REQUEST, the obstacle awareness's INFORM).
        self.system_terms = system_terms(task)
        self._end_receivers = (*roster, *self.system_terms)

        ext = extensions or round_extensions(task, roster, kinematics, self.robot, self.system_terms)
        self.target = ext.target
        self.objective = ext.objective
        self.policy = ext.policy
        self._parts = parts = ext.parts
        self._after_round = self.policy.after_round  # None: steps that do not change
        self._evaluate = self.objective.evaluate  # (key, target_mm) -> the pass: distance_mm is f_obj
        # The parts' hooks (control/round_extension.py), those filled in, in order: none but the
        # terms for the thesis's task.
        self._cfp_terms = {key: value for part in parts for key, value in part.cfp_terms().items()}
        self._task_terms = {**contract_terms(task), **{key: value for part in parts for key, value in part.task_terms().items()}}
        self._inform_receivers = (*roster, *(name for part in parts for name in part.inform_receivers))
        self._inform_terms = hooks(parts, "add_inform_terms")
        self._f_obj_extras = hooks(parts, "f_obj_extra_mm")
        self._composers = hooks(parts, "compose_round")
        self._after_moves = hooks(parts, "after_move")
        self._round_closers = hooks(parts, "round_closed")
        self._finishers = hooks(parts, "on_finish")
        self._system_handlers = {part.system_agent: part.on_system_message for part in parts
                                 if part.system_agent is not None and part.on_system_message is not None}

        self._stop_status: str | None = None  # set by request_stop: the status the task ends with
        self.rounds = 0
        self.trace_log = trace if trace is not None else TraceLog()
        self.trace: list[TraceRow] = self.trace_log.rows  # every row, or the first and last (TraceLog)
        self._append_row = self.trace_log.append
        self.status: str | None = None
        self.lost_agents: list[LostAgent] = []  # each loss of a contractor (missed deadline), in order
        self._lost_now: dict[str, LostAgent] = {}  # the contractors lost and not back yet
        self.ignored: list[ACLMessage] = []  # answers from outside the roster or for another round
        self._answers: dict[str, ACLMessage] = {}
        self._call_id: str | None = None
        self._phase = _IDLE
        self._f_obj_mm = 0.0
        if control is not None:  # else the class's None: the instance's attributes stay those of the thesis's run
            self.control = control
            control.attach(self)  # the stop and faults asked before the task began apply from round 1

    @property
    def phase(self) -> RoundPhase:
        """Where the current round stands (control/round_phase.py)."""
        return self._phase

    @property
    def finished(self) -> bool:
        return self._phase is _FINISHED

    @property
    def parts(self) -> tuple:
        """The supervisor's parts, in the order their hooks are called (control/round_extensions.py)."""
        return self._parts

    @property
    def f_obj_mm(self) -> float:
        """f_obj of the robot's current state (mm): the objective's distance, plus what parts add."""
        return self._f_obj_mm

    def evaluated(self):
        """The objective's pass at the robot's current state and target (control/objective.py)."""
        return self._evaluate(self.robot.key, self.target.target_mm)

    @property
    def call_id(self) -> str | None:
        """The open round's call id (the reply-with of its messages, `round-r`), else None."""
        return self._call_id if self._phase.open else None

    @property
    def answered(self):
        """The contractors that have answered the open round's call (a view, in arrival order)."""
        return self._answers.keys()

    @property
    def lost_agent_names(self) -> list[str]:
        """The contractors that missed a deadline at least once, in order of first loss."""
        return list(dict.fromkeys(lost.name for lost in self.lost_agents))

    @property
    def lost_now(self):
        """The contractors lost and not back yet (a view): the rounds no longer wait for them."""
        return self._lost_now.keys()

    def agent_back(self, name: str) -> None:
        """A message from the lost contractor `name` shows it is back (the runtime says so):
        it is waited for again from the next round."""
        lost = self._lost_now.pop(name, None)
        if lost is not None:
            lost.round_back = self.rounds

    def result(self, runtime: str) -> TaskResult:
        fields = {key: value for part in self._parts for key, value in part.result_fields(self).items()}
        return TaskResult(self.task, self.status or "running", self.rounds, self.trace, runtime,
                          [LostAgent(a.name, a.round_lost, a.round_back) for a in self.lost_agents],
                          detected_faults=list(self.detected_faults),
                          fault_events=list(self.fault_events),
                          trace_rows=self.trace_log.count, **fields)

    def start(self) -> list[ACLMessage]:
        """Check reachability, record the initial state and open the first round."""
        self.record(0)
        if not self.task.base_broken and not self.target_reachable():
            return self._finish("unreachable")
        return self._next_round()

    def target_reachable(self) -> bool:
        """A working base can go anywhere on the floor: the height decides (see workspace.py).
        A fixed base also bounds the distance from the base origin."""
        model, (x, y, z) = self.task.model, self.target.target_mm
        low, high = vertical_reach_mm(model)
        if not max(low, 0.0) <= z <= high:
            return False
        if model.base.mobile:
            return True
        initial = self.task.initial
        return math.hypot(x - initial.base_x_mm, y - initial.base_y_mm, z) <= reach_radius_mm(model)

    def inject_fault(self, part: str, silent: bool = False) -> None:
        """Break `part` (an agent name of the roster) from the next round on; safe from another
        thread (a deque's append)."""
        if part not in self._roster_set:
            raise must_be("part", f"one of {', '.join(self.roster)}", f"{part!r}")
        self._pending_faults.append((part, silent, "operator"))

    def request_stop(self, status: str = "stopped") -> None:
        """Stop the task when the next round would open, with `status`: "stopped" (the operator's
        stop) or "interrupted" (a signal: SIGINT, SIGTERM); safe from another thread and from a
        signal handler."""
        self._stop_status = status

    def _apply_pending_faults(self) -> None:
        while self._pending_faults:
            part, silent, source = self._pending_faults.popleft()
            if part not in self.robot.broken:
                self.fault_events.append(FaultEvent(part, self.rounds + 1, silent, source))
            self.robot.break_part(part)
            if not silent and part not in self.known_broken:
                self.known_broken = tuple(n for n in self.roster if n in self.known_broken or n == part)

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        """Collect one contractor's answer; close the round when everyone has answered. A system
        agent's message goes to the part that answers that agent (control/round_extension.py)."""
        if message.performative not in _ANSWERS:
            # The round's target (a moving target): the round's call for proposals goes out.
            if self._phase is _AWAITING_TARGET and message.in_reply_to == self._call_id \
                    and self.target.take(message):
                self._f_obj_mm = self.evaluated().distance_mm
                return self._call_for_proposals()
            handler = self._system_handlers.get(message.sender)
            return handler(self, message) if handler is not None else []
        if message.sender not in self._roster_set or message.in_reply_to != self._call_id:
            self.ignored.append(message)
            return []
        if self._lost_now and message.sender in self._lost_now:
            self.agent_back(message.sender)
        self._answers[message.sender] = message
        if len(self._answers) == len(self.roster):
            return self._close_round()
        return []

    def on_deadline(self) -> list[ACLMessage]:
        """The reply-by deadline passed: decide with the answers that arrived (a contractor missing
        from a call for proposals is lost until `agent_back`)."""
        if not self._phase.open:
            return []
        if self._phase is _AWAITING_PROPOSALS:
            for name in self.roster:
                if name not in self._answers and name not in self._lost_now:
                    self._lost_now[name] = lost = LostAgent(name, self.rounds)
                    self.lost_agents.append(lost)
        return self._close_round()

    def _close_round(self) -> list[ACLMessage]:
        """handleAllResponses: accept the best proposal, reject the other proposers, execute, next round."""
        round_no = self.rounds
        call = self._call_id
        self._call_id = None
        answers, self._answers = self._answers, {}
        proposers = [name for name in self.roster
                     if (answer := answers.get(name)) is not None and answer.performative is _PROPOSE]
        best = None
        bar = self._f_obj_mm - IMPROVEMENT_MM
        for name in proposers:
            answer = answers[name]
            f = answer.content["f_obj_mm"]
            if f < bar:
                best, bar = answer, f - IMPROVEMENT_MM
        for compose in self._composers:  # a move of several proposers
            composed = compose(self, answers, proposers, best)
            if composed is not None:
                return self._accept_several(composed, proposers, round_no, call)
        if best is None:
            # Proposals that do not improve (a composed round's shares) are rejected (FIPA).
            out = self._rejections(proposers, round_no, call)
            after_round = self._after_round  # smaller steps may improve
            settled = after_round is not None and after_round(answers, self._f_obj_mm, False)
            for closed in self._round_closers:  # a moving target, an escape: the task goes on
                settled = closed(self, False, settled)
            return out + (self._next_round() if settled else self._finish("stalled"))
        winner, move, parts = best.sender, best.content["move"], best.content.get("moves")
        out = [ACLMessage(Performative.ACCEPT_PROPOSAL, SUPERVISOR, (winner,), self.conversation_id,
                          {"round": round_no, "move": move} if parts is None else {"round": round_no, "moves": parts},
                          in_reply_to=call)]
        proposers.remove(winner)
        out.extend(self._rejections(proposers, round_no, call))
        before, f_before_mm = self.robot.key, self._f_obj_mm
        if parts is None:
            # The move is executed with the steps the agent was sent (the task's, under the fixed policy).
            after = self.robot.execute(winner, move, self.policy.move_steps(best))
        else:  # a move of several parts (exact moves), in order
            for part, size in parts:
                after = self.robot.execute(winner, part, sized(size, self.task.steps.prismatic_joints))
        for after_move in self._after_moves:
            after_move(best.content)
        if after == before:
            self._mark_failed(winner, round_no)  # the state feedback shows that nothing moved
        else:
            self.record(round_no)
        if self._after_round is not None:
            self._after_round(answers, f_before_mm, True)
        return self._after_move(out)

    def _after_move(self, out: list[ACLMessage]) -> list[ACLMessage]:
        """After an accepted move: the parts' bookkeeping (a moving target's tracking, an escape from
        a crawling descent), then the next round."""
        settled = False
        for closed in self._round_closers:
            settled = closed(self, True, settled)
        out.extend(self._next_round())
        return out

    def _accept_several(self, composed, proposers: list[str], round_no: int, call: str | None) -> list[ACLMessage]:
        """A move of several proposers (control/composition.py ComposedMove): ACCEPT_PROPOSAL to each
        proposer that moves, with its moves, REJECT_PROPOSAL to the other proposers; the robot executes
        the moves in order."""
        moves = composed.moves
        out = [ACLMessage(Performative.ACCEPT_PROPOSAL, SUPERVISOR, (name,), self.conversation_id,
                          {"round": round_no, "moves": moves[name]}, in_reply_to=call)
               for name in proposers if name in moves]
        out.extend(self._rejections([name for name in proposers if name not in moves], round_no, call))
        start, predicted, prismatic = self.robot.key, composed.key, self.task.steps.prismatic_joints
        for name, parts in moves.items():
            for move, size in parts:
                after = self.robot.execute(name, move, sized(size, prismatic))
            # Each part moves its own coordinates: composed.key has them as predicted.
            where = state_slice(name)
            if after[where] == start[where] != predicted[where]:
                self._mark_failed(name, round_no)  # the state feedback shows that this part did not move
        if self.robot.key != start:
            self.record(round_no)
        return self._after_move(out)

    def _rejections(self, proposers: list[str], round_no: int, call: str | None) -> list[ACLMessage]:
        """REJECT_PROPOSAL to `proposers` (one message), or nothing if there are none."""
        if not proposers:
            return []
        return [ACLMessage(Performative.REJECT_PROPOSAL, SUPERVISOR, tuple(proposers), self.conversation_id,
                           {"round": round_no}, in_reply_to=call)]

    def record(self, round_no: int) -> None:
        """Append the robot's state to the trace as round `round_no`'s; f_obj of that state."""
        key, target = self.robot.key, self.target
        evaluated = self._evaluate(key, target.target_mm)
        f_obj_mm = evaluated.distance_mm
        for extra in self._f_obj_extras:
            f_obj_mm += extra()
        self._f_obj_mm = f_obj_mm
        self._append_row(TraceRow(round_no, key, evaluated.effector_mm, evaluated.position_error_mm,
                                   target.trace_target_mm))

    def _mark_failed(self, part: str, round_no: int) -> None:
        """A part that did not execute its accepted move is broken: list it and stop accepting it."""
        if part not in self.known_broken:
            self.known_broken = tuple(n for n in self.roster if n in self.known_broken or n == part)
            self.detected_faults.append((part, round_no))

    def _next_round(self) -> list[ACLMessage]:
        status = self.target.status(self.rounds, self._f_obj_mm)
        if status is not None:
            return self._finish(status)
        if self.rounds >= self.task.max_rounds:
            return self._finish("max_iterations")
        if self._stop_status is not None:
            return self._finish(self._stop_status)
        if self.rounds + 1 == self._fault_round:
            self._pending_faults.extend((part, self.task.silent_fault, "scheduled") for part in self._scheduled_faults)
        self._apply_pending_faults()
        self.rounds += 1
        self._call_id = call = f"round-{self.rounds}"
        request = self.target.request(self.rounds, call, self.conversation_id)
        if request is not None:
            self._phase = _AWAITING_TARGET
            return [request]
        return self._call_for_proposals()

    def _call_for_proposals(self) -> list[ACLMessage]:
        """The round's INFORM, and the CFP (once if it stands for the task, every round otherwise)."""
        self._phase = _AWAITING_PROPOSALS
        call, round_no = self._call_id, self.rounds
        content = {"round": round_no, "state": self.robot.key, "f_obj_mm": self._f_obj_mm,
                   "failed": self.known_broken}
        for add_terms in self._inform_terms:
            add_terms(content, round_no)
        out = [ACLMessage(Performative.INFORM, SUPERVISOR, self._inform_receivers, self.conversation_id, content,
                          reply_with=call, reply_by_s=self.deadline_s)]
        standing = self.target.standing
        if round_no == 1 or not standing:
            out.append(ACLMessage(Performative.CFP, SUPERVISOR, self.roster, self.conversation_id,
                                  {"round": round_no, "target_mm": self.target.target_mm, "standing": standing,
                                   **self._cfp_terms, **({"task": self._task_terms} if round_no == 1 else {})},
                                  reply_with=call, reply_by_s=self.deadline_s))
        return out

    def _finish(self, status: str) -> list[ACLMessage]:
        for on_finish in self._finishers:  # e.g. back to the best minimum (escapes)
            on_finish(self, status)
        self.status = status
        self._phase = _FINISHED
        return [ACLMessage(END, SUPERVISOR, self._end_receivers, self.conversation_id, {"status": status})]
