"""Timed trajectories (momas.robot.timed_trajectory, momas run --timed-trajectory) and the robot's
motion limits: checked with independent numerics (finite differences of the samples), against the
limits as the robot file states them (read here with yaml), not against the generator's claims."""

import json
import math
from importlib import resources

import numpy as np
import pytest
import yaml

from momas.api import TaskRequest, resolve, run_task
from momas.control.trace_log import TraceLog
from momas.errors import InvalidInput, RobotFileError
from momas.robot.catalog import load_robot
from momas.robot.model import parse_robot
from momas.robot.timed_trajectory import timed_trajectory, trajectory_json

from conftest import momas_in_process

REL = 1e-6  # limits respected within 1e-6 relative
ABS = 1e-9


def file_limits(robot: str) -> dict:
    """The motion_limits block of a built-in robot file, as written (deg, mm)."""
    return yaml.safe_load(resources.files("momas.robots").joinpath(f"{robot}.yaml").read_text())["motion_limits"]


def run_states(request: TaskRequest):
    task = resolve(request)
    trace = TraceLog()
    run_task(task, trace=trace)
    return task, [row.state_key for row in trace.rows]


@pytest.fixture(scope="module")
def scenario2():
    """Scenario 2's first 120 rounds with the thesis's fixed footsteps (joint and base moves, both directions) and their trajectory JSON."""
    task, states = run_states(TaskRequest(scenario=2, max_rounds=120, steps=(3.0, 20.0, 3.0), step_policy="fixed"))
    return task, states, trajectory_json(timed_trajectory(task.model, states, 100.0))


def check_trajectory(data: dict, states, model, limits: dict) -> None:
    """Every check of the issue on a trajectory's JSON, with the file's limits (deg, mm)."""
    t = np.array(data["t_s"])
    q, qd, qdd = (np.array(data[k]) for k in ("q", "qd", "qdd"))
    base = {k: np.array(v) for k, v in data["base"].items()}
    default = limits["joints"]["default"]
    vmax, amax, jmax = default["velocity_deg_s"], default["acceleration_deg_s2"], default["jerk_deg_s3"]
    b = limits["base"]
    dt = 1.0 / data["sample_hz"]
    assert np.allclose(np.diff(t)[:-1], dt) and 0 < t[-1] - t[-2] <= dt + 1e-12
    assert data["duration_s"] == t[-1] and np.array_equal(base["t_s"], t)
    # Starts and ends at rest.
    for series in (qd, qdd, base["v_mm_s"], base["w_deg_s"]):
        assert np.all(np.abs(series[0]) < ABS) and np.all(np.abs(series[-1]) < ABS)
    # Every sample within the limits (1e-6 relative).
    assert np.max(np.abs(qd)) <= vmax * (1 + REL) and np.max(np.abs(qdd)) <= amax * (1 + REL)
    assert np.max(np.abs(base["v_mm_s"])) <= b["velocity_mm_s"] * (1 + REL)
    assert np.max(np.abs(base["w_deg_s"])) <= b["angular_velocity_deg_s"] * (1 + REL)
    # Independent numerics on the uniform samples: finite differences of q are mean values of the
    # velocity over each interval (so within its limit), second differences mean accelerations.
    u = slice(0, len(t) - 1)  # the uniform part (the last interval ends at the duration)
    fd = np.diff(q[u], axis=0) / dt
    assert np.max(np.abs(fd)) <= vmax * (1 + REL)
    assert np.max(np.abs(np.diff(q[u], 2, axis=0))) / dt ** 2 <= amax * (1 + REL)
    xy = np.hypot(np.diff(base["x_mm"][u]), np.diff(base["y_mm"][u])) / dt
    assert np.max(xy) <= b["velocity_mm_s"] * (1 + REL)
    assert np.max(np.abs(np.diff(base["theta_deg"][u]))) / dt <= b["angular_velocity_deg_s"] * (1 + REL)
    # The samples' velocities and accelerations are those of the positions: the trapezoid rule on
    # qd gives the finite difference of q to within jerk dt^2 / 12, on qdd that of qd to jerk dt / 2.
    assert np.max(np.abs(fd - (qd[u][1:] + qd[u][:-1]) / 2)) <= jmax * dt ** 2 / 12 * (1 + REL) + ABS
    fdd = np.diff(qd[u], axis=0) / dt
    assert np.max(np.abs(fdd - (qdd[u][1:] + qdd[u][:-1]) / 2)) <= jmax * dt / 2 + ABS
    assert np.max(np.abs(np.diff(qdd[u], axis=0))) / dt <= jmax * (1 + REL)
    # Every accepted state reached, in order: a sample within one sample's travel of each state.
    surface = np.array([[math.degrees(v) for v in s[3:]] for s in states])
    pose = np.array([[s[0], s[1], math.degrees(s[2])] for s in states])
    sampled_pose = np.column_stack([base["x_mm"], base["y_mm"], base["theta_deg"]])
    reach = np.array([b["velocity_mm_s"] * dt] * 2 + [b["angular_velocity_deg_s"] * dt])
    j = 0
    for k in range(len(states)):
        near = np.flatnonzero((np.max(np.abs(q[j:] - surface[k]), axis=1) <= vmax * dt + ABS)
                              & np.all(np.abs(sampled_pose[j:] - pose[k]) <= reach + ABS, axis=1))
        assert near.size, f"state {k} is never reached after sample {j}"
        j += int(near[0])
    assert np.allclose(q[-1], surface[-1], atol=ABS) and np.allclose(sampled_pose[-1], pose[-1], atol=1e-6)
    assert len(data["waypoint_t_s"]) == len(states) and np.all(np.diff(data["waypoint_t_s"]) >= 0)


