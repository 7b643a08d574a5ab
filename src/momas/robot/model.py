"""The robot description: an immutable model loaded from a data file.

Internal units: lengths in millimetres, angles in radians. A data file declares the units of its
chain (`units.length`, `units.angle`); keys ending in `_mm` are always millimetres. The model holds
no state; a configuration is a `RobotState`.

The arm is stored in one normal form whatever the source (MDH or standard DH rows, or URDF): a
sequence of `ChainFrame`s, each a fixed rigid transform followed by the motion of one actuated joint
about (revolute) or along (prismatic) its local z axis, and a last frame (the tool) with no joint
whose origin is the effector. Fixed frames of the source are merged into their neighbours, so the
chain has exactly n_joints + 1 frames. The source rows are kept (`RobotModel.source`) so that
independent libraries can rebuild the robot from them (`momas validate-fk`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from momas.errors import InvalidInput, RobotFileError, must_be
from momas.limits import MAX_ANGLE_DEG, MAX_JOINTS, MAX_LENGTH_MM, MAX_TRAVEL_MM
from momas.robot.motion_limits import JointMotionLimits, MotionLimits, parse_motion_limits
from momas.robot.geometry import CollisionShape, parse_geometry, rows as _rows
from momas.robot.transforms import joint_motion, rot_x, rot_z, translation

BASE_KINDS = ("differential_drive", "fixed")
ANGLE_UNITS = ("rad", "deg")
CONVENTIONS = ("mdh", "dh")


@dataclass(frozen=True, slots=True)
class ChainFrame:
    """One step of the arm chain: `fixed_mm` (4x4, rows; translation in mm), then joint `joint`'s
    motion along the local z axis (RotZ(q) for a revolute joint, TransZ(q) for a prismatic one).

    `joint` is the index (0-based) of the actuated joint, or None for the tool frame (the last one).
    """

    name: str
    fixed_mm: tuple[tuple[float, float, float, float], ...]
    joint: int | None

    def matrix(self) -> np.ndarray:
        return np.array(self.fixed_mm)


@dataclass(frozen=True, slots=True)
class JointSpec:
    """An actuated joint and its limits in internal units: rad (revolute) or mm (prismatic)."""

    name: str
    lower: float
    upper: float
    kind: str = "revolute"

    @property
    def prismatic(self) -> bool:
        return self.kind == "prismatic"

    @property
    def surface_unit(self) -> str:
        """The unit of this joint on the surfaces (CLI, JSON, traces): "deg" or "mm"."""
        return "mm" if self.prismatic else "deg"

    def to_surface(self, value: float) -> float:
        """An internal value (rad or mm) in the surface unit (deg or mm)."""
        return value if self.prismatic else math.degrees(value)

    def from_surface(self, value: float) -> float:
        """A surface value (deg or mm) in the internal unit (rad or mm)."""
        return float(value) if self.prismatic else math.radians(value)

    @property
    def min_rad(self) -> float:
        return self._angle(self.lower)

    @property
    def max_rad(self) -> float:
        return self._angle(self.upper)

    def _angle(self, value: float) -> float:
        if self.prismatic:
            raise ValueError(f"joint {self.name} is prismatic: its limits are lengths (lower/upper, mm)")
        return value


@dataclass(frozen=True, slots=True)
class BaseSpec:
    """The base: a differential drive (moves along its heading, turns in place) or fixed."""

    kind: str
    footprint_mm: tuple[float, float] = (0.0, 0.0)
    wheel_radius_mm: float = 0.0
    track_mm: float = 0.0

    @property
    def mobile(self) -> bool:
        return self.kind == "differential_drive"


@dataclass(frozen=True, slots=True)
class DHRow:
    """A row of a DH or MDH table as written in the source (internal units).

    theta_rad and d_mm are the constant parts; for an actuated row the joint variable adds to
    theta (revolute) or to d (prismatic).
    """

    name: str
    alpha_rad: float
    a_mm: float
    theta_rad: float
    d_mm: float
    joint: int | None
    kind: str = "revolute"


@dataclass(frozen=True, slots=True)
class RobotSource:
    """Where the chain came from: "mdh"/"dh" rows, or a URDF file and its tip link."""

    convention: str
    rows: tuple[DHRow, ...] = ()
    urdf_path: str | None = None
    tip_link: str | None = None
    urdf_limits: tuple[JointMotionLimits, ...] | None = None  # each joint's URDF velocity and effort


@dataclass(frozen=True, slots=True)
class RobotModel:
    """Immutable description of a manipulator on a base: base, mount offset B_T_M, arm chain."""

    name: str
    description: str
    frames: tuple[ChainFrame, ...]
    joints: tuple[JointSpec, ...]
    mount_mm: tuple[float, float, float]
    base: BaseSpec
    source: RobotSource | None = None
    motion_limits: MotionLimits | None = None  # velocity, acceleration, jerk, effort (momas.robot.motion_limits)
    geometry: tuple[CollisionShape, ...] = ()  # collision shapes (momas.robot.geometry); () if none

    def __hash__(self) -> int:
        """The name and the number of joints: equal models hash alike (the generated hash walked the whole
        chain, 16 us, and models are dictionary keys per target in the solver comparison); the rare
        models that share both are told apart by ==, which dictionaries try on the same object first."""
        return hash((self.name, len(self.joints)))

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def prismatic_joints(self) -> frozenset[int]:
        """0-based indices of the prismatic joints (they move by the base translation step, mm)."""
        return frozenset(k for k, spec in enumerate(self.joints) if spec.prismatic)

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower joint limits in internal units (rad or mm), shape (n,)."""
        return np.array([j.lower for j in self.joints])

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper joint limits in internal units (rad or mm), shape (n,)."""
        return np.array([j.upper for j in self.joints])

    def fkine(self, q, unit: str = "rad", base=None) -> np.ndarray:
        """Forward kinematics, as the Robotics Toolbox's `fkine`: the effector pose for joint values
        `q`, a 4x4 homogeneous transform (numpy array; translation in mm).

        q: q1..qn in internal units: rad for a revolute joint, mm for a prismatic one; with
        unit="deg", revolute values (and the base heading) in deg, prismatic values still in mm.
        base: None gives M_T_E, the effector frame R_E in the arm base frame R_M; the base pose
        (x_mm, y_mm, theta) in the world frame R_A gives A_T_E = A_T_B * B_T_M * M_T_E, the
        effector in the world (frames of docs/spec.md section 1)."""
        if unit not in ANGLE_UNITS:
            raise must_be("unit", f"one of {', '.join(ANGLE_UNITS)}", f"{unit!r}")
        if len(q) != self.n_joints:
            raise InvalidInput("q", f"expected {self.n_joints} joint values (robot {self.name}), got {len(q)}")
        if unit == "deg":
            q = [spec.from_surface(v) for v, spec in zip(q, self.joints)]
        t = np.eye(4)
        for frame in self.frames:
            t = t @ frame.matrix()
            if frame.joint is not None:
                t = t @ joint_motion(self.joints[frame.joint].prismatic, q[frame.joint])
        return t if base is None else self.arm_base_pose(base, unit) @ t

    def arm_base_pose(self, base, unit: str = "rad") -> np.ndarray:
        """A_T_M = A_T_B * B_T_M: the arm base frame R_M in the world frame R_A (4x4, mm) for the
        base pose (x_mm, y_mm, theta) (theta in rad, or deg with unit="deg")."""
        x_mm, y_mm, theta = base
        theta_rad = math.radians(theta) if unit == "deg" else theta
        c, s = math.cos(theta_rad), math.sin(theta_rad)
        mx, my, mz = self.mount_mm
        return np.array([[c, -s, 0.0, x_mm + c * mx - s * my], [s, c, 0.0, y_mm + s * mx + c * my],
                         [0.0, 0.0, 1.0, mz], [0.0, 0.0, 0.0, 1.0]])

    def to_rtb(self, base=None, unit: str = "rad"):
        """This robot as a Robotics Toolbox for Python robot (an ERobot, `roboticstoolbox.Robot`),
        built by RTB from the source rows or URDF (momas.robot.rtb_bridge). Experimental.

        RTB works in SI: its q is rad (revolute) and m (prismatic; ours: mm), its poses in m.
        base: None puts the RTB robot's base at the arm base frame R_M (its fkine is M_T_E in m);
        a base pose (x_mm, y_mm, theta), as in `fkine`, puts it at A_T_M composed by spatialmath (its
        fkine is A_T_E in m).
        Needs roboticstoolbox-python (the sim extra)."""
        from momas.robot.rtb_bridge import place_base, rtb_robot

        robot = rtb_robot(self)
        if base is not None:
            x_mm, y_mm, theta = base
            place_base(robot, self, (x_mm, y_mm, math.radians(theta) if unit == "deg" else theta))
        return robot

    def with_joint_max(self, joint: int, max_rad: float) -> "RobotModel":
        """A copy with joint `joint` (0-based)'s upper limit replaced."""
        joints = list(self.joints)
        joints[joint] = replace(joints[joint], upper=max_rad)
        return replace(self, joints=tuple(joints))


