"""The collision shapes of a robot (momas.robot.geometry) as URDF and MJCF elements (metres, radians).

Each shape goes to the link (URDF) or body (MJCF) of its chain frame, written by momas.robot.export:
frame 0 (the arm base R_M) to `base_link` (the base frame R_B: the mount offset is added), frame k
to joint k's link, the effector frame to `effector` (URDF) or to the last arm body (MJCF: the tool
transform is added). URDF has no capsule: a capsule is written as its cylinder and two spheres
(their union is the capsule); MJCF has capsules. The same shape is the `<visual>` and the
`<collision>` of a URDF link; in MJCF the geoms are massless and collide with nothing (contype 0,
the file's default), in group 3, so that the servos and inertias of the file are unchanged.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np

from momas.robot.geometry import CollisionShape
from momas.robot.model import RobotModel
from momas.robot.transforms import quaternion_wxyz, rpy_from_matrix, translation

MM_TO_M = 1e-3
GEOMETRY_GROUP = 3  # MJCF: the group of the collision shapes (hidden by default in MuJoCo's viewer)


def _numbers(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def _placements(model: RobotModel, shape: CollisionShape, tool_in_last_body: bool) -> tuple[str, np.ndarray]:
    """(the URDF/MJCF link frame's chain-frame index as a link key, the shape's pose in that link, mm)."""
    n = model.n_joints
    pose = shape.pose()
    if shape.frame == 0:
        return "base_link", translation(*model.mount_mm) @ pose
    if shape.frame == n + 1 and tool_in_last_body:
        return f"{model.joints[n - 1].name}_link", model.frames[n].matrix() @ pose
    if shape.frame == n + 1:
        return "effector", pose
    return f"{model.joints[shape.frame - 1].name}_link", pose


def _parts(shape: CollisionShape) -> list[tuple[str, np.ndarray, dict]]:
    """A shape as URDF primitives: (kind, pose in the shape's frame, sizes in mm)."""
    if shape.kind != "capsule":
        return [(shape.kind, np.eye(4), {"radius": shape.radius_mm, "length": shape.length_mm, "size": shape.size_mm})]
    half = shape.length_mm / 2
    return [("cylinder", np.eye(4), {"radius": shape.radius_mm, "length": shape.length_mm}),
            ("sphere", translation(0, 0, half), {"radius": shape.radius_mm}),
            ("sphere", translation(0, 0, -half), {"radius": shape.radius_mm})]


def _urdf_geometry(kind: str, sizes: dict) -> str:
    if kind == "box":
        return f'<box size="{_numbers(v * MM_TO_M for v in sizes["size"])}"/>'
    if kind == "cylinder":
        return f'<cylinder radius="{sizes["radius"] * MM_TO_M!r}" length="{sizes["length"] * MM_TO_M!r}"/>'
    return f'<sphere radius="{sizes["radius"] * MM_TO_M!r}"/>'


def urdf_link_geometry(model: RobotModel) -> dict[str, str]:
    """The `<visual>` and `<collision>` elements of each URDF link, by link name."""
    out: dict[str, str] = {}
    for shape in model.geometry:
        link, pose = _placements(model, shape, tool_in_last_body=False)
        for kind, part, sizes in _parts(shape):
            placed = pose @ part
            origin = f'<origin xyz="{_numbers(placed[:3, 3] * MM_TO_M)}" rpy="{_numbers(rpy_from_matrix(placed))}"/>'
            geometry = f"<geometry>{_urdf_geometry(kind, sizes)}</geometry>"
            name = quoteattr(shape.name)
            out[link] = (out.get(link, "") + f"<visual name={name}>{origin}{geometry}</visual>"
                         f"<collision name={name}>{origin}{geometry}</collision>")
    return out


def mjcf_body_geoms(model: RobotModel) -> dict[str, list[str]]:
    """The collision shapes' `<geom>` elements of each MJCF body, by body name."""
    out: dict[str, list[str]] = {}
    for shape in model.geometry:
        body, pose = _placements(model, shape, tool_in_last_body=True)
        if shape.kind == "box":
            size = _numbers(v * MM_TO_M / 2 for v in shape.size_mm)
        elif shape.kind == "sphere":
            size = repr(shape.radius_mm * MM_TO_M)
        else:
            size = _numbers((shape.radius_mm * MM_TO_M, shape.length_mm * MM_TO_M / 2))
        out.setdefault(body, []).append(
            f'<geom name={quoteattr(shape.name + "_shape")} type="{shape.kind}" size="{size}" pos="{_numbers(pose[:3, 3] * MM_TO_M)}" '
            f'quat="{_numbers(quaternion_wxyz(pose))}" mass="0" group="{GEOMETRY_GROUP}"/>')
    return out
