"""What the browser draws: the robot's geometry and, per state, the world positions of its frames.

Lengths in mm (world frame R_A, z up), angles in deg on the surfaces; `theta_rad` is the heading as
the kinematics use it (in thesis-compatible mode the surface heading is in the original program's
units, see momas.control.modes).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from momas.control.modes import Mode
from momas.control.obstacle_kinds import documents
from momas.control.task import Task
from momas.robot.kinematics import chain_frame_poses
from momas.robot.model import RobotModel


def robot_geometry(model: RobotModel) -> dict[str, Any]:
    """The static description the 3-D view needs (base box, wheels, joint names and limits in deg or mm)."""
    return {
        "name": model.name,
        "description": model.description,
        "mount_mm": list(model.mount_mm),
        "base": {"footprint_mm": list(model.base.footprint_mm), "wheel_radius_mm": model.base.wheel_radius_mm,
                 "track_mm": model.base.track_mm},
        "frames": [{"name": f.name, "joint": None if f.joint is None else f.joint + 1} for f in model.frames],
        "joints": [{"name": j.name, "unit": j.surface_unit, "min": j.to_surface(j.lower), "max": j.to_surface(j.upper)}
                   for j in model.joints],
    }


TARGET_PATH_POINTS = 600  # points of a moving target's whole path (thinned beyond)


def task_world(task: Task) -> dict[str, Any]:
    """What a task puts in the world besides the robot: the obstacles on the floor and in space (as
    the scenario file gives them, mm), the base footprint (length, width in mm) and, for a moving target, the
    target's whole path (world frame, mm; null for a static target)."""
    path = None
    if task.trajectory is not None:
        rounds = min(task.trajectory.rounds, task.max_rounds)
        picked = thin_indices(rounds + 1, TARGET_PATH_POINTS)
        path = [[round(v, 2) for v in task.trajectory.target_mm(r)] for r in picked]
    return {"target_mm": list(task.target_mm), "target_path_mm": path, "obstacles": documents((*task.floor_obstacles, *task.solids)),
            "footprint_mm": list(task.model.base.footprint_mm)}


def states_payload(model: RobotModel, mode: Mode, rounds: list[int], keys: list[tuple[float, ...]],
                   errors_mm: list[float], targets_mm: list[tuple[float, ...]]) -> dict[str, Any]:
    """Column arrays for a list of states (x_mm, y_mm, theta_rad, q_rad...), rounded for transfer;
    round[i]: the round of state i (iteration[i]: the same, its deprecated name).

    points_mm[i]: R_M then every chain frame origin (the last is the effector); gripper[i]: the
    effector frame's z axis (approach) then x axis, unit vectors in the world frame; target_mm[i]:
    the target of that state's round (it moves with a trajectory).
    """
    if not keys:
        return {"round": [], "iteration": [], "joints_deg": [], "base": [], "theta_rad": [], "effector_mm": [],
                "error_mm": [], "points_mm": [], "gripper": [], "target_mm": []}
    array = np.asarray(keys, dtype=float)
    poses = chain_frame_poses(model, array[:, :3], array[:, 3:])
    points = np.round(poses[:, :, :3, 3], 1)
    effector = poses[:, -1]
    gripper = np.round(np.concatenate([effector[:, :3, 2], effector[:, :3, 0]], axis=1), 4)
    surface_theta = [mode.heading_from_rad(t) for t in array[:, 2]]
    return {
        "round": list(rounds),
        "iteration": list(rounds),  # deprecated: round (docs/cli.md, Vocabulary)
        "joints_deg": np.round(np.degrees(array[:, 3:]), 4).tolist(),
        "base": np.round(np.column_stack([array[:, 0], array[:, 1], surface_theta]), 4).tolist(),
        "theta_rad": np.round(array[:, 2], 6).tolist(),
        "effector_mm": np.round(poses[:, -1, :3, 3], 4).tolist(),
        "error_mm": [round(e, 4) for e in errors_mm],
        "points_mm": points.tolist(),
        "gripper": gripper.tolist(),
        "target_mm": np.round(np.asarray(targets_mm, dtype=float), 2).tolist(),
    }


def thin_indices(count: int, limit: int) -> list[int]:
    """At most `limit` indices spread evenly over range(count), always with the first and last."""
    if count <= limit:
        return list(range(count))
    step = (count - 1) / (limit - 1)
    return sorted({round(i * step) for i in range(limit)})
