"""The JSON bodies of the web API, with the command line's names and units (mm, deg, joints from 1)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from momas.api import DEFAULT_MAX_ITERATIONS, DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG, DEFAULT_STEPS, DEFAULT_TOLERANCE_MM
from momas.api import TaskRequest
from momas.robot.catalog import BUILTIN_ROBOTS, DEFAULT_ROBOT

class TaskBody(BaseModel):
    """A task, as `momas run` takes it: a thesis scenario, or a target with an initial situation."""

    model_config = ConfigDict(extra="forbid")

    scenario: int | None = Field(None, description="thesis scenario 1..5 (fills target, base and joints)")
    target: list[float] | None = Field(None, description="target X, Y, Z in the world frame (mm)")
    base: list[float] | None = Field(None, description="initial base x, y (mm), heading (deg; thesis units with compat)")
    joints: list[float] | None = Field(None, description="initial joint angles q1..qn (deg; mm for prismatic joints)")
    steps: list[float] = Field(list(DEFAULT_STEPS), description="footsteps: joint (deg), base translation (mm), base rotation (deg)")
    fail_joints: list[int] = Field([], description="joints (numbered from 1) broken from the start")
    fail_base: bool = Field(False, description="the mobile base is broken from the start")
    compat: Literal["thesis"] | None = Field(None, description='"thesis": reproduce the original program')
    tolerance: float = Field(DEFAULT_TOLERANCE_MM, description="the task is reached below this error (mm)")
    max_iterations: int = Field(DEFAULT_MAX_ITERATIONS, description="round limit")
    runtime: Literal["direct", "spade"] = Field("direct", description="how the agents are executed")
    pace_rounds_per_s: float | None = Field(
        None, gt=0, le=100_000,
        description="slow the run down to this many rounds per second to watch it (null: full speed; direct runtime)")
    # The robot: built-ins only (the web API never reads a path named by a request).
    robot: Literal[BUILTIN_ROBOTS] = Field(DEFAULT_ROBOT, description="a built-in robot (`momas robots` lists them)")
    # Beyond the thesis (all off by default); validated by momas.api.resolve, errors name the field.
    step_policy: str = Field("fixed", description="footsteps: fixed (the thesis), halving, fuzzy or adaptive")
    min_steps: list[float] | None = Field(
        None, description="smallest footsteps of halving/fuzzy/adaptive: J (deg), T (mm), R (deg)")
    escapes: int = Field(0, description="restarts from local minima")
    seed: int = Field(0, description="seed of the escapes' perturbations")
    fault_at_round: int | None = Field(None, description="the parts of fail_joints/fail_base break when this round opens")
    silent_fault: bool = Field(False, description="the broken parts are not reported: the supervisor must notice")
    target_orientation: list[float] | None = Field(
        None, description="effector orientation target psi, theta, phi (deg; world frame, Euler z-x-z)")
    orientation_weight: float = Field(DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG,
                                      description="mm of error per deg of orientation error in f_obj")
    trajectory: str | None = Field(None, description="a moving target starting from the target: line, zigzag, circle, sine")
    trajectory_params: dict[str, Any] | None = Field(
        None, description='e.g. {"radius": 200, "centre": [0, 0, 900]}: centre, radius, amplitude, period, speed '
                          '(mm per round), direction, rounds')
    obstacles: list[dict[str, Any]] | None = Field(
        None, description='2-D obstacles on the floor (world frame, mm), as a scenario file\'s `obstacles`: '
                          '[{"circle": {"centre_mm": [2000, 0], "radius_mm": 300}}, '
                          '{"polygon": {"points_mm": [[1000, 500], [1500, 500], [1500, 900]]}}]')

    def request(self) -> TaskRequest:
        """The API request (validated further by momas.api.resolve)."""
        return TaskRequest(
            scenario=self.scenario,
            target_mm=None if self.target is None else tuple(self.target),
            base=None if self.base is None else tuple(self.base),
            joints_deg=None if self.joints is None else tuple(self.joints),
            steps=tuple(self.steps),
            fail_joints=tuple(self.fail_joints),
            fail_base=self.fail_base,
            compat=self.compat,
            tolerance_mm=self.tolerance,
            max_iterations=self.max_iterations,
            robot=self.robot,
            step_policy=self.step_policy,
            min_steps=None if self.min_steps is None else tuple(self.min_steps),
            escapes=self.escapes,
            seed=self.seed,
            fault_at_round=self.fault_at_round,
            silent_fault=self.silent_fault,
            target_orientation_deg=None if self.target_orientation is None else tuple(self.target_orientation),
            orientation_weight_mm_per_deg=self.orientation_weight,
            trajectory=self.trajectory,
            trajectory_params=self.trajectory_params,
            obstacles=tuple(self.obstacles or ()),
        )


class TaskCreated(BaseModel):
    id: str


class TaskStatus(BaseModel):
    id: str
    state: Literal["running", "done", "failed"]
    status: str | None = Field(None, description="the supervisor's status once done (reached, stalled, stopped...)")
    error: str | None = Field(None, description="why the task failed (state failed)")
    round: int = Field(0, description="the Contract-Net round in progress")
    result: dict | None = Field(None, description="the JSON of `momas run --json`, when done")
    summary: str | None = Field(None, description="the summary `momas run` prints, when done")


class FaultBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    part: str = Field(..., description="the part to break: joint1..jointn or base")
    silent: bool = Field(False, description="the robot does not report the fault (the agent keeps proposing)")


class SweepCreated(BaseModel):
    id: str


class SweepStatus(BaseModel):
    id: str
    state: Literal["running", "reporting", "done", "failed"]
    done: int = 0
    total: int = 0
    figures: list[str] = []
    report: bool = False
    error: str | None = None
