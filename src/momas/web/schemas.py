"""The JSON bodies of the web API; a task's are the task schema's names and units (mm, deg, joints from 1)."""

from __future__ import annotations

import dataclasses
import json
from typing import Annotated, Any, Literal

from fastapi.exceptions import RequestValidationError
from pydantic import AliasChoices, BaseModel, ConfigDict, Field, TypeAdapter, model_validator
from pydantic.dataclasses import dataclass

from momas.control.step_policies import STEP_POLICIES
from momas.experiments.fault_cases import FAULT_KEYS
from momas.experiments.sweep_options import CHOICES
from momas.experiments.vary import MAX_VARY_CHARS, VARIABLE_FIELDS
from momas.robot.catalog import BUILTIN_ROBOTS, DEFAULT_ROBOT
from momas.robot.timed_trajectory import MAX_SAMPLE_HZ, MIN_SAMPLE_HZ
from momas.scenarios import THESIS_SCENARIOS
from momas.limits import MAX_WEB_ROUNDS
from momas.optional import installed
from momas.schema import COMPAT_MODES, JSON_SCHEMA_DIALECT, Flag, Integer, Number, TaskRequest, _field, warn_renamed
from momas.sim import DEFAULT_ROBOT_BACKEND, ROBOT_BACKENDS


MAX_PACE_ROUNDS_PER_S = 100_000


@dataclass(frozen=True, config=ConfigDict(extra="forbid"))
class TaskBody(TaskRequest):
    """A task, as `momas run` takes it (the fields of momas.schema.TaskRequest, their names and
    units), plus how the web app runs it. The web API only takes built-in robots: it never reads a
    path named by a request."""

    robot: Literal[BUILTIN_ROBOTS] = Field(DEFAULT_ROBOT, description="a built-in robot (`momas robots` lists them)",
                                           examples=["planar3"])
    runtime: Literal["direct", "spade"] = Field("direct", description="how the agents are executed")
    max_rounds: Annotated[Integer, Field(ge=0, le=MAX_WEB_ROUNDS)] = _field(
        MAX_WEB_ROUNDS, f"round limit (a web task's: at most {MAX_WEB_ROUNDS}, its default; docs/limits.md)", 2000,
        unit="rounds", cli="--max-rounds", metavar="N", renamed=("max_rounds", "max_iterations"),
        old_cli=("--max-iterations",))
    pace_rounds_per_s: float | None = Field(
        None, gt=0, le=MAX_PACE_ROUNDS_PER_S,
        description="slow the run down to this many rounds per second to watch it (null: full speed)")
    paused: Flag = Field(False, description="start paused: held before its first round (its agents not asked yet) "
                                            "until POST .../resume, or one round per POST .../step")
    robot_backend: Literal[ROBOT_BACKENDS] = Field(
        DEFAULT_ROBOT_BACKEND, description="who executes the accepted moves: kinematic (exact), or the physics "
        "simulator mujoco or pybullet where installed (`momas run --robot-backend`; docs/robots.md)")
    timed_trajectory: Flag = Field(
        False, description="make a timed trajectory through the accepted states (`momas run --timed-trajectory`; "
        "with robot_backend mujoco also executed, its tracking error in the result): GET .../outputs/timed-trajectory.json")
    sample_hz: Annotated[Number, Field(ge=MIN_SAMPLE_HZ, le=MAX_SAMPLE_HZ)] | None = Field(
        None, description="the timed trajectory's sampling rate, Hz (null: "
        f"`momas run --sample-hz`'s default), {MIN_SAMPLE_HZ:g}..{MAX_SAMPLE_HZ:g}; only with timed_trajectory")
    rosbag: Flag = Field(False, description="make a ROS 2 bag (MCAP) of the run (`momas run --rosbag`): "
                                            "GET .../outputs/rosbag.zip, the bag folder zipped")

    def request(self) -> TaskRequest:
        """The task alone (checked further by momas.api.resolve)."""
        return TaskRequest(**{f.name: getattr(self, f.name) for f in dataclasses.fields(TaskRequest)})


