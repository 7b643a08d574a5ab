"""A box in space (3-D: every body of the robot keeps the clearance to it):
`{"box": {"centre_mm": [x, y, z], "size_mm": [lx, ly, lz], "yaw_deg": a}}`, world frame R_A, mm; its
edges along the world axes turned by `yaw_deg` (optional, 0) about z."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from momas.control.obstacle_kinds.fields import (MAX_YAW_DEG, POINT_3D, SIZES_3D, YAW, finite_number, floats, is_size,
                                                 point_3d, world_pose)
from momas.errors import InvalidInput, must_be
from momas.limits import MAX_LENGTH_MM, MIN_SIZE_MM
from momas.robot.geometry import Primitive


@dataclass(frozen=True, slots=True)
class Box:
    """A box: centre, full sizes along its own axes (mm) and its turn about z (deg)."""

    KIND: ClassVar[str] = "box"
    NOUN: ClassVar[str] = "boxes"
    DIMENSION: ClassVar[int] = 3
    PROPERTIES: ClassVar[dict[str, Any]] = {"centre_mm": POINT_3D, "size_mm": SIZES_3D, "yaw_deg": YAW}
    REQUIRED: ClassVar[tuple[str, ...]] = ("centre_mm", "size_mm")
    EXAMPLE: ClassVar[dict[str, Any]] = {"centre_mm": [1250, 0, 360], "size_mm": [500, 1000, 720], "yaw_deg": 0}

    centre_mm: tuple[float, float, float]
    size_mm: tuple[float, float, float]
    yaw_deg: float = 0.0

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Box:
        """The box of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]") and the key."""
        centre = point_3d(where, "box", "centre_mm", spec)
        sizes = spec.get("size_mm")
        if not (isinstance(sizes, list) and len(sizes) == 3 and all(is_size(v) for v in sizes)):
            raise InvalidInput(f"{where}.box.size_mm", f"must be three numbers in {MIN_SIZE_MM:g}..{MAX_LENGTH_MM:g} mm "
                               "[lx, ly, lz]")
        yaw = spec.get("yaw_deg", 0.0)
        if not finite_number(yaw) or abs(yaw) > MAX_YAW_DEG:
            raise must_be(f"{where}.box.yaw_deg", f"a number in -{MAX_YAW_DEG:g}..{MAX_YAW_DEG:g} deg", f"{yaw!r}")
        return cls(centre, floats(sizes), float(yaw))  # type: ignore[arg-type]

    def document(self) -> dict[str, Any]:
        return {"box": {"centre_mm": list(self.centre_mm), "size_mm": list(self.size_mm), "yaw_deg": self.yaw_deg}}

    def solid(self) -> tuple[Primitive, np.ndarray]:
        """(the box's primitive, its 4x4 pose in the world frame, mm)."""
        return Primitive("box", size_mm=self.size_mm), world_pose(self.centre_mm, self.yaw_deg)
