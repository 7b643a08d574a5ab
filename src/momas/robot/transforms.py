"""Homogeneous transforms (4x4 numpy arrays, lengths in mm, angles in rad) used to build chains."""

from __future__ import annotations

import math

import numpy as np


def _cos_sin(angle_rad: float) -> tuple[float, float]:
    """cos and sin, exactly 0 where they are 0 up to rounding (quarter turns give exact matrices)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return (0.0 if abs(c) < 1e-15 else c), (0.0 if abs(s) < 1e-15 else s)


def rot_x(angle_rad: float) -> np.ndarray:
    c, s = _cos_sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])


def rot_z(angle_rad: float) -> np.ndarray:
    c, s = _cos_sin(angle_rad)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def translation(x_mm: float, y_mm: float, z_mm: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x_mm, y_mm, z_mm)
    return t


def joint_motion(prismatic: bool, value: float) -> np.ndarray:
    """The motion of one joint along its local z: RotZ(q rad), or TransZ(q mm) if prismatic."""
    if prismatic:
        t = np.eye(4)
        t[2, 3] = value
        return t
    c, s = math.cos(value), math.sin(value)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def z_to_axis(axis: np.ndarray) -> np.ndarray:
    """A rotation (4x4) that maps the z axis onto the unit vector `axis` (Rodrigues' formula)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, a)
    s, c = np.linalg.norm(v), float(z @ a)
    t = np.eye(4)
    if s < 1e-12:
        if c < 0:  # axis = -z: half a turn about x
            t[:3, :3] = np.diag([1.0, -1.0, -1.0])
        return t
    k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]) / s
    t[:3, :3] = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    return t


def rpy_from_matrix(t: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw (rad) of a rotation: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r = t[:3, :3]
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-12:  # gimbal lock: put everything in roll
        return math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def quaternion_wxyz(t: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    r = t[:3, :3]
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        return 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[0] = (r[k, j] - r[j, k]) / s
    q[1 + i] = 0.25 * s
    q[1 + j] = (r[j, i] + r[i, j]) / s
    q[1 + k] = (r[k, i] + r[i, k]) / s
    return q[0], q[1], q[2], q[3]