def test_scenario_trajectory_respects_the_file_limits_and_reaches_every_state(scenario2):
    task, states, data = scenario2
    assert len(states) == 121
    assert any(s[:3] != states[0][:3] for s in states) and any(s[3:] != states[0][3:] for s in states)
    assert data["units"]["q"] == ["deg"] * 6 and data["units"]["qdd"][0] == "deg/s^2"
    check_trajectory(data, states, task.model, file_limits("robuter_ulm"))


def test_trajectory_of_the_planar_arm_and_reversals():
    """A hand-made sequence: a joint forth and back, the base forward, turning, backward."""
    model = load_robot("planar3")
    start = (0.0, 0.0, 0.0, 0.0, math.radians(30), 0.0)
    states = [start]
    for delta in [(0, 0, 0, 0.05, 0, 0)] * 3 + [(0, 0, 0, -0.05, 0, 0)] * 2 + [(0, 0, 0.1, 0, 0, 0)] * 2:
        states.append(tuple(a + b for a, b in zip(states[-1], delta)))
    for _ in range(3):
        x, y, th = states[-1][:3]
        states.append((x + 40 * math.cos(th), y + 40 * math.sin(th), th, *states[-1][3:]))
    states.append(states[-1])  # a move that changed nothing (a broken part)
    data = trajectory_json(timed_trajectory(model, states, 200.0))
    check_trajectory(data, states, model, file_limits("planar3"))
    assert data["base"]["theta_deg"][-1] == pytest.approx(math.degrees(0.2))
    still = trajectory_json(timed_trajectory(model, [start, start], 100.0))  # no move: at rest, at once
    assert still["t_s"] == [0.0] and still["duration_s"] == 0.0 and still["waypoint_t_s"] == [0.0, 0.0]
    assert still["q"][0] == pytest.approx([0.0, 30.0, 0.0]) and still["qd"] == [[0.0] * 3]


def test_robot_files_and_urdf_carry_the_limits(tmp_path):
    from momas.robot.export import to_mjcf, to_urdf

    model = load_robot("robuter_ulm")
    limits = file_limits("robuter_ulm")
    urdf = tmp_path / "ulm.urdf"
    urdf.write_text(to_urdf(model))
    import yourdfpy

    read = {j.name: j.limit for j in yourdfpy.URDF.load(str(urdf), load_meshes=False).robot.joints if j.limit}
    assert read["joint1"].velocity == pytest.approx(math.radians(45)) and read["joint1"].effort == 100
    assert read["joint6"].effort == limits["joints"]["joint6"]["effort_nm"]
    assert read["base_x"].velocity == pytest.approx(0.3) and read["base_yaw"].velocity == pytest.approx(math.radians(45))
    again = load_robot(urdf)  # a bare URDF (the base's planar joints become arm joints): velocity and effort come back
    back = dict(zip((j.name for j in again.joints), again.motion_limits.joints))
    assert (back["base_x"].velocity, back["base_yaw"].velocity) == pytest.approx((300.0, math.radians(45)))
    for spec, original in zip(model.joints, model.motion_limits.joints):
        assert (back[spec.name].velocity, back[spec.name].effort) == pytest.approx((original.velocity, original.effort))
    assert all(j.acceleration is None for j in again.motion_limits.joints)
    import mujoco

    sim = mujoco.MjModel.from_xml_string(to_mjcf(model))
    assert sim.numeric("motion_limits/joint2/acceleration").data[0] == pytest.approx(math.radians(90))
    assert sim.numeric("motion_limits/base_x/velocity").data[0] == pytest.approx(0.3)
    kuka = load_robot("kuka_iiwa14")  # velocities from its URDF, the rest from its YAML
    assert kuka.motion_limits.joints[0].velocity == pytest.approx(1.4834)
    assert kuka.motion_limits.joints[0].effort == 320 and kuka.motion_limits.joints[0].acceleration == pytest.approx(math.radians(200))


