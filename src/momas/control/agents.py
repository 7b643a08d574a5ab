"""The control agents (Contract-Net contractors): one per arm joint, one for the mobile base.

An agent keeps the last state the supervisor sent (INFORM) and the standing call for proposals
(CFP, which carries the target). For each round it evaluates its virtual moves with the forward
model, all other parts of the robot considered stationary, and answers PROPOSE with its best move
if that improves on the supervisor's current f_obj, REFUSE otherwise. An agent whose part the
INFORM lists as failed always REFUSEs (reason "failed"). No I/O, no clock: the same objects run
under every runtime.

Optional content (absent in the thesis's protocol): an INFORM may carry `"steps"` (the current
footsteps per agent, see control/step_policy.py); a CFP may carry `"target_rotation"` (3x3, world
frame) and `"orientation_weight_mm_per_deg"`, which turn f_obj into the weighted pose error (the
objective, control/objective.py, the same code as the supervisor's); the round-1 CFP's contract
terms may carry `"scene"` (3-D obstacles and the clearance, control/solid_obstacles.py): then a move
whose swept volume would come closer than the clearance to an obstacle, or bring two bodies of the
robot into contact, is not proposed (the agent proposes its best free move, or REFUSEs).

A CFP may carry `"moves": "exact"` (the exact and composed step policies, control/step_policy.py)
and `"max_move"` ([joint rad, translation mm, rotation rad]): then an agent proposes, instead of a
footstep, the exact minimiser of f_obj along its own coordinate (control/best_move.py) within its
limits and the largest move per round: a joint agent MoveUp/MoveDown, the base agent the better of
its best translation (Forward/Backward) and its best turn (TurnLeft/TurnRight), with the move's size
in the PROPOSE's `"step"` (rad or mm). A move that a collision check forbids is halved until free (at
most FREE_HALVINGS times), else not proposed. With `"columns": true` too (the composed policy) a
PROPOSE carries the agent's `"columns"`: the effector's sensitivity to its coordinates (joint: one
3-vector, mm per rad or mm per mm; base: along the heading, mm per mm, then turning, mm per rad;
world frame), from which the supervisor may compose a move of several agents (control/composition.py);
then an agent without an improving move of its own PROPOSEs its share instead of REFUSing: `"move":
None`, the INFORM's f_obj, its columns (never accepted alone).
"""

from __future__ import annotations

import functools
import math

from momas.acl.message import ACLMessage, Performative
from momas.control.best_move import (base_drive, base_translation_mm, base_turn_rad, golden_minimiser, prismatic_minimiser,
                                     revolute_minimiser)
from momas.control.objective import Objective, PositionObjective, objective_from_cfp
from momas.control.moves import (BASE_AGENT, BASE_MOVES, JOINT_MOVES, SUPERVISOR, Footsteps,
                                 base_target, joint_agent_name, joint_target_rad)
from momas.control.hooks import hooks
from momas.control.proposal_part import ProposalPart
from momas.control.proposal_parts import proposal_parts
from momas.robot.incremental import ChainPass, IncrementalKinematics
from momas.robot.model import JointSpec
from momas.robot.state_key import BASE_LEN, joints_of, with_joint

# A move improves only when it lowers f_obj by more than this (mm); below it, two values are a tie
# broken by the order of docs/spec.md section 8, whatever the floating-point noise.
IMPROVEMENT_MM = 1e-9
# Limit checks allow this much rounding (rad or mm) so that a joint can step exactly onto its limit.
LIMIT_SLACK_RAD = 1e-9
# An exact move that a collision check forbids is halved at most this many times before it is given up.
FREE_HALVINGS = 6

_INFORM, _CFP, _CANCEL = Performative.INFORM, Performative.CFP, Performative.CANCEL


