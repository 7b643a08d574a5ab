"""Link geometry and 3-D obstacles: the robot file's shapes, their exports, the swept-volume checks
(coal) and table_reach.yaml, checked independently in PyBullet."""

from __future__ import annotations

import importlib.util
import json
import math
import re
import subprocess
import sys
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest

from momas.acl.message import Performative
from momas.api import build_agents, resolve, result_json, run_task
from momas.control.collision import SWEEP_RESOLUTION_MM, CollisionChecker, task_checker
from momas.control.obstacle_kinds import parse_obstacles
from momas.errors import InvalidInput, RobotFileError
from momas.robot.catalog import load_robot
from momas.robot.document import model_from_document, robot_document
from momas.robot.export import to_mjcf, to_urdf
from momas.robot.model import parse_robot
from momas.scenario_files import load_scenario_file
from factories import make_task

pytestmark = pytest.mark.skipif(importlib.util.find_spec("coal") is None, reason="coal is not installed")

TABLE_REACH = str(resources.files("momas.scenarios").joinpath("examples", "table_reach.yaml"))


@pytest.fixture(scope="module")
def table_reach():
    """(the request, its run with the table, the same task's run without it)."""
    request = load_scenario_file(TABLE_REACH)
    return request, run_task(request), run_task(replace(request, obstacles=()))


def sphere(x, y, z, r):
    return {"sphere": {"centre_mm": [x, y, z], "radius_mm": r}}


def solids(*items):
    """The typed obstacles of scenario-file items (what a CollisionChecker takes)."""
    return parse_obstacles(list(items))


# --- the robot file -------------------------------------------------------------------------

def test_the_ulm_links_lie_along_the_thesis_mdh_table():
    shapes = {s.name: s for s in load_robot("robuter_ulm").geometry}
    assert [s.kind for s in shapes.values()] == ["box", "cylinder", "capsule", "capsule", "capsule", "sphere",
                                                "cylinder", "box"]
    # docs/spec.md section 1: d1 = 290, upper arm a = 402 with the 113 mm elbow offset, forearm d4 = 389,
    # effector d6 = 220.
    assert shapes["mount"].length_mm == pytest.approx(290)
    assert shapes["joint2"].length_mm == pytest.approx(math.hypot(402, 113))
    assert shapes["joint3"].length_mm == pytest.approx(389)
    assert shapes["joint5"].length_mm == pytest.approx(220)
    assert shapes["base"].size_mm == (1000, 700, 400)


def test_a_link_shape_ends_at_the_next_frame_in_the_world():
    model = load_robot("robuter_ulm")
    key = (120.0, -40.0, 0.3, 0.2, 0.5, 0.9, -0.4, 0.3, 0.1)
    forearm = next(s for s in model.geometry if s.name == "joint3")
    checker = CollisionChecker(model, (), 20.0)
    placed = checker._placed(key)[model.geometry.index(forearm)]
    axis = placed.getRotation()[:, 2] * forearm.length_mm / 2
    ends = [placed.getTranslation() - axis, placed.getTranslation() + axis]
    # The forearm runs from joint 3's frame to joint 4's: by the model's own reference fkine, the
    # wrist centre is the effector less d6 along the effector's z axis.
    effector = model.fkine(key[3:], base=key[:3])
    wrist = effector[:3, 3] - 220 * effector[:3, 2]
    assert min(np.linalg.norm(e - wrist) for e in ends) < 1e-6


def test_the_geometry_travels_in_the_robot_document():
    model = load_robot("robuter_ulm")
    assert model_from_document(robot_document(model)).geometry == model.geometry


@pytest.mark.parametrize("geometry, key", [
    ({"links": [{"shape": "capsule", "radius_mm": 10}]}, "geometry.links"),
    ({"links": [None, {"shape": "capsule", "radius_mm": -1}, None, None]}, "geometry.links[1].radius_mm"),
    ({"links": [None, {"shape": "cone", "radius_mm": 5}, None, None]}, "geometry.links[1].shape"),
    ({"gripper": {"size_mm": [1, 2]}}, "geometry.gripper.size_mm"),
    ({"base": {"height_mm": 0}}, "geometry.base.height_mm"),
    ({"wheels": 4}, "geometry.wheels"),
])
def test_a_bad_geometry_names_its_key(geometry, key):
    data = {"name": "p", "units": {"length": "mm", "angle": "deg"}, "mount_mm": [0, 0, 0],
            "base": {"type": "differential_drive", "footprint_mm": [500, 400]}, "geometry": geometry,
            "chain": [{"alpha": 0, "a": 100, "d": 0, "theta": "q", "limits": [-90, 90]}] * 3}
    with pytest.raises(RobotFileError, match="^x: " + re.escape(key) + ": "):
        parse_robot(data, "x")


