"""A state key is read only through momas.robot.state_key (or momas.robot.state.RobotState): no module
of src/momas indexes the flat (x_mm, y_mm, theta_rad, q1, ..., qn) tuple by hand; and the accessors
agree with the robot's geometry (a prismatic joint's value is a length in mm along its axis)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from momas.robot.catalog import load_robot
from momas.robot.kinematics import effector_position
from momas.robot.state import RobotState
from momas.robot.state_key import (BASE_LEN, base_of, heading_of, joint_index, joint_of, joints_of, make_key,
                                   with_base, with_joint)

SRC = Path(__file__).resolve().parent.parent / "src" / "momas"
ACCESSOR = SRC / "robot" / "state_key.py"
PRISMATIC_ROBOT = str(Path(__file__).with_name("robots") / "user_dh_prismatic.yaml")

# A bare index into a state: joint j at [3 + j], the base at [:3], the joints at [3:], x/y/theta at
# key[0..2], the joint count as len(...) - 3.
BARE_INDEX = re.compile(r"\[\s*3\s*\+|\[\s*:\s*3\s*\]|\[\s*3\s*:\s*\]|\b\w*(?:key|state|start)\[\s*[0-3]\s*\]"
                        r"|len\([^)]*\)\s*-\s*3\b|\[\s*\w+\s*-\s*3\s*\]|\b2 \+ int\(")
# Not states: the first three rows of a 6-row Jacobian, and xyz of a point in mm.
NOT_A_STATE = re.compile(r"jacob0\([^)]*\)\[:3\]|_mm\[:3\]")


def bare_index_sites() -> list[str]:
    sites = []
    for path in sorted(SRC.rglob("*.py")):
        if path == ACCESSOR:
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if BARE_INDEX.search(NOT_A_STATE.sub("", line)):
                sites.append(f"{path.relative_to(SRC)}:{number}: {line.strip()}")
    return sites


def test_no_module_indexes_a_state_key_by_hand():
    assert bare_index_sites() == [], "read states with momas.robot.state_key or RobotState (CONTRIBUTING.md)"


@pytest.mark.parametrize("line", ["q = key[3 + joint]", "pose = state_key[:3]", "joints = key[3:]",
                                  "x = key[0]", "n = len(row.state_key) - 3", "columns[index - 3] = c"])
def test_the_rule_catches_a_bare_index(line):
    assert BARE_INDEX.search(NOT_A_STATE.sub("", line))


@pytest.mark.parametrize("line", ["rows = chain.jacob0(q)[:3]", "x, y, z = target_mm[:3]", "q = joint_of(key, j)"])
def test_the_rule_lets_non_states_be(line):
    assert not BARE_INDEX.search(NOT_A_STATE.sub("", line))


KEY = (120.0, -40.0, 0.5, 0.1, 250.0, -0.3)  # x_mm, y_mm, theta_rad, q1_rad, q2_mm (prismatic), q3_rad


def test_the_accessors_read_the_layout():
    assert BASE_LEN == 3
    assert base_of(KEY) == (120.0, -40.0, 0.5)
    assert heading_of(KEY) == 0.5
    assert joints_of(KEY) == (0.1, 250.0, -0.3)
    assert [joint_of(KEY, j) for j in range(3)] == [0.1, 250.0, -0.3]
    assert [KEY[joint_index(j)] for j in range(3)] == [0.1, 250.0, -0.3]
    assert make_key((1.0, 2.0, 3.0), (4.0,)) == (1.0, 2.0, 3.0, 4.0)


def test_the_accessors_read_arrays_too():
    d = np.array(KEY)
    assert list(base_of(d)) == [120.0, -40.0, 0.5] and list(joints_of(d)) == [0.1, 250.0, -0.3]


def test_with_joint_and_with_base_change_only_their_part():
    assert with_joint(KEY, 1, 300.0) == (120.0, -40.0, 0.5, 0.1, 300.0, -0.3)
    assert with_joint(KEY, 2, 0.0) == (120.0, -40.0, 0.5, 0.1, 250.0, 0.0)
    assert with_base(KEY, (0.0, 0.0, 0.0)) == (0.0, 0.0, 0.0, 0.1, 250.0, -0.3)
    assert with_joint(list(KEY), 0, 1.0) == (120.0, -40.0, 0.5, 1.0, 250.0, -0.3)


def test_robot_state_round_trips_its_key():
    state = RobotState.from_key(KEY)
    assert (state.base_x_mm, state.base_y_mm, state.base_theta_rad) == state.base_pose == (120.0, -40.0, 0.5)
    assert state.q == (0.1, 250.0, -0.3)
    assert state.key() == KEY
    assert RobotState.from_key(list(KEY)) == state


def _effector_mm(model, key) -> np.ndarray:
    return np.asarray(effector_position(model, RobotState.from_key(key)), dtype=float)


def test_a_prismatic_joints_value_is_a_length_in_mm_along_its_axis():
    """Sliding the lift (joint 2, prismatic) by 80 mm moves the effector by exactly 80 mm (a pure
    translation along the joint's axis), whatever the other joints."""
    model = load_robot(PRISMATIC_ROBOT)
    assert model.joints[1].prismatic
    key = (0.0, 0.0, 0.0, 0.4, 100.0, -0.7)
    moved = with_joint(key, 1, joint_of(key, 1) + 80.0)
    assert np.linalg.norm(_effector_mm(model, moved) - _effector_mm(model, key)) == pytest.approx(80.0, abs=1e-9)


def test_the_base_pose_is_in_mm_and_rad_in_the_world_frame():
    """Moving the base 100 mm along the world x axis moves the effector by (100, 0, 0) mm; turning it
    by pi about the world z axis through the base origin mirrors the effector's x and y."""
    model = load_robot(PRISMATIC_ROBOT)
    key = (0.0, 0.0, 0.0, 0.4, 100.0, -0.7)
    x_mm, y_mm, theta_rad = base_of(key)
    shifted = with_base(key, (x_mm + 100.0, y_mm, theta_rad))
    np.testing.assert_allclose(_effector_mm(model, shifted) - _effector_mm(model, key), [100.0, 0.0, 0.0], atol=1e-9)
    turned = _effector_mm(model, with_base(key, (x_mm, y_mm, theta_rad + math.pi)))
    original = _effector_mm(model, key)
    np.testing.assert_allclose(turned, [-original[0], -original[1], original[2]], atol=1e-9)
