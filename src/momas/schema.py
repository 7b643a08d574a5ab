"""The task schema: every field of a task declared once, with its type, unit, default, range, help and example.

`TaskRequest` is the one declaration. The other surfaces are derived from it or validated by it:
the CLI options of `momas run` (cli/task_options.py: option names, help, types), the web API body
(web/schemas.py `TaskBody` extends it with the web-only fields) and the form (it reads
GET /api/schema/task for its defaults), the scenario-file keys (scenario_files.py) and the sweep's
run specs (experiments/runs.py). `task_json_schema()` is the JSON Schema (draft 2020-12) printed by
`momas schema --json` and served by GET /api/schema/task.

Why a pydantic dataclass: the task stays what it was, a frozen dataclass (dataclasses.replace and
fields work, it pickles to sweep workers), while pydantic reads the same field declarations to
validate every construction and to write the JSON Schema, so the ranges exist once. Validation
here covers what one field says alone (types, finite numbers, counts, ranges, choices); the checks
that need several fields or the robot (joint limits and count, min_steps <= steps, fault timing
needs broken parts, trajectories, obstacles) stay in momas.api.resolve. Both raise InvalidInput
(field, why), with the field's name of this schema in `exc.field`; each surface renames it from
there (CLI: `--fault-round`, web: 422 with `loc`, scenario file: `faults.round`).

Surface units: lengths in mm, angles in deg, joints numbered from 1, headings in deg (the original
program's units with compat "thesis").
"""

from __future__ import annotations

import copy
import functools
import warnings
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from annotated_types import Len
from pydantic import AfterValidator, AliasChoices, ConfigDict, Field, Strict, TypeAdapter, ValidationError, model_validator
from pydantic.dataclasses import dataclass

from momas.control.obstacle_kinds import items_json_schema, kinds_text
from momas.control.step_policies import ADAPTING_POLICIES, STEP_POLICIES, policies_help
from momas.control.trajectory import TRAJECTORY_KINDS
from momas.errors import InvalidInput, shown
from momas.limits import (MAX_ANGLE_DEG, MAX_ESCAPES, MAX_JOINTS, MAX_LENGTH_MM, MAX_OBSTACLES, MAX_ROUNDS,
                          MAX_SEED)
from momas.robot.catalog import BUILTIN_ROBOTS, DEFAULT_ROBOT
from momas.scenarios import THESIS_SCENARIOS

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
DEFAULT_STEPS = (1.0, 5.0, 1.0)
DEFAULT_STEP_POLICY = "composed"  # normal mode's (compat thesis: "fixed"); measured in docs/performance.md
DEFAULT_TOLERANCE_MM = 1.0
DEFAULT_MAX_ROUNDS = 100_000
COMPAT_MODES = ("thesis",)
DEFAULT_MIN_STEPS = (1e-4, 1e-3, 1e-4)  # joint deg, translation mm, rotation deg: ~2 um at the effector
DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG = 5.0
DEFAULT_CLEARANCE_MM = 20.0

# Value types: numbers are finite (ints accepted), integers and booleans strict (no "1", no True for 1).
# Every number has a physical range (momas.limits, docs/limits.md): lengths (and the steps, whose
# units are mm and deg) within +-MAX_LENGTH_MM, angles within +-MAX_ANGLE_DEG.
Number = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Length = Annotated[float, Strict(), Field(allow_inf_nan=False, ge=-MAX_LENGTH_MM, le=MAX_LENGTH_MM)]
Angle = Annotated[float, Strict(), Field(allow_inf_nan=False, ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG)]
Positive = Annotated[float, Strict(), Field(allow_inf_nan=False, gt=0, le=MAX_LENGTH_MM)]
Integer = Annotated[int, Strict()]
Rounds = Annotated[Integer, Field(ge=0, le=MAX_ROUNDS)]
Flag = Annotated[bool, Strict()]
Triple = Annotated[tuple[Length, ...], Len(3, 3)]
AngleTriple = Annotated[tuple[Angle, ...], Len(3, 3)]
PositiveTriple = Annotated[tuple[Positive, ...], Len(3, 3)]


