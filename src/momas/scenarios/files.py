"""Scenario files: a whole task in YAML (`momas run --scenario-file PATH.yaml`).

The five thesis scenarios (scenarioN.yaml beside this module) are valid scenario files. Every key
is optional except a target (`target_mm`, or `scenario: N` for a thesis scenario's):

    scenario: 1                          # start from thesis scenario N (its target, base, joints)
    target_mm: [-330, -630, 1080]        # world frame
    base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with compat: thesis)
    joints_deg: [0, 0, 0, 0, 0, 0]
    steps: [8, 100, 8]                   # joint deg, translation mm, rotation deg
    step_policy: halving                 # fixed | halving | fuzzy | adaptive
    min_steps: [0.0001, 0.001, 0.0001]
    escapes: 4                           # restarts from local minima
    seed: 0
    tolerance_mm: 0.01
    max_iterations: 2000
    compat: null                         # or thesis
    faults: {joints: [3, 4], base: false, at_round: 20, silent: true}
    target_orientation_deg: [0, 90, 0]   # psi, theta, phi (world frame, Euler z-x-z)
    orientation_weight_mm_per_deg: 5
    trajectory: {type: circle, centre: [600, 0, 900], radius: 200, speed: 2, rounds: 300}
    obstacles:                           # on the floor, world frame (mm)
      - circle: {centre_mm: [2000, 0], radius_mm: 300}
      - polygon: {points_mm: [[1000, 500], [1500, 500], [1500, 900]]}

A bad file gets one error naming the file and the key.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from momas.errors import InvalidInput
from momas.scenarios import thesis_scenario

KEYS = ("scenario", "target_mm", "base", "joints_deg", "steps", "step_policy", "min_steps", "escapes", "seed",
        "tolerance_mm", "max_iterations", "compat", "faults", "target_orientation_deg",
        "orientation_weight_mm_per_deg", "trajectory", "obstacles")
FAULT_KEYS = ("joints", "base", "at_round", "silent")
BASE_KEYS = ("x_mm", "y_mm", "theta")


def load_scenario_file(path: str | Path):
    """The `momas.api.TaskRequest` of a scenario file; InvalidInput names the file and the key."""
    from momas.api import TaskRequest  # the API depends on the scenarios, not the other way round

    source = str(path)
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise InvalidInput(f"scenario_file: cannot read {source}: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise InvalidInput(f"scenario_file: {source}: not valid YAML ({exc.__class__.__name__})") from None

    def fail(key: str, why: str) -> InvalidInput:
        return InvalidInput(f"scenario_file: {source}: {key}: {why}")

    if not isinstance(data, dict):
        raise fail("<top>", "must be a mapping of keys to values")
    unknown = [k for k in data if k not in KEYS]
    if unknown:
        raise fail(str(unknown[0]), f"unknown key (allowed: {', '.join(KEYS)})")
    fields: dict[str, Any] = {}
    number = data.get("scenario")
    target = _vector(data, "target_mm", 3, fail)
    if number is not None:
        if isinstance(number, bool) or number not in (1, 2, 3, 4, 5):
            raise fail("scenario", f"must be a thesis scenario 1..5, got {number!r}")
        if target is not None and tuple(target) != thesis_scenario(number).target_mm:
            raise fail("target_mm", f"differs from thesis scenario {number}'s; drop 'scenario' to give your own target")
        fields["scenario"] = number
    elif target is not None:
        fields["target_mm"] = target
    else:
        raise fail("target_mm", "missing (or give scenario: 1..5)")
    if "base" in data:
        base = data["base"]
        if isinstance(base, dict):
            bad = [k for k in base if k not in BASE_KEYS]
            if bad:
                raise fail(f"base.{bad[0]}", f"unknown key (allowed: {', '.join(BASE_KEYS)})")
            base = [base.get(k, 0.0) for k in BASE_KEYS]
        fields["base"] = _vector({"base": base}, "base", 3, fail)
    for key, count in (("joints_deg", None), ("steps", 3), ("min_steps", 3), ("target_orientation_deg", 3)):
        value = _vector(data, key, count, fail)
        if value is not None:
            fields[key] = value
    for key in ("tolerance_mm", "orientation_weight_mm_per_deg"):
        if key in data:
            fields[key] = _vector({key: [data[key]]}, key, 1, fail)[0]
    for key in ("escapes", "seed", "max_iterations"):
        if key in data:
            if isinstance(data[key], bool) or not isinstance(data[key], int):
                raise fail(key, f"must be an integer, got {data[key]!r}")
            fields[key] = data[key]
    for key in ("step_policy", "compat"):
        if data.get(key) is not None:
            fields[key] = data[key]
    if "faults" in data:
        fields.update(_faults(data["faults"], fail))
    if "trajectory" in data:
        trajectory = data["trajectory"]
        if not isinstance(trajectory, dict) or "type" not in trajectory:
            raise fail("trajectory", "must be a mapping with a type (line, zigzag, circle, sine) and parameters")
        fields["trajectory"] = trajectory["type"]
        fields["trajectory_params"] = {k: v for k, v in trajectory.items() if k != "type"}
    if "obstacles" in data:
        fields["obstacles"] = tuple(data["obstacles"]) if isinstance(data["obstacles"], list) else data["obstacles"]
    try:
        request = TaskRequest(**fields)
        from momas.api import resolve
        resolve(request)  # validate now, naming the file
    except InvalidInput as exc:
        raise InvalidInput(f"scenario_file: {source}: {exc}") from None
    return request


def _faults(faults: Any, fail) -> dict[str, Any]:
    if not isinstance(faults, dict):
        raise fail("faults", f"must be a mapping with keys {', '.join(FAULT_KEYS)}")
    bad = [k for k in faults if k not in FAULT_KEYS]
    if bad:
        raise fail(f"faults.{bad[0]}", f"unknown key (allowed: {', '.join(FAULT_KEYS)})")
    out: dict[str, Any] = {}
    joints = faults.get("joints", [])
    if not isinstance(joints, list) or not all(isinstance(j, int) and not isinstance(j, bool) for j in joints):
        raise fail("faults.joints", f"must be a list of joint numbers from 1, got {joints!r}")
    out["fail_joints"] = tuple(joints)
    for key, field in (("base", "fail_base"), ("silent", "silent_fault")):
        value = faults.get(key, False)
        if not isinstance(value, bool):
            raise fail(f"faults.{key}", f"must be true or false, got {value!r}")
        out[field] = value
    if faults.get("at_round") is not None:
        at = faults["at_round"]
        if isinstance(at, bool) or not isinstance(at, int) or at < 1:
            raise fail("faults.at_round", f"must be an integer >= 1, got {at!r}")
        out["fault_at_round"] = at
    return out


def _vector(data: dict, key: str, count: int | None, fail) -> tuple[float, ...] | None:
    value = data.get(key)
    if value is None:
        return None
    if not isinstance(value, list) or (count is not None and len(value) != count):
        raise fail(key, f"must be a list of {count or 'the'} numbers, got {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise fail(key, f"values must be finite numbers, got {v!r}")
    return tuple(float(v) for v in value)