class ContractorAgent:
    """What every control agent shares: the Contract-Net responder side."""

    def __init__(self, name: str, kinematics: IncrementalKinematics, steps: Footsteps):
        self.name = name
        self.kinematics = kinematics
        self.steps = self._initial_steps = steps
        self.ended = False
        self._inform: ACLMessage | None = None
        self._cfp: ACLMessage | None = None
        self._target_mm: tuple[float, float, float] | None = None
        self._position = PositionObjective(kinematics)
        self._objective: Objective = self._position  # what the CFP states (control/objective.py)
        self._max_move: tuple[float, float, float] | None = None  # exact moves: the CFP's largest move, else None
        self._columns = False  # exact moves: PROPOSE carries the agent's Jacobian columns
        self._use_parts(())

    def reset(self) -> None:
        """Forget the last task (a warm controller reuses the agent for the next one)."""
        self.ended = False
        self._inform = self._cfp = None
        self._use_parts(())
        self.use_steps(self._initial_steps)

    def _use_parts(self, parts: tuple[ProposalPart, ...]) -> None:
        """The task's parts (control/proposal_parts.py) and their hooks, each None or one callable."""
        self._early: dict[str, ACLMessage] = {}  # the last message of each other sender before the parts
        if not parts and not getattr(self, "_parts", True):  # none before, none now (a thesis task)
            return
        self._parts = parts
        self._intercept = _one(hooks(parts, "handle"))  # sees every message first
        self._own_handle = functools.partial(self.handle, own=True)  # the `inner` it is given
        self._offsets = hooks(parts, "f_obj_offset_mm")
        self._move_free = _all(hooks(parts, "move_free"))
        self._pose_extra = _one(hooks(parts, "pose_extra_mm"))
        self._pose_free = _all(hooks(parts, "pose_free"))
        self._chose = _one(hooks(parts, "chose"))

    @property
    def inform_round(self) -> int:
        """The round of the supervisor's last INFORM."""
        return self._inform.content["round"]  # type: ignore[union-attr]

    @property
    def inform_state(self) -> tuple[float, ...]:
        """The robot's state in the supervisor's last INFORM (state key)."""
        return self._inform.content["state"]  # type: ignore[union-attr]

    @property
    def target_mm(self) -> tuple[float, float, float] | None:
        """The target of the last CFP (world frame, mm)."""
        return self._target_mm

    def has_round(self, round_no: int) -> bool:
        """The supervisor's INFORM and CFP of round `round_no` are in (a runtime over a network may
        deliver another agent's message of that round before them)."""
        inform, cfp = self._inform, self._cfp
        return inform is not None and cfp is not None and inform.content["round"] == round_no \
            and (cfp.content["standing"] or cfp.content["round"] == round_no)

    def handle(self, message: ACLMessage, own: bool = False) -> list[ACLMessage]:
        """React to one message from the supervisor; returns the messages to send. Another sender's
        message is kept until the round-1 CFP has chosen the task's parts: a part that reads such
        messages (its `handle` hook) then sees it, and every message after it first, and calls this
        with `own` True for the agent's own handling."""
        if self._intercept is not None and not own:
            return self._intercept(self, message, self._own_handle)
        if message.sender != SUPERVISOR:
            if self._cfp is None:  # a part of the task may read it, once the CFP has chosen them
                self._early[message.sender] = message
            return []
        performative = message.performative
        if performative is _INFORM:
            self._inform = message
            steps = message.content.get("steps")
            if steps is not None:
                self.use_steps(Footsteps(*steps[self.name], self.steps.prismatic_joints))
            cfp = self._cfp
            if cfp is not None and (cfp.content["standing"] or cfp.content["round"] == message.content["round"]):
                return [self.answer()]
        elif performative is _CFP:
            self._cfp = message
            content = message.content
            self._target_mm = tuple(content["target_mm"])
            self._objective = objective_from_cfp(content, self.kinematics, self._position)
            exact = content.get("moves") == "exact"
            self._max_move = tuple(content["max_move"]) if exact else None
            self._columns = exact and bool(content.get("columns"))
            early = self._early
            if "task" in content:  # the round-1 CFP (again, to a restarted agent): the task's parts, once
                self._use_parts(proposal_parts(self, content))
            inform = self._inform
            out = [self.answer()] if inform is not None and inform.content["round"] == content["round"] else []
            if early and self._intercept is not None:  # the messages that came before the part that reads them
                for other in early.values():
                    out += self._intercept(self, other, self._own_handle)
            return out
        elif performative is _CANCEL:
            self.ended = True
        return []

    def answer(self) -> ACLMessage:
        """The answer to the open round: PROPOSE the best improving move, else REFUSE (see the module
        docstring)."""
        inform = self._inform.content  # type: ignore[union-attr]
        round_no = inform["round"]
        call = self._inform.reply_with  # type: ignore[union-attr]
        conversation = self._inform.conversation_id  # type: ignore[union-attr]
        if self.name in inform["failed"]:
            return ACLMessage(Performative.REFUSE, self.name, (SUPERVISOR,), conversation,
                              {"round": round_no, "reason": "failed"}, in_reply_to=call)
        key = tuple(inform["state"])
        chain = self._objective.evaluate(key, self._target_mm)  # type: ignore[arg-type]
        if not self._offsets:
            best = self.best_move(chain, key, inform["f_obj_mm"])
            offset = None
        else:  # f_obj = the distance + what the parts add (the base's detour)
            offset = 0.0
            for offset_of in self._offsets:
                offset += offset_of(inform)
            best = self.best_move(chain, key, inform["f_obj_mm"] - offset)
        if best is None:
            if self._columns:  # no improving move of its own, yet its share of a composed move may be one
                return ACLMessage(Performative.PROPOSE, self.name, (SUPERVISOR,), conversation,
                                  {"round": round_no, "move": None, "f_obj_mm": inform["f_obj_mm"],
                                   "columns": self.columns(key)}, in_reply_to=call)
            return ACLMessage(Performative.REFUSE, self.name, (SUPERVISOR,), conversation,
                              {"round": round_no, "reason": "no-improvement"}, in_reply_to=call)
        move, f_obj = best[0], best[1]
        if offset is None:
            content = {"round": round_no, "move": move, "f_obj_mm": f_obj}
        else:
            content = {"round": round_no, "move": move, "f_obj_mm": f_obj + offset}
            for part in self._parts:
                content.update(part.proposal_terms())
        if self._max_move is not None:
            content["step"] = best[2]
            if len(best) > 3:  # a move of several parts (the base's turn then drive): [[move, size], ...]
                content["moves"] = best[3]
            if self._columns:
                content["columns"] = self.columns(key)
        return ACLMessage(Performative.PROPOSE, self.name, (SUPERVISOR,), conversation, content, in_reply_to=call)

    def use_steps(self, steps: Footsteps) -> None:
        """Move by `steps` from now on (an adaptive step policy's INFORM)."""
        self.steps = steps

    def best_move(self, chain: ChainPass, key: tuple[float, ...], f_obj_mm: float) -> tuple | None:
        """The agent's best improving move and its f_obj (mm) (exact moves: and the move's size; for a
        move of several parts, then its parts ((move, size), ...), executed in order), or None to stay."""
        raise NotImplementedError

    def columns(self, key: tuple[float, ...]) -> tuple[tuple[float, float, float], ...]:
        """The effector's sensitivity to the agent's coordinates at `key` (world frame; see the module
        docstring)."""
        raise NotImplementedError

    def _free_size(self, key: tuple[float, ...], size: float, moved, f, bar: float) -> tuple[float, float] | None:
        """The exact move of signed `size` (`moved(size)`: the state after it; `f(size)`: f_obj there),
        halved until the parts' `move_free` lets it through; (size, f) if it improves on `bar`, else None."""
        move_free = self._move_free
        for _ in range(FREE_HALVINGS + 1):
            value = f(size)
            if value >= bar:
                return None
            if move_free is None or move_free(key, moved(size)):
                return size, value
            size *= 0.5
        return None