def _distinct(values: tuple) -> tuple:
    if len(set(values)) != len(values):
        raise ValueError("values must be distinct")
    return values


# A set written as a list: each value at most once (JSON Schema uniqueItems).
Distinct = (AfterValidator(_distinct), Field(json_schema_extra={"uniqueItems": True}))


def _field(default: Any, help: str, example: Any, *, unit: str | None = None, cli: str | None = None,
           metavar: str | None = None, renamed: tuple[str, ...] | None = None, old_cli: tuple[str, ...] = (),
           allowed: str | None = None, items: dict[str, Any] | None = None) -> Any:
    """A schema field: `help` (surface-neutral), one `example`, its `unit`, its CLI option (None: no
    option) with `metavar`; `renamed`: (the field's name, its deprecated names...), still accepted with
    a DeprecationWarning (x-deprecated-names); `old_cli`: its deprecated CLI options, still accepted with
    a warning (x-deprecated-cli-options); `allowed`: the allowed values in words where JSON Schema
    cannot say them (x-allowed); `items`: the JSON Schema of a list's items where the field's type
    leaves them open (their checks are elsewhere). The words: docs/cli.md, Vocabulary."""
    extra: dict[str, Any] = {}
    if items:
        extra["items"] = items
    if allowed:
        extra["x-allowed"] = allowed
    if unit:
        extra["x-unit"] = unit
    if cli:
        extra["x-cli-option"] = cli
    if metavar:
        extra["x-cli-metavar"] = metavar
    if renamed:
        extra["x-deprecated-names"] = list(renamed[1:])
    if old_cli:
        extra["x-deprecated-cli-options"] = list(old_cli)
    return Field(default, description=help, examples=[example], json_schema_extra=extra or None,
                 validation_alias=None if renamed is None else AliasChoices(*renamed))


