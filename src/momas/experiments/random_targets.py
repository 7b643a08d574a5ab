"""Random reachable targets, drawn as the IK literature benchmarks solvers.

A target is the effector position (forward kinematics) of a random configuration: joints uniform
within their limits, base uniform in a disc of radius `base_radius_mm` around the origin, heading
uniform in [-180, 180) deg (a fixed base stays at the origin). Such a target is reachable by
construction. `locked` joints keep a given value: the targets are then reachable with them locked.
"""

from __future__ import annotations

import numpy as np

from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel


def random_reachable_targets(model: RobotModel, n: int, seed: int,
                             base_radius_mm: float = 5000.0,
                             locked: dict[int, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(targets_mm (n, 3), bases (n, 3) as x_mm, y_mm, theta_rad, joints_rad (n, n_joints)).

    locked: {0-based joint: value (rad, mm if prismatic)} for joints that do not move. The same
    (model, n, seed, base_radius_mm, locked) always gives the same targets.
    """
    rng = np.random.default_rng(seed)
    lows, highs = model.lower_limits, model.upper_limits
    joints = rng.uniform(lows, highs, size=(n, model.n_joints))
    radius = base_radius_mm * np.sqrt(rng.uniform(0.0, 1.0, n))  # uniform over the disc's area
    angle = rng.uniform(-np.pi, np.pi, n)
    heading = rng.uniform(-np.pi, np.pi, n)
    bases = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), heading])
    if not model.base.mobile:
        bases[:] = 0.0
    for joint, value in (locked or {}).items():
        joints[:, joint] = value
    targets = effector_poses(model, bases, joints)[:, :3, 3]
    return targets, bases, joints
