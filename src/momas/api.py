"""The public API: describe a task in surface units, run it, read the result.

Surface units (CLI, JSON, web API): lengths in mm, joint angles in deg, joints numbered from 1,
headings in deg (or in the original program's units with compat="thesis"). Example:

    >>> from momas.api import TaskRequest, run_task
    >>> result = run_task(TaskRequest(scenario=1, compat="thesis"))
    >>> result.status, result.iterations
    ('reached', 75)
"""

from __future__ import annotations

import math
import uuid
from dataclasses import dataclass
from typing import Any

from momas.control.agents import BaseAgent, JointAgent
from momas.control.modes import mode_named
from momas.control.moves import Footsteps
from momas.control.supervisor import Supervisor
from momas.control.task import Task, TaskResult
from momas.errors import InvalidInput
from momas.robot.incremental import IncrementalKinematics
from momas.robot.kinematics import arm_transform, euler_angles_rad
from momas.robot.model import RobotModel, load_robot
from momas.robot.state import RobotState
from momas.runtime import runner
from momas.runtime.direct import run_direct
from momas.runtime.options import RuntimeOptions, check_deadline_ms
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario

DEFAULT_STEPS = (1.0, 5.0, 1.0)
DEFAULT_TOLERANCE_MM = 1.0
DEFAULT_MAX_ITERATIONS = 100_000
COMPAT_MODES = ("thesis",)


@dataclass(frozen=True)
class TaskRequest:
    """A task as the user states it (the CLI's and the web API's names and units).

    scenario: a thesis scenario 1..5 (fills target, base and joints unless those are given);
    target_mm: (x, y, z) world frame; base: (x_mm, y_mm, theta) with theta in deg (thesis units in
    compat mode); joints_deg: one angle per joint; steps: (joint deg, base translation mm, base
    rotation deg or thesis units); fail_joints: joint numbers from 1; compat: None or "thesis".
    """

    scenario: int | None = None
    target_mm: tuple[float, ...] | None = None
    base: tuple[float, ...] | None = None
    joints_deg: tuple[float, ...] | None = None
    steps: tuple[float, ...] = DEFAULT_STEPS
    fail_joints: tuple[int, ...] = ()
    fail_base: bool = False
    compat: str | None = None
    tolerance_mm: float = DEFAULT_TOLERANCE_MM
    max_iterations: int = DEFAULT_MAX_ITERATIONS
    robot: str = "robuter_ulm"


def resolve(request: TaskRequest) -> Task:
    """Validate `request` and convert it to internal units; raises InvalidInput naming the field."""
    if request.compat not in (None, *COMPAT_MODES):
        raise InvalidInput(f"compat: must be one of {', '.join(COMPAT_MODES)}, got {request.compat!r}")
    mode = mode_named(request.compat)
    model = mode.robot(load_robot(request.robot))
    n = model.n_joints

    target, base, joints = request.target_mm, request.base, request.joints_deg
    if request.scenario is not None:
        if request.target_mm is not None:
            raise InvalidInput("scenario: give either a scenario or a target, not both")
        if not isinstance(request.scenario, int) or request.scenario not in THESIS_SCENARIOS:
            raise InvalidInput(f"scenario: must be one of 1..5, got {request.scenario!r}")
        scenario = thesis_scenario(request.scenario)
        target = scenario.target_mm
        base = base if base is not None else scenario.base
        joints = joints if joints is not None else scenario.joints_deg
    elif target is None:
        raise InvalidInput("target: give a scenario (1..5) or a target X,Y,Z in mm")
    target = _numbers("target", target, 3)
    base = _numbers("base", base if base is not None else (0.0, 0.0, 0.0), 3)
    joints = _numbers("joints", joints if joints is not None else (0.0,) * n, n)
    steps = _numbers("steps", request.steps, 3)
    for name, value in zip(("joint", "base translation", "base rotation"), steps):
        if value <= 0:
            raise InvalidInput(f"steps: the {name} step must be > 0, got {value:g}")
    for k, (q, spec) in enumerate(zip(joints, model.joints)):
        lo, hi = math.degrees(spec.min_rad), math.degrees(spec.max_rad)
        if not lo - 1e-9 <= q <= hi + 1e-9:
            raise InvalidInput(f"joints: q{k + 1} = {q:g} deg is outside its limits [{lo:g}, {hi:g}] deg")
    failed = set()
    for j in request.fail_joints:
        if isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= n:
            raise InvalidInput(f"fail_joints: joint numbers must be integers in 1..{n}, got {j!r}")
        failed.add(j - 1)
    tolerance = _numbers("tolerance", (request.tolerance_mm,), 1)[0]
    if tolerance <= 0:
        raise InvalidInput(f"tolerance: must be > 0 mm, got {tolerance:g}")
    if isinstance(request.max_iterations, bool) or not isinstance(request.max_iterations, int) \
            or request.max_iterations < 0:
        raise InvalidInput(f"max_iterations: must be an integer >= 0, got {request.max_iterations!r}")
    return Task(
        model=model,
        target_mm=target,
        initial=RobotState(base[0], base[1], mode.heading_to_rad(base[2]),
                           tuple(math.radians(q) for q in joints)),
        steps=Footsteps(math.radians(steps[0]), steps[1], mode.heading_to_rad(steps[2])),
        steps_given=steps,
        failed_joints=frozenset(failed),
        base_failed=bool(request.fail_base),
        tolerance_mm=tolerance,
        max_rounds=request.max_iterations,
        mode=mode,
        scenario=request.scenario,
    )


