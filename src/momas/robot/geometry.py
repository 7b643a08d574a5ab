"""The robot's collision geometry: one simple shape per rigid body, attached to a chain frame.

A `CollisionShape` is a box, capsule, cylinder or sphere (lengths in mm), placed by `pose_mm` (4x4)
in one of the frames of momas.robot.kinematics.chain_frame_poses: index 0 is the arm base R_M
(which moves with the mobile base, so the base's own box is there too), index k (1..n) the frame
moved by joint k, index n + 1 the effector frame R_E (rigid with joint n's link). A capsule or a
cylinder lies along its local z axis, centred on its origin; `length_mm` is the length of its
axis (a capsule's hemispheres add `radius_mm` at each end); a box has full sizes `size_mm`.

A robot file states its geometry under `geometry` (`parse_geometry`): the base box (the footprint
times `height_mm`, standing on the floor), one entry per body along the chain (`links`: the mount
column from R_M to the first joint frame, then each joint's link from its frame to the next one;
`null` for no shape, e.g. a zero-length wrist link) and a gripper box ending at the effector point
along the effector's z axis. A URDF file's primitive `<collision>` elements are read by
momas.robot.urdf. Without a `geometry` key a robot has no shapes (3-D obstacles then refuse it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from momas.robot.transforms import rpy_from_matrix, translation, z_to_axis

SHAPE_KINDS = ("box", "capsule", "cylinder", "sphere")
LINK_SHAPES = ("capsule", "cylinder")
MAX_SHAPE_MM = 1e5  # 100 m: any larger size is a unit slip


@dataclass(frozen=True, slots=True)
class Primitive:
    """A shape's kind and sizes, without its placement: what a collision library builds (the robot's
    shapes and the 3-D obstacles alike, momas.control.collision). `kind` in SHAPE_KINDS; a capsule or
    a cylinder lies along its local z axis, centred on its origin, `length_mm` the length of its
    axis; a box has full sizes `size_mm`; mm."""

    kind: str
    radius_mm: float = 0.0
    length_mm: float = 0.0
    size_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class CollisionShape:
    """One collision shape: `kind` in SHAPE_KINDS, attached to chain-frame index `frame` (see the
    module docstring) at `pose_mm` (4x4 rows, translation mm); sizes in mm."""

    name: str
    kind: str
    frame: int
    pose_mm: tuple[tuple[float, float, float, float], ...]
    radius_mm: float = 0.0
    length_mm: float = 0.0
    size_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def pose(self) -> np.ndarray:
        return np.array(self.pose_mm)

    @property
    def primitive(self) -> Primitive:
        """The shape's kind and sizes (mm), without its placement."""
        return Primitive(self.kind, self.radius_mm, self.length_mm, self.size_mm)

    @property
    def extent_mm(self) -> float:
        """The largest distance from the shape's own origin to a point of the shape (mm)."""
        if self.kind == "box":
            return 0.5 * math.hypot(*self.size_mm)
        if self.kind == "capsule":
            return self.length_mm / 2 + self.radius_mm
        if self.kind == "cylinder":
            return math.hypot(self.length_mm / 2, self.radius_mm)
        return self.radius_mm


def rows(t: np.ndarray) -> tuple[tuple[float, float, float, float], ...]:
    return tuple(tuple(float(v) for v in row) for row in t)  # type: ignore[return-value]


def segment_shape(name: str, kind: str, frame: int, end_mm: np.ndarray, radius_mm: float) -> CollisionShape:
    """A capsule or cylinder from the origin of frame `frame` to `end_mm` (a point of that frame);
    a sphere of `radius_mm` at the origin when the segment has no length."""
    length = float(np.linalg.norm(end_mm))
    if length < 1e-9:
        return CollisionShape(name, "sphere", frame, rows(np.eye(4)), radius_mm)
    pose = translation(*(end_mm / 2)) @ z_to_axis(end_mm / length)
    return CollisionShape(name, kind, frame, rows(pose), radius_mm, length)


def box_shape(name: str, frame: int, pose: np.ndarray, size_mm) -> CollisionShape:
    return CollisionShape(name, "box", frame, rows(pose), size_mm=tuple(float(v) for v in size_mm))  # type: ignore[arg-type]


