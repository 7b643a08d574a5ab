"""Orientation targets: the O(1) orientation terms against scipy's rotations, and the controller."""

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import momas_in_process
from momas.api import TaskRequest, result_json, run_task
from momas.experiments.classical import solve_classical
from momas.experiments.policy_study import orientation_request
from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics, rotation_from_euler_rad
from momas.robot.kinematics import effector_pose
from momas.robot.state import RobotState

MODEL = load_robot()


def reference_f_obj(key, target, rotation, weight):
    pose = effector_pose(MODEL, RobotState.from_key(key))
    angle_deg = math.degrees((Rotation.from_matrix(np.array(rotation)).inv() * Rotation.from_matrix(pose[:3, :3])).magnitude())
    return math.hypot(np.linalg.norm(pose[:3, 3] - target), weight * angle_deg)


def test_the_pose_pass_matches_full_kinematics_and_scipy():
    rng = np.random.default_rng(7)
    kinematics = IncrementalKinematics(MODEL)
    for _ in range(20):
        euler = rng.uniform(-3, 3, 3)
        rotation = rotation_from_euler_rad(*euler)
        assert np.allclose(rotation, Rotation.from_euler("ZXZ", euler).as_matrix())
        key = (*rng.uniform(-500, 500, 2), rng.uniform(-3, 3), *rng.uniform(-1, 1, 6))
        target = tuple(rng.uniform(-800, 800, 3))
        pose = kinematics.pose_pass(key, target, rotation, 3.0)
        assert pose.distance_mm == pytest.approx(reference_f_obj(key, target, rotation, 3.0), abs=1e-6)
        for joint in range(6):
            moved = list(key)
            moved[3 + joint] += 0.2
            assert pose.joint_distance_mm(joint, moved[3 + joint]) == pytest.approx(
                reference_f_obj(moved, target, rotation, 3.0), abs=1e-6)
        moved = (key[0] + 40, key[1] - 30, key[2] + 0.5, *key[3:])
        assert pose.base_distance_mm(*moved[:3]) == pytest.approx(reference_f_obj(moved, target, rotation, 3.0), abs=1e-6)


def test_a_full_pose_is_reached():
    # Scenario 3's target with the gripper horizontal along +x (psi 90, theta 90, phi 90).
    result = run_task(TaskRequest(scenario=3, steps=(8, 100, 8), step_policy="fuzzy", tolerance_mm=0.01,
                                  target_orientation_deg=(90, 90, 90)))
    assert result.final.error_mm < 0.01 and result.orientation_error_deg < 0.01
    key = result.final.state_key
    assert reference_f_obj(key, result.task.target_mm, result.task.target_rotation, 5.0) < 0.01


@pytest.mark.slow
def test_orientation_error_is_in_the_json_only_with_an_orientation_target():
    plain = result_json(run_task(TaskRequest(scenario=1)))
    assert "orientation_error_deg" not in plain and "target_orientation_deg" not in plain
    oriented = json.loads(momas_in_process("run", "--scenario", "3", "--steps", "8,100,8", "--step-policy", "fuzzy",
                                "--tolerance", "0.01", "--target-orientation", "90,90,90", "--json", check=True).stdout)
    assert oriented["orientation_error_deg"] < 0.01 and oriented["target_orientation_deg"] == [90, 90, 90]
    assert oriented["orientation_weight_mm_per_deg"] == 5


@pytest.mark.parametrize("scenario", [1, 2, 3, 4, 5])
def test_the_classical_pose_ik_reaches_every_thesis_target_with_the_study_orientation_within_the_limits(scenario):
    # The independent check that the study's orientation (gripper horizontal along +x) is reachable.
    solved = solve_classical("whole_body", orientation_request(scenario))
    pose = effector_pose(MODEL, solved.final)
    angle_deg = math.degrees((Rotation.from_matrix(np.array(solved.task.target_rotation)).inv()
                              * Rotation.from_matrix(pose[:3, :3])).magnitude())
    assert np.linalg.norm(pose[:3, 3] - solved.task.target_mm) < 1e-6 and angle_deg < 1e-6
    assert solved.orientation_error_deg == pytest.approx(angle_deg, abs=1e-6)
    joints = np.array(solved.final.q)
    assert np.all(joints >= MODEL.lower_limits - 1e-12) and np.all(joints <= MODEL.upper_limits + 1e-12)


@pytest.mark.slow
def test_the_agents_reach_the_full_pose_on_the_five_thesis_targets():
    # Adaptive steps from (8, 100, 8) with escapes (seed 0), tolerance 0.01 on the weighted pose error.
    for scenario in (1, 2, 3, 4, 5):
        result = run_task(orientation_request(scenario))
        assert result.status == "reached", scenario
        assert result.final.error_mm < 0.01 and result.orientation_error_deg < 0.002, scenario
        task = result.task
        assert reference_f_obj(result.final.state_key, task.target_mm, task.target_rotation, 5.0) < 0.01
