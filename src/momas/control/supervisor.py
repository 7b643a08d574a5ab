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

The features beyond the thesis are round extensions chosen when the supervisor is built
(control/round_extensions.py): where the target comes from (static, or moving: REQUESTed from the
target-localisation agent every round), the objective (position or pose, shared with the agents),
the step policy, the escapes from local minima, the obstacle awareness. The core knows none of
them beyond their interfaces.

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
from momas.control.collision import scene_terms
from momas.control.contract_terms import contract_terms
from momas.control.moves import BASE_AGENT, SUPERVISOR, joint_agent_name
from momas.control.robot_backend import RobotBackend
from momas.control.round_extensions import RoundExtensions, round_extensions
from momas.control.round_phase import RoundPhase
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
    extensions: the round extensions (default: those the task asks for); trace: where the trace rows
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
        # The system agents' terms (they may run in another process): carried by the extensions'
        # messages (target source, obstacle awareness).
        self.system_terms = system_terms(task)
        self._end_receivers = (*roster, *self.system_terms)

        ext = extensions or round_extensions(task, roster, kinematics, self.robot, self.system_terms)
        self.target = ext.target
        self.objective = ext.objective
        self.policy = ext.policy
        self._adaptive = self.policy.adaptive
        self._escapes = ext.escapes
        self._obstacles = obstacles = ext.obstacles
        self._evaluate = self.objective.evaluate  # (key, target_mm) -> the pass: distance_mm is f_obj
        # What the extensions add to the round's messages: nothing for the thesis's task.
        self._inform_terms = tuple(add for add in (self.policy.add_inform_terms if self._adaptive else None,
                                                   obstacles.add_inform_terms if obstacles else None) if add)
        self._cfp_terms = {**self.objective.cfp_terms(), **(obstacles.cfp_terms() if obstacles else {}),
                           **scene_terms(task), **self.policy.cfp_terms()}
        self._composition = ext.composition
        self._inform_receivers = obstacles.inform_receivers(roster) if obstacles else roster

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
        target_mm = self.target.target_mm
        return TaskResult(self.task, self.status or "running", self.rounds, self.trace, runtime,
                          [LostAgent(a.name, a.round_lost, a.round_back) for a in self.lost_agents],
                          detected_faults=list(self.detected_faults),
                          fault_events=list(self.fault_events),
                          tracking_errors_mm=list(self.target.tracking_errors_mm),
                          escapes=dict(self._escapes.counts) if self._escapes is not None else None,
                          orientation_error_deg=self.objective.orientation_error_deg(self.robot.key, target_mm),
                          trace_rows=self.trace_log.count)

    def start(self) -> list[ACLMessage]:
        """Check reachability, record the initial state and open the first round."""
        self._record(0)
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
        """Collect one contractor's answer; close the round when everyone has answered."""
        if message.performative not in _ANSWERS:
            # The round's target (a moving target): the round's call for proposals goes out.
            if self._phase is _AWAITING_TARGET and message.in_reply_to == self._call_id \
                    and self.target.take(message):
                self._f_obj_mm = self._evaluate(self.robot.key, self.target.target_mm).distance_mm
                return self._call_for_proposals()
            return []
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
        composition = self._composition
        if composition is not None and (len(proposers) > 1 or BASE_AGENT in proposers):  # two columns at least
            single_mm = best.content["f_obj_mm"] if best is not None else self._f_obj_mm
            composed = composition.compose(self.robot.key, self.target.target_mm, answers, proposers,
                                           self._f_obj_mm, single_mm - IMPROVEMENT_MM)
            if composed is not None:
                return self._accept_composed(composed, proposers, answers, round_no, call)
        if best is None:
            # Composed rounds: the shares proposed (no single improving move) are rejected (FIPA).
            out = self._rejections(proposers, round_no, call) if composition is not None else []
            repeat = self.policy.after_round(answers, self._f_obj_mm, False)  # smaller steps may improve
            if self.target.tracks:  # the target moves: a round without improvement does not stall
                self._track()
                return out + self._next_round()
            if repeat or self._escape():
                return out + self._next_round()
            return out + self._finish("stalled")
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
        if self._obstacles is not None:
            self._obstacles.after_move(best.content)
        if after == before:
            self._mark_failed(winner, round_no)  # the state feedback shows that nothing moved
        else:
            self._record(round_no)
        if self._adaptive:
            self.policy.after_round(answers, f_before_mm, True)
        return self._after_move(out)

    def _after_move(self, out: list[ACLMessage]) -> list[ACLMessage]:
        """After an executed move: the tracking or escape bookkeeping, then the next round."""
        if self.target.tracks:
            self._track()
        elif self._escapes is not None and self._escapes.crawling(self.rounds, self._f_obj_mm):
            self._escape()
        out.extend(self._next_round())
        return out

    def _accept_composed(self, composed, proposers: list[str], answers: dict[str, ACLMessage], round_no: int,
                         call: str | None) -> list[ACLMessage]:
        """A composed move (control/composition.py): ACCEPT_PROPOSAL to each proposer that moves, with
        its moves, REJECT_PROPOSAL to the other proposers; the robot executes the moves in order."""
        moves = composed.moves
        out = [ACLMessage(Performative.ACCEPT_PROPOSAL, SUPERVISOR, (name,), self.conversation_id,
                          {"round": round_no, "moves": moves[name]}, in_reply_to=call)
               for name in proposers if name in moves]
        out.extend(self._rejections([name for name in proposers if name not in moves], round_no, call))
        sized = self._composition.sized  # type: ignore[union-attr]
        start, predicted, coordinates = self.robot.key, composed.key, self._composition.where  # type: ignore[union-attr]
        for name, parts in moves.items():
            for move, size in parts:
                after = self.robot.execute(name, move, sized(size))
            # Each part moves its own coordinates: composed.key has them as predicted.
            where = coordinates[name]
            if after[where] == start[where] != predicted[where]:
                self._mark_failed(name, round_no)  # the state feedback shows that this part did not move
        if self.robot.key != start:
            self._record(round_no)
        return self._after_move(out)

    def _rejections(self, proposers: list[str], round_no: int, call: str | None) -> list[ACLMessage]:
        """REJECT_PROPOSAL to `proposers` (one message), or nothing if there are none."""
        if not proposers:
            return []
        return [ACLMessage(Performative.REJECT_PROPOSAL, SUPERVISOR, tuple(proposers), self.conversation_id,
                           {"round": round_no}, in_reply_to=call)]

    def _record(self, round_no: int) -> None:
        """Append the robot's state to the trace; f_obj of that state."""
        key, target = self.robot.key, self.target
        evaluated = self._evaluate(key, target.target_mm)
        f_obj_mm = evaluated.distance_mm
        if self._obstacles is not None:
            f_obj_mm += self._obstacles.detour_mm
        self._f_obj_mm = f_obj_mm
        self._append_row(TraceRow(round_no, key, evaluated.effector_mm, evaluated.position_error_mm,
                                   target.trace_target_mm))

    def _track(self) -> None:
        """Record the round's tracking error (moving target): the position error after the round."""
        self.target.track(self._evaluate(self.robot.key, self.target.target_mm).position_error_mm)

    def _mark_failed(self, part: str, round_no: int) -> None:
        """A part that did not execute its accepted move is broken: list it and stop accepting it."""
        if part not in self.known_broken:
            self.known_broken = tuple(n for n in self.roster if n in self.known_broken or n == part)
            self.detected_faults.append((part, round_no))

    def _escape(self) -> bool:
        """At a local minimum or a crawling descent: restart from a perturbed configuration, with
        the initial steps (control/escape.py); False if no escape is left, or if every contractor
        is lost (nobody would move the robot on from the new configuration)."""
        escapes = self._escapes
        if escapes is None or all(name in self._lost_now for name in self.roster):
            return False
        if not escapes.restart(self._f_obj_mm):
            return False
        self.policy.reset()
        self._record(self.rounds)
        escapes.watch(self.rounds, self._f_obj_mm)
        return True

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
                                   **self._cfp_terms, **({"task": contract_terms(self.task)} if round_no == 1 else {})},
                                  reply_with=call, reply_by_s=self.deadline_s))
        return out

    def _finish(self, status: str) -> list[ACLMessage]:
        escapes = self._escapes
        if status in ("stalled", "max_iterations") and escapes is not None and escapes.backtrack(self._f_obj_mm):
            self._record(self.rounds)  # back at the best minimum
        self.status = status
        self._phase = _FINISHED
        return [ACLMessage(END, SUPERVISOR, self._end_receivers, self.conversation_id, {"status": status})]