def compile_chain(steps: list[tuple[str, np.ndarray, int | None]]) -> tuple[ChainFrame, ...]:
    """The normal form of a chain given as (name, fixed transform, joint or None) steps in order.

    A step's joint moves after its fixed transform; fixed steps are merged into the next one, and
    whatever follows the last joint becomes the tool frame.
    """
    frames = []
    pending = np.eye(4)
    for name, fixed, joint in steps:
        pending = pending @ fixed
        if joint is not None:
            frames.append(ChainFrame(name, _rows(pending), joint))
            pending = np.eye(4)
    frames.append(ChainFrame("tool", _rows(pending), None))
    return tuple(frames)


def dh_steps(rows: tuple[DHRow, ...], convention: str) -> list[tuple[str, np.ndarray, int | None]]:
    """The chain steps of DH rows.

    MDH (Khalil-Kleinfinger / Craig): T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d); the joint
    moves at the end of its row (RotZ and TransZ commute).
    Standard DH: T = RotZ(theta) TransZ(d) TransX(a) RotX(alpha); the joint moves first.
    """
    steps = []
    for row in rows:
        if convention == "mdh":
            fixed = rot_x(row.alpha_rad) @ translation(row.a_mm, 0, 0) @ rot_z(row.theta_rad) @ translation(0, 0, row.d_mm)
            steps.append((row.name, fixed, row.joint))
        else:
            after = rot_z(row.theta_rad) @ translation(0, 0, row.d_mm) @ translation(row.a_mm, 0, 0) @ rot_x(row.alpha_rad)
            if row.joint is not None:
                steps.append((row.name, np.eye(4), row.joint))
            steps.append((f"{row.name}_link", after, None))
    return steps


