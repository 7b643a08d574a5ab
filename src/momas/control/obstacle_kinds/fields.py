"""What the obstacle kinds share: the checks of their values, the JSON Schema of those values, and
the placement of a solid (world frame R_A, mm; angles in deg)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from momas.errors import InvalidInput, must_be
from momas.limits import MAX_LENGTH_MM, MIN_SIZE_MM

MAX_YAW_DEG = 360.0

COORDINATE = {"type": "number", "minimum": -MAX_LENGTH_MM, "maximum": MAX_LENGTH_MM}
POINT_2D = {"type": "array", "items": COORDINATE, "minItems": 2, "maxItems": 2}
POINT_3D = {"type": "array", "items": COORDINATE, "minItems": 3, "maxItems": 3}
LENGTH = {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_LENGTH_MM}  # a floor circle's radius
POLYGON_2D = {"type": "array", "items": POINT_2D, "minItems": 3}
SIZE = {"type": "number", "minimum": MIN_SIZE_MM, "maximum": MAX_LENGTH_MM}  # a 3-D obstacle's dimension
SIZES_3D = {"type": "array", "items": SIZE, "minItems": 3, "maxItems": 3}
YAW = {"type": "number", "minimum": -MAX_YAW_DEG, "maximum": MAX_YAW_DEG}


def finite_number(v: Any) -> bool:
    """A finite int or float (not a bool)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def is_size(v: Any) -> bool:
    """A 3-D obstacle's dimension: a number in MIN_SIZE_MM..MAX_LENGTH_MM (mm)."""
    return finite_number(v) and MIN_SIZE_MM <= v <= MAX_LENGTH_MM


def is_point(p: Any, n: int) -> bool:
    """A list of `n` finite numbers, each within +-MAX_LENGTH_MM (mm)."""
    return isinstance(p, list) and len(p) == n and all(finite_number(v) and abs(v) <= MAX_LENGTH_MM for v in p)


def floats(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def world_pose(centre_mm: tuple[float, float, float], yaw_deg: float = 0.0) -> np.ndarray:
    """The 4x4 pose (world frame, mm) of a solid centred on `centre_mm`, turned by `yaw_deg` about z."""
    pose = np.eye(4)
    pose[:3, 3] = centre_mm
    yaw = math.radians(yaw_deg)
    pose[:2, :2] = [[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]]
    return pose


def item_schema(kind: str, properties: dict[str, Any], required: tuple[str, ...]) -> dict[str, Any]:
    """The JSON Schema of one obstacle `{kind: {key: value, ...}}` (no other key)."""
    body = {"type": "object", "properties": properties, "required": list(required), "additionalProperties": False}
    return {"type": "object", "properties": {kind: body}, "required": [kind], "additionalProperties": False}


def point_3d(where: str, kind: str, key: str, spec: dict[str, Any], range_text: str = "in mm") -> tuple[float, ...]:
    """The point `spec[key]`: three finite numbers within +-MAX_LENGTH_MM (mm); InvalidInput
    "{where}.{kind}.{key}: must be three finite numbers [x, y, z] {range_text}" otherwise."""
    value = spec.get(key)
    if not is_point(value, 3):
        raise InvalidInput(f"{where}.{kind}.{key}", f"must be three finite numbers [x, y, z] {range_text}")
    return floats(value)


def size(where: str, kind: str, key: str, spec: dict[str, Any]) -> float:
    """The dimension `spec[key]` (mm, MIN_SIZE_MM..MAX_LENGTH_MM); InvalidInput naming it otherwise."""
    value = spec.get(key)
    if not is_size(value):
        raise must_be(f"{where}.{kind}.{key}", f"a number in {MIN_SIZE_MM:g}..{MAX_LENGTH_MM:g} mm", f"{value!r}")
    return float(value)