class JointAgent(ContractorAgent):
    """A reactive joint agent: MoveUp / MoveDown by the joint footstep, within the joint's limits.

    A prismatic joint moves by the translation footstep (mm) along its axis."""

    def __init__(self, joint: int, spec: JointSpec, kinematics: IncrementalKinematics, steps: Footsteps):
        super().__init__(joint_agent_name(joint), kinematics, steps)
        self.joint = joint
        self.lower = spec.lower - LIMIT_SLACK_RAD
        self.upper = spec.upper + LIMIT_SLACK_RAD
        self.limits = (spec.lower, spec.upper)  # an exact move goes to a limit, not into its slack
        self.step = steps.joint_step(joint)

    def use_steps(self, steps: Footsteps) -> None:
        super().use_steps(steps)
        self.step = steps.joint_step(self.joint)

    def best_move(self, chain, key, f_obj_mm):
        if self._max_move is not None:
            return self._exact_move(chain, key, f_obj_mm)
        angle = key[BASE_LEN + self.joint]
        best = None
        bar = f_obj_mm - IMPROVEMENT_MM
        move_free = self._move_free
        for move in JOINT_MOVES:
            new_angle = joint_target_rad(angle, move, self.step)
            if self.lower <= new_angle <= self.upper:
                f = chain.joint_distance_mm(self.joint, new_angle)
                if f < bar and (move_free is None or move_free(key, with_joint(key, self.joint, new_angle))):
                    best, bar = (move, f), f - IMPROVEMENT_MM
        return best

    def _exact_move(self, chain, key, f_obj_mm):
        """The minimiser of f_obj along the joint, within its limits and the largest move."""
        joint, angle = self.joint, key[BASE_LEN + self.joint]
        pose_objective = chain.__class__ is not ChainPass
        _, b, c, prismatic = (chain.position if pose_objective else chain).joint_terms[joint]
        reach = self._max_move[1] if prismatic else self._max_move[0]  # type: ignore[index]
        low, high = max(self.limits[0], angle - reach), min(self.limits[1], angle + reach)
        if low > high:
            return None
        if pose_objective:  # no closed form
            value = golden_minimiser(lambda t: chain.joint_distance_mm(joint, t), low, high)
        elif prismatic:
            value = prismatic_minimiser(b, low, high)
        else:
            value = revolute_minimiser(b, c, angle, low, high)
        if self._move_free is None:  # the common case, without the closures
            size, f = value - angle, chain.joint_distance_mm(joint, value)
            if f >= f_obj_mm - IMPROVEMENT_MM:
                return None
        else:
            found = self._free_size(key, value - angle, lambda d: with_joint(key, joint, angle + d),
                                    lambda d: chain.joint_distance_mm(joint, angle + d), f_obj_mm - IMPROVEMENT_MM)
            if found is None:
                return None
            size, f = found
        if size == 0.0:
            return None
        return ("MoveUp" if size > 0 else "MoveDown"), f, abs(size)

    def columns(self, key):
        return (self.kinematics.columns(key)[self.joint],)