_LENGTH_TO_MM = {"mm": 1.0, "m": 1000.0}
_ANGLE_TO_RAD = {"deg": math.pi / 180.0, "rad": 1.0}
MAX_ANGLE_RAD = math.radians(MAX_ANGLE_DEG)


def parse_robot(data: Any, source: str = "robot file", urdf_loader=None) -> RobotModel:
    """Build a `RobotModel` from the parsed YAML mapping; errors name the offending key.

    The arm is either `chain` (DH/MDH rows) or `urdf` (a URDF file: {file: PATH} relative to the
    YAML file, or {package: NAME, path: PATH} inside an installed Python package; optional `tip`
    link), read by `urdf_loader(spec, fail)` -> (frames, joints, RobotSource).
    """

    def fail(key: str, why: str) -> RobotFileError:
        return RobotFileError(key, why, file=source)

    if not isinstance(data, dict):
        raise fail("<top>", "must be a mapping")
    base = _parse_base(data, fail)
    mount = data.get("mount_mm", [0, 0, 0]) if base.kind == "fixed" else _require(data, "mount_mm", list, fail)
    if not isinstance(mount, list) or len(mount) != 3 or not all(_is_length(v) for v in mount):
        raise fail("mount_mm", f"must be three numbers [x, y, z] within +-{MAX_LENGTH_MM:g} mm")

    if "urdf" in data:
        if "chain" in data:
            raise fail("urdf", "give either chain (DH rows) or urdf, not both")
        spec = _require(data, "urdf", dict, fail)
        if urdf_loader is None:
            raise fail("urdf", "not allowed here")
        frames, joints, robot_source, geometry = urdf_loader(spec, fail)
    else:
        geometry = ()
        frames, joints, robot_source = _parse_chain(data, fail)
        if len(joints) > MAX_JOINTS:
            raise fail("chain", f"{len(joints)} joints: at most {MAX_JOINTS} are allowed")
    motion_limits = parse_motion_limits(data.get("motion_limits"), joints, base.mobile, fail,
                                        known=robot_source.urdf_limits)
    mount_mm = (float(mount[0]), float(mount[1]), float(mount[2]))
    if "geometry" in data:
        geometry = parse_geometry(data["geometry"], frames, joints, mount_mm, base.footprint_mm, fail)
    return RobotModel(
        name=str(data.get("name", source)),
        description=str(data.get("description", "")),
        frames=frames,
        joints=joints,
        mount_mm=mount_mm,
        base=base,
        source=robot_source,
        motion_limits=motion_limits,
        geometry=geometry,
    )


