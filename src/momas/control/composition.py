"""Composed rounds: a round that may accept several proposals (the `composed` step policy).

Under the composed policy every PROPOSE carries the proposer's Jacobian columns (control/agents.py):
the effector's sensitivity to its coordinates, world frame; an agent without an improving move of its
own proposes its share all the same (no move, the current f_obj, its columns). When a round closes
with at least two columns proposed, the supervisor composes from them one joint move: the damped
least-squares step

    dq = J^T (J J^T + lambda^2 I)^-1 (target - effector)

over the proposers' columns J (3 x m; mm per rad, mm per mm), scaled down as a whole so that no
coordinate moves more than the largest move per round (step_policy.MAX_MOVE), each joint then held
within its limits. It checks the move with its forward model (the f_obj after it; with 3-D obstacles
the collision check along it, the move halved until free, at most FREE_HALVINGS times) and accepts
it when it lowers f_obj more than the best single proposal (or, without one, at all): ACCEPT_PROPOSAL to each proposer whose
coordinate moves (content: its "moves", [[move, size], ...]), REJECT_PROPOSAL to the other proposers.
When that move does not beat the best single proposal and the base proposed its turn then drive
(control/best_move.base_drive), the supervisor tries the drive with the joints' least-squares move
from where the drive leaves the effector (`_after_drive`), checked and accepted the same way.
Parts the supervisor knows to be broken do not propose; a silently broken part's share is not
executed by the robot, and the next round starts from the measured state (the closed loop).

The damping adapts as in Levenberg-Marquardt: lambda^2 starts at LAMBDA2_START (mm^2), is divided
by LAMBDA2_FACTOR after an accepted composed move (down to LAMBDA2_MIN) and multiplied by it after
a rejected one (up to LAMBDA2_MAX). Not used with the pose objective (the columns are the position's)
nor with floor obstacles (their f_obj counts the base's detour): those rounds accept one proposal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from momas.acl.message import ACLMessage
from momas.control.agents import FREE_HALVINGS, IMPROVEMENT_MM, LIMIT_SLACK_RAD
from momas.control.collision import CollisionChecker
from momas.control.moves import BASE_AGENT
from momas.control.round_extension import RoundExtension
from momas.control.step_policy import MAX_MOVE
from momas.robot.incremental import IncrementalKinematics
from momas.robot.model import RobotModel
from momas.robot.state_key import base_of, joint_index

# One unit of a translation in the least-squares problem (mm), so that the base's metre weighs about
# as much as a joint's radian (measured with MAX_MOVE, 300 random RobuTER targets: 200 mm takes 2,950
# rounds in all, 250 mm 3,077, 300 mm 3,593, 500 mm a long tail).
TRANSLATION_UNIT_MM = 200.0
LAMBDA2_START = 1.0  # mm^2
LAMBDA2_MIN = 1e-6
LAMBDA2_MAX = 1e8
LAMBDA2_FACTOR = 3.0
ATTEMPTS = 3  # tries of a round's composed move, each BACKTRACK times the last
BACKTRACK = 0.3
MIN_SIZE = 1e-12  # rad or mm: a smaller share of the composed move is left out (a no-op in floating point)
_JOINT_MOVES = ("MoveUp", "MoveDown")
_BASE_MOVES = (("Forward", "Backward"), ("TurnLeft", "TurnRight"))
_POSITIVE = frozenset(("Forward", "TurnLeft"))
_TRANSLATIONS = frozenset(("Forward", "Backward"))


@dataclass(frozen=True, slots=True)
class ComposedMove:
    """A composed move: per moving agent its moves [(move, size)], the state after them, f_obj there (mm)."""

    moves: dict[str, list[tuple[str, float]]]
    key: tuple[float, ...]
    f_obj_mm: float


class Composition(RoundExtension):
    """Composes, checks and adapts the damped least-squares move of a round (see the module docstring):
    a part of the supervisor (control/round_extension.py), its hook `compose_round`."""

    def __init__(self, kinematics: IncrementalKinematics, roster: tuple[str, ...], checker: CollisionChecker | None):
        self.kinematics = kinematics
        self._coordinates, self._joint_index = _coordinate_table(kinematics.model, roster)
        self._checker = checker
        self.lambda2 = LAMBDA2_START

    def reset(self) -> None:
        self.lambda2 = LAMBDA2_START

    def compose_round(self, run, answers: dict[str, ACLMessage], proposers: list[str],
                      best: ACLMessage | None) -> ComposedMove | None:
        """The round's composed move, if it beats `best` (the best single proposal, or None: the
        current f_obj); two columns proposed at least (two proposers, or the base's two)."""
        if len(proposers) < 2 and BASE_AGENT not in proposers:
            return None
        single_mm = best.content["f_obj_mm"] if best is not None else run.f_obj_mm
        return self.compose(run.robot.key, run.target.target_mm, answers, proposers, run.f_obj_mm,
                            single_mm - IMPROVEMENT_MM)

    def compose(self, key: tuple[float, ...], target_mm: tuple[float, float, float],
                answers: dict[str, ACLMessage], proposers: list[str], f_obj_mm: float,
                bar_mm: float) -> ComposedMove | None:
        """The composed move of `proposers` from state `key` (f_obj there: `f_obj_mm`) if the forward
        model shows f_obj below `bar_mm` after it (the best single proposal's f_obj less IMPROVEMENT_MM),
        else None. A move that raises f_obj is shortened by BACKTRACK, ATTEMPTS times in all (one that
        lowers it, though not below `bar_mm`, is not: a shorter one would gain less still).
        The damping follows the first attempt: divided by LAMBDA2_FACTOR if it lowered f_obj, multiplied
        by it otherwise (Levenberg-Marquardt)."""
        coordinates = []  # (the coordinate, see __init__; its column in the problem's units)
        known = self._coordinates
        for name in proposers:  # a proposal without columns (an agent of another make) takes no part
            columns = answers[name].content.get("columns")
            if columns:
                for coordinate, (x, y, z) in zip(known[name], columns):
                    unit = coordinate[2]
                    coordinates.append((coordinate, (x, y, z) if unit == 1.0 else (x * unit, y * unit, z * unit)))
        if len(coordinates) < 2:
            return None
        ex, ey, ez = self.kinematics.chain_pass(key, target_mm).effector_mm
        error = (target_mm[0] - ex, target_mm[1] - ey, target_mm[2] - ez)
        step = self._step(key, coordinates, error)
        for attempt in range(ATTEMPTS):
            found = self._checked(key, step, target_mm)
            if attempt == 0:
                self.lambda2 = (max(self.lambda2 / LAMBDA2_FACTOR, LAMBDA2_MIN)
                                if found is not None and found.f_obj_mm < f_obj_mm - IMPROVEMENT_MM
                                else min(self.lambda2 * LAMBDA2_FACTOR, LAMBDA2_MAX))
            if found is not None and found.f_obj_mm < bar_mm:
                return found
            if found is not None and found.f_obj_mm < f_obj_mm:  # a shorter move would gain less still
                break
            step = {name: [(move, size * BACKTRACK) for move, size in parts] for name, parts in step.items()}
        return self._after_drive(key, target_mm, answers, coordinates, bar_mm)

    def _after_drive(self, key: tuple[float, ...], target_mm: tuple[float, float, float], answers: dict[str, ACLMessage],
                     coordinates: list, bar_mm: float) -> ComposedMove | None:
        """The base's turn then drive (a proposal of two parts) with the joints' damped least-squares move
        from where the drive leaves the effector, if the forward model shows f_obj below `bar_mm` after
        both, else None. A base move turns the whole arm: the joints' columns after the turn are theirs
        now turned by it about the vertical."""
        proposal = answers.get(BASE_AGENT)
        drive = proposal.content.get("moves") if proposal is not None else None
        if not drive:
            return None
        (turn, angle), _ = drive
        angle = angle if turn in _POSITIVE else -angle
        c, s = math.cos(angle), math.sin(angle)
        joints = [(coordinate, (c * x - s * y, s * x + c * y, z))
                  for coordinate, (x, y, z) in coordinates if coordinate[0] != BASE_AGENT]
        if not joints:
            return None
        x, y, theta = base_of(self.executed(key, {BASE_AGENT: drive}))
        px, py, pz = self.kinematics.chain_pass(key, target_mm).effector_base_mm
        ct, st = math.cos(theta), math.sin(theta)
        error = (target_mm[0] - (x + ct * px - st * py), target_mm[1] - (y + st * px + ct * py), target_mm[2] - pz)
        step = self._step(key, joints, error)
        found = self._checked(key, {BASE_AGENT: [tuple(part) for part in drive], **step}, target_mm)
        return found if found is not None and found.f_obj_mm < bar_mm else None

    def _step(self, key: tuple[float, ...], coordinates: list, error: tuple[float, float, float]) -> dict:
        """The damped least-squares moves {agent: [(move, size)]} with the current damping: the joints at
        a limit that the step would push beyond it left out, the whole scaled to the largest move per
        round, each joint then held within its limits."""
        while True:
            kept, scale = [], 1.0
            for pair, size in zip(coordinates, _damped_least_squares(
                    [column for _, column in coordinates], error, self.lambda2)):
                coordinate = pair[0]
                size *= coordinate[2]
                index = coordinate[1]
                if index is not None:  # a joint at a limit that the step would push beyond: left out
                    value = key[index]
                    if (size > 0 and value >= coordinate[5] - LIMIT_SLACK_RAD) or \
                            (size < 0 and value <= coordinate[4] + LIMIT_SLACK_RAD):
                        continue
                kept.append((pair, size))
                if abs(size) * scale > coordinate[3]:
                    scale = coordinate[3] / abs(size)
            if len(kept) == len(coordinates):
                break
            if not kept:
                return {}
            coordinates = [pair for pair, _ in kept]
        moves: dict[str, list[tuple[str, float]]] = {}
        for ((name, index, _, _, low, high, names), _), size in kept:
            size *= scale
            if index is not None:  # a joint: within its limits
                value = key[index]
                size = min(max(value + size, low), high) - value
            if abs(size) > MIN_SIZE:
                moves.setdefault(name, []).append((names[0] if size > 0 else names[1], abs(size)))
        return moves

    def _checked(self, key: tuple[float, ...], moves: dict, target_mm: tuple[float, float, float]) -> ComposedMove | None:
        """`moves` as a ComposedMove with the forward model's f_obj after them (with 3-D obstacles: halved
        until the collision check lets them through, at most FREE_HALVINGS times, else None)."""
        if not moves:
            return None
        for _ in range(FREE_HALVINGS + 1):
            after = self.executed(key, moves)
            if self._checker is None or self._checker.move_free(key, after):
                return ComposedMove(moves, after, self.kinematics.chain_pass(after, target_mm).distance_mm)
            moves = {name: [(move, size / 2) for move, size in parts] for name, parts in moves.items()}
        return None

    def executed(self, key: tuple[float, ...], moves: dict[str, list[tuple[str, float]]]) -> tuple[float, ...]:
        """The state after `moves`, executed in order as the robot executes them (control/moves.py:
        a joint adds its size, the base translates along its heading, then turns)."""
        new = list(key)
        joint_index = self._joint_index
        for name, parts in moves.items():
            if name == BASE_AGENT:
                for move, size in parts:
                    signed = size if move in _POSITIVE else -size
                    if move in _TRANSLATIONS:
                        new[0] += signed * math.cos(new[2])
                        new[1] += signed * math.sin(new[2])
                    else:
                        new[2] += signed
            else:
                move, size = parts[0]
                new[joint_index[name]] += size if move == "MoveUp" else -size
        return tuple(new)

@lru_cache(maxsize=16)
def _coordinate_table(model: RobotModel, roster: tuple[str, ...]
                      ) -> tuple[dict[str, tuple[tuple, ...]], dict[str, int]]:
    """Per agent, per column it proposes: (agent, state index or None for the base, the unit of the
    coordinate in the least-squares problem (a translation, the base's or a prismatic joint's, counts
    in TRANSLATION_UNIT_MM, so that it weighs like a joint's radian), its largest move, its limits
    (a joint's), (positive move, negative move)); per joint agent its index in the state key. Built once
    per robot and roster (shared, read-only)."""
    coordinates: dict[str, tuple[tuple, ...]] = {
        name: ((name, joint_index(k), TRANSLATION_UNIT_MM if spec.prismatic else 1.0,
                MAX_MOVE.base_translation_mm if spec.prismatic else MAX_MOVE.joint_rad,
                spec.lower, spec.upper, _JOINT_MOVES),)
        for k, (name, spec) in enumerate(zip(roster, model.joints))}
    coordinates[BASE_AGENT] = (
        (BASE_AGENT, None, TRANSLATION_UNIT_MM, MAX_MOVE.base_translation_mm, 0.0, 0.0, _BASE_MOVES[0]),
        (BASE_AGENT, None, 1.0, MAX_MOVE.base_rotation_rad, 0.0, 0.0, _BASE_MOVES[1]))
    joints = {name: joint_index(k) for k, name in enumerate(roster[:model.n_joints])}
    return coordinates, joints


def _damped_least_squares(columns: list, error: tuple[float, float, float], lambda2: float) -> list[float]:
    """dq = J^T (J J^T + lambda2 I)^-1 error, J's columns given (3-vectors); 3 x 3 solved by Cramer's rule."""
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    for x, y, z in columns:
        m00 += x * x
        m01 += x * y
        m02 += x * z
        m11 += y * y
        m12 += y * z
        m22 += z * z
    m00 += lambda2
    m11 += lambda2
    m22 += lambda2
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    det = m00 * c00 + m01 * c01 + m02 * c02
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    e0, e1, e2 = error
    y0 = (c00 * e0 + c01 * e1 + c02 * e2) / det
    y1 = (c01 * e0 + c11 * e1 + c12 * e2) / det
    y2 = (c02 * e0 + c12 * e1 + c22 * e2) / det
    return [x * y0 + y * y1 + z * y2 for x, y, z in columns]
