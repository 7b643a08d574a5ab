"""Our forward kinematics against Robotics Toolbox, PyBullet and MuJoCo (momas validate-fk)."""

import json
from pathlib import Path

import pytest

from momas.fk_check import validate_fk
from momas.robot.catalog import BUILTIN_ROBOTS, load_robot

from conftest import momas_in_process

ROBOTS = Path(__file__).parent / "robots"
TOLERANCE_MM = 0.001


@pytest.mark.parametrize("against", ["rtb", "mujoco", "pybullet"])
@pytest.mark.parametrize("robot", [*BUILTIN_ROBOTS, "synthetic:12", str(ROBOTS / "user_dh_prismatic.yaml")])
def test_every_builtin_against_three_libraries(robot, against):
    data = validate_fk(load_robot(robot), against, samples=200, seed=1)
    assert data["samples"] == 200 and data["max_error_mm"] < TOLERANCE_MM


@pytest.mark.parametrize("against", ["mujoco", "pybullet"])
def test_user_urdf_with_general_axes(against):
    # rtb's URDF import only handles joint axes along x, y or z; this arm has a skew axis.
    data = validate_fk(load_robot(str(ROBOTS / "user_arm.urdf")), against, samples=200)
    assert data["max_error_mm"] < TOLERANCE_MM


@pytest.mark.slow
def test_rtb_refuses_a_urdf_with_a_skew_axis():
    proc = momas_in_process("validate-fk", "--against", "rtb", "--robot", str(ROBOTS / "user_arm.urdf"))
    assert proc.returncode == 2 and "--against: rtb's URDF import handles joint axes along x, y or z only; " \
        "joint j2" in proc.stderr


def test_the_check_can_fail():
    # A robot whose exported file disagrees with our chain must be caught: move the mount in the
    # model used by the library but not in ours.
    from dataclasses import replace

    import momas.fk_check as fk

    model = load_robot("planar3")
    shifted = replace(model, mount_mm=(model.mount_mm[0] + 0.01, *model.mount_mm[1:]))
    original = fk._LIBRARIES["mujoco"]
    try:
        fk._LIBRARIES["mujoco"] = lambda m, b, j: original(shifted, b, j)
        assert fk.validate_fk(model, "mujoco", samples=20)["max_error_mm"] == pytest.approx(0.01, abs=1e-6)
    finally:
        fk._LIBRARIES["mujoco"] = original


@pytest.mark.slow
def test_cli_json():
    proc = momas_in_process("validate-fk", "--against", "rtb", "--robot", "planar3", "--samples", "50", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert {"against": "rtb", "robot": "planar3", "samples": 50}.items() <= data.items()
    assert data["max_error_mm"] < TOLERANCE_MM and data["passed"] is True
    proc = momas_in_process("validate-fk", "--against", "rtb", "--samples", "0")
    assert proc.returncode == 2 and "--samples" in proc.stderr


@pytest.mark.slow
def test_exports_write_files_that_the_libraries_load(tmp_path):
    import mujoco
    import pybullet

    urdf, mjcf = tmp_path / "r.urdf", tmp_path / "r.xml"
    assert momas_in_process("export-urdf", "--robot", "kuka_iiwa14", "-o", str(urdf)).returncode == 0
    assert momas_in_process("export-mjcf", "--robot", "kuka_iiwa14", "-o", str(mjcf)).returncode == 0
    sim = mujoco.MjModel.from_xml_path(str(mjcf))
    assert sim.njnt == 3 + 7 and sim.nu == 10
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        names = [pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode()
                 for j in range(pybullet.getNumJoints(body, physicsClientId=client))]
        assert names[:3] == ["base_x", "base_y", "base_yaw"] and "joint_a7" in names
    finally:
        pybullet.disconnect(client)
    proc = momas_in_process("export-urdf", "-o", str(tmp_path / "missing" / "r.urdf"))
    assert proc.returncode == 2 and "--output" in proc.stderr
