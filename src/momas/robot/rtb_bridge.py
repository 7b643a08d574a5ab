"""The bridge to the Robotics Toolbox for Python (RTB): a momas robot as an RTB robot, built by RTB
from the robot's source (not from momas's compiled chain), so that RTB can check our kinematics.

RTB works in SI: lengths in m, angles in rad, prismatic joint values in m (momas: mm). The robot is
an ERobot (`roboticstoolbox.Robot`) over an ETS, its joints q0..q(n-1) being momas's q1..qn:
- DH/MDH rows: per MDH row Rx(alpha) tx(a) Rz(theta) [Rz(q)] tz(d) [tz(q)], per standard DH row
  Rz(theta) [Rz(q)] tz(d) [tz(q)] tx(a) Rx(alpha). Not a DHRobot: a fixed row in mid-chain (the
  RobuTER/ULM's elbow offset) has no DH link of its own;
- URDF: RTB's own URDF parser, the path from the root link to the tip link.
The robot's `base` (its pose in RTB's world) is identity (R_M), or A_T_M for a base pose (`place_base`).
"""

from __future__ import annotations

import re

import numpy as np

from momas.errors import InvalidInput
from momas.optional import require

MM_TO_M = 1e-3


def rtb_robot(model, field: str = "to_rtb"):
    """`model` (a momas.robot.model.RobotModel) as an RTB robot with its base at the arm base frame
    R_M. InvalidInput names `field` if RTB is missing or cannot read the robot."""
    require("roboticstoolbox", field)
    import roboticstoolbox as rtb

    source = model.source
    if source is None:
        raise InvalidInput(field, f"robot {model.name} has no source rows or URDF to rebuild it from")
    ets = _urdf_ets(source, field) if source.convention == "urdf" else _rows_ets(source)
    return rtb.Robot(ets, name=model.name)


def place_base(robot, model, base_rad) -> None:
    """Put the RTB `robot`'s base at A_T_M for the base pose `base_rad` (x_mm, y_mm, theta_rad in the
    world frame R_A), composed by spatialmath: A_T_B = SE3(x, y, 0) Rz(theta), B_T_M = the mount."""
    from spatialmath import SE3

    x_mm, y_mm, theta_rad = base_rad
    robot.base = SE3(x_mm * MM_TO_M, y_mm * MM_TO_M, 0) * SE3.Rz(theta_rad) * SE3(*(v * MM_TO_M for v in model.mount_mm))


def _rows_ets(source):
    import roboticstoolbox as rtb

    ets = rtb.ETS()
    for row in source.rows:
        revolute = row.joint is not None and row.kind == "revolute"
        prismatic = row.joint is not None and row.kind == "prismatic"
        rz = [rtb.ET.Rz(row.theta_rad)] + ([rtb.ET.Rz()] if revolute else [])
        tz = [rtb.ET.tz(row.d_mm * MM_TO_M)] + ([rtb.ET.tz()] if prismatic else [])
        rx, tx = [rtb.ET.Rx(row.alpha_rad)], [rtb.ET.tx(row.a_mm * MM_TO_M)]
        for et in (rx + tx + rz + tz if source.convention == "mdh" else rz + tz + tx + rx):
            ets = ets * et
    return ets


def _urdf_ets(source, field: str):
    import roboticstoolbox as rtb
    from roboticstoolbox.models.URDF.URDFRobot import URDF_file

    check_urdf_axes(source.urdf_path, field)
    # Meshes do not matter for kinematics; rtb would insist on finding them.
    elinks, name, _ = URDF_file(source.urdf_path, patch=lambda text: re.sub(
        r"<(visual|collision)\b.*?</\1>", "", text, flags=re.S))
    ets = rtb.Robot(elinks, name=name).ets(end=source.tip_link)
    for k, et in enumerate(et for et in ets if et.isjoint):
        et.jindex = k  # the path's joints in chain order, whatever the other branches
    return ets


def check_urdf_axes(path: str, field: str, hint: str = "") -> None:
    """rtb 1.5's URDF import handles only joint axes along x, y or z (others give wrong poses)."""
    import yourdfpy

    urdf = yourdfpy.URDF.load(path, load_meshes=False, build_scene_graph=False,
                              build_collision_scene_graph=False, load_collision_meshes=False)
    for joint in urdf.robot.joints:
        axis = np.abs(np.array(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float))
        if joint.type != "fixed" and np.count_nonzero(axis > 1e-12) != 1:
            raise InvalidInput(field, "rtb's URDF import handles joint axes along x, y or z only; joint "
                               f"{joint.name} has axis {joint.axis.tolist()}{hint}")
