"""Forward kinematics against the published numbers, an independent library, and invariants."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics
from momas.robot.kinematics import effector_pose, effector_poses, effector_position, euler_angles_rad
from momas.robot.state import RobotState

MODEL = load_robot("robuter_ulm")
LIMITS = [(j.min_rad, j.max_rad) for j in MODEL.joints]


def state_from_deg(base_xy_mm, theta_rad, joints_deg) -> RobotState:
    return RobotState(base_xy_mm[0], base_xy_mm[1], theta_rad, tuple(math.radians(q) for q in joints_deg))


def test_zero_configuration_is_the_published_effector_position():
    p = effector_position(MODEL, RobotState(0.0, 0.0, 0.0, (0.0,) * 6))
    np.testing.assert_allclose(p, [432.0, -108.49, 434.0], atol=1e-9)


def test_table1_initial_distances(table1):
    for scenario in table1["scenarios"]:
        state = state_from_deg((0, 0), 0.0, scenario["joints_deg"])
        distance = np.linalg.norm(effector_position(MODEL, state) - scenario["target_mm"])
        assert distance == pytest.approx(scenario["initial_distance_mm"], abs=1e-4)


def test_every_annex_b_row(annex_b):
    header, rows = annex_b
    col = {name: i for i, name in enumerate(header)}
    target = np.array([-330.0, -630.0, 1080.0])
    for row in rows:
        v = [float(x) for x in row]
        joints = [v[col[f"Q{k}"]] for k in range(1, 7)]
        # Theta_Base is in the original program's units: a plain number used as radians.
        state = state_from_deg((v[col["X_Base"]], v[col["Y_Base"]]), v[col["Theta_Base"]], joints)
        p = effector_position(MODEL, state)
        np.testing.assert_allclose(p, [v[col["X_E"]], v[col["Y_E"]], v[col["Z_E"]]], atol=1e-3)
        assert np.linalg.norm(p - target) == pytest.approx(v[col["Error_mm"]], abs=1e-3)


def random_states(rng, n):
    lo, hi = np.array(LIMITS).T
    joints = rng.uniform(lo, hi, size=(n, 6))
    bases = np.column_stack([rng.uniform(-5000, 5000, n), rng.uniform(-5000, 5000, n), rng.uniform(-7, 7, n)])
    return bases, joints


def test_batch_equals_single():
    bases, joints = random_states(np.random.default_rng(1), 200)
    batch = effector_poses(MODEL, bases, joints)
    for b, q, pose in zip(bases, joints, batch):
        single = effector_pose(MODEL, RobotState(b[0], b[1], b[2], tuple(q)))
        np.testing.assert_allclose(pose, single, atol=1e-9)


def test_incremental_kinematics_equals_full_chain():
    bases, joints = random_states(np.random.default_rng(2), 100)
    target = (-330.0, -630.0, 1080.0)
    kin = IncrementalKinematics(MODEL)
    for b, q in zip(bases, joints):
        state = RobotState(b[0], b[1], b[2], tuple(q))
        chain = kin.chain_pass(state.key(), target)
        full = effector_position(MODEL, state)
        np.testing.assert_allclose(chain.effector_mm, full, atol=1e-9)
        for k in range(6):
            moved = list(q)
            moved[k] += 0.3
            expected = np.linalg.norm(effector_position(MODEL, RobotState(b[0], b[1], b[2], tuple(moved))) - target)
            assert chain.joint_distance_mm(k, moved[k]) == pytest.approx(expected, abs=1e-8)
        x, y, t = b[0] + 12.0, b[1] - 7.0, b[2] + 0.4
        expected = np.linalg.norm(effector_position(MODEL, RobotState(x, y, t, tuple(q))) - target)
        assert chain.base_distance_mm(x, y, t) == pytest.approx(expected, abs=1e-8)


def test_euler_angles_rebuild_the_rotation_with_scipy():
    # docs/spec.md's classical Euler angles are intrinsic z-x-z: M_R_E = Rz(psi) Rx(theta) Rz(phi).
    _, joints = random_states(np.random.default_rng(3), 100)
    for q in joints:
        pose = MODEL.fkine(q)
        rebuilt = Rotation.from_euler("ZXZ", euler_angles_rad(pose)).as_matrix()
        np.testing.assert_allclose(rebuilt, pose[:3, :3], atol=1e-12)


joint_vectors = st.tuples(*(st.floats(lo, hi) for lo, hi in LIMITS))
poses = st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(-10, 10))


@settings(max_examples=200, deadline=None)
@given(joints=joint_vectors, first=poses, second=poses)
def test_base_motion_keeps_height_and_distance_to_the_base_axis(joints, first, second):
    def height_and_radius(pose):
        p = effector_position(MODEL, RobotState(pose[0], pose[1], pose[2], joints))
        return p[2], math.hypot(p[0] - pose[0], p[1] - pose[1])

    h1, r1 = height_and_radius(first)
    h2, r2 = height_and_radius(second)
    assert h1 == pytest.approx(h2, abs=1e-9)
    assert r1 == pytest.approx(r2, abs=1e-6)
