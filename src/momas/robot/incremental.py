"""Incremental kinematics: the distance to a target after moving one coordinate, in O(1) per move.

One pass over the chain for a state (target carried forwards, effector carried backwards) gives,
for every joint k, numbers (A_k, B_k, C_k) with, for a revolute joint moved to t,

    ||effector(q with q_k := t) - target||^2 = A_k - 2 (B_k cos t + C_k sin t)

and for a prismatic joint moved to t (a translation along its axis)

    ||effector(q with q_k := t) - target||^2 = A_k + t (2 B_k + t),

and for the base the effector position in the base frame (a base move is a planar rigid motion).
A virtual move then costs a cos, a sin and a square root instead of a whole chain. Lengths in mm,
angles in rad. Pure functions, no I/O. The result of the last pass is cached: every agent in a
process that evaluates the same (state, target) shares one pass, so the cost of a round grows
linearly with the number of joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from momas.robot.model import RobotModel


@dataclass(frozen=True, slots=True)
class ChainPass:
    """The decomposition of one (state, target).

    joint_terms[k] = (A_k, B_k, C_k, prismatic_k) for joint k (0-based).
    effector_base_mm: effector in the base frame R_B; effector_mm: in the world frame R_A.
    """

    state_key: tuple[float, ...]
    target_mm: tuple[float, float, float]
    joint_terms: tuple[tuple[float, float, float, bool], ...]
    effector_base_mm: tuple[float, float, float]
    effector_mm: tuple[float, float, float]
    distance_mm: float

    def joint_distance_mm(self, joint: int, value: float) -> float:
        """Distance to the target with joint `joint` at `value` (rad, or mm if prismatic), all else unchanged."""
        a, b, c, prismatic = self.joint_terms[joint]
        if prismatic:
            return math.sqrt(max(a + value * (2.0 * b + value), 0.0))
        return math.sqrt(max(a - 2.0 * (b * math.cos(value) + c * math.sin(value)), 0.0))

    def base_distance_mm(self, x_mm: float, y_mm: float, theta_rad: float) -> float:
        """Distance to the target with the base at (x_mm, y_mm, theta_rad), the arm unchanged."""
        px, py, pz = self.effector_base_mm
        c, s = math.cos(theta_rad), math.sin(theta_rad)
        tx, ty, tz = self.target_mm
        dx = x_mm + c * px - s * py - tx
        dy = y_mm + s * px + c * py - ty
        dz = pz - tz
        return math.sqrt(dx * dx + dy * dy + dz * dz)


class IncrementalKinematics:
    """Computes `ChainPass`es for one robot model, remembering the last one."""

    def __init__(self, model: RobotModel):
        self.model = model
        mx, my, mz = model.mount_mm
        steps = []
        for k, frame in enumerate(model.frames[:-1]):
            (r00, r01, r02, tx), (r10, r11, r12, ty), (r20, r21, r22, tz), _ = frame.fixed_mm
            if k == 0:  # fold the mount B_T_M (a translation) into the first frame
                tx, ty, tz = tx + mx, ty + my, tz + mz
            steps.append((r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz,
                          3 + frame.joint, model.joints[frame.joint].prismatic))
        self._steps = tuple(steps)
        self._reversed_steps = tuple(reversed(steps))
        tool = model.frames[-1].fixed_mm
        self._tool_mm = (tool[0][3], tool[1][3], tool[2][3])
        self._n_joints = model.n_joints
        self._last: ChainPass | None = None

    def chain_pass(self, state_key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        """The decomposition for `state_key` = (x_mm, y_mm, theta_rad, q1, ..., qn) (rad or mm)."""
        last = self._last
        # Every agent of a round is sent the same key object: `is` saves an O(n) comparison each.
        if last is not None and (last.state_key is state_key or last.state_key == state_key) \
                and last.target_mm == target_mm:
            return last
        last = self._last = self._compute(state_key, target_mm)
        return last

    def _compute(self, key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        bx, by, bt = key[0], key[1], key[2]
        cb, sb = math.cos(bt), math.sin(bt)
        tx, ty, tz = target_mm
        # Target in the base frame R_B.
        rx, ry = tx - bx, ty - by
        px, py, pz = cb * rx + sb * ry, -sb * rx + cb * ry, tz
        # Forward: the target in each frame before its joint's motion (w), then after it.
        pre = []
        motions = []
        for r00, r01, r02, r10, r11, r12, r20, r21, r22, ox, oy, oz, index, prismatic in self._steps:
            dx, dy, dz = px - ox, py - oy, pz - oz
            wx = r00 * dx + r10 * dy + r20 * dz
            wy = r01 * dx + r11 * dy + r21 * dz
            wz = r02 * dx + r12 * dy + r22 * dz
            pre.append((wx, wy, wz))
            q = key[index]
            if prismatic:
                motions.append(q)
                px, py, pz = wx, wy, wz - q
            else:
                c, s = math.cos(q), math.sin(q)
                motions.append((c, s))
                px, py, pz = c * wx + s * wy, c * wy - s * wx, wz
        # Backward: the effector in each frame after its joint's motion (u), then into the parent.
        ux, uy, uz = self._tool_mm
        terms: list = [None] * self._n_joints
        for (r00, r01, r02, r10, r11, r12, r20, r21, r22, ox, oy, oz, index, prismatic), motion, (wx, wy, wz) in zip(
                self._reversed_steps, reversed(motions), reversed(pre)):
            if prismatic:
                dx, dy, dz = ux - wx, uy - wy, uz - wz
                terms[index - 3] = (dx * dx + dy * dy + dz * dz, dz, 0.0, True)
                vx, vy, vz = ux, uy, uz + motion
            else:
                terms[index - 3] = (ux * ux + uy * uy + uz * uz + wx * wx + wy * wy + wz * wz - 2.0 * uz * wz,
                                    ux * wx + uy * wy, ux * wy - uy * wx, False)
                c, s = motion
                vx, vy, vz = c * ux - s * uy, s * ux + c * uy, uz
            ux = r00 * vx + r01 * vy + r02 * vz + ox
            uy = r10 * vx + r11 * vy + r12 * vz + oy
            uz = r20 * vx + r21 * vy + r22 * vz + oz
        ex, ey = bx + cb * ux - sb * uy, by + sb * ux + cb * uy
        dx, dy, dz = ex - tx, ey - ty, uz - tz
        return ChainPass(
            state_key=key,
            target_mm=target_mm,
            joint_terms=tuple(terms),
            effector_base_mm=(ux, uy, uz),
            effector_mm=(ex, ey, uz),
            distance_mm=math.sqrt(dx * dx + dy * dy + dz * dz),
        )
