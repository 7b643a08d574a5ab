"""A vertical cylinder in space (3-D: every body of the robot keeps the clearance to it):
`{"cylinder": {"centre_mm": [x, y, z], "radius_mm": r, "height_mm": h}}`, world frame R_A, mm; its
axis vertical through the centre, `height_mm` its length."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from momas.control.obstacle_kinds.fields import POINT_3D, SIZE, point_3d, size, world_pose
from momas.robot.geometry import Primitive


@dataclass(frozen=True, slots=True)
class Cylinder:
    """A vertical cylinder: the centre of its axis, its radius and height, mm."""

    KIND: ClassVar[str] = "cylinder"
    NOUN: ClassVar[str] = "vertical cylinders"
    DIMENSION: ClassVar[int] = 3
    PROPERTIES: ClassVar[dict[str, Any]] = {"centre_mm": POINT_3D, "radius_mm": SIZE, "height_mm": SIZE}
    REQUIRED: ClassVar[tuple[str, ...]] = ("centre_mm", "radius_mm", "height_mm")
    EXAMPLE: ClassVar[dict[str, Any]] = {"centre_mm": [0, 1500, 500], "radius_mm": 200, "height_mm": 1000}

    centre_mm: tuple[float, float, float]
    radius_mm: float
    height_mm: float

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Cylinder:
        """The cylinder of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]") and the key."""
        centre = point_3d(where, "cylinder", "centre_mm", spec)
        return cls(centre, size(where, "cylinder", "radius_mm", spec),  # type: ignore[arg-type]
                   size(where, "cylinder", "height_mm", spec))

    def document(self) -> dict[str, Any]:
        return {"cylinder": {"centre_mm": list(self.centre_mm), "radius_mm": self.radius_mm,
                             "height_mm": self.height_mm}}

    def solid(self) -> tuple[Primitive, np.ndarray]:
        """(the cylinder's primitive, its 4x4 pose in the world frame, mm)."""
        return Primitive("cylinder", self.radius_mm, self.height_mm), world_pose(self.centre_mm)