def test_the_exports_carry_the_shapes_and_the_urdf_reads_back(tmp_path):
    """The URDF's <collision> elements, read back, measure the same distances (the capsules as a
    cylinder and two spheres) with the base joints of the export as the read-back arm's first joints."""
    model = load_robot("robuter_ulm")
    text = to_urdf(model)
    assert text.count("<collision") == text.count("<visual") == 8 + 2 * 3  # three capsules: 3 parts each
    assert to_mjcf(model).count('group="3"') == 8
    path = tmp_path / "ulm.urdf"
    path.write_text(text)
    back = load_robot(path)
    assert len(back.geometry) == 14 and back.n_joints == 9
    obstacles = solids(*(sphere(x, y, z, 30) for x, y, z in ((700, 0, 900), (300, 400, 500), (0, 0, 1500))))
    original, again = CollisionChecker(model, obstacles, 0), CollisionChecker(back, obstacles, 0)
    for key in ((0, 0, 0, 0, 0, 0, 0, 0, 0), (100, -50, 0.4, 0.3, 0.6, 1.2, -0.5, 0.4, 0.8)):
        assert again.distances_mm((0, 0, 0, *key))[0] == pytest.approx(original.distances_mm(key)[0], abs=1e-6)


def test_mujoco_loads_the_mjcf_with_unchanged_masses():
    mujoco = pytest.importorskip("mujoco")
    model = load_robot("robuter_ulm")
    sim = mujoco.MjModel.from_xml_string(to_mjcf(model))
    assert sorted(sim.body_mass.tolist()) == [0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 20.0]
    assert all(sim.geom_contype[g] == 0 for g in range(sim.ngeom))


# --- the checks -------------------------------------------------------------------------------

def test_the_swept_volume_is_checked_not_only_the_end_states():
    """planar3's wrist swings 60 deg through a small ball: clear at both ends, hit half-way."""
    model = load_robot("planar3")
    start = (0.0, 0.0, 0.0, 0.0, 0.0, math.radians(-30))
    end = (0.0, 0.0, 0.0, 0.0, 0.0, math.radians(30))
    # The wrist link runs from (200 + 850, 0, 450) 250 mm along its angle: at 0 deg it points along +x.
    checker = CollisionChecker(model, solids(sphere(1050 + 200, 0, 450, 20)), 20.0)
    assert checker.margin_mm(start) > 0 and checker.margin_mm(end) > 0
    assert not checker.move_free(start, end)
    assert checker.move_free(start, (0.0, 0.0, 0.0, 0.0, 0.0, math.radians(-40)))


def test_two_non_adjacent_links_may_not_touch():
    model = load_robot("planar3")
    checker = CollisionChecker(model, solids(sphere(0, 0, 3000, 10)), 20.0)
    folded = (0.0, 0.0, 0.0, 0.0, math.radians(150), math.radians(150))
    assert checker.distances_mm(folded)[1] < 0
    assert not checker.move_free((0.0, 0.0, 0.0, 0.0, math.radians(150), 0.0), folded)


def test_the_path_report_finds_a_collision_between_two_clear_states():
    model = load_robot("planar3")
    checker = CollisionChecker(model, solids(sphere(1250, 0, 450, 20)), 20.0)
    report = checker.path_report([(0, 0, 0, 0, 0, math.radians(-30)), (0, 0, 0, 0, 0, math.radians(30))])
    assert report["collisions"] == 1 and report["min_clearance_mm"] < 0


# --- tasks ------------------------------------------------------------------------------------

def test_table_reach_reaches_over_the_table_without_touching_it(table_reach):
    request, with_table, _ = table_reach
    out = result_json(with_table)
    assert out["status"] == "reached" and out["error_mm"] < 1.0
    assert out["collisions"] == 0
    assert out["min_clearance_mm"] >= request.clearance_mm - SWEEP_RESOLUTION_MM / 2


def test_without_the_table_the_same_agents_pass_through_it(table_reach):
    request, _, without = table_reach
    assert without.status == "reached"
    report = task_checker(resolve(request)).path_report([row.state_key for row in without.trace])
    assert report["collisions"] > 0 and report["min_clearance_mm"] < -50


