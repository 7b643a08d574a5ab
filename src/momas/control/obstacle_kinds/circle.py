"""A circle on the floor (2-D: the base avoids it): `{"circle": {"centre_mm": [x, y], "radius_mm": r}}`,
world frame R_A, mm."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from shapely.geometry import Point

from momas.control.obstacle_kinds.fields import LENGTH, POINT_2D, finite_number, floats, is_point
from momas.errors import InvalidInput
from momas.limits import MAX_LENGTH_MM


@dataclass(frozen=True, slots=True)
class Circle:
    """A circular floor obstacle (a pillar): centre x, y and radius, mm."""

    KIND: ClassVar[str] = "circle"
    NOUN: ClassVar[str] = "circles"
    DIMENSION: ClassVar[int] = 2
    PROPERTIES: ClassVar[dict[str, Any]] = {"centre_mm": POINT_2D, "radius_mm": LENGTH}
    REQUIRED: ClassVar[tuple[str, ...]] = ("centre_mm", "radius_mm")
    EXAMPLE: ClassVar[dict[str, Any]] = {"centre_mm": [2000, 0], "radius_mm": 300}

    centre_mm: tuple[float, float]
    radius_mm: float

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Circle:
        """The circle of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]")."""
        centre, radius = spec.get("centre_mm"), spec.get("radius_mm")
        if not is_point(centre, 2) or not finite_number(radius) or not 0 < radius <= MAX_LENGTH_MM:
            raise InvalidInput(f"{where}.circle", f"needs centre_mm [x, y] within +-{MAX_LENGTH_MM:g} mm and "
                               f"radius_mm in (0, {MAX_LENGTH_MM:g}] mm")
        return cls(floats(centre), float(radius))  # type: ignore[arg-type]

    def document(self) -> dict[str, Any]:
        return {"circle": {"centre_mm": list(self.centre_mm), "radius_mm": self.radius_mm}}

    def floor_shape(self):
        """The circle as a shapely polygon (128 sides), world frame, mm."""
        return Point(self.centre_mm).buffer(self.radius_mm, quad_segs=32)