class BaseAgent(ContractorAgent):
    """The base agent: Forward / Backward along the heading, TurnRight / TurnLeft in place.

    Its parts may weigh and forbid candidate poses (control/proposal_part.py `pose_extra_mm`,
    `pose_free`, `chose`: with floor obstacles, the detour around what it has sensed and its
    footprint; control/floor_sensing.py)."""

    def __init__(self, kinematics: IncrementalKinematics, steps: Footsteps):
        super().__init__(BASE_AGENT, kinematics, steps)

    def best_move(self, chain, key, f_obj_mm):
        if self._max_move is not None:
            return self._exact_move(chain, key, f_obj_mm)
        best = None
        bar = f_obj_mm - IMPROVEMENT_MM
        pose_extra, pose_free, move_free = self._pose_extra, self._pose_free, self._move_free
        x, y, theta = key[:BASE_LEN]
        current = pose_extra((x, y, theta)) if pose_extra is not None else 0.0
        for move in BASE_MOVES:
            pose = base_target(x, y, theta, move, self.steps)
            f = chain.base_distance_mm(*pose)
            if pose_extra is not None:
                f += pose_extra(pose) - current  # relative to the current extra, which the caller adds back
            if f < bar and (pose_free is None or pose_free(key, pose)) \
                    and (move_free is None or move_free(key, (*pose, *joints_of(key)))):
                best, bar = (move, f), f - IMPROVEMENT_MM
                if self._chose is not None:
                    self._chose(pose)
        return best

    def _exact_move(self, chain, key, f_obj_mm):
        """The better of the best translation along the heading and the best turn in place, each
        within the largest move; the parts may weigh and forbid poses (see best_move). On an open
        floor (no part does, the position objective), `_open_floor_move`."""
        pose_extra, pose_free = self._pose_extra, self._pose_free
        if chain.__class__ is ChainPass and pose_extra is None and pose_free is None and self._move_free is None:
            return self._open_floor_move(chain, key, f_obj_mm)
        x, y, theta = key[:BASE_LEN]
        _, max_mm, max_rad = self._max_move  # type: ignore[misc]
        current = pose_extra((x, y, theta)) if pose_extra is not None else 0.0
        cos_t, sin_t = math.cos(theta), math.sin(theta)

        def translated(s):
            return x + s * cos_t, y + s * sin_t, theta

        def turned(a):
            return x, y, theta + a

        if chain.__class__ is not ChainPass:  # the pose objective: no closed form
            shift = golden_minimiser(lambda s: chain.base_distance_mm(*translated(s)), -max_mm, max_mm)
            turn = golden_minimiser(lambda a: chain.base_distance_mm(*turned(a)), -max_rad, max_rad)
        else:
            ex, ey, ez = chain.effector_mm
            tx, ty, tz = self._target_mm  # type: ignore[misc]
            shift = base_translation_mm((ex - tx, ey - ty, ez - tz), theta, max_mm)
            turn = base_turn_rad((ex - x, ey - y), (tx - x, ty - y), max_rad)
        bar = f_obj_mm - IMPROVEMENT_MM
        best = None
        for moves, size, pose_of in ((("Forward", "Backward"), shift, translated), (("TurnLeft", "TurnRight"), turn, turned)):
            def f(d, pose_of=pose_of):
                pose = pose_of(d)
                value = chain.base_distance_mm(*pose)
                return value if pose_extra is None else value + pose_extra(pose) - current

            def moved(d, pose_of=pose_of):
                return (*pose_of(d), *joints_of(key))

            found = None if size == 0.0 else self._free_size(key, size, moved, f, bar)
            if found is not None and (pose_free is None or pose_free(key, pose_of(found[0]))):
                best, bar = (moves[0] if found[0] > 0 else moves[1], found[1], abs(found[0])), found[1] - IMPROVEMENT_MM
                if self._chose is not None:
                    self._chose(pose_of(found[0]))
        return best

    def _open_floor_move(self, chain, key, f_obj_mm):
        """Without obstacles, the position objective: the best of the translation along the heading, the
        turn in place, and the turn then drive along the new heading (one proposal of two parts), each
        in closed form within the largest move (control/best_move.py)."""
        x, y, theta = key[:BASE_LEN]
        _, max_mm, max_rad = self._max_move  # type: ignore[misc]
        ex, ey, ez = chain.effector_mm
        tx, ty, tz = self._target_mm  # type: ignore[misc]
        distance = chain.base_distance_mm
        bar = f_obj_mm - IMPROVEMENT_MM
        best = None
        shift = base_translation_mm((ex - tx, ey - ty, ez - tz), theta, max_mm)
        if shift != 0.0:
            f = distance(x + shift * math.cos(theta), y + shift * math.sin(theta), theta)
            if f < bar:
                best, bar = ("Forward" if shift > 0 else "Backward", f, abs(shift)), f - IMPROVEMENT_MM
        turn = base_turn_rad((ex - x, ey - y), (tx - x, ty - y), max_rad)
        if turn != 0.0:
            f = distance(x, y, theta + turn)
            if f < bar:
                best, bar = ("TurnLeft" if turn > 0 else "TurnRight", f, abs(turn)), f - IMPROVEMENT_MM
        px, py, _ = chain.effector_base_mm
        for turn, drive in base_drive((x, y, theta), (px, py), (tx, ty), max_mm, max_rad):
            if turn == 0.0 or drive == 0.0:  # a single move: a candidate above
                continue
            phi = theta + turn
            f = distance(x + drive * math.cos(phi), y + drive * math.sin(phi), phi)
            if f < bar:
                turning = ("TurnLeft" if turn > 0 else "TurnRight", abs(turn))
                best = (turning[0], f, turning[1], (turning, ("Forward" if drive > 0 else "Backward", abs(drive))))
                bar = f - IMPROVEMENT_MM
        return best

    def columns(self, key):
        columns = self.kinematics.columns(key)
        return columns[-2], columns[-1]


def _one(methods: tuple):
    """The one part's hook, None for none (two parts cannot both fill it)."""
    if len(methods) > 1:
        raise ValueError(f"two parts fill the same hook: {methods}")
    return methods[0] if methods else None


def _all(checks: tuple):
    """One check that every part's check passes, None for none."""
    if len(checks) <= 1:
        return checks[0] if checks else None
    return lambda *args: all(check(*args) for check in checks)