def _parse_base(data: dict, fail) -> BaseSpec:
    base_data = _require(data, "base", dict, fail)
    kind = base_data.get("type")
    if kind not in BASE_KINDS:
        raise fail("base.type", f"must be one of {', '.join(BASE_KINDS)}, got {kind!r}")
    footprint = base_data.get("footprint_mm", [0, 0])
    if (not isinstance(footprint, list) or len(footprint) != 2
            or not all(_is_length(v) and v >= 0 for v in footprint)):
        raise fail("base.footprint_mm", f"must be two numbers [length, width] in 0..{MAX_LENGTH_MM:g} mm")
    numbers = {}
    for key in ("wheel_radius_mm", "track_mm"):
        value = base_data.get(key, 0.0)
        if not _is_length(value) or value < 0:
            raise fail(f"base.{key}", f"must be a number in 0..{MAX_LENGTH_MM:g} mm, got {value!r}")
        numbers[key] = float(value)
    return BaseSpec(kind, (float(footprint[0]), float(footprint[1])), **numbers)


def _parse_chain(data: dict, fail) -> tuple[tuple[ChainFrame, ...], tuple[JointSpec, ...], RobotSource]:
    units = _require(data, "units", dict, fail)
    length_unit, angle_unit = units.get("length"), units.get("angle")
    if not isinstance(length_unit, str) or length_unit not in _LENGTH_TO_MM:
        raise fail("units.length", f"must be one of {sorted(_LENGTH_TO_MM)}, got {length_unit!r}")
    if not isinstance(angle_unit, str) or angle_unit not in _ANGLE_TO_RAD:
        raise fail("units.angle", f"must be one of {sorted(_ANGLE_TO_RAD)}, got {angle_unit!r}")
    to_mm, to_rad = _LENGTH_TO_MM[length_unit], _ANGLE_TO_RAD[angle_unit]
    convention = data.get("convention", "mdh")
    if convention not in CONVENTIONS:
        raise fail("convention", f"must be one of {', '.join(CONVENTIONS)}, got {convention!r}")

    chain = _require(data, "chain", list, fail)
    if not chain:
        raise fail("chain", "must list at least one frame")
    rows: list[DHRow] = []
    joints: list[JointSpec] = []
    for i, row in enumerate(chain):
        key = f"chain[{i}]"
        if not isinstance(row, dict):
            raise fail(key, "must be a mapping")
        name = str(row.get("name", f"frame{i + 1}"))
        for field in ("alpha", "a", "d"):
            if field not in row:
                raise fail(f"{key}.{field}", "missing")
        theta, d = row.get("theta", "q"), row["d"]
        if theta == "q" and d == "q":
            raise fail(key, "only one of theta and d can be the joint variable q")
        kind = "prismatic" if d == "q" else "revolute" if theta == "q" else None
        for field in ("alpha", "a", "d", "theta"):
            value = row.get(field, 0.0)
            if value != "q" and not _is_number(value):
                raise fail(f"{key}.{field}", f"must be a number (or q for the joint variable), got {value!r}")
            if value != "q":
                _check_range(f"{key}.{field}", value, field in ("a", "d"), to_mm, to_rad, fail)
        joint_index = None
        if kind is not None:
            limits = row.get("limits")
            if not (isinstance(limits, list) and len(limits) == 2 and all(map(_is_number, limits))):
                raise fail(f"{key}.limits", "an actuated joint needs limits [min, max]")
            lo, hi = float(limits[0]), float(limits[1])
            for value in (lo, hi):
                _check_range(f"{key}.limits", value, kind == "prismatic", to_mm, to_rad, fail, MAX_TRAVEL_MM)
            if lo > hi:
                raise fail(f"{key}.limits", f"min {lo:g} > max {hi:g}")
            scale = to_mm if kind == "prismatic" else to_rad
            joint_index = len(joints)
            joints.append(JointSpec(name, lo * scale, hi * scale, kind))
            offset_key = "d_offset" if kind == "prismatic" else "theta_offset"
            offset = row.get(offset_key, 0.0)
            if not _is_number(offset):
                raise fail(f"{key}.{offset_key}", f"must be a number, got {offset!r}")
            _check_range(f"{key}.{offset_key}", offset, kind == "prismatic", to_mm, to_rad, fail)
        theta_rad = float(row.get("theta_offset", 0.0) if theta == "q" else theta) * to_rad
        d_mm = float(row.get("d_offset", 0.0) if d == "q" else d) * to_mm
        rows.append(DHRow(name, float(row["alpha"]) * to_rad, float(row["a"]) * to_mm, theta_rad, d_mm,
                          joint_index, kind or "revolute"))
    if not joints:
        raise fail("chain", "has no actuated joint (theta: q or d: q)")
    frames = compile_chain(dh_steps(tuple(rows), convention))
    return frames, tuple(joints), RobotSource(convention, tuple(rows))


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_length(value: Any) -> bool:
    """A finite number within +-MAX_LENGTH_MM (a length in mm)."""
    return _is_number(value) and abs(value) <= MAX_LENGTH_MM


def _check_range(key: str, value: float, length: bool, to_mm: float, to_rad: float, fail,
                 max_mm: float = MAX_LENGTH_MM) -> None:
    """Refuse a chain number in the file's units (`to_mm` / `to_rad` convert them) beyond the
    physical range: lengths within +-max_mm mm, angles within +-MAX_ANGLE_DEG deg."""
    scale, bound = (to_mm, max_mm) if length else (to_rad, MAX_ANGLE_RAD)
    if abs(value) * scale > bound:
        shown = f"{max_mm:g} mm" if length else f"{MAX_ANGLE_DEG:g} deg"
        raise fail(key, f"must be a number within +-{bound / scale:g} (the file's units; +-{shown}), got {value:g}")


def _require(data: dict, key: str, kind: type, fail) -> Any:
    if key not in data:
        raise fail(key, "missing")
    if not isinstance(data[key], kind):
        raise fail(key, f"must be a {kind.__name__}")
    return data[key]
