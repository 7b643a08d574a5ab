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
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from momas.control.agents import BaseAgent, JointAgent
from momas.control.modes import mode_named
from momas.control.moves import Footsteps
from momas.control.step_policy import STEP_POLICIES
from momas.control.supervisor import Supervisor
from momas.control.obstacles import parse_obstacles
from momas.control.system_agents import system_agents
from momas.control.trajectory import parse_trajectory
from momas.control.task import Task, TaskResult
from momas.errors import InvalidInput
from momas.result import result_json  # noqa: F401 (momas.api.result_json: the public API)
from momas.robot.incremental import IncrementalKinematics, rotation_from_euler_rad
from momas.robot.catalog import DEFAULT_ROBOT, load_robot
from momas.robot.model import RobotModel
from momas.robot.state import RobotState
from momas.runtime import runner
from momas.runtime.direct import run_direct
from momas.runtime.options import RuntimeOptions, check_options
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario
from momas.sim import DEFAULT_ROBOT_BACKEND, make_robot

DEFAULT_STEPS = (1.0, 5.0, 1.0)
DEFAULT_TOLERANCE_MM = 1.0
DEFAULT_MAX_ITERATIONS = 100_000
COMPAT_MODES = ("thesis",)
DEFAULT_MIN_STEPS = (1e-4, 1e-3, 1e-4)  # joint deg, translation mm, rotation deg: ~2 um at the effector
DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG = 5.0


