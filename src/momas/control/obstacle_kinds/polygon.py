"""A polygon on the floor (2-D: the base avoids it): `{"polygon": {"points_mm": [[x, y], ...]}}`, at
least 3 corners, not crossing itself; world frame R_A, mm."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from shapely.geometry import Polygon as ShapelyPolygon

from momas.control.obstacle_kinds.fields import POLYGON_2D, floats, is_point
from momas.errors import InvalidInput
from momas.limits import MAX_LENGTH_MM


@dataclass(frozen=True, slots=True)
class Polygon:
    """A polygonal floor obstacle: its corners x, y in order, mm."""

    KIND: ClassVar[str] = "polygon"
    NOUN: ClassVar[str] = "polygons"
    DIMENSION: ClassVar[int] = 2
    PROPERTIES: ClassVar[dict[str, Any]] = {"points_mm": POLYGON_2D}
    REQUIRED: ClassVar[tuple[str, ...]] = ("points_mm",)
    EXAMPLE: ClassVar[dict[str, Any]] = {"points_mm": [[1000, 500], [1500, 500], [1500, 900]]}

    points_mm: tuple[tuple[float, float], ...]

    @classmethod
    def parse(cls, where: str, spec: dict[str, Any]) -> Polygon:
        """The polygon of a mapping with known keys; InvalidInput names `where` (e.g. "obstacles[0]")."""
        points = spec.get("points_mm")
        if not isinstance(points, list) or len(points) < 3 or not all(is_point(p, 2) for p in points):
            raise InvalidInput(f"{where}.polygon.points_mm", f"needs at least 3 points [x, y] within "
                               f"+-{MAX_LENGTH_MM:g} mm")
        if not ShapelyPolygon(points).is_valid:
            raise InvalidInput(f"{where}.polygon.points_mm", "the polygon crosses itself")
        return cls(tuple(floats(p) for p in points))  # type: ignore[arg-type]

    def document(self) -> dict[str, Any]:
        return {"polygon": {"points_mm": [list(p) for p in self.points_mm]}}

    def floor_shape(self) -> ShapelyPolygon:
        """The polygon in shapely, world frame, mm."""
        return ShapelyPolygon(self.points_mm)
