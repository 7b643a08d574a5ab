"""The result of a task as one JSON object: the shape of `momas run --json`, of the web API's task
results and downloads, and of the rows the sweep, compare and the report read.

Surface units (as momas.api): lengths in mm, joint values in each joint's surface unit (deg, mm for
a prismatic joint: `joint_units`; `joints_q`, and `joints_deg` its deprecated name beside it), joints numbered from 1, the base heading in deg (thesis units in
thesis-compatible mode: `base.theta_unit`). Floats are unrounded.

Faults, whatever broke the part (broken from the start, at `fault_round`, or by the operator
through `Supervisor.inject_fault`: the web panel, the API):
- `faults.joints` (numbers from 1) and `faults.base`: the parts the task breaks (from the start or
  at its fault round) and the parts the operator broke;
- `faults.events`: one {"part", "round", "silent", "source"} per fault applied, in order (round 0:
  from the start; source "start" | "scheduled" | "operator");
- `faults.detected`: {"part", "round"} per silent fault the supervisor noticed;
- `fault_timing` (only with `fault_round` or `silent_fault`): the task's schedule ({"round",
  "silent", "detected"}: the fault round, and the same detected list; "at_round", the fault round's
  deprecated key, beside "round").
`lost_agents`: one {"name", "round_lost", "round_back"} per loss of a contractor that missed a
round's deadline and was carried on without (spade runtime; `round_back` null if it never came
back); `degraded`: true when the task ran without some of its agents for a while (docs/failures.md).
"""

from __future__ import annotations

import math
from typing import Any

from momas.control.moves import BASE_AGENT, joint_agent_name
from momas.control.collision import task_checker
from momas.control.obstacles import ObstacleMap
from momas.control.task import TaskResult
from momas.errors import InvalidInput
from momas.robot.kinematics import euler_angles_rad


def result_json(result: TaskResult) -> dict[str, Any]:
    """The result as the JSON object of `momas run --json` (floats unrounded). Every number in it
    is finite: a NaN or an infinity (from an input out of any sensible range) is InvalidInput
    naming the field, never a NaN or Infinity token that strict JSON parsers refuse."""
    data = _result_json(result)
    check_finite(data)
    return data


def check_finite(value: Any, where: str = "result") -> None:
    """InvalidInput("result.FIELD", "is not a finite number ...") for the first NaN or infinity in `value`."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InvalidInput(where, f"is not a finite number ({value}): an input is out of any sensible range "
                               "(positions within a few metres, finite sizes)")
    elif isinstance(value, dict):
        for key, item in value.items():
            check_finite(item, f"{where}.{key}")
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            check_finite(item, f"{where}[{index}]")


def _result_json(result: TaskResult) -> dict[str, Any]:
    task, final = result.task, result.final
    state = final.state
    psi, theta, phi = euler_angles_rad(task.model.fkine(state.q))
    return {
        "scenario": task.scenario,
        "status": result.status,
        "iterations": result.iterations,
        "rounds": result.rounds,
        "moves": result.moves,
        "error_mm": final.error_mm,
        "joints_q": [spec.to_surface(q) for q, spec in zip(state.q, task.model.joints)],
        "joints_deg": [spec.to_surface(q) for q, spec in zip(state.q, task.model.joints)],  # deprecated: joints_q
        "joint_units": [spec.surface_unit for spec in task.model.joints],
        "base": {"x_mm": state.base_x_mm, "y_mm": state.base_y_mm,
                 "theta": task.mode.heading_from_rad(state.base_theta_rad),
                 "theta_unit": task.mode.theta_unit},
        "effector_mm": list(final.effector_mm),
        "effector_orientation_deg": [math.degrees(psi), math.degrees(theta), math.degrees(phi)],
        "target_mm": list(task.target_mm),
        "initial_error_mm": result.initial_error_mm,
        "steps": list(task.steps_given),
        "tolerance_mm": task.tolerance_mm,
        "faults": faults_json(result),
        "runtime": result.runtime,
        "lost_agents": [{"name": a.name, "round_lost": a.round_lost, "round_back": a.round_back}
                        for a in result.lost_agents],
        "degraded": result.degraded,
        "compat": task.mode.compat,
        "robot": task.model.name,
        "robot_backend": result.robot_backend,
        "simulator": result.simulator,
        **_extras_json(result),
        **result.outputs,  # what the output sinks made: the timed trajectory, the bag (momas.outputs)
    }


def faults_json(result: TaskResult) -> dict[str, Any]:
    """The `faults` object: the broken parts from any source, the events, the detections."""
    task, events = result.task, result.fault_events
    joint_names = {joint_agent_name(j): j + 1 for j in range(task.model.n_joints)}
    joints = {j + 1 for j in task.broken_joints} | {joint_names[e.part] for e in events if e.part in joint_names}
    return {
        "joints": sorted(joints),
        "base": task.base_broken or any(e.part == BASE_AGENT for e in events),
        "events": [{"part": e.part, "round": e.round, "silent": e.silent, "source": e.source} for e in events],
        "detected": _detected_json(result),
    }


def _detected_json(result: TaskResult) -> list[dict[str, Any]]:
    return [{"part": part, "round": r} for part, r in result.detected_faults]


def _extras_json(result: TaskResult) -> dict[str, Any]:
    """The keys of the features beyond the thesis, present only when the feature is on."""
    task, out = result.task, {}
    if task.step_policy != "fixed":
        m = task.min_steps
        out["step_policy"] = task.step_policy
        out["min_steps"] = [math.degrees(m.joint_rad), m.base_translation_mm, task.mode.heading_from_rad(m.base_rotation_rad)]
    if task.escapes or (result.escapes and result.escapes["tried"]):  # asked for, or the composed policy's own
        out["escapes"] = result.escapes
    if task.fault_round is not None or task.silent_fault:
        out["fault_timing"] = {"round": task.fault_round, "at_round": task.fault_round,  # at_round: deprecated
                               "silent": task.silent_fault,
                               "detected": _detected_json(result)}
    if task.target_orientation_deg is not None:
        out["target_orientation_deg"] = list(task.target_orientation_deg)
        out["orientation_weight_mm_per_deg"] = task.orientation_weight_mm_per_deg
        out["orientation_error_deg"] = result.orientation_error_deg
    if task.floor_obstacles:
        obstacle_map = ObstacleMap(task.floor_obstacles, task.model.base.footprint_mm)
        collisions = sum(obstacle_map.collides(*row.state.base_pose) for row in result.trace)
        out["obstacles"] = {"count": len(task.floor_obstacles), "collisions": collisions if result.trace_complete else None}
    checker = task_checker(task)
    if checker is not None:  # 3-D obstacles: the executed path measured (control/collision.py)
        report = checker.path_report([row.state_key for row in result.trace]) if result.trace_complete else \
            {"min_clearance_mm": None, "collisions": None}
        out.update(clearance_mm=task.clearance_mm, **report)
    if task.trajectory is not None:
        errors = result.tracking_errors_mm
        out["trajectory"] = task.trajectory.kind
        out["tracking"] = {"rms_mm": math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else None,
                           "max_mm": max(errors) if errors else None, "rounds": len(errors)}
    return out
