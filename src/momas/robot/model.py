"""The robot description: an immutable model loaded from a data file.

Internal units: lengths in millimetres, angles in radians. A data file declares the units of its
chain (`units.length`, `units.angle`); keys ending in `_mm` are always millimetres. The model holds no state; a configuration is a `RobotState`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from momas.errors import RobotFileError

BUILTIN_ROBOTS = ("robuter_ulm",)


@dataclass(frozen=True, slots=True)
class ChainFrame:
    """One modified-DH step T(k-1,k) = RotX(alpha) TransX(a) RotZ(theta) TransZ(d).

    `joint` is the index (0-based) of the actuated joint driving theta (theta = q + theta_offset_rad),
    or None for a fixed frame (theta = theta_offset_rad).
    """

    name: str
    alpha_rad: float
    a_mm: float
    d_mm: float
    theta_offset_rad: float
    joint: int | None


@dataclass(frozen=True, slots=True)
class JointSpec:
    """An actuated revolute joint and its limits (radians)."""

    name: str
    min_rad: float
    max_rad: float


@dataclass(frozen=True, slots=True)
class BaseSpec:
    """The mobile base: a differential drive (moves along its heading, turns in place)."""

    kind: str
    footprint_mm: tuple[float, float]
    wheel_radius_mm: float
    track_mm: float


@dataclass(frozen=True, slots=True)
class RobotModel:
    """Immutable description of a mobile manipulator: base, mount offset B_T_M, arm chain."""

    name: str
    description: str
    frames: tuple[ChainFrame, ...]
    joints: tuple[JointSpec, ...]
    mount_mm: tuple[float, float, float]
    base: BaseSpec

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    def with_joint_max(self, joint: int, max_rad: float) -> "RobotModel":
        """A copy with joint `joint` (0-based)'s upper limit replaced."""
        joints = list(self.joints)
        joints[joint] = replace(joints[joint], max_rad=max_rad)
        return replace(self, joints=tuple(joints))


def load_robot(name_or_path: str | Path = "robuter_ulm") -> RobotModel:
    """Load a built-in robot by name, or a robot YAML file by path."""
    if str(name_or_path) in BUILTIN_ROBOTS:
        text = resources.files("momas.robots").joinpath(f"{name_or_path}.yaml").read_text()
        source = f"built-in robot {name_or_path}"
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise RobotFileError(
                f"robot: no built-in robot or file named {str(name_or_path)!r} "
                f"(built-ins: {', '.join(BUILTIN_ROBOTS)})"
            )
        text = path.read_text()
        source = str(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RobotFileError(f"{source}: not valid YAML ({exc.__class__.__name__})") from None
    return parse_robot(data, source)


_LENGTH_TO_MM = {"mm": 1.0, "m": 1000.0}
_ANGLE_TO_RAD = {"deg": math.pi / 180.0, "rad": 1.0}


def parse_robot(data: Any, source: str = "robot file") -> RobotModel:
    """Build a `RobotModel` from the parsed YAML mapping; errors name the offending key."""

    def fail(key: str, why: str) -> RobotFileError:
        return RobotFileError(f"{source}: {key}: {why}")

    if not isinstance(data, dict):
        raise fail("<top>", "must be a mapping")
    units = _require(data, "units", dict, fail)
    length_unit = units.get("length")
    angle_unit = units.get("angle")
    if length_unit not in _LENGTH_TO_MM:
        raise fail("units.length", f"must be one of {sorted(_LENGTH_TO_MM)}, got {length_unit!r}")
    if angle_unit not in _ANGLE_TO_RAD:
        raise fail("units.angle", f"must be one of {sorted(_ANGLE_TO_RAD)}, got {angle_unit!r}")
    to_mm = _LENGTH_TO_MM[length_unit]
    to_rad = _ANGLE_TO_RAD[angle_unit]
    convention = data.get("convention", "mdh")
    if convention != "mdh":
        raise fail("convention", f"must be 'mdh', got {convention!r}")

    mount = _require(data, "mount_mm", list, fail)
    if len(mount) != 3 or not all(_is_number(v) for v in mount):
        raise fail("mount_mm", "must be three numbers [x, y, z]")

    base_data = _require(data, "base", dict, fail)
    base_kind = base_data.get("type")
    if base_kind != "differential_drive":
        raise fail("base.type", f"must be 'differential_drive', got {base_kind!r}")
    footprint = base_data.get("footprint_mm", [0, 0])
    base = BaseSpec(
        kind=base_kind,
        footprint_mm=(float(footprint[0]), float(footprint[1])),
        wheel_radius_mm=float(base_data.get("wheel_radius_mm", 0.0)),
        track_mm=float(base_data.get("track_mm", 0.0)),
    )

    chain = _require(data, "chain", list, fail)
    if not chain:
        raise fail("chain", "must list at least one frame")
    frames: list[ChainFrame] = []
    joints: list[JointSpec] = []
    for i, row in enumerate(chain):
        key = f"chain[{i}]"
        if not isinstance(row, dict):
            raise fail(key, "must be a mapping")
        name = str(row.get("name", f"frame{i + 1}"))
        values = {}
        for field in ("alpha", "a", "d"):
            if field not in row:
                raise fail(f"{key}.{field}", "missing")
            if not _is_number(row[field]):
                raise fail(f"{key}.{field}", f"must be a number, got {row[field]!r}")
            values[field] = float(row[field])
        theta = row.get("theta", "q")
        if theta == "q":
            limits = row.get("limits")
            if not (isinstance(limits, list) and len(limits) == 2 and all(map(_is_number, limits))):
                raise fail(f"{key}.limits", "an actuated joint needs limits [min, max]")
            lo, hi = float(limits[0]), float(limits[1])
            if lo > hi:
                raise fail(f"{key}.limits", f"min {lo:g} > max {hi:g}")
            joint_index = len(joints)
            joints.append(JointSpec(name, lo * to_rad, hi * to_rad))
            offset = float(row.get("theta_offset", 0.0)) * to_rad
        elif _is_number(theta):
            joint_index = None
            offset = float(theta) * to_rad
        else:
            raise fail(f"{key}.theta", f"must be 'q' (actuated) or a number (fixed), got {theta!r}")
        frames.append(
            ChainFrame(
                name=name,
                alpha_rad=values["alpha"] * to_rad,
                a_mm=values["a"] * to_mm,
                d_mm=values["d"] * to_mm,
                theta_offset_rad=offset,
                joint=joint_index,
            )
        )
    if not joints:
        raise fail("chain", "has no actuated joint (theta: q)")
    return RobotModel(
        name=str(data.get("name", source)),
        description=str(data.get("description", "")),
        frames=tuple(frames),
        joints=tuple(joints),
        mount_mm=(float(mount[0]), float(mount[1]), float(mount[2])),
        base=base,
    )


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _require(data: dict, key: str, kind: type, fail) -> Any:
    if key not in data:
        raise fail(key, "missing")
    if not isinstance(data[key], kind):
        raise fail(key, f"must be a {kind.__name__}")
    return data[key]
