"""The arm's reach, for the reachability check: the band of heights, and the distance from the base.

The height of the effector in the world does not depend on the base pose (the base moves on the
floor), so with a working mobile base a target is reachable when its height is inside this band and
above the floor. A fixed base also bounds the distance from the base origin (`reach_radius_mm`).
Up to EXACT_SEARCH_MAX_JOINTS joints (every built-in robot), the extremes are found numerically: a
coarse grid over the joint limits (a seeded random sample of the same size when the grid would be
too large), refined by a bounded quasi-Newton search (scipy L-BFGS-B, central-difference gradients
evaluated in one batched call) from the best points. Its cost grows with the square of the joints
and more (about 100 s at 200 joints), so a longer chain gets the chain-length bound instead
(`chain_length_mm`, the triangle inequality): the effector is never farther from the arm's mount
than the sum of the chain's fixed offsets and of the prismatic joints' largest travels. The bound
is conservative: it never calls a reachable target unreachable, but a target beyond the true reach
and within the bound is attempted (and stalls) instead of being refused at once (docs/limits.md).
Lengths in mm.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np
from threadpoolctl import threadpool_limits

from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel

_GRID_POINTS_PER_JOINT = 5
_MAX_SAMPLES = _GRID_POINTS_PER_JOINT ** 6  # the full grid up to six joints
_REFINE_STARTS = 8
_GRADIENT_STEP = 1e-6
_SEED = 0
EXACT_SEARCH_MAX_JOINTS = 24  # above: the chain-length bound (seconds at 512 joints)


@lru_cache(maxsize=16)
def vertical_reach_mm(model: RobotModel) -> tuple[float, float]:
    """(lowest, highest) world height of the effector over all joint configurations within limits
    (bounds by the chain's length above EXACT_SEARCH_MAX_JOINTS joints). Remembered per model."""
    if model.n_joints > EXACT_SEARCH_MAX_JOINTS:
        mount_z_mm, length_mm = model.mount_mm[2], chain_length_mm(model)
        return mount_z_mm - length_mm, mount_z_mm + length_mm
    return _extreme(model, _height, +1.0), _extreme(model, _height, -1.0)


@lru_cache(maxsize=16)
def reach_radius_mm(model: RobotModel) -> float:
    """The largest distance of the effector from the base origin over all configurations (a bound
    by the chain's length above EXACT_SEARCH_MAX_JOINTS joints)."""
    if model.n_joints > EXACT_SEARCH_MAX_JOINTS:
        return float(np.linalg.norm(model.mount_mm)) + chain_length_mm(model)
    return _extreme(model, _radius, -1.0)


def chain_length_mm(model: RobotModel) -> float:
    """An upper bound of the effector's distance from the arm's mount R_M over every configuration:
    the lengths of the chain frames' fixed translations, plus each prismatic joint's largest travel
    (rotations preserve lengths; the triangle inequality does the rest)."""
    offsets_mm = sum(math.hypot(*(row[3] for row in frame.fixed_mm[:3])) for frame in model.frames)
    travels_mm = sum(max(abs(spec.lower), abs(spec.upper)) for spec in model.joints if spec.prismatic)
    return offsets_mm + travels_mm


def _extreme(model: RobotModel, measure, sign: float) -> float:
    """min (sign +1) or max (sign -1) of `measure` over the joint limits."""
    lows, highs = model.lower_limits, model.upper_limits
    starts = _samples(lows, highs)
    values = measure(model, starts)
    best_starts = starts[np.argsort(sign * values)[:_REFINE_STARTS]]
    best = float(np.min(sign * values))
    n = model.n_joints
    steps = np.eye(n) * _GRADIENT_STEP

    def objective(q):
        up, down = np.clip(q + steps, lows, highs), np.clip(q - steps, lows, highs)
        f = sign * measure(model, np.vstack([q[None, :], up, down]))
        span = np.diag(up - down)
        return f[0], (f[1:n + 1] - f[n + 1:]) / np.where(span > 0, span, 1.0)

    from scipy.optimize import minimize  # here: a second to import, only once a reach is computed

    with threadpool_limits(limits=1):  # small problems: BLAS threads only contend for the cores
        for start in best_starts:
            res = minimize(objective, start, jac=True, method="L-BFGS-B", bounds=list(zip(lows, highs)))
            best = min(best, float(res.fun))
    return sign * best


def _samples(lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
    if _GRID_POINTS_PER_JOINT ** len(lows) <= _MAX_SAMPLES:
        axes = [np.linspace(lo, hi, _GRID_POINTS_PER_JOINT) for lo, hi in zip(lows, highs)]
        return np.array(list(itertools.product(*axes)))
    return np.random.default_rng(_SEED).uniform(lows, highs, size=(_MAX_SAMPLES, len(lows)))


def _positions(model: RobotModel, joints: np.ndarray) -> np.ndarray:
    return effector_poses(model, np.zeros((len(joints), 3)), joints)[:, :3, 3]


def _height(model: RobotModel, joints: np.ndarray) -> np.ndarray:
    return _positions(model, joints)[:, 2]


def _radius(model: RobotModel, joints: np.ndarray) -> np.ndarray:
    return np.linalg.norm(_positions(model, joints), axis=1)
