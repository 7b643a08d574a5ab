"""`momas validate-fk`: our forward kinematics against independent libraries.

Random configurations (joints uniform within their limits; for a mobile base, x and y uniform in
+-5 m and the heading in [-pi, pi)) go through `momas.robot.kinematics.effector_poses` and through
one of:
  rtb       Robotics Toolbox for Python: the robot rebuilt by RTB from the *source* rows or the
            URDF file (momas.robot.rtb_bridge, RobotModel.to_rtb), its base placed by spatialmath;
  pybullet  PyBullet loading the URDF that `momas export-urdf` writes (base: a planar x/y/yaw chain);
  mujoco    MuJoCo loading the MJCF that `momas export-mjcf` writes.
The result is the largest effector position difference in mm.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from momas.errors import must_be
from momas.optional import require
from momas.robot.export import EFFECTOR, to_mjcf, to_urdf
from momas.robot.kinematics import effector_poses
from momas.robot.model import RobotModel
from momas.robot.rtb_bridge import MM_TO_M, check_urdf_axes, place_base, rtb_robot

AGAINST = ("rtb", "pybullet", "mujoco")
BASE_RANGE_MM = 5000.0


def random_configurations(model: RobotModel, samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(bases (N, 3) as x_mm, y_mm, theta_rad; joints (N, n) in rad or mm), reproducible by seed."""
    rng = np.random.default_rng(seed)
    joints = rng.uniform(model.lower_limits, model.upper_limits, size=(samples, model.n_joints))
    if not model.base.mobile:
        return np.zeros((samples, 3)), joints
    bases = np.column_stack([rng.uniform(-BASE_RANGE_MM, BASE_RANGE_MM, samples),
                             rng.uniform(-BASE_RANGE_MM, BASE_RANGE_MM, samples),
                             rng.uniform(-np.pi, np.pi, samples)])
    return bases, joints


def validate_fk(model: RobotModel, against: str, samples: int = 200, seed: int = 0) -> dict[str, Any]:
    """Compare our effector positions with library `against` over `samples` configurations."""
    if against not in AGAINST:
        raise must_be("against", f"one of {', '.join(AGAINST)}", f"{against!r}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise must_be("samples", "an integer >= 1", f"{samples!r}")
    require({"rtb": "roboticstoolbox"}.get(against, against), "against")
    bases, joints = random_configurations(model, samples, seed)
    ours_mm = effector_poses(model, bases, joints)[:, :3, 3]
    theirs_mm, version = _LIBRARIES[against](model, bases, joints)
    errors = np.linalg.norm(ours_mm - theirs_mm, axis=1)
    return {"against": against, "robot": model.name, "samples": samples, "max_error_mm": float(errors.max()),
            "mean_error_mm": float(errors.mean()), "seed": seed, "library_version": version,
            "joints": model.n_joints, "base": model.base.kind}


def _planar_values(model: RobotModel, base: np.ndarray, q: np.ndarray) -> list[float]:
    """The exported files' joint values (SI): base x, y (m), yaw (rad) if mobile, then the arm."""
    arm = [v * MM_TO_M if spec.prismatic else v for v, spec in zip(q, model.joints)]
    return ([base[0] * MM_TO_M, base[1] * MM_TO_M, base[2]] if model.base.mobile else []) + arm


def _rtb(model: RobotModel, bases: np.ndarray, joints: np.ndarray):
    import roboticstoolbox as rtb

    if model.source is not None and model.source.convention == "urdf":
        check_urdf_axes(model.source.urdf_path, "against", ": use --against mujoco or pybullet")
    robot = rtb_robot(model, field="against")
    out = []
    for base, q in zip(bases, joints):
        place_base(robot, model, base)
        out.append(robot.fkine([v * MM_TO_M if s.prismatic else v for v, s in zip(q, model.joints)]).t / MM_TO_M)
    return np.array(out), rtb.__version__


def _pybullet(model: RobotModel, bases: np.ndarray, joints: np.ndarray):
    import pybullet

    client = pybullet.connect(pybullet.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / f"{model.name.replace(':', '_')}.urdf"
            path.write_text(to_urdf(model))
            body = pybullet.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
        names = [pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode()
                 for j in range(pybullet.getNumJoints(body, physicsClientId=client))]
        effector = names.index(EFFECTOR)
        movable = [j for j in range(len(names))
                   if pybullet.getJointInfo(body, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]
        out = []
        for base, q in zip(bases, joints):
            for j, value in zip(movable, _planar_values(model, base, q)):
                pybullet.resetJointState(body, j, value, physicsClientId=client)
            state = pybullet.getLinkState(body, effector, computeForwardKinematics=True, physicsClientId=client)
            out.append(np.array(state[4]) / MM_TO_M)  # the URDF link frame, not the centre of mass
        return np.array(out), f"API {pybullet.getAPIVersion(physicsClientId=client)}"
    finally:
        pybullet.disconnect(client)


def _mujoco(model: RobotModel, bases: np.ndarray, joints: np.ndarray):
    import mujoco

    sim = mujoco.MjModel.from_xml_string(to_mjcf(model))
    data = mujoco.MjData(sim)
    site = sim.site(EFFECTOR).id
    out = []
    for base, q in zip(bases, joints):
        data.qpos[:] = _planar_values(model, base, q)
        mujoco.mj_kinematics(sim, data)
        out.append(data.site_xpos[site] / MM_TO_M)
    return np.array(out), mujoco.__version__


_LIBRARIES = {"rtb": _rtb, "pybullet": _pybullet, "mujoco": _mujoco}
