"""Scenario files: a whole task in YAML (`momas run --scenario-file PATH.yaml`).

The five thesis scenarios (scenarioN.yaml beside this module) are valid scenario files. The keys
are the task schema's fields (momas.schema), three of them spelled as nests (FILE_SPELLINGS). Every
key is optional except a target (`target_mm`, or `scenario: N` for a thesis scenario's):

    scenario: 1                          # start from thesis scenario N (its target, base, joints)
    target_mm: [-330, -630, 1080]        # world frame
    base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with compat: thesis)
    joints_q: [0, 0, 0, 0, 0, 0]
    steps: [8, 100, 8]                   # joint deg, translation mm, rotation deg
    step_policy: halving                 # fixed | halving | fuzzy | adaptive
    min_steps: [0.0001, 0.001, 0.0001]
    escapes: 4                           # restarts from local minima
    seed: 0
    tolerance_mm: 0.01
    max_rounds: 2000
    compat: null                         # or thesis
    robot: robuter_ulm                   # a built-in robot, synthetic:N or a robot file
    faults: {joints: [3, 4], base: false, round: 20, silent: true}   # round: the fault round
    target_orientation_deg: [0, 90, 0]   # psi, theta, phi (world frame, Euler z-x-z)
    orientation_weight_mm_per_deg: 5
    trajectory: {type: circle, centre: [600, 0, 900], radius: 200, speed: 2, rounds: 300}
    obstacles:                           # world frame (mm): on the floor (2-D) or in space (3-D)
      - circle: {centre_mm: [2000, 0], radius_mm: 300}
      - polygon: {points_mm: [[1000, 500], [1500, 500], [1500, 900]]}
      - box: {centre_mm: [1250, 0, 360], size_mm: [500, 1000, 720], yaw_deg: 0}
      - capsule: {a_mm: [1050, -1000, 300], b_mm: [1050, 1000, 300], radius_mm: 100}
    clearance_mm: 20                     # the margin every body keeps to the 3-D obstacles

A bad file gets one error naming the file and the key. `load_scenario_file` checks each key
against the schema; the checks that need several keys or the robot (joint limits, obstacles,
trajectories) are momas.api.resolve's, and `scenario_file_error` names the key of their errors.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from momas.errors import InvalidInput, split_field
from momas.input_files import load_yaml, read_text_file
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario
from momas.schema import FIELDS, TaskRequest, deprecated_names, warn_renamed

# The file's nested spellings of schema fields: file key -> (field, what goes there). "x_mm" etc.: an
# element of the field's vector; "*": every other key of the nest, as a mapping.
FILE_SPELLINGS = {
    "base": {"x_mm": ("base", 0), "y_mm": ("base", 1), "theta": ("base", 2)},
    "faults": {"joints": ("broken_joints", None), "base": ("broken_base", None), "round": ("fault_round", None),
               "silent": ("silent_fault", None)},
    "trajectory": {"type": ("trajectory", None), "*": ("trajectory_params", None)},
}
# Deprecated keys of a nest, still read with a DeprecationWarning: nest -> {old key: key} (docs/cli.md, Vocabulary).
OLD_FILE_KEYS = {"faults": {"at_round": "round"}}
_NESTED = {field for nest in FILE_SPELLINGS.values() for field, _ in nest.values()}
KEYS = tuple(dict.fromkeys([*(f for f in FIELDS if f not in _NESTED or f in FILE_SPELLINGS), *FILE_SPELLINGS]))
_FILE_KEY = {field: f"{nest}.{key}" if key != "*" else nest
             for nest, spelling in FILE_SPELLINGS.items() for key, (field, index) in spelling.items() if index is None}


def load_scenario_file(path: str | Path) -> TaskRequest:
    """The task of a scenario file, each key checked against the task schema; InvalidInput names the
    file and the key."""
    source = str(path)
    data = load_yaml(read_text_file(path, "scenario_file"), source, given_by="scenario_file")

    def fail(key: str, why: str) -> InvalidInput:
        return InvalidInput(key, why).in_file(source, "scenario_file")

    if not isinstance(data, dict):
        raise fail("<top>", "must be a mapping of keys to values")
    unknown = [k for k in data if k not in KEYS and deprecated_names().get(k) not in KEYS]  # an old name warns
    if unknown:
        raise fail(str(unknown[0]), f"unknown key (allowed: {', '.join(KEYS)})")
    fields = {key: value for key, value in data.items() if key not in FILE_SPELLINGS}
    for nest in FILE_SPELLINGS:
        if nest in data:
            fields.update(_unnest(nest, data[nest], fail))
    number = fields.get("scenario")
    if number in THESIS_SCENARIOS and fields.get("target_mm") is not None:
        if tuple(fields["target_mm"]) != thesis_scenario(number).target_mm:
            raise fail("target_mm", f"differs from thesis scenario {number}'s; drop 'scenario' to give your own target")
        del fields["target_mm"]
    if fields.get("scenario") is None and fields.get("target_mm") is None:
        raise fail("target_mm", "missing (or give scenario: 1..5)")
    try:
        return TaskRequest(**fields)
    except InvalidInput as exc:
        raise scenario_file_error(source, exc) from None


def _unnest(nest: str, value: Any, fail) -> dict[str, Any]:
    """The schema fields of one nested key of a file (`base` may also be a list, as the field is)."""
    spelling = FILE_SPELLINGS[nest]
    if nest == "base" and isinstance(value, list):
        return {"base": value}
    if not isinstance(value, dict):
        raise fail(nest, f"must be a mapping with keys {', '.join(spelling)}")
    for old, key in OLD_FILE_KEYS.get(nest, {}).items():
        if old in value and key not in value:
            warn_renamed(f"{nest}.{old}", f"{nest}.{key}")
            value = {(key if k == old else k): v for k, v in value.items()}
    if nest == "trajectory" and "type" not in value:
        raise fail(nest, "must be a mapping with a type (line, zigzag, circle, sine) and parameters")
    bad = [k for k in value if k not in spelling and "*" not in spelling]
    if bad:
        raise fail(f"{nest}.{bad[0]}", f"unknown key (allowed: {', '.join(spelling)})")
    out: dict[str, Any] = {}
    for key, item in value.items():
        field, index = spelling.get(key, spelling.get("*"))
        if index is not None:  # an element of a vector: below
            continue
        if key in spelling:
            out[field] = item
        else:
            out.setdefault(field, {})[key] = item
    elements = sorted((index, key) for key, (_, index) in spelling.items() if index is not None)
    if elements:
        out[nest] = [value.get(key, 0.0) for _, key in elements]
    return out


def file_key(field: str) -> str:
    """The key of schema field `field` in a scenario file ("fault_round" -> "faults.round")."""
    return _FILE_KEY.get(field, field)


def scenario_file_error(source: str | Path, exc: InvalidInput) -> InvalidInput:
    """An error about a file's task as one naming the file and the file's key: its field re-rooted
    under the key ("fault_round" -> "faults.round", "obstacles[0].circle" unchanged), its text
    "scenario_file: PATH: faults.round: why"."""
    if exc.field is not None and not exc.within:  # a task field (not a key of a robot file the task names)
        root, rest = split_field(exc.field)
        exc = exc.replaced(field=rest.removeprefix(".") or None).under(file_key(root))
    return exc.in_file(str(source), "scenario_file")
