"""RobotModel.fkine against the Robotics Toolbox for Python (an independent library: the golden
source): RTB rebuilds each robot from its source rows or URDF (RobotModel.to_rtb), composes the base
with spatialmath and evaluates fkine on random configurations. RTB is SI (m, prismatic q in m)."""

from __future__ import annotations

import importlib.util
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from momas.errors import InvalidInput
from momas.robot.catalog import load_robot

pytestmark = pytest.mark.skipif(importlib.util.find_spec("roboticstoolbox") is None, reason="roboticstoolbox is not installed")

ROBOTS = Path(__file__).parent / "robots"
CHECKED = ["robuter_ulm", "kuka_iiwa14", "planar3", str(ROBOTS / "user_dh_prismatic.yaml")]
SAMPLES = 50


def random_q(model, rng) -> np.ndarray:
    return rng.uniform(model.lower_limits, model.upper_limits)


def si(model, q) -> list[float]:
    """Our q (rad, mm) as RTB's (rad, m)."""
    return [v / 1000.0 if spec.prismatic else v for v, spec in zip(q, model.joints)]


def rtb_pose_mm(robot, q_si) -> np.ndarray:
    pose = robot.fkine(q_si).A.copy()
    pose[:3, 3] *= 1000.0
    return pose


@pytest.mark.parametrize("robot", CHECKED, ids=lambda r: Path(r).stem)
def test_fkine_in_the_arm_base_frame_matches_rtb(robot):
    model, rng = load_robot(robot), np.random.default_rng(0)
    theirs = model.to_rtb()
    assert theirs.n == model.n_joints
    for _ in range(SAMPLES):
        q = random_q(model, rng)
        np.testing.assert_allclose(model.fkine(q), rtb_pose_mm(theirs, si(model, q)), atol=1e-9)


@pytest.mark.parametrize("robot", CHECKED, ids=lambda r: Path(r).stem)
def test_fkine_in_the_world_frame_matches_rtb_with_the_base_pose(robot):
    model, rng = load_robot(robot), np.random.default_rng(1)
    for _ in range(10):
        q, base = random_q(model, rng), (rng.uniform(-5000, 5000), rng.uniform(-5000, 5000), rng.uniform(-math.pi, math.pi))
        theirs = model.to_rtb(base=base)
        np.testing.assert_allclose(model.fkine(q, base=base), rtb_pose_mm(theirs, si(model, q)), atol=1e-8)


def test_unit_deg_takes_revolute_joints_and_the_heading_in_degrees():
    model = load_robot(str(ROBOTS / "user_dh_prismatic.yaml"))  # q2 is prismatic: mm in both units
    q, base = np.array([0.4, 120.0, -0.7]), (300.0, -200.0, 0.5)
    q_deg = [math.degrees(q[0]), q[1], math.degrees(q[2])]
    np.testing.assert_array_equal(model.fkine(q_deg, unit="deg", base=(300.0, -200.0, math.degrees(0.5))),
                                  model.fkine([math.radians(q_deg[0]), q[1], math.radians(q_deg[2])],
                                              base=(300.0, -200.0, math.radians(math.degrees(0.5)))))
    np.testing.assert_allclose(model.fkine(q_deg, unit="deg", base=(300.0, -200.0, math.degrees(0.5))),
                               rtb_pose_mm(model.to_rtb(base=base), si(model, q)), atol=1e-9)


def test_a_wrong_unit_or_joint_count_is_one_line_naming_it():
    model = load_robot("planar3")
    with pytest.raises(InvalidInput, match="^unit: must be one of rad, deg, got 'grad'$"):
        model.fkine([0, 0, 0], unit="grad")
    with pytest.raises(InvalidInput, match=r"^q: expected 3 joint values \(robot planar3\), got 2$"):
        model.fkine([0, 0])


def test_the_comparison_can_fail():
    # RTB rebuilds the robot from its source rows: change one row's a_mm there and the poses differ.
    model = load_robot("planar3")
    rows = list(model.source.rows)
    rows[2] = dataclasses.replace(rows[2], a_mm=rows[2].a_mm + 1.0)
    wrong = dataclasses.replace(model, source=dataclasses.replace(model.source, rows=tuple(rows)))
    q = [0.3, -0.5, 0.8]
    assert np.abs(model.fkine(q) - rtb_pose_mm(wrong.to_rtb(), q)).max() > 0.5
