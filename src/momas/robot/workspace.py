"""The arm's vertical reach: the band of heights the effector can reach, for the reachability check.

The height of the effector in the world does not depend on the base pose (the base moves on the
floor), so with a working base a target is reachable when its height is inside this band and above
the floor. The band's ends are found numerically: a coarse grid over the joint limits, refined by a
bounded quasi-Newton search (scipy L-BFGS-B) from the best grid points. Heights in mm.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
from scipy.optimize import minimize

from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel

_GRID_POINTS_PER_JOINT = 5
_REFINE_STARTS = 8


@lru_cache(maxsize=16)
def vertical_reach_mm(model: RobotModel) -> tuple[float, float]:
    """(lowest, highest) world height of the effector over all joint configurations within limits."""
    lows = np.array([j.min_rad for j in model.joints])
    highs = np.array([j.max_rad for j in model.joints])
    axes = [np.linspace(lo, hi, _GRID_POINTS_PER_JOINT) for lo, hi in zip(lows, highs)]
    grid = np.array(list(itertools.product(*axes)))
    heights = _heights(model, grid)

    def extreme(sign: float) -> float:
        starts = grid[np.argsort(sign * heights)[:_REFINE_STARTS]]
        best = sign * heights.min() if sign > 0 else heights.max()
        for start in starts:
            res = minimize(lambda q: sign * _heights(model, q[None, :])[0], start,
                           method="L-BFGS-B", bounds=list(zip(lows, highs)))
            value = sign * float(res.fun)
            best = min(best, value) if sign > 0 else max(best, value)
        return best

    return extreme(+1.0), extreme(-1.0)


def _heights(model: RobotModel, joints_rad: np.ndarray) -> np.ndarray:
    bases = np.zeros((len(joints_rad), 3))
    return effector_poses(model, bases, joints_rad)[:, 2, 3]
