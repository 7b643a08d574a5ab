"""The robot's motion limits: joint and base velocity, acceleration, jerk, and joint effort.

Internal units, as the rest of the model: a revolute joint's limits in rad/s, rad/s^2, rad/s^3 and
its effort in N m; a prismatic joint's in mm/s, mm/s^2, mm/s^3 and N; the base's linear limits in
mm/s, mm/s^2, mm/s^3 along its heading and its angular ones in rad/s, rad/s^2, rad/s^3. A limit
that is not known is None (a URDF file gives velocity and effort, never acceleration or jerk).

A robot file states them under `motion_limits` (every field name says its unit; `default` applies
to every joint, a joint's own entry overrides it key by key):

    motion_limits:
      note: estimates (the thesis gives no velocity or acceleration)
      joints:
        default: {velocity_deg_s: 45, acceleration_deg_s2: 90, jerk_deg_s3: 450, effort_nm: 50}
        joint1: {effort_nm: 120}
        slide: {velocity_mm_s: 200, acceleration_mm_s2: 400, effort_n: 300}   # a prismatic joint
      base: {velocity_mm_s: 300, acceleration_mm_s2: 300, jerk_mm_s3: 1500,
             angular_velocity_deg_s: 45, angular_acceleration_deg_s2: 90, angular_jerk_deg_s3: 450}

The trajectory generator (momas.robot.timed_trajectory) needs a velocity and an acceleration for
every joint (and for the base when it is mobile); a jerk limit where given (infinite otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

# Per joint kind: the file's key -> (the internal quantity, its conversion from the file's unit).
_RAD = math.radians


def _same(value: float) -> float:
    return value


JOINT_KEYS = {
    "revolute": {"velocity_deg_s": ("velocity", _RAD), "acceleration_deg_s2": ("acceleration", _RAD),
                 "jerk_deg_s3": ("jerk", _RAD), "effort_nm": ("effort", _same)},
    "prismatic": {"velocity_mm_s": ("velocity", _same), "acceleration_mm_s2": ("acceleration", _same),
                  "jerk_mm_s3": ("jerk", _same), "effort_n": ("effort", _same)},
}
BASE_KEYS = {"velocity_mm_s": ("linear", 0, _same), "acceleration_mm_s2": ("linear", 1, _same),
             "jerk_mm_s3": ("linear", 2, _same), "angular_velocity_deg_s": ("angular", 0, _RAD),
             "angular_acceleration_deg_s2": ("angular", 1, _RAD), "angular_jerk_deg_s3": ("angular", 2, _RAD)}
QUANTITIES = ("velocity", "acceleration", "jerk", "effort")

Limit = float | None


@dataclass(frozen=True, slots=True)
class JointMotionLimits:
    """One joint's limits (internal units: rad/s... or mm/s..., effort N m or N); None: not known."""

    velocity: Limit = None
    acceleration: Limit = None
    jerk: Limit = None
    effort: Limit = None


@dataclass(frozen=True, slots=True)
class MotionLimits:
    """The robot's limits: one JointMotionLimits per joint (the model's order), the base's linear
    (mm/s, mm/s^2, mm/s^3) and angular (rad/s, rad/s^2, rad/s^3) velocity, acceleration, jerk."""

    joints: tuple[JointMotionLimits, ...]
    base_linear: tuple[Limit, Limit, Limit] = (None, None, None)
    base_angular: tuple[Limit, Limit, Limit] = (None, None, None)
    note: str = ""


