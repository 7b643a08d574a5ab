"""A capsule in space (3-D: every body of the robot keeps the clearance to it):
`{"capsule": {"a_mm": [x, y, z], "b_mm": [x, y, z], "radius_mm": r}}`, world frame R_A, mm: the points
within `radius_mm` of the segment from `a_mm` to `b_mm` (a bar, a pipe, a rail), in any direction."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from momas.control.obstacle_kinds.fields import POINT_3D, SIZE, point_3d, size
from momas.limits import MAX_LENGTH_MM
from momas.robot.geometry import Primitive, segment_shape
from momas.robot.transforms import translation


@dataclass(frozen=True, slots=True)
class Capsule:
    """A capsule: the two ends of its axis and its radius, mm (coincident ends: a sphere)."""

    KIND: ClassVar[str] = "capsule"
    NOUN: ClassVar[str] = "capsules"
    DIMENSION: ClassVar[int] = 3
    PROPERTIES: ClassVar[dict[str, Any]] = {"a_mm": POINT_3D, "b_mm": POINT_3D, "radius_mm": SIZE}
    REQUIRED: ClassVar[tuple[str, ...]] = ("a_mm", "b_mm", "radius_mm")
    EXAMPLE: ClassVar[dict[str, Any]] = {"a_mm": [1050, -1000, 300], "b_mm": [1050, 1000, 300], "radius_mm": 100}

    a_mm: tuple[float, float, float]
    b_mm: tuple[float, float, float]
    radius_mm: float

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Capsule:
        """The capsule of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]") and the key."""
        within = f"within +-{MAX_LENGTH_MM:g} mm"
        return cls(point_3d(where, "capsule", "a_mm", spec, within),  # type: ignore[arg-type]
                   point_3d(where, "capsule", "b_mm", spec, within), size(where, "capsule", "radius_mm", spec))

    def document(self) -> dict[str, Any]:
        return {"capsule": {"a_mm": list(self.a_mm), "b_mm": list(self.b_mm), "radius_mm": self.radius_mm}}

    def solid(self) -> tuple[Primitive, np.ndarray]:
        """(the capsule's primitive, its 4x4 pose in the world frame, mm): the primitive's z axis from
        a_mm to b_mm, its origin half-way (the robot's link capsules are placed the same way)."""
        a = np.array(self.a_mm)
        shape = segment_shape("capsule", "capsule", 0, np.array(self.b_mm) - a, self.radius_mm)
        return shape.primitive, translation(*a) @ shape.pose()
