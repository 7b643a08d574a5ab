"""A time-parameterized trajectory through the accepted states of a task, within the robot's limits.

The controller moves one part at a time by one footstep: consecutive states differ along one
straight line of the state space (one joint's axis; the base's heading; its rotation). Moves in
the same direction are one straight run. Each run is a rest-to-rest motion along its line,
computed by Ruckig (time-optimal, jerk-limited where the robot file gives a jerk) for the path
parameter s (the distance along the run's unit direction u): the state is p0 + s u, its velocity
s' u and its acceleration s'' u, so every coordinate i stays within its limits when s' <= v_i / |u_i|
(and likewise s'', s'''), and the base's linear speed |s'| |u_xy| within its linear limit. The
trajectory so starts and ends at rest, passes through every accepted state in order (a run's
parameter only grows, and stops at its end), and respects every velocity, acceleration and jerk
limit at every instant.

States are keys (x_mm, y_mm, theta_rad, q1..qn) in internal units (mm, rad; mm for prismatic joints).
The JSON (`trajectory_json`) speaks the surfaces' units: deg, deg/s, deg/s^2 (mm, mm/s, mm/s^2 for
prismatic joints), the base in mm and deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momas.errors import InvalidInput, must_be
from momas.limits import MAX_TRAJECTORY_SAMPLES
from momas.optional import require
from momas.robot.model import RobotModel

DEFAULT_SAMPLE_HZ = 100.0
MIN_SAMPLE_HZ = 1.0
MAX_SAMPLE_HZ = 1000.0
SAME_DIRECTION_TOL = 1e-9  # two moves are one run when their unit directions differ by less
BASE = 3  # the base's coordinates (x_mm, y_mm, theta_rad) come first in a state key


@dataclass(frozen=True)
class TimedTrajectory:
    """Samples of a timed trajectory (internal units): `t_s` (s, from 0 to `duration_s`), and per
    sample the state key, its time derivative and second derivative (mm/s, rad/s; mm/s^2, rad/s^2).
    `waypoint_t_s[k]`: when the k-th accepted state is reached."""

    model: RobotModel
    t_s: np.ndarray
    keys: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    waypoint_t_s: np.ndarray
    sample_hz: float

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])


def check_sample_hz(value: float) -> float:
    """The sampling rate, or InvalidInput naming the field and the range."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and MIN_SAMPLE_HZ <= value <= MAX_SAMPLE_HZ):
        raise must_be("sample_hz", f"a number in [{MIN_SAMPLE_HZ:g}, {MAX_SAMPLE_HZ:g}] (Hz)", f"{value!r}")
    return float(value)