@pytest.mark.parametrize("block, message", [
    ({"joints": {"default": {"velocity_deg_s": -1}}}, "motion_limits.joints.default.velocity_deg_s: must be a finite number > 0"),
    ({"joints": {"elbow": {"velocity_deg_s": 1}}}, "motion_limits.joints.elbow: no such joint"),
    ({"joints": {"j1": {"velocity_mm_s": 1}}}, "motion_limits.joints.j1.velocity_mm_s: unknown key for a revolute joint"),
    ({"base": {"speed": 1}}, "motion_limits.base.speed: unknown key"),
    ({"limits": {}}, "motion_limits: unknown key 'limits'"),
])
def test_malformed_motion_limits_name_the_key(block, message):
    data = {"units": {"length": "mm", "angle": "deg"}, "mount_mm": [0, 0, 0], "base": {"type": "differential_drive"},
            "chain": [{"name": "j1", "alpha": 0, "a": 100, "d": 0, "limits": [-90, 90]}], "motion_limits": block}
    with pytest.raises(RobotFileError, match=message.replace("(", r"\(")):
        parse_robot(data, "r.yaml")


def test_mujoco_executes_the_trajectory_and_reports_the_tracking_error():
    from momas.sim.mujoco_robot import track_trajectory

    task, states = run_states(TaskRequest(scenario=1, max_rounds=25, steps=(3.0, 20.0, 3.0)))
    trajectory = timed_trajectory(task.model, states, 100.0)
    report = track_trajectory(trajectory)
    error = report["tracking_error_mm"]
    assert report["samples"] == len(trajectory.t_s)
    assert report["simulated_time_s"] == pytest.approx(trajectory.duration_s, abs=report["timestep_s"])
    # Servo lag while moving (the 20 kg base at 300 mm/s lags about 2 v / omega = 60 mm), not a
    # teleport (0) nor a runaway; at rest at the end the effector is where the last state puts it.
    assert 0 < error["rms"] <= error["max"] < 100.0
    assert report["final_error_mm"] < 0.01


def test_a_robot_without_limits_is_refused_in_one_line(tmp_path):
    model = load_robot("robuter_ulm")
    from dataclasses import replace

    with pytest.raises(InvalidInput, match="timed_trajectory: robot robuter_ulm has no joint joint1 velocity limit"):
        timed_trajectory(replace(model, motion_limits=None), [(0.0,) * 9, (0.0,) * 3 + (0.1,) + (0.0,) * 5])


@pytest.mark.slow
def test_run_writes_trajectory_and_bag_with_the_trace(tmp_path):
    from test_ros_bag import check_bag

    paths = {name: tmp_path / name for name in ("t.json", "bag", "s.jsonl", "t.tsv")}
    done = momas_in_process("run", "--scenario", "2", "--max-rounds", "60", "--steps", "3,20,3", "--json",
                 "--timed-trajectory", str(paths["t.json"]), "--rosbag", str(paths["bag"]),
                 "--sniff", str(paths["s.jsonl"]), "--trace", str(paths["t.tsv"]))
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    data = json.loads(paths["t.json"].read_text())
    assert result["timed_trajectory"]["samples"] == len(data["t_s"]) and result["rosbag"]["storage"] == "mcap"
    task, states = run_states(TaskRequest(scenario=2, max_rounds=60, steps=(3.0, 20.0, 3.0)))
    check_trajectory(data, states, task.model, file_limits("robuter_ulm"))
    check_bag(paths["bag"], paths["t.tsv"], paths["s.jsonl"], data)


@pytest.mark.slow
@pytest.mark.parametrize("options, message", [
    (["--timed-trajectory", "{tmp}/t.json", "--sample-hz", "0"], "--sample-hz: must be a number in [1, 1000] (Hz), got 0.0"),
    (["--rosbag", "{tmp}"], "rosbag: {tmp} exists already"),
    (["--sample-hz", "50"], "--sample-hz: only with --timed-trajectory"),
    (["--timed-trajectory", "{tmp}/t.json", "--robot", "{tmp}/nolimits.yaml"],
     "--timed-trajectory: robot nolimits has no base linear velocity limit"),
])
def test_bad_outputs_are_one_line_and_write_nothing(tmp_path, options, message):
    (tmp_path / "nolimits.yaml").write_text(yaml.safe_dump({
        "name": "nolimits", "units": {"length": "mm", "angle": "deg"}, "mount_mm": [0, 0, 500],
        "base": {"type": "differential_drive"}, "chain": [{"name": "j1", "alpha": 0, "a": 500, "d": 0, "limits": [-90, 90]}]}))
    before = sorted(tmp_path.iterdir())
    done = momas_in_process("run", "--target", "300,0,500", "--trace", str(tmp_path / "t.tsv"),
                 *(o.format(tmp=tmp_path) for o in options))
    assert done.returncode == 2 and done.stdout == ""
    assert message.format(tmp=tmp_path) in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert sorted(tmp_path.iterdir()) == before
