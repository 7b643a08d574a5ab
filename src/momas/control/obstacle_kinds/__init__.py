"""The obstacle kinds: one frozen dataclass per kind, one module each, parsed once from a task's
`obstacles` list (scenario files, the web body, momas.run) by `parse_obstacles`.

A kind is `{KIND: {key: value, ...}}` in the JSON the users write (world frame R_A, mm, deg). Each
kind's class states:
- KIND (the JSON key), NOUN (the schema's help text), DIMENSION: 2 for a floor shape (the base
  avoids it: control/obstacles.py), 3 for a solid in space (every body of the robot keeps the
  clearance to it: control/collision.py);
- PROPERTIES (its keys, in order, with the JSON Schema of each value), REQUIRED and one EXAMPLE;
- `parse(where, spec)` (a mapping of known keys; InvalidInput "where.kind.key: why, the range") and
  `document()` (back to the JSON form, numbers as floats: what the messages carry);
- a 2-D kind `floor_shape()` (shapely, world frame, mm); a 3-D kind `solid()`, its
  momas.robot.geometry.Primitive and 4x4 pose in the world (mm), which the collision library builds.
Adding a kind: its module here, its line in KINDS, its test and its doc page (docs/features/).
"""

from __future__ import annotations

from typing import Any

from momas.control.obstacle_kinds.box import Box
from momas.control.obstacle_kinds.capsule import Capsule
from momas.control.obstacle_kinds.circle import Circle
from momas.control.obstacle_kinds.cylinder import Cylinder
from momas.control.obstacle_kinds.fields import item_schema
from momas.control.obstacle_kinds.polygon import Polygon
from momas.control.obstacle_kinds.sphere import Sphere
from momas.errors import InvalidInput, unknown_key

FloorObstacle = Circle | Polygon
Solid = Box | Cylinder | Sphere | Capsule
Obstacle = FloorObstacle | Solid

KINDS: dict[str, type] = {kind.KIND: kind for kind in (Circle, Polygon, Box, Cylinder, Sphere, Capsule)}


def parse_obstacles(items: Any) -> tuple[Obstacle, ...]:
    """The obstacles of a task's `obstacles` list, in its order; InvalidInput names the item and key
    ("obstacles[2].box.size_mm: must be ...")."""
    if not isinstance(items, list):
        raise InvalidInput("obstacles", f"must be a list of {_choices(lambda kind: '...')}")
    return tuple(parse_obstacle(f"obstacles[{i}]", item) for i, item in enumerate(items))


def parse_obstacle(where: str, item: Any) -> Obstacle:
    """One obstacle `{kind: {...}}`, named `where` in the errors."""
    if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in KINDS:
        raise InvalidInput(where, f"must be {_choices(lambda kind: '{' + ', '.join(kind.PROPERTIES) + '}')}")
    name, spec = next(iter(item.items()))
    kind = KINDS[name]
    if not isinstance(spec, dict):
        raise InvalidInput(f"{where}.{name}", "must be a mapping")
    unknown = [k for k in spec if k not in kind.PROPERTIES]
    if unknown:
        raise unknown_key(f"{where}.{name}.{unknown[0]}", kind.PROPERTIES)
    return kind.parse(where, spec)


def _choices(body) -> str:
    """"{circle: B}, {polygon: B}, ... or {capsule: B}" with each kind's B = body(kind)."""
    forms = [f"{{{name}: {body(kind)}}}" for name, kind in KINDS.items()]
    return ", ".join(forms[:-1]) + " or " + forms[-1]


def kinds_text(dimension: int) -> str:
    """The kinds of a dimension with their keys, for the schema's help: "circles {centre_mm, radius_mm}
    and polygons {points_mm}"."""
    forms = [f"{kind.NOUN} {{{', '.join(kind.PROPERTIES)}}}" for kind in KINDS.values() if kind.DIMENSION == dimension]
    return ", ".join(forms[:-1]) + " and " + forms[-1]


def items_json_schema() -> dict[str, Any]:
    """The JSON Schema of one item of `obstacles`: one of the kinds."""
    return {"oneOf": [item_schema(name, kind.PROPERTIES, kind.REQUIRED) for name, kind in KINDS.items()]}


def floor_obstacles(obstacles: tuple[Obstacle, ...]) -> tuple[FloorObstacle, ...]:
    """The 2-D ones, in order."""
    return tuple(o for o in obstacles if o.DIMENSION == 2)  # type: ignore[misc]


def solids(obstacles: tuple[Obstacle, ...]) -> tuple[Solid, ...]:
    """The 3-D ones, in order."""
    return tuple(o for o in obstacles if o.DIMENSION == 3)  # type: ignore[misc]


def documents(obstacles) -> list[dict[str, Any]]:
    """The obstacles in their JSON form (what the messages and the web's world carry)."""
    return [o.document() for o in obstacles]
