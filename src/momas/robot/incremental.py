"""Incremental kinematics: the distance to a target after moving one coordinate, in O(1) per move.

One pass over the chain for a state (target carried forwards, effector carried backwards) gives,
for every joint k, three numbers (A_k, B_k, C_k) with

    ||effector(q with q_k := t) - target||^2 = A_k - 2 (B_k cos t' + C_k sin t'),   t' = t + offset_k

and for the base the effector position in the base frame. A virtual move then costs a cos, a sin and
a square root instead of a whole chain. Lengths in mm, angles in rad. Pure functions, no I/O.
The result of the last pass is cached: every agent in a process that evaluates the same
(state, target) shares one pass, so the cost of a round grows linearly with the number of joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momas.robot.model import RobotModel


@dataclass(frozen=True, slots=True)
class ChainPass:
    """The decomposition of one (state, target).

    joint_terms[k] = (A_k, B_k, C_k, offset_k) for joint k (0-based).
    effector_base_mm: effector in the base frame R_B; effector_mm: in the world frame R_A.
    """

    state_key: tuple[float, ...]
    target_mm: tuple[float, float, float]
    joint_terms: tuple[tuple[float, float, float, float], ...]
    effector_base_mm: tuple[float, float, float]
    effector_mm: tuple[float, float, float]
    distance_mm: float

    def joint_distance_mm(self, joint: int, angle_rad: float) -> float:
        """Distance to the target with joint `joint` at `angle_rad`, all else unchanged."""
        a, b, c, offset = self.joint_terms[joint]
        t = angle_rad + offset
        return math.sqrt(max(a - 2.0 * (b * math.cos(t) + c * math.sin(t)), 0.0))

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
        self._frames = tuple(
            (math.cos(f.alpha_rad), math.sin(f.alpha_rad), f.a_mm, f.d_mm, f.theta_offset_rad, f.joint)
            for f in model.frames
        )
        self._last: ChainPass | None = None
        self._last_pose: PosePass | None = None

    def chain_pass(self, state_key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        """The decomposition for `state_key` = (x_mm, y_mm, theta_rad, q1_rad, ..., qn_rad)."""
        last = self._last
        if last is not None and last.state_key == state_key and last.target_mm == target_mm:
            return last
        last = self._last = self._compute(state_key, target_mm)
        return last

    def pose_pass(self, state_key: tuple[float, ...], target_mm: tuple[float, float, float],
                  target_rotation: tuple[tuple[float, ...], ...], weight_mm_per_deg: float) -> "PosePass":
        """The decomposition for a 6-D target (rotation matrix in the world frame), remembered."""
        last = self._last_pose
        if last is not None and last.state_key == state_key and last.position.target_mm == target_mm \
                and last.target_rotation == target_rotation and last.weight_mm_per_deg == weight_mm_per_deg:
            return last
        last = self._last_pose = _pose_pass(self, state_key, target_mm, target_rotation, weight_mm_per_deg)
        return last

    def _compute(self, key: tuple[float, ...], target_mm: tuple[float, float, float]) -> ChainPass:
        bx, by, bt = key[0], key[1], key[2]
        cb, sb = math.cos(bt), math.sin(bt)
        tx, ty, tz = target_mm
        # Target in the base frame, then in the arm base frame R_M.
        rx, ry = tx - bx, ty - by
        mx, my, mz = self.model.mount_mm
        px, py, pz = cb * rx + sb * ry - mx, -sb * rx + cb * ry - my, tz - mz
        # Forward: target in each frame's "pre-rotation" frame (after RotX(alpha) TransX(a)).
        frames = self._frames
        cos_sin = []
        targets_pre = []
        for ca, sa, a, d, offset, joint in frames:
            x = px - a
            y = ca * py + sa * pz
            z = -sa * py + ca * pz
            targets_pre.append((x, y, z))
            theta = offset + (key[3 + joint] if joint is not None else 0.0)
            ct, st = math.cos(theta), math.sin(theta)
            cos_sin.append((ct, st))
            px, py, pz = ct * x + st * y, -st * x + ct * y, z - d
        # Backward: effector in each frame after RotZ(theta) (the effector is frame n's origin).
        vx = vy = vz = 0.0
        terms: list[tuple[float, float, float, float] | None] = [None] * self.model.n_joints
        for (ca, sa, a, d, offset, joint), (ct, st), (wx, wy, wz) in zip(
            reversed(frames), reversed(cos_sin), reversed(targets_pre)
        ):
            ux, uy, uz = vx, vy, vz + d
            if joint is not None:
                big_a = ux * ux + uy * uy + uz * uz + wx * wx + wy * wy + wz * wz - 2.0 * uz * wz
                terms[joint] = (big_a, ux * wx + uy * wy, ux * wy - uy * wx, offset)
            # Into the parent frame: RotZ(theta), then RotX(alpha) TransX(a).
            x, y = ct * ux - st * uy, st * ux + ct * uy
            vx, vy, vz = x + a, ca * y - sa * uz, sa * y + ca * uz
        ebx, eby, ebz = vx + mx, vy + my, vz + mz
        ex, ey = bx + cb * ebx - sb * eby, by + sb * ebx + cb * eby
        dx, dy, dz = ex - tx, ey - ty, ebz - tz
        return ChainPass(
            state_key=key,
            target_mm=target_mm,
            joint_terms=tuple(terms),  # type: ignore[arg-type]
            effector_base_mm=(ebx, eby, ebz),
            effector_mm=(ex, ey, ebz),
            distance_mm=math.sqrt(dx * dx + dy * dy + dz * dz),
        )


def rotation_from_euler_rad(psi_rad: float, theta_rad: float, phi_rad: float) -> tuple[tuple[float, ...], ...]:
    """The rotation Rz(psi) Rx(theta) Rz(phi) of the classical Euler angles (SYSTEM.md section 1)."""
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
        t = angle_rad + self.position.joint_terms[joint][3]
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
    """The `PosePass` of a state for a 6-D target (rotation in the world frame R_A)."""
    position = kinematics.chain_pass(state_key, target_mm)
    model = kinematics.model
    r_target_t = np.array(target_rotation).T
    prefix = _rot_z(state_key[2])  # B_T_M is a pure translation
    pre, turns = [], []
    for frame in model.frames:
        theta = frame.theta_offset_rad + (state_key[3 + frame.joint] if frame.joint is not None else 0.0)
        pre.append(prefix @ _rot_x(math.cos(frame.alpha_rad), math.sin(frame.alpha_rad)))
        turns.append(_rot_z(theta))
        prefix = pre[-1] @ turns[-1]
    effector_rotation = prefix
    suffix = np.eye(3)
    terms: list = [None] * model.n_joints
    for frame, before, turn in zip(reversed(model.frames), reversed(pre), reversed(turns)):
        if frame.joint is not None:
            terms[frame.joint] = _trace_terms(suffix @ r_target_t @ before)
        rot_x = _rot_x(math.cos(frame.alpha_rad), math.sin(frame.alpha_rad))
        suffix = rot_x @ turn @ suffix
    arm_rotation = _rot_z(-state_key[2]) @ effector_rotation
    orientation_deg = _angle_deg(float(np.trace(r_target_t @ effector_rotation)))
    return PosePass(position, target_rotation, tuple(terms), _trace_terms(arm_rotation @ r_target_t), weight_mm_per_deg,
                    orientation_deg, math.hypot(position.distance_mm, weight_mm_per_deg * orientation_deg))
