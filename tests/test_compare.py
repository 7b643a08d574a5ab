"""`momas compare`: classical IK baselines, checked with forward kinematics, beside the agents."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import momas_in_process
from momas.robot.catalog import load_robot
from momas.robot.kinematics import effector_position
from momas.robot.state import RobotState


@pytest.fixture(scope="module")
def comparison(table1) -> dict:
    proc = momas_in_process("compare", "--compat", "thesis", "--json", "--repeats", "1")
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def _state(row: dict) -> RobotState:
    # Thesis-compatible mode: headings are in the original program's units (rad).
    base = row["base"]
    assert base["theta_unit"] == "thesis"
    return RobotState(base["x_mm"], base["y_mm"], base["theta"], tuple(math.radians(q) for q in row["joints_deg"]))


def test_every_case_and_method_is_there(comparison):
    keys = {(r["scenario"], r["fault"], r["method"]) for r in comparison["rows"]}
    assert len(keys) == len(comparison["rows"]) == 5 * 3 * 3
    assert {r["method"] for r in comparison["rows"]} == {"agents", "base_then_arm", "whole_body"}


def test_classical_methods_reach_the_fault_free_targets_by_forward_kinematics(comparison, table1):
    model = load_robot()
    for row in comparison["rows"]:
        target = table1["scenarios"][row["scenario"] - 1]["target_mm"]
        error = float(np.linalg.norm(effector_position(model, _state(row)) - target))
        assert error == pytest.approx(row["error_mm"], abs=1e-6)  # the reported error is the real one
        if row["method"] != "agents" and row["fault"] == "none":
            assert error < 0.1, row


def test_classical_methods_respect_limits_and_locked_parts(comparison):
    model = load_robot()
    limits = [(math.degrees(j.min_rad), math.degrees(j.max_rad)) for j in model.joints]
    limits[1] = (limits[1][0], 87.0)  # thesis-compatible mode: joint 2's upper limit
    for row in comparison["rows"]:
        for q, (lo, hi) in zip(row["joints_deg"], limits):
            assert lo - 1e-6 <= q <= hi + 1e-6, row
        if row["fault"] == "joints34":
            assert row["joints_deg"][2] == 0.0 and row["joints_deg"][3] == 0.0
            if row["method"] != "agents":
                assert "told: q3, q4 locked" == row["fault_knowledge"]
        if row["fault"] == "base":
            assert (row["base"]["x_mm"], row["base"]["y_mm"], row["base"]["theta"]) == (0.0, 0.0, 0.0)


def test_agents_rows_equal_momas_run(comparison):
    row = next(r for r in comparison["rows"] if r["method"] == "agents" and r["scenario"] == 2 and r["fault"] == "base")
    data = json.loads(momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--broken-base", "--json").stdout)
    assert (row["iterations"], row["error_mm"], row["joints_deg"]) == (data["iterations"], data["error_mm"],
                                                                        data["joints_deg"])


def test_markdown_table(comparison):
    from momas.experiments.compare import markdown_table

    lines = markdown_table(comparison).strip().splitlines()
    assert lines[0].startswith("| scenario | fault | method |") and "theta (rad (thesis units))" in lines[0]
    assert len(lines) == 2 + 45 and sum("told: base locked" in line for line in lines) == 10


def test_markdown_header_says_which_joints_are_in_mm(comparison):
    from momas.experiments.compare import markdown_table

    assert comparison["joint_units"] == ["deg"] * 6
    assert "| joints q1..q6 (deg) |" in markdown_table(comparison).splitlines()[0]
    header = markdown_table({"compat": None, "joint_units": ["deg", "mm", "deg"], "rows": []}).splitlines()[0]
    assert header.endswith("| joints q1..q3 (deg; q2 in mm) |")


def test_bad_repeats():
    proc = momas_in_process("compare", "--repeats", "0")
    assert proc.returncode == 2 and "--repeats" in proc.stderr


PLANAR_LINKS_MM = (450.0, 400.0, 250.0)  # robots/planar3.yaml
PLANAR_MOUNT_MM = (200.0, 0.0, 450.0)
PLANAR_LIMITS_DEG = ((-90.0, 180.0), (-150.0, 150.0), (-150.0, 150.0))


def _planar_effector_mm(row: dict) -> np.ndarray:
    """The planar arm's closed form: the arm in the base's vertical x-z plane, the base on the floor."""
    q = np.radians(np.cumsum(row["joints_deg"]))
    reach = sum(l * math.cos(a) for l, a in zip(PLANAR_LINKS_MM, q))
    height = sum(l * math.sin(a) for l, a in zip(PLANAR_LINKS_MM, q))
    base = row["base"]
    heading = math.radians(base["theta"])
    forward = PLANAR_MOUNT_MM[0] + reach
    return np.array([base["x_mm"] + math.cos(heading) * forward, base["y_mm"] + math.sin(heading) * forward,
                     PLANAR_MOUNT_MM[2] + height])


@pytest.mark.slow
def test_compare_on_the_planar_robot_checked_by_its_closed_form(table1):
    proc = momas_in_process("compare", "--robot", "planar3", "--scenarios", "1", "--faults", "none,base", "--repeats", "1",
                 "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["robot"] == "planar3"
    assert {(r["fault"], r["method"]) for r in data["rows"]} == {
        (f, m) for f in ("none", "base") for m in ("agents", "base_then_arm", "whole_body")}
    target = table1["scenarios"][0]["target_mm"]
    for row in data["rows"]:
        assert len(row["joints_deg"]) == 3
        for q, (lo, hi) in zip(row["joints_deg"], PLANAR_LIMITS_DEG):
            assert lo - 1e-6 <= q <= hi + 1e-6, row
        error = float(np.linalg.norm(_planar_effector_mm(row) - target))
        assert error == pytest.approx(row["error_mm"], abs=1e-6)  # the reported error is the planar arm's
        if row["method"] != "agents" and row["fault"] == "none":
            assert error < 0.1, row
        if row["fault"] == "base":
            assert (row["base"]["x_mm"], row["base"]["y_mm"], row["base"]["theta"]) == (0.0, 0.0, 0.0)
    agents = next(r for r in data["rows"] if r["method"] == "agents" and r["fault"] == "none")
    # compare's agents take one fixed footstep triple (the thesis's): so does the run.
    run = json.loads(momas_in_process("run", "--scenario", "1", "--robot", "planar3", "--step-policy", "fixed", "--json").stdout)
    assert (agents["iterations"], agents["error_mm"], agents["joints_deg"]) == (
        run["iterations"], run["error_mm"], run["joints_deg"])


def test_compare_refuses_scenarios_that_do_not_fit_the_robot():
    proc = momas_in_process("compare", "--robot", "planar3", "--faults", "none", "--repeats", "1")
    assert proc.returncode == 2 and "--scenarios" in proc.stderr and "1, 2" in proc.stderr, proc.stderr