@dataclass(frozen=True)
class TaskRequest:
    """A task as the user states it (the CLI's and the web API's names and units).

    scenario: a thesis scenario 1..5 (fills target, base and joints unless those are given);
    target_mm: (x, y, z) world frame; base: (x_mm, y_mm, theta) with theta in deg (thesis units in
    compat mode); joints_deg: one angle per joint; steps: (joint deg, base translation mm, base
    rotation deg or thesis units); fail_joints: joint numbers from 1; compat: None or "thesis".

    Beyond the thesis (all off by default): step_policy "fixed" | "halving" | "fuzzy" | "adaptive" with
    min_steps (J deg, T mm, R deg); escapes (restarts from local minima, seeded by seed);
    fault_at_round (the faults above happen when that round opens) and silent_fault (not reported:
    the supervisor must notice); target_orientation_deg (psi, theta, phi: world frame, Euler z-x-z
    of SYSTEM.md section 1) with orientation_weight_mm_per_deg; trajectory (one of line, zigzag,
    circle, sine) with trajectory_params (control/trajectory.py: centre, radius, amplitude,
    period, speed, direction, rounds).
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
    robot: str = DEFAULT_ROBOT
    step_policy: str = "fixed"
    min_steps: tuple[float, ...] | None = None
    escapes: int = 0
    seed: int = 0
    fault_at_round: int | None = None
    silent_fault: bool = False
    target_orientation_deg: tuple[float, ...] | None = None
    orientation_weight_mm_per_deg: float = DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG
    trajectory: str | None = None
    trajectory_params: Mapping[str, Any] | None = None
    obstacles: tuple[Mapping[str, Any], ...] = ()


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
        joints = joints if joints is not None else _scenario_joints(scenario, model)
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
        lo, hi, unit = spec.to_surface(spec.lower), spec.to_surface(spec.upper), spec.surface_unit
        if not lo - 1e-9 <= q <= hi + 1e-9:
            raise InvalidInput(f"joints: q{k + 1} = {q:g} {unit} is outside its limits [{lo:g}, {hi:g}] {unit}")
    if request.fail_base and not model.base.mobile:
        raise InvalidInput(f"fail_base: robot {model.name} has a fixed base (no base agent)")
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
    extras = _resolve_extras(request, mode, steps, bool(failed) or bool(request.fail_base), target,
                             model.prismatic_joints)
    return Task(
        model=model,
        target_mm=target,
        initial=RobotState(base[0], base[1], mode.heading_to_rad(base[2]),
                           tuple(spec.from_surface(q) for q, spec in zip(joints, model.joints))),
        steps=Footsteps(math.radians(steps[0]), steps[1], mode.heading_to_rad(steps[2]), model.prismatic_joints),
        steps_given=steps,
        failed_joints=frozenset(failed),
        base_failed=bool(request.fail_base),
        tolerance_mm=tolerance,
        max_rounds=request.max_iterations,
        mode=mode,
        scenario=request.scenario,
        **extras,
    )


def _scenario_joints(scenario, model: RobotModel) -> tuple[float, ...]:
    """A thesis scenario's initial joints (written for the 6-joint RobuTER/ULM) on `model`.

    The home configuration (all zero) carries over to any robot; other configurations only to a
    robot with as many joints."""
    if len(scenario.joints_deg) == model.n_joints:
        return scenario.joints_deg
    if not any(scenario.joints_deg):
        return (0.0,) * model.n_joints
    raise InvalidInput(f"joints: scenario {scenario.number}'s initial joints are for 6 joints; robot "
                       f"{model.name} has {model.n_joints}: give --joints")


def _integer(field_name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InvalidInput(f"{field_name}: must be an integer >= {low}, got {value!r}")
    return value


def _resolve_extras(request: TaskRequest, mode, steps: tuple[float, ...], has_faults: bool,
                    target: tuple[float, ...], prismatic: frozenset[int]) -> dict[str, Any]:
    """The Task fields of the features beyond the thesis, validated (InvalidInput names the field)."""
    if request.step_policy not in STEP_POLICIES:
        raise InvalidInput(f"step_policy: must be one of {', '.join(STEP_POLICIES)}, got {request.step_policy!r}")
    extras: dict[str, Any] = {"step_policy": request.step_policy,
                              "escapes": _integer("escapes", request.escapes, 0),
                              "seed": _integer("seed", request.seed, 0)}
    if request.step_policy != "fixed" or request.min_steps is not None:
        minimum = _numbers("min_steps", request.min_steps if request.min_steps is not None else DEFAULT_MIN_STEPS, 3)
        for name, low, high in zip(("joint", "base translation", "base rotation"), minimum, steps):
            if not 0 < low <= high:
                raise InvalidInput(f"min_steps: the {name} step must be in (0, {high:g}] (the step), got {low:g}")
        extras["min_steps"] = Footsteps(math.radians(minimum[0]), minimum[1], mode.heading_to_rad(minimum[2]),
                                        prismatic)
    if request.fault_at_round is not None or request.silent_fault:
        if not has_faults:
            raise InvalidInput("fault_at_round: name the broken parts with fail_joints and/or fail_base")
        if request.fault_at_round is not None:
            extras["fault_round"] = _integer("fault_at_round", request.fault_at_round, 1)
        extras["silent_fault"] = bool(request.silent_fault)
    if request.target_orientation_deg is not None:
        orientation = _numbers("target_orientation", request.target_orientation_deg, 3)
        weight = _numbers("orientation_weight", (request.orientation_weight_mm_per_deg,), 1)[0]
        if weight <= 0:
            raise InvalidInput(f"orientation_weight: must be > 0 mm per deg, got {weight:g}")
        extras.update(target_orientation_deg=orientation, orientation_weight_mm_per_deg=weight,
                      target_rotation=rotation_from_euler_rad(*(math.radians(a) for a in orientation)))
    if request.trajectory is not None:
        extras["trajectory"] = parse_trajectory(request.trajectory, dict(request.trajectory_params or {}), target)
    elif request.trajectory_params:
        raise InvalidInput("trajectory_params: give a trajectory (line, zigzag, circle, sine) too")
    if request.obstacles:
        extras["obstacles"] = parse_obstacles(list(request.obstacles))
    return extras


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


def build_agents(task: Task, robot=None) -> tuple[Supervisor, list]:
    """The supervisor and the contractors (joint1..jointn, and base unless the base is fixed) of
    `task`, sharing one kinematics. `robot`: the robot that executes the accepted moves (default:
    the kinematic virtual robot; see momas.sim for simulator backends)."""
    kinematics = IncrementalKinematics(task.model)
    contractors: list = [JointAgent(j, spec, kinematics, task.steps) for j, spec in enumerate(task.model.joints)]
    if task.model.base.mobile:
        contractors.append(BaseAgent(kinematics, task.steps))
    roster = tuple(agent.name for agent in contractors)
    supervisor = Supervisor(task, roster, kinematics, conversation_id=f"task-{uuid.uuid4().hex[:12]}", robot=robot)
    contractors.extend(system_agents(task))  # not contractors: outside the roster
    return supervisor, contractors


def run_task(request: TaskRequest | Task, runtime: str = "direct", observer=None,
             options: RuntimeOptions | None = None, robot_backend: str = DEFAULT_ROBOT_BACKEND) -> TaskResult:
    """Run one task to its end on the given runtime ("direct" or "spade") and return its result.

    observer(message) sees every ACL message once (a sniffer); options: the deadline and the XMPP
    server of the spade runtime (momas.runtime.options.RuntimeOptions); robot_backend: who executes
    the accepted moves: "kinematic" (exact), "mujoco" or "pybullet" (a physics simulator; see
    momas.sim).
    """
    task = resolve(request) if isinstance(request, TaskRequest) else request
    options = options or RuntimeOptions()
    check_options(options)
    if runtime == "direct" and (options.xmpp is not None or options.remote_agents):
        raise InvalidInput("xmpp: an XMPP server is only used with the spade runtime")
    run_on_runtime = _run_direct if runtime == "direct" else runner(runtime)
    robot = make_robot(robot_backend, task)
    try:
        result = run_on_runtime(task, observer, options, robot)
        if robot is not None:
            result.robot_backend, result.simulator = robot_backend, robot.report()
    finally:
        if robot is not None:
            robot.close()
    return result


def _run_direct(task: Task, observer, options: RuntimeOptions, robot) -> TaskResult:
    supervisor, contractors = build_agents(task, robot)
    run_direct(supervisor, contractors, observer)
    return supervisor.result("direct")