def coordinate_limits(model: RobotModel, used: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(velocity, acceleration, jerk) limits per state coordinate (x, y: the base's linear limit;
    theta: its angular one; then the joints), internal units; jerk inf where not given. Coordinates
    not `used` (boolean mask) may lack limits; a used one without a velocity or an acceleration is
    InvalidInput naming it."""
    limits = model.motion_limits
    names = ["base", "base", "base", *(spec.name for spec in model.joints)]
    rows = []
    for i in range(BASE + model.n_joints):
        if i < BASE:
            values = (limits.base_linear if i < 2 else limits.base_angular) if limits else (None, None, None)
            what = "base " + ("linear" if i < 2 else "angular")
        else:
            joint = limits.joints[i - BASE] if limits else None
            values = (joint.velocity, joint.acceleration, joint.jerk) if joint else (None, None, None)
            what = f"joint {names[i]}"
        if used[i]:
            for quantity, value in zip(("velocity", "acceleration"), values):
                if value is None:
                    raise InvalidInput("timed_trajectory", f"robot {model.name} has no {what} {quantity} limit "
                                       "(motion_limits in its robot file, docs/features/timed-trajectories.md)")
        rows.append([math.inf if v is None else v for v in values])
    table = np.array(rows, dtype=float)
    return table[:, 0], table[:, 1], table[:, 2]


@dataclass(frozen=True)
class _Run:
    """A straight run: from `start` along unit `direction` for `length`; waypoints at `marks` (s)."""

    start: np.ndarray
    direction: np.ndarray
    length: float
    marks: list[float]


def _runs(keys: np.ndarray) -> tuple[list[_Run], list[tuple[int, int]]]:
    """The straight runs of the states, and for each state (run index, mark index) where it is
    reached ((-1, -1): the initial state, or a state equal to the one before)."""
    runs: list[_Run] = []
    where: list[tuple[int, int]] = [(-1, -1)]
    for k in range(1, len(keys)):
        delta = keys[k] - keys[k - 1]
        step = float(np.linalg.norm(delta))
        if step == 0.0:
            where.append(where[-1])
            continue
        direction = delta / step
        last = runs[-1] if runs else None
        if last is not None and where[-1][0] == len(runs) - 1 and np.max(np.abs(direction - last.direction)) < SAME_DIRECTION_TOL:
            length = last.length + step
            runs[-1] = _Run(last.start, last.direction, length, [*last.marks, length])
        else:
            runs.append(_Run(keys[k - 1].copy(), direction, step, [step]))
        where.append((len(runs) - 1, len(runs[-1].marks) - 1))
    return runs, where


def _path_limits(direction: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray) -> tuple[float, float, float]:
    """The limits of the path parameter s along `direction`: each coordinate's limit over |u_i|,
    the base's x and y together (their linear limit bounds the speed along the heading)."""
    weights = np.abs(direction).copy()
    weights[0] = math.hypot(direction[0], direction[1])
    weights[1] = 0.0
    moving = weights > 0

    def bound(limits: np.ndarray) -> float:
        return float(np.min(limits[moving] / weights[moving]))

    return bound(vel), bound(acc), bound(jerk)


def timed_trajectory(model: RobotModel, states, sample_hz: float = DEFAULT_SAMPLE_HZ) -> TimedTrajectory:
    """The timed trajectory through `states` (state keys in order, the first the initial one),
    sampled at `sample_hz` (and at its end). Needs the Python package ruckig."""
    require("ruckig", "timed_trajectory")
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    sample_hz = check_sample_hz(sample_hz)
    keys = np.array(states, dtype=float)
    used = np.any(keys != keys[0], axis=0)
    vel, acc, jerk = coordinate_limits(model, used)
    runs, where = _runs(keys)
    generator = Ruckig(1)
    profiles, starts, elapsed = [], [], 0.0
    for run in runs:
        v, a, j = _path_limits(run.direction, vel, acc, jerk)
        request = InputParameter(1)
        request.current_position, request.target_position = [0.0], [run.length]
        request.max_velocity, request.max_acceleration, request.max_jerk = [v], [a], [j]
        profile = Trajectory(1)
        if generator.calculate(request, profile) not in (Result.Working, Result.Finished):
            raise InvalidInput("timed_trajectory", f"Ruckig found no trajectory for a run of {run.length:g} "
                               f"(limits {v:g}, {a:g}, {j:g})")
        profiles.append(profile)
        starts.append(elapsed)
        elapsed += profile.duration
    count = math.floor(elapsed * sample_hz) + 2
    if count > MAX_TRAJECTORY_SAMPLES:
        raise InvalidInput("sample_hz", f"{count} samples ({elapsed:.1f} s at {sample_hz:g} Hz) exceed the limit of "
                           f"{MAX_TRAJECTORY_SAMPLES}; give a lower --sample-hz")
    times = np.arange(count - 1) / sample_hz
    times = np.append(times[times < elapsed], elapsed)
    out = np.empty((3, len(times), keys.shape[1]))
    run_of = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
    for i, (t, r) in enumerate(zip(times, run_of)):
        if not runs:  # nothing moved: the robot stays at rest where it is
            out[0, i], out[1:, i] = keys[0], 0.0
            continue
        s, sd, sdd = profiles[r].at_time(min(t - starts[r], profiles[r].duration))
        out[0, i] = runs[r].start + s[0] * runs[r].direction
        out[1, i] = sd[0] * runs[r].direction
        out[2, i] = sdd[0] * runs[r].direction
    waypoints = [0.0 if r < 0 else _time_at(profiles[r], runs[r], m) + starts[r] for r, m in where]
    return TimedTrajectory(model, times, out[0], out[1], out[2], np.array(waypoints), sample_hz)


def _time_at(profile, run: _Run, mark: int) -> float:
    """When the run's parameter reaches its `mark`-th waypoint (the run's end: its duration)."""
    if mark == len(run.marks) - 1:
        return profile.duration
    t = profile.get_first_time_at_position(0, run.marks[mark])
    return profile.duration if t is None else float(t)


def trajectory_json(trajectory: TimedTrajectory) -> dict:
    """The trajectory in the surface units: joints in deg (mm), their rates per s and s^2, the base
    pose (mm, deg) with its speed along the heading (mm/s) and its turn rate (deg/s)."""
    model = trajectory.model
    scale = np.array([1.0 if spec.prismatic else 180.0 / math.pi for spec in model.joints])
    keys, vel = trajectory.keys, trajectory.velocities
    theta = keys[:, 2]
    speed = vel[:, 0] * np.cos(theta) + vel[:, 1] * np.sin(theta)
    units = [spec.surface_unit for spec in model.joints]
    return {
        "joints": [spec.name for spec in model.joints],
        "t_s": trajectory.t_s.tolist(),
        "q": (keys[:, BASE:] * scale).tolist(),
        "qd": (vel[:, BASE:] * scale).tolist(),
        "qdd": (trajectory.accelerations[:, BASE:] * scale).tolist(),
        "base": {"t_s": trajectory.t_s.tolist(), "x_mm": keys[:, 0].tolist(), "y_mm": keys[:, 1].tolist(),
                 "theta_deg": np.degrees(theta).tolist(), "v_mm_s": speed.tolist(),
                 "w_deg_s": np.degrees(vel[:, 2]).tolist()},
        "waypoint_t_s": trajectory.waypoint_t_s.tolist(),
        "sample_hz": trajectory.sample_hz,
        "duration_s": trajectory.duration_s,
        "units": {"t_s": "s", "q": units, "qd": [f"{u}/s" for u in units], "qdd": [f"{u}/s^2" for u in units],
                  "base": {"x_mm": "mm", "y_mm": "mm", "theta_deg": "deg", "v_mm_s": "mm/s", "w_deg_s": "deg/s"},
                  "waypoint_t_s": "s: when each accepted state (trace row) is reached"},
    }
