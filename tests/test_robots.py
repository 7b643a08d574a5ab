"""Robot descriptions beyond the RobuTER: built-ins, user YAML / URDF files, malformed files."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from momas.api import TaskRequest, result_json, run_task
from momas.errors import InvalidInput, RobotFileError
from momas.robot.catalog import BUILTIN_ROBOTS, load_robot
from momas.robot.incremental import IncrementalKinematics
from momas.robot.kinematics import effector_position, effector_poses
from momas.robot.state import RobotState

from conftest import momas_in_process
from factories import make_agents, make_task

ROBOTS = Path(__file__).parent / "robots"
USER_YAML = ROBOTS / "user_dh_prismatic.yaml"
USER_URDF = ROBOTS / "user_arm.urdf"


@pytest.mark.parametrize("name, joints, base", [
    ("robuter_ulm", 6, "differential_drive"), ("planar3", 3, "differential_drive"),
    ("kuka_iiwa14", 7, "differential_drive"), ("synthetic:24", 24, "differential_drive"),
])
def test_builtins_load(name, joints, base):
    model = load_robot(name)
    assert model.n_joints == joints and model.base.kind == base
    assert len(model.frames) == joints + 1 and model.frames[-1].joint is None
    assert all(j.lower < j.upper for j in model.joints)


def test_kuka_limits_come_from_the_shipped_urdf():
    model = load_robot("kuka_iiwa14")
    assert [j.name for j in model.joints] == [f"joint_a{k}" for k in range(1, 8)]
    assert model.joints[0].upper == pytest.approx(2.9668) and model.joints[6].upper == pytest.approx(3.0541)
    assert "rtbdata" in model.source.urdf_path


def test_user_yaml_with_a_prismatic_joint():
    model = load_robot(USER_YAML)
    assert [j.kind for j in model.joints] == ["revolute", "prismatic", "revolute"]
    lift = model.joints[1]
    assert (lift.lower, lift.upper, lift.surface_unit) == (0.0, 500.0, "mm")  # metres converted to mm
    assert model.mount_mm == (100.0, 50.0, 300.0)


def test_user_urdf_is_a_fixed_base_arm_along_the_path_to_its_tip():
    model = load_robot(USER_URDF)
    assert model.base.kind == "fixed" and model.source.tip_link == "tip"
    assert [j.name for j in model.joints] == ["j1", "j2", "j3", "j4", "j5"]  # not the camera branch
    assert model.joints[3].lower == pytest.approx(-math.pi)  # continuous
    assert model.joints[2].kind == "prismatic" and model.joints[2].upper == pytest.approx(250.0)


def test_user_urdf_fk_equals_pybullet_reading_the_original_file():
    # PyBullet parses the user's own file (not our export): an independent reading of origins/axes.
    import pybullet

    model = load_robot(USER_URDF)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(USER_URDF), useFixedBase=True, physicsClientId=client)
        infos = [pybullet.getJointInfo(body, j, physicsClientId=client)
                 for j in range(pybullet.getNumJoints(body, physicsClientId=client))]
        index = {info[1].decode(): info[0] for info in infos}
        tip = next(info[0] for info in infos if info[12].decode() == "tip")
        rng = np.random.default_rng(5)
        for _ in range(50):
            q = rng.uniform(model.lower_limits, model.upper_limits)
            for spec, value in zip(model.joints, q):
                pybullet.resetJointState(body, index[spec.name], value / 1000 if spec.prismatic else value,
                                         physicsClientId=client)
            theirs = np.array(pybullet.getLinkState(body, tip, computeForwardKinematics=True,
                                                    physicsClientId=client)[4]) * 1000
            ours = effector_position(model, RobotState(0, 0, 0, tuple(q)))
            assert np.abs(ours - theirs).max() < 1e-3
    finally:
        pybullet.disconnect(client)


def test_planar_arm_fk_is_the_closed_form():
    model = load_robot("planar3")
    l1, l2, l3 = 450.0, 400.0, 250.0
    mx, my, mz = model.mount_mm
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.uniform(model.lower_limits, model.upper_limits)
        x_b, y_b, heading = rng.uniform(-3000, 3000), rng.uniform(-3000, 3000), rng.uniform(-math.pi, math.pi)
        reach = l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]) + l3 * math.cos(q[0] + q[1] + q[2])
        height = l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1]) + l3 * math.sin(q[0] + q[1] + q[2])
        forward = mx + reach  # in the base frame: x forward, the arm in the x-z plane at y = my
        expected = (x_b + math.cos(heading) * forward - math.sin(heading) * my,
                    y_b + math.sin(heading) * forward + math.cos(heading) * my, mz + height)
        got = effector_position(model, RobotState(x_b, y_b, heading, tuple(q)))
        np.testing.assert_allclose(got, expected, atol=1e-9)


@pytest.mark.parametrize("robot", ["kuka_iiwa14", str(USER_YAML), str(USER_URDF), "synthetic:9"])
def test_incremental_kinematics_equals_the_full_chain(robot):
    model = load_robot(robot)
    rng = np.random.default_rng(11)
    kin = IncrementalKinematics(model)
    target = (400.0, -250.0, 700.0)
    for _ in range(30):
        q = rng.uniform(model.lower_limits, model.upper_limits)
        base = (rng.uniform(-2000, 2000), rng.uniform(-2000, 2000), rng.uniform(-4, 4))
        chain = kin.chain_pass((*base, *q), target)
        np.testing.assert_allclose(chain.effector_mm, effector_position(model, RobotState(*base, tuple(q))), atol=1e-9)
        for k, spec in enumerate(model.joints):
            moved = q.copy()
            moved[k] = rng.uniform(spec.lower, spec.upper)
            expected = np.linalg.norm(effector_poses(model, np.array([base]), moved[None])[0, :3, 3] - target)
            assert chain.joint_distance_mm(k, moved[k]) == pytest.approx(expected, abs=1e-7)


def user_data():
    return yaml.safe_load(USER_YAML.read_text())


def write(tmp_path, data, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("mutate, key", [
    (lambda d: d["chain"][1].pop("limits"), "chain[1].limits"),            # a joint without limits
    (lambda d: d["chain"][1].update(limits=[0.5, 0.0]), "chain[1].limits"),  # min > max (prismatic)
    (lambda d: d["units"].update(angle="grad"), "units.angle"),              # wrong units
    (lambda d: d.update(convention="hartenberg"), "convention"),
    (lambda d: d["chain"][0].update(d="q"), "chain[0]"),                     # both theta and d variable
    (lambda d: [row.update(theta=0.0) for row in d["chain"] if row.get("theta") == "q"]
     and d["chain"][1].update(d=0.1), "chain"),                              # no actuated joint left
    (lambda d: d.pop("base"), "base"),
])
def test_malformed_yaml_names_the_key(tmp_path, mutate, key):
    data = user_data()
    mutate(data)
    with pytest.raises(RobotFileError, match=key.replace("[", r"\[").replace("]", r"\]")):
        load_robot(write(tmp_path, data))


@pytest.mark.parametrize("old, new, key", [
    ('lower="-1.5" upper="1.8"', 'lower="1.8" upper="-1.5"', "joint j2.limit"),   # min > max
    ('<limit lower="-0.05" upper="0.25" effort="10" velocity="1"/>', "", "joint j3.limit"),  # no limits
    ('<child link="l3"/>', '<child link="l9"/>', "joint j3"),                     # a missing link
    ('type="continuous"', 'type="floating"', "joint j4"),
])
def test_malformed_urdf_names_the_joint(tmp_path, old, new, key):
    text = USER_URDF.read_text()
    assert old in text
    path = write(tmp_path, text.replace(old, new), "arm.urdf")
    with pytest.raises(RobotFileError, match=key):
        load_robot(path)


def test_yaml_urdf_reference_with_a_missing_tip(tmp_path):
    data = {"name": "x", "urdf": {"file": str(USER_URDF), "tip": "hand"}, "mount_mm": [0, 0, 0],
            "base": {"type": "differential_drive"}}
    with pytest.raises(RobotFileError, match="urdf.tip: no link named 'hand'"):
        load_robot(write(tmp_path, data))
    data["urdf"]["tip"] = "l4"
    model = load_robot(write(tmp_path, data))
    assert [j.name for j in model.joints] == ["j1", "j2", "j3", "j4"] and model.base.mobile


def test_unknown_robot_and_bad_synthetic():
    for name in ("no_such_robot", "synthetic:0", "synthetic:x"):
        with pytest.raises(RobotFileError, match="robot"):
            load_robot(name)


def test_one_agent_per_actuated_joint_and_no_base_agent_for_a_fixed_base():
    _, contractors = make_agents(target_mm=(300, 100, 500), robot=str(USER_URDF))
    assert [a.name for a in contractors] == ["joint1", "joint2", "joint3", "joint4", "joint5"]
    _, contractors = make_agents(scenario=1, robot="synthetic:12")
    assert [a.name for a in contractors][-1] == "base" and len(contractors) == 13
    with pytest.raises(InvalidInput, match="broken_base"):
        make_task(target_mm=(300, 100, 500), robot=str(USER_URDF), broken_base=True)


def test_thesis_scenarios_on_other_robots():
    # The home pose carries over; scenario 3's RobuTER configuration does not.
    assert make_task(scenario=2, robot="planar3").initial.q == (0.0, 0.0, 0.0)
    with pytest.raises(InvalidInput, match="joints_q: scenario 3"):
        make_task(scenario=3, robot="planar3")
    # The thesis's joint 2 limit of 87 deg is a RobuTER quirk only.
    planar = make_task(scenario=1, robot="planar3", compat="thesis").model
    assert planar.joints[1].upper == load_robot("planar3").joints[1].upper


@pytest.mark.parametrize("robot, steps", [("planar3", (0.1, 1.0, 0.1)), ("kuka_iiwa14", (1.0, 1.0, 1.0))])
def test_scenario_1_solved_on_other_robots(robot, steps):
    result = run_task(TaskRequest(scenario=1, robot=robot, steps=steps))
    data = result_json(result)
    assert data["status"] == "reached" and data["error_mm"] < 1.0 and data["robot"] == robot
    assert len(data["joints_q"]) == load_robot(robot).n_joints
    # The final state, recomputed by an independent chain, is at the target.
    final = result.final.state_key
    assert np.linalg.norm(effector_position(result.task.model, RobotState.from_key(final))
                          - np.array(data["target_mm"])) < 1.0


def test_prismatic_joint_moves_by_the_translation_step():
    result = run_task(TaskRequest(target_mm=(500.0, 300.0, 650.0), robot=str(USER_YAML), steps=(1.0, 2.0, 1.0),
                                  joints_q=(0.0, 100.0, 0.0), max_rounds=300, step_policy="fixed"))
    lifts = sorted({round(row.state_key[4], 9) for row in result.trace})
    assert len(lifts) > 1 and all(abs((v - 100.0) / 2.0 - round((v - 100.0) / 2.0)) < 1e-6 for v in lifts)
    assert result_json(result)["joint_units"] == ["deg", "mm", "deg"]
    from momas.trace import trace_rows

    assert sorted({float(cells[2]) for cells in trace_rows(result)}) == pytest.approx(lifts)  # Q2 in mm


@pytest.mark.slow
def test_cli_robot_option_and_robots_command():
    proc = momas_in_process("run", "--target", "-330,-630,1080", "--robot", "planar3", "--joints", "0,0,0,0", "--json")
    assert proc.returncode == 2 and "--joints: expected 3 numbers" in proc.stderr
    proc = momas_in_process("run", "--scenario", "1", "--robot", "nope.yaml")
    assert proc.returncode == 2 and "--robot: no built-in robot or file named 'nope.yaml'" in proc.stderr
    proc = momas_in_process("robots")
    assert proc.returncode == 0
    for name in BUILTIN_ROBOTS:
        assert f"{name}:" in proc.stdout
    assert "joint_a7" in proc.stdout and "synthetic:N" in proc.stdout
