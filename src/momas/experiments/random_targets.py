"""Random reachable targets, drawn as the IK literature benchmarks solvers.

A target is the effector position (forward kinematics) of a random configuration: joints uniform
within their limits, base uniform in a disc of radius `base_radius_mm` around the origin, heading
uniform in [-180, 180) deg (a fixed base stays at the origin). Such a target is reachable by
construction, if it is above the floor: every robot stands on the floor, world z = 0 (FLOOR_Z_MM; the
supervisor refuses a target below it as unreachable, robot/workspace.py), so a configuration whose
effector is below the floor is drawn again (synthetic:12 puts about 9 % of its configurations there;
the built-in robots none). `locked` joints keep a given value: the targets are then reachable with
them locked.
"""

from __future__ import annotations

import numpy as np

from momas.errors import InvalidInput
from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel

FLOOR_Z_MM = 0.0  # the floor every robot stands on (world frame)
MAX_DRAWS = 100  # batches of n configurations drawn at most to find n above the floor


def random_reachable_targets(model: RobotModel, n: int, seed: int,
                             base_radius_mm: float = 5000.0,
                             locked: dict[int, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(targets_mm (n, 3), bases (n, 3) as x_mm, y_mm, theta_rad, joints_q (n, n_joints): rad, mm if prismatic).

    locked: {0-based joint: value (rad, mm if prismatic)} for joints that do not move. The same
    (model, n, seed, base_radius_mm, locked) always gives the same targets.
    """
    rng = np.random.default_rng(seed)
    drawn: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    count = 0
    for _ in range(MAX_DRAWS):  # batches of n: the first is the whole answer when none is below the floor
        targets, bases, joints = _draw(model, n, rng, base_radius_mm, locked or {})
        above = targets[:, 2] >= FLOOR_Z_MM
        drawn.append((targets[above], bases[above], joints[above]))
        count += int(above.sum())
        if count >= n:
            break
    else:
        raise InvalidInput("robot", f"{model.name} puts its effector below the floor in almost every configuration "
                           f"({count} of {MAX_DRAWS * n} draws above it)")
    targets, bases, joints = (np.concatenate(parts)[:n] for parts in zip(*drawn))
    return targets, bases, joints


def _draw(model: RobotModel, n: int, rng: np.random.Generator, base_radius_mm: float,
          locked: dict[int, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n random configurations and their effector positions (the module docstring), floor not checked."""
    lows, highs = model.lower_limits, model.upper_limits
    joints = rng.uniform(lows, highs, size=(n, model.n_joints))
    radius = base_radius_mm * np.sqrt(rng.uniform(0.0, 1.0, n))  # uniform over the disc's area
    angle = rng.uniform(-np.pi, np.pi, n)
    heading = rng.uniform(-np.pi, np.pi, n)
    bases = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), heading])
    if not model.base.mobile:
        bases[:] = 0.0
    for joint, value in locked.items():
        joints[:, joint] = value
    return effector_poses(model, bases, joints)[:, :3, 3], bases, joints