_BODY = TypeAdapter(TaskBody)
TASK_BODY_SCHEMA = _BODY.json_schema()
# What a web task accepts (GET /api/schema/task-body: the page's defaults and ranges): the task
# schema of `momas schema --json` with a web task's fields (robot: built-ins only; max_rounds: at
# most MAX_WEB_ROUNDS, its default; runtime; pace_rounds_per_s; paused).
WEB_TASK_SCHEMA = {"$schema": JSON_SCHEMA_DIALECT, **TASK_BODY_SCHEMA, "title": "momas web task"}
# The robot backends installed here (the page offers only these; another is refused, 422).
TASK_BODY_SCHEMA["properties"]["robot_backend"]["x-installed"] = [
    backend for backend in ROBOT_BACKENDS if backend == DEFAULT_ROBOT_BACKEND or installed(backend)]


def parse_task_body(raw: bytes, content_type: str) -> TaskBody:
    """The TaskBody of a request's raw body (the checks FastAPI makes of a body parameter, for a
    route that validates in a worker thread): JSON when the content type says so (application/json,
    */*+json); InvalidInput naming the field, RequestValidationError for malformed JSON."""
    subtype = content_type.split(";")[0].strip().lower().partition("/")[2]
    if subtype != "json" and not subtype.endswith("+json"):
        return _BODY.validate_python(raw)  # not JSON: refused, naming the body
    try:
        data = json.loads(raw) if raw else None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        position = getattr(exc, "pos", getattr(exc, "start", 0))
        raise RequestValidationError([{"type": "json_invalid", "loc": ("body", position),
                                       "msg": "JSON decode error", "input": {}}]) from None
    return _BODY.validate_python(data)


def body_json(body: TaskBody, exclude_defaults: bool = False) -> dict:
    """The JSON of a task body (the request in GET /api/tasks, the bodies of GET /api/examples)."""
    return _BODY.dump_python(body, mode="json", exclude_defaults=exclude_defaults)


TASK_NUMBER = Field(..., description="the task's number on this server: 1, 2, ... in the order started (every tab shows it)")


class TaskCreated(BaseModel):
    id: str
    number: int = TASK_NUMBER


class TaskStatus(BaseModel):
    id: str
    state: Literal["running", "done", "failed"]
    status: str | None = Field(None, description="the supervisor's status once done (reached, stalled, stopped...)")
    error: str | None = Field(None, description="why the task failed (state failed)")
    round: int = Field(0, description="the Contract-Net round in progress")
    result: dict | None = Field(None, description="the JSON of `momas run --json`, when done")
    summary: str | None = Field(None, description="the summary `momas run` prints, when done")
    paused: bool = Field(False, description="a pause was asked (POST .../pause) and not resumed")
    held: bool = Field(False, description="paused and waiting at the round shown: the round count cannot change")
    pace_rounds_per_s: float | None = Field(None, description="the pace (null: full speed)")


class TaskControls(BaseModel):
    """The answer of a simulator control: the task's round and controls right after it."""

    id: str
    round: int = Field(..., description="the round in progress")
    paused: bool
    held: bool
    pace_rounds_per_s: float | None


class TaskSummary(BaseModel):
    """A task in the task list (GET /api/tasks, the live connection /api/live)."""

    id: str
    number: int = TASK_NUMBER
    state: Literal["running", "done", "failed"]
    status: str | None = None
    error: str | None = None
    round: int = Field(0, description="the Contract-Net round in progress (the result's `rounds` once done)")
    moves: int | None = Field(None, description="the moves made, once done (the result's `moves`; docs/cli.md)")
    error_mm: float | None = Field(None, description="the error now (mm; the result's once done)")
    initial_error_mm: float | None = Field(None, description="the error at round 0 (mm)")
    paused: bool = False
    held: bool = False
    pace_rounds_per_s: float | None = None
    created_s: float = Field(..., description="when it was started (Unix time, s)")
    request: dict = Field(..., description="the body it was started with (POST /api/tasks)")


class PaceBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    rounds_per_s: float | None = Field(..., gt=0, le=MAX_PACE_ROUNDS_PER_S, description="rounds per second (null: full speed)")


class FaultBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    part: str = Field(..., description="the part to break: joint1..jointn or base")
    silent: bool = Field(False, description="the robot does not report the fault (the agent keeps proposing)")


MAX_STEP_LIST_LENGTH = 100  # steps_set values in a request (5 distinct at most are run)


class SweepBody(BaseModel):
    """The options of a sweep (momas.experiments.sweep_options: the options of `momas sweep`); a
    field left out takes the CLI's default. Runs on the RobuTER/ULM, direct runtime."""

    model_config = ConfigDict(extra="forbid")

    @model_validator(mode="before")
    @classmethod
    def _warn_deprecated(cls, values: Any) -> Any:
        """max_iterations, the deprecated name of max_rounds, warns (docs/cli.md, Vocabulary)."""
        if isinstance(values, dict) and "max_iterations" in values:
            warn_renamed("max_iterations", "max_rounds")
        return values

    compat: Literal[COMPAT_MODES] | None = Field(None, description=CHOICES["compat"].help)
    scenarios: list[Literal[THESIS_SCENARIOS]] | None = Field(
        None, min_length=1, max_length=len(THESIS_SCENARIOS), description=CHOICES["scenarios"].help)
    faults: list[Literal[FAULT_KEYS]] | None = Field(None, min_length=1, max_length=len(FAULT_KEYS),
                                                     description=CHOICES["faults"].help)
    # The values are checked as `momas sweep --steps-set` checks them (plan_sweep: 1 to 5 distinct
    # values, a repeated one counted once), with its one-line refusal; the length bounds the body only.
    steps_set: list[float] | None = Field(None, max_length=MAX_STEP_LIST_LENGTH, description=CHOICES["steps_set"].help)
    step_policy: Literal[STEP_POLICIES] | None = Field(None, description=CHOICES["step_policy"].help)
    max_rounds: Annotated[Integer, Field(ge=0, le=MAX_WEB_ROUNDS)] | None = Field(
        None, validation_alias=AliasChoices("max_rounds", "max_iterations"), description=f"round limit per run (null: {MAX_WEB_ROUNDS}, a web task's cap and default; docs/limits.md)")
    # `momas sweep --vary`: the fields and their values, checked as the command line checks them
    # (momas.experiments.vary.check_vary: the task schema's validators); the lengths bound the body only.
    vary: dict[str, Annotated[list[Any], Field(min_length=1, max_length=MAX_VARY_CHARS // 2)]] | None = Field(
        None, max_length=len(VARIABLE_FIELDS), description="task fields and the values each takes in turn, "
        "the runs their product (`momas sweep --vary FIELD=V1,V2`): {\"step_policy\": [\"fixed\", \"exact\"], "
        "\"broken_joints\": [[], [3, 4]]}; docs/thesis.md, Sweeping any task field", examples=[{"step_policy": ["fixed", "exact"]}])


class SweepCreated(BaseModel):
    id: str


class ReportProgress(BaseModel):
    stage: str | None = Field(None, description="the part of the report being built; done at the end")
    step: int = Field(0, description="parts of the report built")
    steps: int = Field(0, description="parts of the report in all (0: not started)")


class SweepStatus(BaseModel):
    id: str
    state: Literal["running", "reporting", "done", "failed", "cancelled", "interrupted"]
    options: dict = Field({}, description="the options it was started with (SweepBody's fields)")
    created_s: float = Field(0.0, description="when it was started (Unix time, s)")
    done: int = Field(0, description="runs done")
    total: int = Field(0, description="runs in all")
    report_progress: ReportProgress = ReportProgress()
    figures: list[str] = []
    report: bool = False
    error: str | None = None