def _numbers(field_name: str, values: Any, count: int) -> tuple[float, ...]:
    try:
        values = tuple(values)
    except TypeError:
        raise InvalidInput(f"{field_name}: expected {count} numbers") from None
    if len(values) != count:
        raise InvalidInput(f"{field_name}: expected {count} numbers, got {len(values)}")
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InvalidInput(f"{field_name}: values must be finite numbers, got {v!r}")
        out.append(float(v))
    return tuple(out)


def build_agents(task: Task) -> tuple[Supervisor, list]:
    """The supervisor and the contractors (joint1..jointn, base) of `task`, sharing one kinematics."""
    kinematics = IncrementalKinematics(task.model)
    contractors: list = [JointAgent(j, spec, kinematics, task.steps) for j, spec in enumerate(task.model.joints)]
    contractors.append(BaseAgent(kinematics, task.steps))
    roster = tuple(agent.name for agent in contractors)
    supervisor = Supervisor(task, roster, kinematics, conversation_id=f"task-{uuid.uuid4().hex[:12]}")
    return supervisor, contractors


def run_task(request: TaskRequest | Task, runtime: str = "direct", observer=None,
             options: RuntimeOptions | None = None) -> TaskResult:
    """Run one task to its end on the given runtime ("direct" or "spade") and return its result.

    observer(message) sees every ACL message once (a sniffer); options: the deadline and the XMPP
    server of the spade runtime (momas.runtime.options.RuntimeOptions).
    """
    task = resolve(request) if isinstance(request, TaskRequest) else request
    options = options or RuntimeOptions()
    check_deadline_ms(options.deadline_ms)
    if runtime != "direct":
        return runner(runtime)(task, observer, options)
    if options.xmpp is not None or options.remote_agents:
        raise InvalidInput("xmpp: an XMPP server is only used with the spade runtime")
    supervisor, contractors = build_agents(task)
    run_direct(supervisor, contractors, observer)
    return supervisor.result(runtime)


def result_json(result: TaskResult) -> dict[str, Any]:
    """The result as the JSON object of `momas run --json` (floats unrounded)."""
    task, final = result.task, result.final
    key = final.state_key
    psi, theta, phi = euler_angles_rad(arm_transform(task.model, key[3:]))
    return {
        "scenario": task.scenario,
        "status": result.status,
        "iterations": result.iterations,
        "rounds": result.rounds,
        "moves": result.moves,
        "error_mm": final.error_mm,
        "joints_deg": [math.degrees(q) for q in key[3:]],
        "base": {"x_mm": key[0], "y_mm": key[1], "theta": task.mode.heading_from_rad(key[2]),
                 "theta_unit": task.mode.theta_unit},
        "effector_mm": list(final.effector_mm),
        "effector_orientation_deg": [math.degrees(psi), math.degrees(theta), math.degrees(phi)],
        "target_mm": list(task.target_mm),
        "initial_error_mm": result.initial_error_mm,
        "steps": list(task.steps_given),
        "tolerance_mm": task.tolerance_mm,
        "faults": {"joints": sorted(j + 1 for j in task.failed_joints), "base": task.base_failed},
        "runtime": result.runtime,
        "compat": task.mode.compat,
        "robot": task.model.name,
    }