@dataclass(frozen=True, config=ConfigDict(extra="forbid"))
class TaskRequest:
    """A task as the user states it, in surface units (mm, deg, joints from 1); the features beyond
    the thesis are all off by default. Example: TaskRequest(scenario=1, compat="thesis").

    Deprecated names, still accepted with a DeprecationWarning naming the new one (each property's
    x-deprecated-names; docs/cli.md, Vocabulary): the web API's before they carried their unit (target,
    joints, tolerance, target_orientation, orientation_weight), and the words before the vocabulary
    (max_iterations, fail_joints, fail_base, fault_at_round, joints_deg: joints_q is a joint value q in
    its joint's unit, deg or mm)."""

    scenario: Annotated[Integer, Field(ge=min(THESIS_SCENARIOS), le=max(THESIS_SCENARIOS))] | None = _field(
        None, "a thesis scenario: fills target, base and joints unless those are given", 2, cli="--scenario",
        metavar="N")
    target_mm: Triple | None = _field(
        None, "target X, Y, Z in the world frame (mm); give a scenario or a target", [-330, -630, 1080],
        unit="mm", cli="--target", metavar="X,Y,Z", renamed=("target_mm", "target"))
    base: Triple | None = _field(
        None, "initial base x, y (mm) and heading theta (deg; the thesis units with compat thesis); "
              "default 0,0,0 or the scenario's", [0, 0, 0], unit="mm, mm, deg", cli="--base", metavar="X,Y,THETA")
    joints_q: Annotated[tuple[Length, ...], Len(0, MAX_JOINTS)] | None = _field(
        None, "initial joints q1..qn, one per joint within its limits (deg; mm for prismatic joints); "
              "default all 0 or the scenario's", [0, 0, 0, 0, 0, 0], unit="deg; mm if prismatic",
        cli="--joints", metavar="Q1,...,Qn", renamed=("joints_q", "joints_deg", "joints"))
    steps: PositiveTriple = _field(
        DEFAULT_STEPS, "footsteps: joint (deg), base translation (mm), base rotation (deg); the exact and composed "
                       "policies size their own moves", [1, 5, 1],
        unit="deg, mm, deg", cli="--steps", metavar="J,T,R")
    broken_joints: Annotated[tuple[Annotated[Integer, Field(ge=1, le=MAX_JOINTS)], ...], *Distinct] = _field(
        (), "joints (numbered from 1) broken from the start: stuck at their angle", [3, 4], cli="--broken-joints",
        metavar="I[,J...]", renamed=("broken_joints", "fail_joints"), old_cli=("--fail-joints",))
    broken_base: Flag = _field(False, "the mobile base is broken: it stays where it is", True, cli="--broken-base",
                               renamed=("broken_base", "fail_base"), old_cli=("--fail-base",))
    compat: Literal[COMPAT_MODES] | None = _field(
        None, "thesis: reproduce the original program, its unit slip included (docs/spec.md section 8); "
              "not given: normal mode", "thesis", cli="--compat")
    tolerance_mm: Positive = _field(
        DEFAULT_TOLERANCE_MM, "the task is reached when the error is below this (mm)", 0.01, unit="mm",
        cli="--tolerance", metavar="MM", renamed=("tolerance_mm", "tolerance"))
    max_rounds: Rounds = _field(
        DEFAULT_MAX_ROUNDS, "round limit", 2000, unit="rounds", cli="--max-rounds", metavar="N",
        renamed=("max_rounds", "max_iterations"), old_cli=("--max-iterations",))
    robot: str = _field(
        DEFAULT_ROBOT, f"built-in robot ({', '.join(BUILTIN_ROBOTS)}), synthetic:N (a snake of N joints), or a "
                       "robot file (.yaml: DH/MDH rows or a urdf reference; .urdf: a fixed-base arm); "
                       f"at most {MAX_JOINTS} joints; `momas robots` lists them", "planar3", cli="--robot", metavar="NAME|PATH")
    step_policy: Literal[STEP_POLICIES] | None = _field(
        None, f"how the agents size their moves: {policies_help()}; not given: "
              f"{DEFAULT_STEP_POLICY} in normal mode, fixed with compat thesis", "halving",
        cli="--step-policy")
    min_steps: PositiveTriple | None = _field(
        None, f"smallest footsteps of {'/'.join(ADAPTING_POLICIES)}, each at most its step: joint (deg), translation "
              f"(mm), rotation (deg); default {','.join(f'{v:g}' for v in DEFAULT_MIN_STEPS)}",
        [0.001, 0.01, 0.001], unit="deg, mm, deg", cli="--min-steps", metavar="J,T,R")
    escapes: Annotated[Integer, Field(ge=0, le=MAX_ESCAPES)] = _field(
        0, "restarts from local minima (a perturbation, then back to the best minimum)", 4, cli="--escapes",
        metavar="N")
    seed: Annotated[Integer, Field(ge=0, le=MAX_SEED)] = _field(0, "seed of the escapes' perturbations", 7, cli="--seed",
                                                   metavar="N")
    fault_round: Annotated[Integer, Field(ge=1, le=MAX_ROUNDS)] | None = _field(
        None, "the parts of broken_joints/broken_base break when this round opens (not given: from the start)", 20,
        unit="round", cli="--fault-round", metavar="ROUND", renamed=("fault_round", "fault_at_round"),
        old_cli=("--fault-at",))
    silent_fault: Flag = _field(
        False, "the broken parts are not reported: the supervisor detects them from the state feedback", True,
        cli="--silent-fault")
    target_orientation_deg: AngleTriple | None = _field(
        None, "effector orientation target psi, theta, phi (deg; world frame, Euler z-x-z of docs/spec.md "
              "section 1); not given: position only", [0, 90, 0], unit="deg", cli="--target-orientation",
        metavar="PSI,THETA,PHI", renamed=("target_orientation_deg", "target_orientation"))
    orientation_weight_mm_per_deg: Positive = _field(
        DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG, "f_obj = norm of (position error, this x orientation error)", 2.5,
        unit="mm/deg", cli="--orientation-weight", metavar="MM_PER_DEG",
        renamed=("orientation_weight_mm_per_deg", "orientation_weight"))
    trajectory: Literal[TRAJECTORY_KINDS] | None = _field(
        None, "a moving target, starting from the target", "circle", cli="--trajectory")
    trajectory_params: dict[str, Any] | None = _field(
        None, f"parameters of the trajectory: centre (X,Y,Z mm), radius (> 0), amplitude (mm), speed (mm per "
              f"round), direction (X,Y,Z, not all 0), each within +-{MAX_LENGTH_MM:.0f}; period (rounds, in "
              f"1..{MAX_ROUNDS}), rounds (an integer in 1..{MAX_ROUNDS})", {"centre": [600, 0, 900], "radius": 200},
        unit="mm, rounds", cli="--trajectory-params", metavar="KEY=VALUE",
        allowed=f"a mapping: lengths within +-{MAX_LENGTH_MM:.0f}, period and rounds in 1..{MAX_ROUNDS}")
    obstacles: Annotated[tuple[Any, ...], Len(0, MAX_OBSTACLES)] = _field(
        (), f"obstacles (world frame, mm), at most {MAX_OBSTACLES}: on the floor (2-D, for the base) {kinds_text(2)}; "
            f"in space (3-D, for every body of the robot) {kinds_text(3)}",
        [{"circle": {"centre_mm": [2000, 0], "radius_mm": 300}}], unit="mm", items=items_json_schema())
    clearance_mm: Annotated[Number, Field(ge=0, le=1000)] = _field(
        DEFAULT_CLEARANCE_MM, "with 3-D obstacles: no move may bring the robot closer than this to one (mm)", 20,
        unit="mm", cli="--clearance-mm", metavar="MM")

    @model_validator(mode="wrap")
    @classmethod
    def _one_line_errors(cls, values: Any, handler: Any) -> Any:
        """Every construction is validated; the first problem becomes InvalidInput("field", "why"). A
        deprecated name given warns (DeprecationWarning), naming the field's name."""
        warn_deprecated_names(getattr(values, "kwargs", values), cls)
        try:
            return handler(values)
        except ValidationError as exc:
            raise input_error(exc.errors()[0], cls) from None


