"""Is a target out of reach, or did the controller stop in a local minimum?

The classical answer, independent of the agents: a whole-body numerical inverse kinematics with the
same parts locked. Minimise the effector-target distance over the working coordinates (joints
within their limits, base pose free if the base works) with bounded L-BFGS-B (scipy) from many
starts (the current state, then uniform random configurations); the best distance found is
what is reachable. A controller that stops well above it is in a local minimum.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize

from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel

BASE_RANGE_MM = 20_000.0  # search box of a working base around the target


def best_reachable_error_mm(model: RobotModel, target_mm, start_key, failed_joints=frozenset(),
                            base_failed: bool = False, starts: int = 64, seed: int = 0) -> float:
    """The smallest effector-target distance (mm) reachable with these parts locked.

    start_key: (x_mm, y_mm, theta_rad, q1_rad..qn_rad); failed joints and a failed base keep the
    values of start_key. Deterministic for a given seed.
    """
    target = np.asarray(target_mm, dtype=float)
    start = np.asarray(start_key, dtype=float)
    n = model.n_joints
    free = [i for i in range(3 + n)
            if (i < 3 and not base_failed) or (i >= 3 and (i - 3) not in failed_joints)]
    bounds = []
    for i in free:
        if i < 2:
            bounds.append((target[i] - BASE_RANGE_MM, target[i] + BASE_RANGE_MM))
        elif i == 2:
            bounds.append((-2 * math.pi, 2 * math.pi))
        else:
            spec = model.joints[i - 3]
            bounds.append((spec.min_rad, spec.max_rad))
    if not free:
        return _distance(model, start, target)

    def objective(x: np.ndarray) -> float:
        key = start.copy()
        key[free] = x
        return float(np.sum((effector_poses(model, key[None, :3], key[None, 3:])[0, :3, 3] - target) ** 2))

    rng = np.random.default_rng(seed)
    lows, highs = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])
    best = _distance(model, start, target)
    for k in range(starts):
        x0 = start[free] if k == 0 else rng.uniform(lows, highs)
        if k and not base_failed:  # start the base near the target, not anywhere in the box
            x0[:2] = target[:2] + rng.uniform(-1500.0, 1500.0, 2)
        res = minimize(objective, np.clip(x0, lows, highs), method="L-BFGS-B", bounds=bounds)
        best = min(best, math.sqrt(max(res.fun, 0.0)))
    return best


def _distance(model: RobotModel, key: np.ndarray, target: np.ndarray) -> float:
    return float(np.linalg.norm(effector_poses(model, key[None, :3], key[None, 3:])[0, :3, 3] - target))