def parse_geometry(data: Any, frames, joints, mount_mm, footprint_mm, fail) -> tuple[CollisionShape, ...]:
    """The shapes of a robot file's `geometry` mapping (see the module docstring) for the chain
    `frames` (normal form); `fail(key, why)` makes the errors."""
    if not isinstance(data, dict):
        raise fail("geometry", "must be a mapping with base, links and gripper")
    unknown = [k for k in data if k not in ("base", "links", "gripper")]
    if unknown:
        raise fail(f"geometry.{unknown[0]}", "unknown key (allowed: base, links, gripper)")
    shapes = []
    if "base" in data:
        base = data["base"]
        height = base.get("height_mm") if isinstance(base, dict) else None
        if not _size(height):
            raise fail("geometry.base.height_mm", f"must be a number in (0, {MAX_SHAPE_MM:g}] mm, got {height!r}")
        if not all(_size(v) for v in footprint_mm):
            raise fail("geometry.base", "needs base.footprint_mm [length, width] > 0")
        pose = translation(-mount_mm[0], -mount_mm[1], float(height) / 2 - mount_mm[2])
        shapes.append(box_shape("base", 0, pose, (*footprint_mm, height)))
    links = data.get("links", [])
    if not isinstance(links, list) or len(links) not in (0, len(joints) + 1):
        raise fail("geometry.links", f"must list {len(joints) + 1} entries (the mount column, then one per joint) "
                                     "of {shape: capsule|cylinder, radius_mm: R} or null")
    names = ["mount", *(j.name for j in joints)]
    for k, link in enumerate(links):
        if link is None:
            continue
        key = f"geometry.links[{k}]"
        if not isinstance(link, dict) or link.get("shape") not in LINK_SHAPES:
            raise fail(f"{key}.shape", f"must be one of {', '.join(LINK_SHAPES)}")
        if not _size(link.get("radius_mm")):
            raise fail(f"{key}.radius_mm", f"must be a number in (0, {MAX_SHAPE_MM:g}] mm, got {link.get('radius_mm')!r}")
        end = np.array(frames[k].fixed_mm)[:3, 3]
        shapes.append(segment_shape(names[k], link["shape"], k, end, float(link["radius_mm"])))
    if "gripper" in data:
        size = data["gripper"].get("size_mm") if isinstance(data["gripper"], dict) else None
        if not (isinstance(size, list) and len(size) == 3 and all(map(_size, size))):
            raise fail("geometry.gripper.size_mm", f"must be three numbers in (0, {MAX_SHAPE_MM:g}] mm [x, y, z]")
        shapes.append(box_shape("gripper", len(joints) + 1, translation(0, 0, -float(size[2]) / 2), size))
    return tuple(shapes)


def _size(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and 0 < value <= MAX_SHAPE_MM


def shape_document(shape: CollisionShape) -> dict[str, Any]:
    """A shape as a JSON-ready mapping (mm); `shape_from_document` reads it back."""
    return {"name": shape.name, "kind": shape.kind, "frame": shape.frame, "pose_mm": [list(r) for r in shape.pose_mm],
            "radius_mm": shape.radius_mm, "length_mm": shape.length_mm, "size_mm": list(shape.size_mm)}


def shape_from_document(d: dict[str, Any]) -> CollisionShape:
    return CollisionShape(str(d["name"]), str(d["kind"]), int(d["frame"]),
                          tuple(tuple(float(v) for v in r) for r in d["pose_mm"]),  # type: ignore[arg-type]
                          float(d["radius_mm"]), float(d["length_mm"]),
                          tuple(float(v) for v in d["size_mm"]))  # type: ignore[arg-type]


def shape_summary(shape: CollisionShape) -> dict[str, Any]:
    """A shape for `momas robots --json`: its kind, body, sizes (mm) and placement (mm, rad)."""
    pose = shape.pose()
    sizes = {"box": {"size_mm": list(shape.size_mm)},
             "capsule": {"radius_mm": shape.radius_mm, "length_mm": shape.length_mm},
             "cylinder": {"radius_mm": shape.radius_mm, "length_mm": shape.length_mm},
             "sphere": {"radius_mm": shape.radius_mm}}[shape.kind]
    return {"name": shape.name, "kind": shape.kind, "frame": shape.frame, **sizes,
            "xyz_mm": [float(v) for v in pose[:3, 3]], "rpy_rad": list(rpy_from_matrix(pose))}


def body_of(frame: int, n_joints: int) -> int:
    """The rigid body of a chain-frame index: 0 the base (R_M), k joint k's link; the effector frame
    (n + 1) is rigid with joint n's link."""
    return min(frame, n_joints)
