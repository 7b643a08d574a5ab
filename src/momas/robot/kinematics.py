"""Forward kinematics of the mobile manipulator: A_T_E = A_T_B * B_T_M * M_T_E.

Frames (docs/spec.md section 1): R_A world, R_B base, R_M arm base, R_E effector. Lengths in mm,
angles in rad (prismatic joint values in mm). The arm is the model's normal-form chain (fixed
transform, then the joint's motion along local z, per frame; see momas.robot.model). `effector_pose`
evaluates one state with plain 4x4 products (the reference: RobotModel.fkine); `effector_poses`
evaluates a batch of candidate states in one vectorised call.
"""

from __future__ import annotations

import math

import numpy as np

from momas.robot.model import RobotModel
from momas.robot.state import RobotState


def effector_pose(model: RobotModel, state: RobotState) -> np.ndarray:
    """A_T_E: the effector frame in the world frame (4x4, mm)."""
    return model.fkine(state.q, base=(state.base_x_mm, state.base_y_mm, state.base_theta_rad))


def effector_position(model: RobotModel, state: RobotState) -> np.ndarray:
    """The effector position in the world frame, shape (3,), mm."""
    return effector_pose(model, state)[:3, 3]


def effector_poses(model: RobotModel, bases: np.ndarray, joints_q: np.ndarray) -> np.ndarray:
    """A_T_E for a batch: `bases` (N, 3) as (x_mm, y_mm, theta_rad), `joints_q` (N, n), joint values q in the
    joints' internal units (rad; mm for prismatic joints).

    Returns an (N, 4, 4) array. One vectorised pass over the chain, whatever N.
    """
    for t in _chain_poses(model, bases, joints_q):
        pass
    return t


def chain_frame_poses(model: RobotModel, bases: np.ndarray, joints_q: np.ndarray) -> np.ndarray:
    """World poses of the arm base R_M and of every chain frame, for a batch of states.

    `bases` (N, 3) as (x_mm, y_mm, theta_rad), `joints_q` (N, n). Returns (N, len(frames) + 1, 4, 4)
    in mm: index 0 is R_M (A_T_B * B_T_M), index k the frame after the k-th chain frame (and its joint
    motion, if any); the last is R_E.
    """
    return np.stack(list(_chain_poses(model, bases, joints_q)), axis=1)


def _chain_poses(model: RobotModel, bases: np.ndarray, joints_q: np.ndarray):
    """Yield the (N, 4, 4) world pose of R_M, then of each chain frame in turn."""
    bases = np.asarray(bases, dtype=float).reshape(-1, 3)
    joints_q = np.asarray(joints_q, dtype=float).reshape(len(bases), model.n_joints)
    n = len(bases)
    c, s = np.cos(bases[:, 2]), np.sin(bases[:, 2])
    mx, my, mz = model.mount_mm
    t = np.zeros((n, 4, 4))
    t[:, 0, 0], t[:, 0, 1] = c, -s
    t[:, 1, 0], t[:, 1, 1] = s, c
    t[:, 2, 2] = t[:, 3, 3] = 1.0
    t[:, 0, 3] = bases[:, 0] + c * mx - s * my
    t[:, 1, 3] = bases[:, 1] + s * mx + c * my
    t[:, 2, 3] = mz
    yield t
    for frame in model.frames:
        t = t @ frame.matrix()
        if frame.joint is not None:
            q = joints_q[:, frame.joint]
            step = np.zeros((n, 4, 4))
            step[:, 0, 0] = step[:, 1, 1] = step[:, 2, 2] = step[:, 3, 3] = 1.0
            if model.joints[frame.joint].prismatic:
                step[:, 2, 3] = q
            else:
                c, s = np.cos(q), np.sin(q)
                step[:, 0, 0], step[:, 0, 1], step[:, 1, 0], step[:, 1, 1] = c, -s, s, c
            t = t @ step
        yield t


def euler_angles_rad(arm_pose: np.ndarray) -> tuple[float, float, float]:
    """Classical Euler angles (psi, theta, phi) in rad of a 4x4 M_T_E (docs/spec.md section 1).

    psi = atan2(-t13, t23); theta = atan2(sin psi t13 - cos psi t23, t33);
    phi = atan2(-cos psi t12 - sin psi t22, cos psi t11 + sin psi t21). Indices are 1-based there.
    """
    t = arm_pose
    psi = math.atan2(-t[0, 2], t[1, 2])
    cp, sp = math.cos(psi), math.sin(psi)
    theta = math.atan2(sp * t[0, 2] - cp * t[1, 2], t[2, 2])
    phi = math.atan2(-cp * t[0, 1] - sp * t[1, 1], cp * t[0, 0] + sp * t[1, 0])
    return psi, theta, phi
