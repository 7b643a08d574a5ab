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
