import numpy as np

from momas.experiments.random_targets import random_reachable_targets
from momas.robot.catalog import load_robot
from momas.robot.kinematics import effector_position
from momas.robot.state import RobotState


def test_random_targets_are_reproducible_and_reachable():
    model = load_robot()
    targets, bases, joints = random_reachable_targets(model, 50, seed=7, base_radius_mm=5000)
    again, _, _ = random_reachable_targets(model, 50, seed=7, base_radius_mm=5000)
    np.testing.assert_array_equal(targets, again)
    assert np.all(np.hypot(bases[:, 0], bases[:, 1]) <= 5000)
    for spec, column in zip(model.joints, joints.T):
        assert np.all((spec.min_rad <= column) & (column <= spec.max_rad))
    for t, b, q in zip(targets, bases, joints):
        np.testing.assert_allclose(effector_position(model, RobotState(b[0], b[1], b[2], tuple(q))), t, atol=1e-9)


def test_random_targets_stay_above_the_floor_the_robot_stands_on():
    """synthetic:12 puts some configurations' effector below the floor (z < 0): those are drawn again,
    so that every target is one the supervisor accepts as reachable; each is still the effector of
    the configuration returned with it."""
    model = load_robot("synthetic:12")
    targets, bases, joints = random_reachable_targets(model, 100, seed=0)
    assert targets.shape == (100, 3) and bases.shape == (100, 3) and joints.shape == (100, 12)
    assert np.all(targets[:, 2] >= 0.0)
    for t, b, q in zip(targets, bases, joints):
        np.testing.assert_allclose(effector_position(model, RobotState(b[0], b[1], b[2], tuple(q))), t, atol=1e-9)
    plain = np.random.default_rng(0).uniform(model.lower_limits, model.upper_limits, size=(100, 12))
    assert not np.array_equal(joints, plain)  # the plain draw has configurations below the floor
