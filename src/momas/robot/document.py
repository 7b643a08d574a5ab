"""A robot model as a plain document (the robot-file format), to send it to agents in other processes.

`robot_document(model)` writes the model in the format `parse_robot` reads (lengths in mm, angles
in rad, so that every float survives a JSON round trip exactly): parse_robot(robot_document(m)) == m.
"""

from __future__ import annotations

from typing import Any

from momas.robot.model import RobotModel


def robot_document(model: RobotModel) -> dict[str, Any]:
    """The model as a JSON-serialisable robot-file mapping (units mm and rad)."""
    chain = []
    for frame in model.frames:
        row: dict[str, Any] = {"name": frame.name, "alpha": frame.alpha_rad, "a": frame.a_mm, "d": frame.d_mm}
        if frame.joint is None:
            row["theta"] = frame.theta_offset_rad
        else:
            spec = model.joints[frame.joint]
            row.update(theta="q", theta_offset=frame.theta_offset_rad, limits=[spec.min_rad, spec.max_rad])
        chain.append(row)
    base = model.base
    return {
        "name": model.name,
        "description": model.description,
        "units": {"length": "mm", "angle": "rad"},
        "convention": "mdh",
        "mount_mm": list(model.mount_mm),
        "base": {"type": base.kind, "footprint_mm": list(base.footprint_mm),
                 "wheel_radius_mm": base.wheel_radius_mm, "track_mm": base.track_mm},
        "chain": chain,
    }
