"""The public API: describe a task in surface units, run it, read the result.

Surface units (CLI, JSON, web API): lengths in mm, joint angles in deg, joints numbered from 1,
headings in deg (or in the original program's units with compat="thesis"). Example:

    >>> from momas.api import TaskRequest, run_task
    >>> result = run_task(TaskRequest(scenario=1, compat="thesis"))
    >>> result.status, result.iterations
    ('reached', 75)
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Iterable
from typing import Any

from momas.control.modes import mode_named
from momas.control.moves import Footsteps
from momas.control.collision import task_checker
from momas.control.obstacle_kinds import Obstacle, parse_obstacles
from momas.control.obstacles import covering_start
from momas.control.task_agents import build_agents  # noqa: F401 (momas.api.build_agents: the public API)
from momas.control.trajectory import parse_trajectory
from momas.control.task import Task, TaskResult
from momas.control.trace_log import TraceLog
from momas.errors import InvalidInput
from momas.outputs import OutputRun, OutputSink
from momas.result import result_json  # noqa: F401 (momas.api.result_json: the public API)
from momas.robot.incremental import rotation_from_euler_rad
from momas.robot.catalog import load_robot
from momas.robot.model import RobotModel
from momas.robot.state import RobotState
from momas.runtime import runner
from momas.runtime.options import RuntimeOptions, check_options
from momas.runtime.run_control import RunControl
from momas.scenarios import thesis_scenario
from momas.schema import (COMPAT_MODES, DEFAULT_MAX_ROUNDS, DEFAULT_MIN_STEPS,  # noqa: F401 (re-exported)
                          DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG, DEFAULT_STEP_POLICY, DEFAULT_STEPS, DEFAULT_TOLERANCE_MM,
                          TaskRequest)
from momas.sim import DEFAULT_ROBOT_BACKEND, make_robot


def resolve(request: TaskRequest, robot: RobotModel | None = None) -> Task:
    """Check what `request`'s fields say together and convert it to internal units.

    Each field alone was checked when the request was made (momas.schema); the checks here need
    several fields or the robot. `robot`: the model of `request.robot` already loaded (a sweep's
    worker on another host gets it as a document, momas.robot.document); None: load it. Raises
    InvalidInput naming the field."""
    mode = mode_named(request.compat)
    model = mode.robot(robot if robot is not None else load_robot(request.robot))
    n = model.n_joints

    target, base, joints = request.target_mm, request.base, request.joints_q
    if request.scenario is not None:
        if request.target_mm is not None:
            raise InvalidInput("scenario", "give either a scenario or a target, not both")
        scenario = thesis_scenario(request.scenario)
        target = scenario.target_mm
        base = base if base is not None else scenario.base
        joints = joints if joints is not None else _scenario_joints(scenario, model)
    elif target is None:
        raise InvalidInput("target_mm", "give a scenario (1..5) or a target X,Y,Z in mm")
    base = base if base is not None else (0.0, 0.0, 0.0)
    joints = tuple(joints) if joints is not None else (0.0,) * n
    steps = request.steps
    initial = initial_state(model, mode, base, joints)
    if request.broken_base and not model.base.mobile:
        raise InvalidInput("broken_base", f"robot {model.name} has a fixed base (no base agent)")
    for j in request.broken_joints:
        if j > n:
            raise InvalidInput("broken_joints", f"joint numbers must be integers in 1..{n}, got {j!r}")
    failed = {j - 1 for j in request.broken_joints}
    if len(failed) == n and (request.broken_base or not model.base.mobile) and request.fault_round is None:
        broken = "every joint and the base are" if model.base.mobile else "every joint is (the base is fixed)"
        raise InvalidInput("broken_joints", f"{broken} broken from the start: nothing can move (leave one part "
                           "working, or give fault_round)")
    extras = _resolve_extras(request, mode, steps, bool(failed) or bool(request.broken_base), target,
                             model.prismatic_joints)
    _check_start_is_free(extras.get("obstacles", ()), model, mode, base)
    task = Task(
        model=model,
        target_mm=tuple(target),
        initial=initial,
        steps=Footsteps(math.radians(steps[0]), steps[1], mode.heading_to_rad(steps[2]), model.prismatic_joints),
        steps_given=steps,
        broken_joints=frozenset(failed),
        base_broken=bool(request.broken_base),
        tolerance_mm=request.tolerance_mm,
        max_rounds=request.max_rounds,
        mode=mode,
        scenario=request.scenario,
        **extras,
    )
    _check_initial_clearance(task)
    return task


def initial_state(model: RobotModel, mode, base: tuple[float, ...], joints: tuple[float, ...]) -> RobotState:
    """The initial state from surface units (base x, y mm and heading; joints deg, mm if prismatic),
    each joint within its limits (InvalidInput "joints_q: ..." otherwise)."""
    if len(joints) != model.n_joints:
        raise InvalidInput("joints_q", f"expected {model.n_joints} numbers (robot {model.name}), got {len(joints)}")
    for k, (q, spec) in enumerate(zip(joints, model.joints)):
        lo, hi, unit = spec.to_surface(spec.lower), spec.to_surface(spec.upper), spec.surface_unit
        if not lo - 1e-9 <= q <= hi + 1e-9:
            raise InvalidInput("joints_q", f"q{k + 1} = {q:g} {unit} is outside its limits [{lo:g}, {hi:g}] {unit}")
    return RobotState(base[0], base[1], mode.heading_to_rad(base[2]),
                      tuple(spec.from_surface(q) for q, spec in zip(joints, model.joints)))


def _check_start_is_free(obstacles: tuple[Obstacle, ...], model: RobotModel, mode, base: tuple[float, ...]) -> None:
    """InvalidInput naming the first 2-D obstacle (its index in the request's list, which may hold 3-D
    solids too: those are checked by _check_initial_clearance) that covers the base footprint at its start pose."""
    planar = [(index, item) for index, item in enumerate(obstacles) if item.DIMENSION == 2]
    hit = covering_start(tuple(item for _, item in planar), model.base.footprint_mm, base[0], base[1],
                         mode.heading_to_rad(base[2]))
    if hit is not None:
        index = planar[hit][0]
        length, width = model.base.footprint_mm
        unit = "deg" if mode.theta_unit == "deg" else "(thesis units)"
        raise InvalidInput(f"obstacles[{index}]", f"covers the robot's start (its {length:g} x {width:g} mm base at "
                           f"x {base[0]:g} mm, y {base[1]:g} mm, theta {base[2]:g} {unit}): move the obstacle or the base")


def _scenario_joints(scenario, model: RobotModel) -> tuple[float, ...]:
    """A thesis scenario's initial joints (written for the 6-joint RobuTER/ULM) on `model`.

    The home configuration (all zero) carries over to any robot; other configurations only to a
    robot with as many joints."""
    if len(scenario.joints_deg) == model.n_joints:
        return scenario.joints_deg
    if not any(scenario.joints_deg):
        return (0.0,) * model.n_joints
    raise InvalidInput("joints_q", f"scenario {scenario.number}'s initial joints are for 6 joints; robot "
                       f"{model.name} has {model.n_joints}: give --joints")


def _resolve_extras(request: TaskRequest, mode, steps: tuple[float, ...], has_faults: bool,
                    target: tuple[float, ...], prismatic: frozenset[int]) -> dict[str, Any]:
    """The Task fields of the features beyond the thesis, checked together (InvalidInput names the field)."""
    policy = request.step_policy or ("fixed" if mode.thesis else DEFAULT_STEP_POLICY)
    extras: dict[str, Any] = {"step_policy": policy, "escapes": request.escapes, "seed": request.seed}
    if policy != "fixed" or request.min_steps is not None:
        minimum = request.min_steps if request.min_steps is not None else DEFAULT_MIN_STEPS
        for name, low, high in zip(("joint", "base translation", "base rotation"), minimum, steps):
            if not 0 < low <= high:
                raise InvalidInput("min_steps", f"the {name} step must be in (0, {high:g}] (the step), got {low:g}")
        extras["min_steps"] = Footsteps(math.radians(minimum[0]), minimum[1], mode.heading_to_rad(minimum[2]),
                                        prismatic)
    if request.fault_round is not None or request.silent_fault:
        if not has_faults:
            raise InvalidInput("fault_round", "name the broken parts with broken_joints and/or broken_base")
        if request.fault_round is not None:
            extras["fault_round"] = request.fault_round
        extras["silent_fault"] = request.silent_fault
    if request.target_orientation_deg is not None:
        orientation = request.target_orientation_deg
        extras.update(target_orientation_deg=orientation,
                      orientation_weight_mm_per_deg=request.orientation_weight_mm_per_deg,
                      target_rotation=rotation_from_euler_rad(*(math.radians(a) for a in orientation)))
    if request.trajectory is not None:
        extras["trajectory"] = parse_trajectory(request.trajectory, dict(request.trajectory_params or {}), target)
    elif request.trajectory_params:
        raise InvalidInput("trajectory_params", "give a trajectory (line, zigzag, circle, sine) too")
    if request.obstacles:
        extras["obstacles"] = parse_obstacles(list(request.obstacles))
    extras["clearance_mm"] = request.clearance_mm
    return extras


def _check_initial_clearance(task: Task) -> None:
    """With 3-D obstacles, the initial state must keep the clearance (InvalidInput otherwise)."""
    checker = task_checker(task)
    if checker is not None:
        obstacle_mm, own_mm = checker.distances_mm(task.initial.key())
        if obstacle_mm < task.clearance_mm:
            raise InvalidInput("obstacles", f"the initial state is {obstacle_mm:.1f} mm from an obstacle, closer than "
                               f"clearance_mm {task.clearance_mm:g} mm: move the robot or the obstacle")
        if own_mm < 0:
            raise InvalidInput("joints_q", "the initial joints bring two bodies of the robot into contact")


def run_task(request: TaskRequest | Task, runtime: str = "direct", observer=None,
             options: RuntimeOptions | None = None, robot_backend: str = DEFAULT_ROBOT_BACKEND,
             on_supervisor=None, trace: TraceLog | None = None, outputs: Iterable[OutputSink] = (),
             control: RunControl | None = None, agents=None) -> TaskResult:
    """Run one task to its end on the given runtime ("direct" or "spade") and return its result:
    every surface (the CLI, the web app, momas.run and the Controller, the benchmarks, the sweep,
    the studies) runs its tasks through here, and here through the runtime's runner (momas.runtime).

    observer(message) sees every ACL message once (a sniffer); options: the deadline and the XMPP
    server of the spade runtime (momas.runtime.options.RuntimeOptions); robot_backend: who executes
    the accepted moves: "kinematic" (exact), "mujoco" or "pybullet" (a physics simulator; see
    momas.sim); on_supervisor(supervisor), if given, is called with the task's supervisor before its
    first round, for a handle on the running task (`request_stop`, `inject_fault`; the CLI stops
    on SIGINT/SIGTERM through it); trace: where the trace rows go (a TraceLog: every row kept by default, or only
    the first and last of a long run, streamed to its listeners; other runtimes than direct keep the
    rows and replay them into it at the end); outputs: the run's output sinks (momas.outputs: the
    trace file, the sniff, the timed trajectory, the bag, the result JSON), checked before the run,
    fed its rows and messages, finished into `result.outputs` (the result JSON's keys) and committed
    after it, in order, or all discarded if the run or one of them fails; control: the operator's
    controls of the running task, from any thread, on either runtime (momas.runtime.run_control:
    pause, step one round, pace, stop, break a part; the web app's); agents: the direct runtime's
    agent objects, agents(task, robot, trace, control) -> (supervisor, contractors) (default:
    build_agents; the warm momas.Controller reuses its contractors).
    """
    task = resolve(request) if isinstance(request, TaskRequest) else request
    if options is None:
        options = RuntimeOptions()  # valid as made (a warm Controller's solves skip the checks)
    else:
        check_options(options)
    if runtime == "direct" and (options.xmpp is not None or options.remote_agents):
        raise InvalidInput("xmpp", "an XMPP server is only used with the spade runtime")
    if agents is not None and runtime != "direct":
        raise InvalidInput("runtime", "warm agents (a Controller's) run on the direct runtime only")
    attached = OutputRun(outputs)
    attached.check(task)
    try:
        result = _run(task, runtime, attached.observer(observer), options, robot_backend, on_supervisor, control,
                      attached.trace_log(trace), agents)
        attached.finish(result)
    except BaseException:
        attached.discard()
        raise
    attached.commit()
    return result


def _run(task: Task, runtime: str, observer, options: RuntimeOptions, robot_backend: str, on_supervisor,
         control: RunControl | None, trace: TraceLog | None, agents) -> TaskResult:
    run = runner(runtime)
    warm = {"agents": agents} if agents is not None else {}
    robot = make_robot(robot_backend, task)
    try:
        result = run(task, observer, options, robot, on_supervisor, control, trace, **warm)
        if robot is not None:
            result.robot_backend, result.simulator = robot_backend, robot.report()
    finally:
        if robot is not None:
            robot.close()
    return result


async def run_task_async(request: TaskRequest | Task, runtime: str = "direct", observer=None,
                         options: RuntimeOptions | None = None,
                         robot_backend: str = DEFAULT_ROBOT_BACKEND, control: RunControl | None = None) -> TaskResult:
    """`run_task` for a coroutine (a notebook cell, a web handler): `await run_task_async(...)`.

    The task runs in a worker thread (the spade runtime's agents on their own loop): the caller's
    event loop goes on meanwhile (and may pause, step or stop the task through `control`);
    `observer` is called from that thread."""
    return await asyncio.to_thread(run_task, request, runtime, observer, options, robot_backend, control=control)