FIELDS: tuple[str, ...] = tuple(TaskRequest.__dataclass_fields__)


def deprecated_names(model: type = TaskRequest) -> dict[str, str]:
    """Each deprecated name of a field of `model` -> the field's name ("target" -> "target_mm")."""
    return {old: name for name, prop in _json_schema(model)["properties"].items()
            for old in prop.get("x-deprecated-names", ())}


def warn_deprecated_names(given: Any, model: type = TaskRequest) -> None:
    """One DeprecationWarning per deprecated name among the keys of `given` (a mapping; anything else
    is left alone), naming the new one; attributed to the caller of the construction."""
    if isinstance(given, Mapping):
        renamed = deprecated_names(model)
        for key in given:
            if key in renamed:
                warn_renamed(key, renamed[key], stacklevel=5)


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """The DeprecationWarning of a deprecated name `old` given for `new` (docs/cli.md, Vocabulary);
    `stacklevel` as warnings.warn's, counted from the caller of this function (3: its caller's caller)."""
    warnings.warn(f"{old} is deprecated: use {new} (docs/cli.md, Vocabulary)", DeprecationWarning,
                  stacklevel=stacklevel)


def canonical_name(name: str, model: type = TaskRequest) -> str:
    """The field's name of `name`, a field's name or a deprecated one (this one warns)."""
    new = deprecated_names(model).get(name)
    if new is None:
        return name
    warn_renamed(name, new)
    return new


def default_of(name: str) -> Any:
    """The default of field `name` (pydantic's, not the dataclass field's: that one is a FieldInfo)."""
    return TaskRequest.__pydantic_fields__[name].get_default(call_default_factory=True)


