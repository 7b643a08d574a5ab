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

import numpy as np

from momas.robot.model import RobotModel
from momas.robot.state_key import BASE_LEN, heading_of, joint_index, joint_of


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

    @property
    def position_error_mm(self) -> float:
        """The distance effector-target (mm); f_obj is the same for a position-only target."""
        return self.distance_mm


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
                          joint_index(frame.joint), model.joints[frame.joint].prismatic))
        self._steps = tuple(steps)
        self._reversed_steps = tuple(reversed(steps))
        tool = model.frames[-1].fixed_mm
        self._tool_mm = (tool[0][3], tool[1][3], tool[2][3])
        self._n_joints = model.n_joints
        self._last: ChainPass | None = None
        self._last_pose: PosePass | None = None
        self.fixed_rotations = tuple(np.array(frame.fixed_mm)[:3, :3] for frame in model.frames)
        self._target_transposed: tuple[tuple, np.ndarray] | None = None  # (R_A as given, R_A^T)
        self._last_columns: tuple[tuple[float, ...], tuple] | None = None  # (state key, its columns)

    def chain_pass(self, state_key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        """The decomposition for `state_key` = (x_mm, y_mm, theta_rad, q1, ..., qn) (rad or mm)."""
        last = self._last
        # Every agent of a round is sent the same key object: `is` saves an O(n) comparison each.
        if last is not None and (last.state_key is state_key or last.state_key == state_key) \
                and last.target_mm == target_mm:
            return last
        last = self._last = self._compute(state_key, target_mm)
        return last

    def pose_pass(self, state_key: tuple[float, ...], target_mm: tuple[float, float, float],
                  target_rotation: tuple[tuple[float, ...], ...], weight_mm_per_deg: float) -> "PosePass":
        """The decomposition for a 6-D target (rotation matrix in the world frame), remembered."""
        last = self._last_pose
        if last is not None and (last.state_key is state_key or last.state_key == state_key) \
                and last.position.target_mm == target_mm \
                and last.target_rotation == target_rotation and last.weight_mm_per_deg == weight_mm_per_deg:
            return last
        last = self._last_pose = _pose_pass(self, state_key, target_mm, target_rotation, weight_mm_per_deg)
        return last

    def columns(self, state_key: tuple[float, ...]) -> tuple[tuple[float, float, float], ...]:
        """The effector's sensitivities at `state_key`, world frame R_A, remembered: for each joint k,
        d effector / d q_k (mm per rad, or mm per mm for a prismatic joint), then the base's
        d effector / d s along its heading (mm per mm) and d effector / d theta turning in place
        (mm per rad): n + 2 columns of the position Jacobian."""
        last = self._last_columns
        if last is not None and (last[0] is state_key or last[0] == state_key):
            return last[1]
        bx, by, bt = state_key[:BASE_LEN]
        cb, sb = math.cos(bt), math.sin(bt)
        # The current frame in the world: rotation rows (a, b, c) and origin o.
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = cb, -sb, 0.0, sb, cb, 0.0, 0.0, 0.0, 1.0
        ox, oy, oz = bx, by, 0.0
        axes = []
        for r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz, index, prismatic in self._steps:
            ox, oy, oz = (a00 * tx + a01 * ty + a02 * tz + ox, a10 * tx + a11 * ty + a12 * tz + oy,
                          a20 * tx + a21 * ty + a22 * tz + oz)
            a00, a01, a02, a10, a11, a12, a20, a21, a22 = (
                a00 * r00 + a01 * r10 + a02 * r20, a00 * r01 + a01 * r11 + a02 * r21, a00 * r02 + a01 * r12 + a02 * r22,
                a10 * r00 + a11 * r10 + a12 * r20, a10 * r01 + a11 * r11 + a12 * r21, a10 * r02 + a11 * r12 + a12 * r22,
                a20 * r00 + a21 * r10 + a22 * r20, a20 * r01 + a21 * r11 + a22 * r21, a20 * r02 + a21 * r12 + a22 * r22)
            q = state_key[index]
            axes.append((a02, a12, a22, ox, oy, oz, prismatic))
            if prismatic:
                ox, oy, oz = ox + q * a02, oy + q * a12, oz + q * a22
            else:
                c, s = math.cos(q), math.sin(q)
                a00, a01, a10, a11, a20, a21 = (a00 * c + a01 * s, a01 * c - a00 * s, a10 * c + a11 * s,
                                                a11 * c - a10 * s, a20 * c + a21 * s, a21 * c - a20 * s)
        ux, uy, uz = self._tool_mm
        ex, ey, ez = (a00 * ux + a01 * uy + a02 * uz + ox, a10 * ux + a11 * uy + a12 * uz + oy,
                      a20 * ux + a21 * uy + a22 * uz + oz)
        columns: list = [None] * self._n_joints
        for (zx, zy, zz, px, py, pz, prismatic), step in zip(axes, self._steps):
            if prismatic:
                columns[step[12] - BASE_LEN] = (zx, zy, zz)
            else:
                dx, dy, dz = ex - px, ey - py, ez - pz
                columns[step[12] - BASE_LEN] = (zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx)
        columns.append((cb, sb, 0.0))
        columns.append((by - ey, ex - bx, 0.0))
        result = tuple(columns)
        self._last_columns = (state_key, result)
        return result

    def transposed(self, target_rotation: tuple[tuple[float, ...], ...]) -> np.ndarray:
        """R_A^T of a target rotation, computed once per target."""
        cached = self._target_transposed
        if cached is None or cached[0] != target_rotation:
            cached = self._target_transposed = (target_rotation, np.array(target_rotation).T)
        return cached[1]

    def _compute(self, key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        bx, by, bt = key[:BASE_LEN]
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
                terms[index - BASE_LEN] = (dx * dx + dy * dy + dz * dz, dz, 0.0, True)
                vx, vy, vz = ux, uy, uz + motion
            else:
                terms[index - BASE_LEN] = (ux * ux + uy * uy + uz * uz + wx * wx + wy * wy + wz * wz - 2.0 * uz * wz,
                                    ux * wx + uy * wy, ux * wy - uy * wx, False)
                c, s = motion
                vx, vy, vz = c * ux - s * uy, s * ux + c * uy, uz
            ux = r00 * vx + r01 * vy + r02 * vz + ox
            uy = r10 * vx + r11 * vy + r12 * vz + oy
            uz = r20 * vx + r21 * vy + r22 * vz + oz
        ex, ey = bx + cb * ux - sb * uy, by + sb * ux + cb * uy
        dx, dy, dz = ex - tx, ey - ty, uz - tz
        # state_key, target_mm, joint_terms, effector_base_mm, effector_mm, distance_mm
        return ChainPass(key, target_mm, tuple(terms), (ux, uy, uz), (ex, ey, uz), math.sqrt(dx * dx + dy * dy + dz * dz))


def rotation_from_euler_rad(psi_rad: float, theta_rad: float, phi_rad: float) -> tuple[tuple[float, ...], ...]:
    """The rotation Rz(psi) Rx(theta) Rz(phi) of the classical Euler angles (docs/spec.md section 1)."""
    r = _rot_z(psi_rad) @ _rot_x(math.cos(theta_rad), math.sin(theta_rad)) @ _rot_z(phi_rad)
    return tuple(tuple(float(v) for v in row) for row in r)


def _rot_x(ca: float, sa: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])


def _rot_z(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, slots=True)
class PosePass:
    """A (state, target position, target orientation) decomposition: the pose error f_obj.

    f_obj (mm) = sqrt(||p - target||^2 + (weight_mm_per_deg * angle(R, R_target) in deg)^2), with R
    the effector's orientation in the world frame R_A: the norm of the weighted pose error. (A plain
    sum has a kink at zero position error, where every single-joint move raises the position term at
    first order and no agent can trade position for orientation; the norm is smooth there.) For every joint k,
    trace(R_target^T R(q_k := t)) = D_k cos t' + E_k sin t' + F_k (and the same in the base heading),
    so an orientation error also costs O(1) per virtual move.
    """

    position: ChainPass
    target_rotation: tuple[tuple[float, ...], ...]
    rotation_terms: tuple[tuple[float, float, float], ...]
    base_rotation_terms: tuple[float, float, float]
    weight_mm_per_deg: float
    orientation_error_deg: float
    distance_mm: float

    @property
    def state_key(self) -> tuple[float, ...]:
        return self.position.state_key

    @property
    def effector_mm(self) -> tuple[float, float, float]:
        return self.position.effector_mm

    @property
    def position_error_mm(self) -> float:
        return self.position.distance_mm

    def joint_distance_mm(self, joint: int, angle_rad: float) -> float:
        """f_obj with joint `joint` at `angle_rad`, all else unchanged (mm)."""
        d, e, f = self.rotation_terms[joint]
        t = angle_rad
        return math.hypot(self.position.joint_distance_mm(joint, angle_rad),
                          self.weight_mm_per_deg * _angle_deg(d * math.cos(t) + e * math.sin(t) + f))

    def base_distance_mm(self, x_mm: float, y_mm: float, theta_rad: float) -> float:
        """f_obj with the base at (x_mm, y_mm, theta_rad), the arm unchanged (mm)."""
        d, e, f = self.base_rotation_terms
        return math.hypot(self.position.base_distance_mm(x_mm, y_mm, theta_rad),
                          self.weight_mm_per_deg * _angle_deg(d * math.cos(theta_rad) + e * math.sin(theta_rad) + f))


def _angle_deg(trace: float) -> float:
    """The rotation angle (deg) of a rotation matrix with this trace."""
    return math.degrees(math.acos(min(max((trace - 1.0) * 0.5, -1.0), 1.0)))


def _trace_terms(m: np.ndarray) -> tuple[float, float, float]:
    """(D, E, F) with trace(m RotZ(t)) = D cos t + E sin t + F."""
    return float(m[0, 0] + m[1, 1]), float(m[0, 1] - m[1, 0]), float(m[2, 2])


def _pose_pass(kinematics: IncrementalKinematics, state_key: tuple[float, ...], target_mm: tuple[float, float, float],
               target_rotation: tuple[tuple[float, ...], ...], weight_mm_per_deg: float) -> PosePass:
    """The `PosePass` of a state for a 6-D target (rotation in the world frame R_A).

    The chain is R = RotZ(theta_B) F_1 Z(q_1) F_2 Z(q_2) ... F_n Z(q_n) F_tool with F_k the fixed
    rotations of the frames and Z(q) = RotZ(q) for a revolute joint (identity for a prismatic one).
    """
    position = kinematics.chain_pass(state_key, target_mm)
    model = kinematics.model
    r_target_t = kinematics.transposed(target_rotation)
    fixed = kinematics.fixed_rotations
    turns = [np.eye(3) if model.joints[frame.joint].prismatic else _rot_z(joint_of(state_key, frame.joint))
             for frame in model.frames[:-1]]
    prefix = _rot_z(heading_of(state_key))  # B_T_M is a pure translation
    pre = []
    for k, turn in enumerate(turns):
        pre.append(prefix @ fixed[k])
        prefix = pre[-1] @ turn
    effector_rotation = prefix @ fixed[-1]
    suffix = fixed[-1]
    terms: list = [None] * model.n_joints
    for k in reversed(range(len(turns))):
        joint = model.frames[k].joint
        m = suffix @ r_target_t @ pre[k]
        terms[joint] = (0.0, 0.0, float(np.trace(m @ turns[k]))) if model.joints[joint].prismatic else _trace_terms(m)
        suffix = fixed[k] @ turns[k] @ suffix
    arm_rotation = _rot_z(-heading_of(state_key)) @ effector_rotation
    orientation_deg = _angle_deg(float(np.trace(r_target_t @ effector_rotation)))
    return PosePass(position, target_rotation, tuple(terms), _trace_terms(arm_rotation @ r_target_t),
                    weight_mm_per_deg, orientation_deg, math.hypot(position.distance_mm, weight_mm_per_deg * orientation_deg))
