"""Obstacles on the floor: the map, the base footprint, and the simulated range sensors.

Obstacles are the 2-D kinds of momas.control.obstacle_kinds (circles, polygons) in the world frame
R_A (mm), each giving its shapely geometry (`floor_shape()`). The base footprint is a rectangle
(robot file `base.footprint_mm`: length along the heading, width) centred on the base frame's origin. The sensors of the RobuTER: a belt of 24
ultrasonic sensors (every 15 deg around the base, range 3 m) and a laser scanner at the front
(180 deg, one ray per deg, range 8 m); each ray reports the nearest hit point.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import Point, Polygon, box
from shapely.affinity import rotate, translate

from momas.control.obstacle_kinds import FloorObstacle

SONAR_COUNT = 24
SONAR_RANGE_MM = 3000.0
LASER_RAYS = 181
LASER_RANGE_MM = 8000.0
SAFETY_MARGIN_MM = 50.0  # the base agent keeps its footprint this far from every sensed point


class ObstacleMap:
    """The true obstacles (the world, as the simulator knows it): the 2-D `obstacles` and the base's
    `footprint_mm` (length along the heading, width)."""

    def __init__(self, obstacles: tuple[FloorObstacle, ...], footprint_mm: tuple[float, float]):
        self.geometry = shapely.union_all([item.floor_shape() for item in obstacles])
        shapely.prepare(self.geometry)
        self.footprint_mm = footprint_mm
        sonar = np.radians(np.arange(SONAR_COUNT) * 360.0 / SONAR_COUNT)
        laser = np.radians(np.linspace(-90.0, 90.0, LASER_RAYS))
        self._rays = np.concatenate([np.column_stack([sonar, np.full(SONAR_COUNT, SONAR_RANGE_MM)]),
                                     np.column_stack([laser, np.full(LASER_RAYS, LASER_RANGE_MM)])])

    def footprint(self, x_mm: float, y_mm: float, theta_rad: float, margin_mm: float = 0.0) -> Polygon:
        """The base rectangle at a pose (world frame), grown by `margin_mm`."""
        length, width = self.footprint_mm
        rect = box(-length / 2 - margin_mm, -width / 2 - margin_mm, length / 2 + margin_mm, width / 2 + margin_mm)
        return translate(rotate(rect, theta_rad, origin=(0, 0), use_radians=True), x_mm, y_mm)

    def collides(self, x_mm: float, y_mm: float, theta_rad: float) -> bool:
        """True if the base footprint at this pose overlaps an obstacle."""
        return bool(self.geometry.intersects(self.footprint(x_mm, y_mm, theta_rad)))

    def sense(self, x_mm: float, y_mm: float, theta_rad: float) -> list[list[float]]:
        """The hit points (world frame, mm) of the 24 sonars and the front laser at a base pose."""
        angles = self._rays[:, 0] + theta_rad
        ranges = self._rays[:, 1]
        ends = np.column_stack([x_mm + ranges * np.cos(angles), y_mm + ranges * np.sin(angles)])
        rays = shapely.linestrings([[[x_mm, y_mm], [ex, ey]] for ex, ey in ends])
        hits = shapely.intersection(rays, self.geometry)
        origin = Point(x_mm, y_mm)
        points = []
        for hit in hits:
            if hit.is_empty:
                continue
            nearest = shapely.ops.nearest_points(origin, hit)[1] if not isinstance(hit, Point) else hit
            points.append([nearest.x, nearest.y])
        return points


def covering_start(obstacles: tuple[FloorObstacle, ...], footprint_mm: tuple[float, float],
                   x_mm: float, y_mm: float, theta_rad: float) -> int | None:
    """The index of the first obstacle that the base footprint overlaps at the pose (x_mm, y_mm,
    theta_rad; world frame), None if it overlaps none: a task whose base starts inside one is refused."""
    for index, item in enumerate(obstacles):
        if ObstacleMap((item,), footprint_mm).collides(x_mm, y_mm, theta_rad):
            return index
    return None


def footprint_hits(points_mm: np.ndarray, x_mm: float, y_mm: float, theta_rad: float,
                   footprint_mm: tuple[float, float], margin_mm: float = SAFETY_MARGIN_MM) -> bool:
    """True if any sensed point (N x 2, world frame) lies in the footprint at this pose, grown by the margin."""
    if len(points_mm) == 0:
        return False
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    dx, dy = points_mm[:, 0] - x_mm, points_mm[:, 1] - y_mm
    along, across = c * dx + s * dy, -s * dx + c * dy
    return bool(np.any((np.abs(along) <= footprint_mm[0] / 2 + margin_mm)
                       & (np.abs(across) <= footprint_mm[1] / 2 + margin_mm)))


GRID_MM = 100.0
GRID_PAD_MM = 1500.0
LOOK_AHEAD_MM = 600.0  # a little beyond the front of the footprint


class DetourField:
    """How much longer than the straight line the way from a floor point to the target is (mm).

    The base agent's local planner: a grid (100 mm) over the base and the target with every sensed
    point grown by the base's half width plus the margin; geodesic distances to the target by
    Dijkstra (scipy.sparse.csgraph, 8-connected). detour(x, y) = geodesic - the same grid's
    distance with no obstacle (the octile distance), so that it is 0 where nothing is in the way.
    """

    def __init__(self, points_mm: np.ndarray, target_xy_mm: tuple[float, float], base_xy_mm: tuple[float, float],
                 clearance_mm: float):
        from scipy.ndimage import distance_transform_edt
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        xs = [target_xy_mm[0], base_xy_mm[0], *points_mm[:, 0]]
        ys = [target_xy_mm[1], base_xy_mm[1], *points_mm[:, 1]]
        self.x0, self.y0 = min(xs) - GRID_PAD_MM, min(ys) - GRID_PAD_MM
        nx = int((max(xs) + GRID_PAD_MM - self.x0) / GRID_MM) + 1
        ny = int((max(ys) + GRID_PAD_MM - self.y0) / GRID_MM) + 1
        occupied = np.zeros((nx, ny), dtype=bool)
        ix = ((points_mm[:, 0] - self.x0) / GRID_MM).round().astype(int)
        iy = ((points_mm[:, 1] - self.y0) / GRID_MM).round().astype(int)
        occupied[ix, iy] = True
        blocked = distance_transform_edt(~occupied) * GRID_MM <= clearance_mm if occupied.any() else occupied
        index = np.arange(nx * ny).reshape(nx, ny)
        rows, cols, weights = [], [], []
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a = index[max(0, -dx):nx - max(0, dx), max(0, -dy):ny - max(0, dy)]
            b = index[max(0, dx):nx - max(0, -dx) or None, max(0, dy):ny - max(0, -dy) or None]
            free = ~blocked.ravel()[a.ravel()] & ~blocked.ravel()[b.ravel()]
            rows.append(a.ravel()[free])
            cols.append(b.ravel()[free])
            weights.append(np.full(free.sum(), GRID_MM * math.hypot(dx, dy)))
        graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(nx * ny, nx * ny)).tocsr()
        target_cell = self._cell(*target_xy_mm, nx, ny)
        geodesic = dijkstra(graph, directed=False, indices=index[target_cell]).reshape(nx, ny)
        if blocked.any():  # a point inside the grown obstacles: the way from its nearest free cell
            gap, (fx, fy) = distance_transform_edt(blocked, return_indices=True)
            geodesic = np.where(blocked, geodesic[fx, fy] + gap * GRID_MM, geodesic)
        # The same grid's distance with no obstacle (octile), so that the detour is 0 in free space.
        dx = np.abs(np.arange(nx) - target_cell[0])[:, None] * np.ones((1, ny))
        dy = np.abs(np.arange(ny) - target_cell[1])[None, :] * np.ones((nx, 1))
        octile = GRID_MM * (np.maximum(dx, dy) + (math.sqrt(2.0) - 1.0) * np.minimum(dx, dy))
        self._detour = np.maximum(geodesic - octile, 0.0)
        self.nx, self.ny = nx, ny

    def _cell(self, x_mm: float, y_mm: float, nx: int, ny: int) -> tuple[int, int]:
        return (min(max(int(round((x_mm - self.x0) / GRID_MM)), 0), nx - 1),
                min(max(int(round((y_mm - self.y0) / GRID_MM)), 0), ny - 1))

    def detour_ahead_mm(self, x_mm: float, y_mm: float, theta_rad: float) -> float:
        """The detour from the point LOOK_AHEAD_MM ahead of a base pose: turning towards a way round counts."""
        return self.detour_mm(x_mm + LOOK_AHEAD_MM * math.cos(theta_rad), y_mm + LOOK_AHEAD_MM * math.sin(theta_rad))

    def detour_mm(self, x_mm: float, y_mm: float) -> float:
        """Geodesic minus obstacle-free grid distance to the target from (x, y), bilinear between cells (mm)."""
        gx = min(max((x_mm - self.x0) / GRID_MM, 0.0), self.nx - 1.000001)
        gy = min(max((y_mm - self.y0) / GRID_MM, 0.0), self.ny - 1.000001)
        ix, iy = int(gx), int(gy)
        fx, fy = gx - ix, gy - iy
        cells = self._detour[ix:ix + 2, iy:iy + 2]
        value = (cells[0, 0] * (1 - fx) * (1 - fy) + cells[1, 0] * fx * (1 - fy)
                 + cells[0, 1] * (1 - fx) * fy + cells[1, 1] * fx * fy)
        return float(value) if math.isfinite(value) else 0.0