def parse_motion_limits(data: Any, joints, mobile: bool, fail,
                        known: tuple[JointMotionLimits, ...] | None = None) -> MotionLimits | None:
    """The `motion_limits` mapping of a robot file (None if absent and nothing is `known`).

    joints: the model's JointSpecs; known: limits the arm's source gave (a URDF's velocity and
    effort), overridden key by key by the file's. Errors name the key and the allowed range."""
    if data is None:
        return None if known is None or not any(map(_has_any, known)) else MotionLimits(known)
    if not isinstance(data, dict):
        raise fail("motion_limits", "must be a mapping (joints, base, note)")
    unknown = set(data) - {"joints", "base", "note"}
    if unknown:
        raise fail("motion_limits", f"unknown key {sorted(unknown)[0]!r} (joints, base, note)")
    entries = data.get("joints", {})
    if not isinstance(entries, dict):
        raise fail("motion_limits.joints", "must be a mapping from joint names (or default) to limits")
    names = {spec.name for spec in joints}
    for name in entries:
        if name != "default" and name not in names:
            raise fail(f"motion_limits.joints.{name}", f"no such joint (joints: {', '.join(spec.name for spec in joints)})")
    out = []
    for k, spec in enumerate(joints):
        values = {q: getattr(known[k], q) for q in QUANTITIES} if known else dict.fromkeys(QUANTITIES)
        for name in ("default", spec.name):
            entry = entries.get(name, {})
            if not isinstance(entry, dict):
                raise fail(f"motion_limits.joints.{name}", "must be a mapping")
            allowed = JOINT_KEYS[spec.kind]
            other_kind = JOINT_KEYS["revolute" if spec.prismatic else "prismatic"]
            for key, value in entry.items():
                if key in allowed:
                    quantity, scale = allowed[key]
                    values[quantity] = scale(_positive(value, f"motion_limits.joints.{name}.{key}", fail))
                elif not (name == "default" and key in other_kind):
                    raise fail(f"motion_limits.joints.{name}.{key}",
                               f"unknown key for a {spec.kind} joint ({', '.join(allowed)})")
        out.append(JointMotionLimits(**values))
    base = data.get("base", {})
    if not isinstance(base, dict):
        raise fail("motion_limits.base", "must be a mapping")
    if base and not mobile:
        raise fail("motion_limits.base", "a fixed base has no motion limits")
    linear: list[Limit] = [None, None, None]
    angular: list[Limit] = [None, None, None]
    for key, value in base.items():
        if key not in BASE_KEYS:
            raise fail(f"motion_limits.base.{key}", f"unknown key ({', '.join(BASE_KEYS)})")
        which, slot, scale = BASE_KEYS[key]
        (linear if which == "linear" else angular)[slot] = scale(_positive(value, f"motion_limits.base.{key}", fail))
    note = data.get("note", "")
    if not isinstance(note, str):
        raise fail("motion_limits.note", "must be a string")
    return MotionLimits(tuple(out), tuple(linear), tuple(angular), note)  # type: ignore[arg-type]


def _has_any(limits: JointMotionLimits) -> bool:
    return any(getattr(limits, q) is not None for q in QUANTITIES)


def _positive(value: Any, key: str, fail) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise fail(key, f"must be a finite number > 0, got {value!r}")
    return float(value)


def motion_limits_summary(model) -> dict[str, Any] | None:
    """The limits in surface units, for `momas robots --json` (None: the robot file has none).

    Per joint: velocity, acceleration, jerk in deg/s, deg/s^2, deg/s^3 (mm/s... for a prismatic
    joint) and effort in N m (N); the base: mm/s... along the heading and deg/s... turning."""
    limits = model.motion_limits
    if limits is None:
        return None

    def surface(value: Limit, scale) -> float | None:
        return None if value is None else scale(value)

    joints = []
    for spec, joint in zip(model.joints, limits.joints):
        scale = _same if spec.prismatic else math.degrees
        unit = spec.surface_unit
        joints.append({"name": spec.name, "velocity": surface(joint.velocity, scale),
                       "acceleration": surface(joint.acceleration, scale), "jerk": surface(joint.jerk, scale),
                       "effort": joint.effort,
                       "units": {"velocity": f"{unit}/s", "acceleration": f"{unit}/s^2", "jerk": f"{unit}/s^3",
                                 "effort": "N" if spec.prismatic else "N m"}})
    out: dict[str, Any] = {"note": limits.note, "joints": joints}
    if model.base.mobile:
        lin, ang = limits.base_linear, limits.base_angular
        out["base"] = {"velocity_mm_s": lin[0], "acceleration_mm_s2": lin[1], "jerk_mm_s3": lin[2],
                       "angular_velocity_deg_s": surface(ang[0], math.degrees),
                       "angular_acceleration_deg_s2": surface(ang[1], math.degrees),
                       "angular_jerk_deg_s3": surface(ang[2], math.degrees)}
    return out
