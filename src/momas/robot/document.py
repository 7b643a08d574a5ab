"""A robot model as a plain JSON document, to send it to agents in other processes.

The document is the model's normal form itself (momas.robot.model: one fixed 4x4 transform and one
joint motion per chain frame, the joints' kinds and limits, the mount and the base), in mm and rad,
so that every float survives a JSON round trip exactly and the remote agents compute bit for bit
what in-process agents compute: model_from_document(robot_document(m)) equals m except for
`source` (the DH rows or URDF the model was built from, which only `momas validate-fk` needs) and
`motion_limits` (velocities and accelerations: the trajectory generator's, not the agents' business).
"""

from __future__ import annotations

from typing import Any

from momas.errors import RobotFileError
from momas.robot.geometry import shape_document, shape_from_document
from momas.robot.model import BaseSpec, ChainFrame, JointSpec, RobotModel


def robot_document(model: RobotModel) -> dict[str, Any]:
    """The model as a JSON-serialisable mapping (lengths in mm, angles in rad)."""
    base = model.base
    return {
        "name": model.name,
        "description": model.description,
        "frames": [{"name": f.name, "fixed_mm": [list(row) for row in f.fixed_mm], "joint": f.joint}
                   for f in model.frames],
        "joints": [{"name": j.name, "lower": j.lower, "upper": j.upper, "kind": j.kind} for j in model.joints],
        "mount_mm": list(model.mount_mm),
        "base": {"kind": base.kind, "footprint_mm": list(base.footprint_mm),
                 "wheel_radius_mm": base.wheel_radius_mm, "track_mm": base.track_mm},
        "geometry": [shape_document(s) for s in model.geometry],
    }


def model_from_document(document: dict[str, Any]) -> RobotModel:
    """The model `robot_document` wrote; RobotFileError naming the key if the document is malformed."""
    try:
        base = document["base"]
        return RobotModel(
            name=str(document["name"]),
            description=str(document["description"]),
            frames=tuple(ChainFrame(str(f["name"]), tuple(tuple(float(v) for v in row) for row in f["fixed_mm"]),
                                    None if f["joint"] is None else int(f["joint"]))
                         for f in document["frames"]),
            joints=tuple(JointSpec(str(j["name"]), float(j["lower"]), float(j["upper"]), str(j["kind"]))
                         for j in document["joints"]),
            mount_mm=tuple(float(v) for v in document["mount_mm"]),
            base=BaseSpec(str(base["kind"]), tuple(float(v) for v in base["footprint_mm"]),
                          float(base["wheel_radius_mm"]), float(base["track_mm"])),
            geometry=tuple(shape_from_document(s) for s in document.get("geometry", ())),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise RobotFileError(None, f"malformed robot document ({exc.__class__.__name__}: {exc})", file="the CFP's robot") from None