def test_pybullet_sees_no_penetration_with_the_table_and_one_without(table_reach):
    """Independent check: the exported URDF's collision shapes and the table as a box in PyBullet."""
    pybullet = pytest.importorskip("pybullet")
    request, with_table, without = table_reach
    task = resolve(request)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        import tempfile
        with tempfile.NamedTemporaryFile("w", suffix=".urdf") as urdf:
            urdf.write(to_urdf(task.model))
            urdf.flush()
            robot = pybullet.loadURDF(urdf.name, useFixedBase=True, physicsClientId=client)
        box = task.solids[0]
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[v / 2000 for v in box.size_mm],
                                              physicsClientId=client)
        table = pybullet.createMultiBody(0, shape, basePosition=[v / 1000 for v in box.centre_mm],
                                         physicsClientId=client)
        joints = [j for j in range(pybullet.getNumJoints(robot, physicsClientId=client))
                  if pybullet.getJointInfo(robot, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]

        def distance_mm(key):
            for j, value in zip(joints, (key[0] / 1000, key[1] / 1000, *key[2:])):
                pybullet.resetJointState(robot, j, value, physicsClientId=client)
            return 1000 * min(p[8] for p in pybullet.getClosestPoints(robot, table, 2.0, physicsClientId=client))

        assert min(distance_mm(row.state_key) for row in with_table.trace) > request.clearance_mm - 1e-6
        assert min(distance_mm(row.state_key) for row in without.trace) < 0
    finally:
        pybullet.disconnect(physicsClientId=client)


@pytest.mark.parametrize("changes", [{"joints_q": (0, 0, 0, 0, 0, 0), "escapes": 20, "seed": 1},
                                     {"step_policy": "adaptive"}])
def test_escapes_and_adaptive_steps_keep_the_clearance(changes):
    """From the home configuration the arm hangs in front of the table and the descent stalls
    there; restarts along free lines get it out."""
    request = replace(load_scenario_file(TABLE_REACH), max_rounds=1500, **changes)
    out = result_json(run_task(request))
    assert out["status"] == "reached" and out["error_mm"] < 1.0
    assert out.get("escapes", {"tried": 1})["tried"] >= 1
    assert out["collisions"] == 0
    assert out["min_clearance_mm"] >= request.clearance_mm - SWEEP_RESOLUTION_MM / 2


def test_an_agent_in_another_process_gets_the_shapes_and_the_scene():
    """What travels in the round-1 CFP's contract terms (JSON) is enough to rebuild the agents'
    collision checks; the scene travels there once, not in every CFP."""
    from momas.control.contract_terms import KinematicsPool, contractor_from_terms
    from momas.control.collision import checker_for

    task = resolve(load_scenario_file(TABLE_REACH))
    supervisor, _ = build_agents(task)
    cfp = next(m for m in supervisor.start() if m.performative is Performative.CFP)
    terms = json.loads(json.dumps(cfp.content["task"]))
    assert "scene" not in cfp.content and terms["scene"]["clearance_mm"] == task.clearance_mm
    agent = contractor_from_terms("joint3", terms, KinematicsPool())
    remote = checker_for(agent.kinematics.model, terms["scene"])
    assert agent.kinematics.model.geometry == task.model.geometry
    key = task.initial.key()
    assert remote.distances_mm(key) == task_checker(task).distances_mm(key)


def test_a_task_without_3d_obstacles_has_no_scene_and_no_new_keys():
    from momas.control.collision import checker_for

    task = make_task(scenario=2)
    assert task_checker(task) is None and task.solids == ()
    assert checker_for(task.model, None) is None  # what an agent gets from terms without a scene
    assert not {"min_clearance_mm", "collisions", "clearance_mm"} & result_json(run_task(task)).keys()


@pytest.mark.parametrize("obstacle, message", [
    ({"box": {"centre_mm": [1, 2, 3], "size_mm": [1, -2, 3]}}, r"^obstacles\[0\]\.box\.size_mm: "),
    ({"box": {"centre_mm": [1, 2], "size_mm": [1, 2, 3]}}, r"^obstacles\[0\]\.box\.centre_mm: "),
    ({"cylinder": {"centre_mm": [1, 2, 3], "radius_mm": 5}}, r"^obstacles\[0\]\.cylinder\.height_mm: "),
    ({"sphere": {"centre_mm": [1, 2, 3], "radius_mm": 5, "colour": 1}}, r"^obstacles\[0\]\.sphere\.colour: "),
    (sphere(432, -108, 434, 10), r"^obstacles: the initial state is .* closer than clearance_mm 20 mm"),
])
def test_bad_3d_obstacles_are_refused_in_one_line(obstacle, message):
    with pytest.raises(InvalidInput, match=message):
        make_task(target_mm=(1000, 0, 800), obstacles=(obstacle,))


def test_a_robot_without_geometry_refuses_3d_obstacles():
    with pytest.raises(InvalidInput, match="robot synthetic:4 has no collision geometry"):
        make_task(target_mm=(1000, 0, 800), robot="synthetic:4", obstacles=(sphere(0, 0, 3000, 10),))


@pytest.mark.slow
def test_the_cli_reports_clearance_and_collisions():
    out = subprocess.run([sys.executable, "-m", "momas", "run", "--scenario-file", TABLE_REACH, "--clearance-mm", "25",
                          "--json"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["clearance_mm"] == 25 and result["collisions"] == 0 and result["min_clearance_mm"] >= 24.5