def task_json_schema() -> dict[str, Any]:
    """The task schema as JSON Schema draft 2020-12 (`momas schema --json`, GET /api/schema/task)."""
    return copy.deepcopy(_json_schema(TaskRequest))


@functools.cache
def _json_schema(model: type) -> dict[str, Any]:
    schema = TypeAdapter(model).json_schema()
    schema["title"] = "momas task"
    return {"$schema": JSON_SCHEMA_DIALECT, **schema}


def properties() -> dict[str, dict[str, Any]]:
    """The JSON Schema property of each field, by field name (do not modify)."""
    return _json_schema(TaskRequest)["properties"]


def cli_option(name: str) -> str | None:
    """The `momas run` option of field `name` ("fault_round" -> "--fault-round"), None if it has none."""
    return properties().get(name, {}).get("x-cli-option")


def value_schema(prop: Mapping[str, Any]) -> Mapping[str, Any]:
    """The schema of a property's value without its null alternative."""
    choices = [s for s in prop.get("anyOf", ()) if s.get("type") != "null"]
    return choices[0] if len(choices) == 1 else prop


def allowed_text(prop: Mapping[str, Any]) -> str:
    """The allowed values of a JSON Schema property in words: "an integer in 1..5", "3 numbers > 0"."""
    if "x-allowed" in prop:
        return prop["x-allowed"]
    value = value_schema(prop)
    choices = value.get("enum") or ([value["const"]] if "const" in value else None)
    if choices:
        return "one of " + ", ".join(map(str, choices))
    kind = value.get("type")
    if kind == "array":
        items = value.get("items", {})
        count = value.get("minItems") if value.get("minItems") == value.get("maxItems") else None
        most = f" of at most {value['maxItems']}" if not count and "maxItems" in value else ""
        noun = {"number": " finite numbers", "integer": " integers"}.get(items.get("type"), " items" if most else "")
        distinct = ", each at most once" if value.get("uniqueItems") else ""
        return (f"{count or 'a list'}{most}{' of' if not count and noun and not most else ''}{noun}"
                f"{_bounds(items)}{distinct}")
    if kind in ("integer", "number"):
        low, high = value.get("minimum"), value.get("maximum")
        noun = "an integer" if kind == "integer" else "a finite number"
        return f"{noun} in {low}..{high}" if low is not None and high is not None else noun + _bounds(value)
    return {"boolean": "true or false", "object": "a mapping", "string": "a string"}.get(kind, "a value")


def _bounds(value: Mapping[str, Any]) -> str:
    marks = (("exclusiveMinimum", ">"), ("minimum", ">="), ("exclusiveMaximum", "<"), ("maximum", "<="))
    return " and".join(f" {mark} {value[key]:g}" for key, mark in marks if key in value)


def input_error(error: Mapping[str, Any], model: type = TaskRequest) -> InvalidInput:
    """The InvalidInput ("field: why", one line) of a pydantic error on `model` (TaskRequest or an
    extension of it), `allowed` the field's allowed values (allowed_text; the fields, for an unknown one)."""
    props = _json_schema(model)["properties"]
    new_name = deprecated_names(model)
    loc = error.get("loc") or ("<body>",)
    name = new_name.get(str(loc[0]), str(loc[0]))
    got = shown(error.get("input"))
    if error["type"] in ("unexpected_keyword_argument", "extra_forbidden"):
        return InvalidInput(name, f"unknown field (allowed: {', '.join(props)})", ", ".join(props))
    prop = props.get(name)
    if prop is None:
        return InvalidInput(name, error["msg"])
    allowed = allowed_text(prop)
    why = f"must be {allowed}"
    if "x-unit" in prop:
        why += f" ({prop['x-unit']})"
    if error["type"] in ("too_short", "too_long") and hasattr(error.get("input"), "__len__"):
        return InvalidInput(name, f"{why}, got {len(error['input'])}", allowed)
    place = f" (value {int(loc[1]) + 1})" if len(loc) > 1 and isinstance(loc[1], int) else ""
    return InvalidInput(name, f"{why}, got {got}{place}", allowed)

