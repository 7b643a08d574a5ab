"""A sphere in space (3-D: every body of the robot keeps the clearance to it):
`{"sphere": {"centre_mm": [x, y, z], "radius_mm": r}}`, world frame R_A, mm."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from momas.control.obstacle_kinds.fields import POINT_3D, SIZE, point_3d, size, world_pose
from momas.robot.geometry import Primitive


@dataclass(frozen=True, slots=True)
class Sphere:
    """A sphere: centre and radius, mm."""

    KIND: ClassVar[str] = "sphere"
    NOUN: ClassVar[str] = "spheres"
    DIMENSION: ClassVar[int] = 3
    PROPERTIES: ClassVar[dict[str, Any]] = {"centre_mm": POINT_3D, "radius_mm": SIZE}
    REQUIRED: ClassVar[tuple[str, ...]] = ("centre_mm", "radius_mm")
    EXAMPLE: ClassVar[dict[str, Any]] = {"centre_mm": [800, -600, 1200], "radius_mm": 150}

    centre_mm: tuple[float, float, float]
    radius_mm: float

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Sphere:
        """The sphere of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]") and the key."""
        return cls(point_3d(where, "sphere", "centre_mm", spec), size(where, "sphere", "radius_mm", spec))  # type: ignore[arg-type]

    def document(self) -> dict[str, Any]:
        return {"sphere": {"centre_mm": list(self.centre_mm), "radius_mm": self.radius_mm}}

    def solid(self) -> tuple[Primitive, np.ndarray]:
        """(the sphere's primitive, its 4x4 pose in the world frame, mm)."""
        return Primitive("sphere", self.radius_mm), world_pose(self.centre_mm)
