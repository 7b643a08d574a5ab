"""Writing a robot model as URDF or MJCF, for simulators and independent checks of the kinematics.

Both files are generated from the model's normal-form chain (see momas.robot.model) and speak SI
(metres, radians). A mobile base becomes a planar chain world -> base_x (prismatic along x) ->
base_y (prismatic along y) -> base_yaw (revolute about z), so that a base pose (x, y, theta) is a
joint configuration; a fixed base is welded to the world. Every arm joint keeps its name and moves
about / along its frame's z axis; the effector is the origin of the link (URDF) or site (MJCF)
named "effector". Links get simple capsule-like masses (1 kg per link, base 20 kg) so that the
files load in physics engines; they are not the robots' real inertias. The robot's collision shapes,
if it has any, are each link's visual and collision (momas.robot.export_geometry).

Motion limits (momas.robot.motion_limits): the URDF's `<limit velocity=... effort=...>` of every
joint are the robot file's (the base's x and y joints: its linear velocity; yaw: its angular one),
UNKNOWN_VELOCITY and UNKNOWN_EFFORT where the file gives none (URDF requires both). MJCF has no
velocity or acceleration limit: the limits go into `<custom>` numerics named
"motion_limits/JOINT/QUANTITY" (SI: rad/s, m/s, rad/s^2, ...; effort N m or N), which tools can read
(mjModel.numeric) and which change nothing in the simulation.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np

from momas.robot.export_geometry import mjcf_body_geoms, urdf_link_geometry
from momas.robot.model import RobotModel
from momas.robot.transforms import quaternion_wxyz, rpy_from_matrix

MM_TO_M = 1e-3
EFFECTOR = "effector"
LINK_MASS_KG = 1.0
BASE_MASS_KG = 20.0
PLANAR_RANGE_M = 1e3
SERVO_KP = 2000.0  # N m / rad, N / m
UNKNOWN_VELOCITY = 10.0  # rad/s or m/s in a URDF <limit> when the robot file gives none
UNKNOWN_EFFORT = 1000.0  # N m or N, likewise
BASE_JOINTS = (("base_x", "prismatic", "1 0 0"), ("base_y", "prismatic", "0 1 0"), ("base_yaw", "continuous", "0 0 1"))


def _m(values_mm) -> str:
    return " ".join(repr(float(v) * MM_TO_M) for v in values_mm)


def _numbers(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def _limits_si(spec) -> tuple[float, float]:
    scale = MM_TO_M if spec.prismatic else 1.0
    return spec.lower * scale, spec.upper * scale


def joint_limits_si(model: RobotModel) -> dict[str, dict[str, float]]:
    """Each exported joint's known motion limits in SI: {joint: {velocity, acceleration, jerk, effort}}
    (rad/s... or m/s...; N m or N); the base's planar joints get its linear (x, y) and angular (yaw)
    limits. Empty without motion limits."""
    limits = model.motion_limits
    if limits is None:
        return {}
    out = {}
    if model.base.mobile:
        for name, values, scale in (("base_x", limits.base_linear, MM_TO_M), ("base_y", limits.base_linear, MM_TO_M),
                                    ("base_yaw", limits.base_angular, 1.0)):
            out[name] = {q: v * scale for q, v in zip(("velocity", "acceleration", "jerk"), values) if v is not None}
    for spec, joint in zip(model.joints, limits.joints):
        scale = MM_TO_M if spec.prismatic else 1.0
        out[spec.name] = {q: getattr(joint, q) * (1.0 if q == "effort" else scale)
                          for q in ("velocity", "acceleration", "jerk", "effort") if getattr(joint, q) is not None}
    return out


def _mjcf_limits(model: RobotModel) -> list[str]:
    """The motion limits as MJCF <custom> numerics (no element when there are none)."""
    numerics = [f'    <numeric name={quoteattr(f"motion_limits/{joint}/{quantity}")} data="{value!r}"/>'
                for joint, values in joint_limits_si(model).items() for quantity, value in values.items()]
    return ["  <custom>", *numerics, "  </custom>"] if numerics else []


def arm_links(model: RobotModel) -> list[tuple[str, np.ndarray, object]]:
    """(joint name, fixed transform in mm, JointSpec or None for the tool), mount folded in first."""
    out = []
    for k, frame in enumerate(model.frames):
        fixed = frame.matrix()
        if k == 0:
            fixed[:3, 3] += model.mount_mm
        out.append((model.joints[frame.joint].name if frame.joint is not None else "tool", fixed,
                    model.joints[frame.joint] if frame.joint is not None else None))
    return out


def to_urdf(model: RobotModel) -> str:
    """The model as a URDF document (metres, radians)."""
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(model.name)}>", '  <link name="world"/>']
    ratings = joint_limits_si(model)
    shapes = urdf_link_geometry(model)

    def link(name: str, mass_kg: float) -> None:
        inertia = 0.01 * mass_kg
        lines.append(f'  <link name={quoteattr(name)}><inertial><mass value="{mass_kg!r}"/>'
                     f'<inertia ixx="{inertia!r}" iyy="{inertia!r}" izz="{inertia!r}" ixy="0" ixz="0" iyz="0"/>'
                     f"</inertial>{shapes.get(name, '')}</link>")

    def joint(name: str, kind: str, parent: str, child: str, fixed_mm: np.ndarray, axis="0 0 1",
              limits: tuple[float, float] | None = None) -> None:
        xyz, rpy = _m(fixed_mm[:3, 3]), _numbers(rpy_from_matrix(fixed_mm))
        body = (f'<parent link={quoteattr(parent)}/><child link={quoteattr(child)}/>'
                f'<origin xyz="{xyz}" rpy="{rpy}"/>')
        if kind != "fixed":
            body += f'<axis xyz="{axis}"/>'
            lo, hi = limits if limits is not None else (-PLANAR_RANGE_M, PLANAR_RANGE_M)
            rating = ratings.get(name, {})
            effort, velocity = rating.get("effort", UNKNOWN_EFFORT), rating.get("velocity", UNKNOWN_VELOCITY)
            body += f'<limit lower="{lo!r}" upper="{hi!r}" effort="{effort!r}" velocity="{velocity!r}"/>'
        lines.append(f"  <joint name={quoteattr(name)} type=\"{kind}\">{body}</joint>")

    parent = "world"
    if model.base.mobile:
        for name, kind, axis in BASE_JOINTS:
            child = "base_link" if name == "base_yaw" else f"{name}_link"
            link(child, BASE_MASS_KG if child == "base_link" else 0.1)
            joint(name, kind, parent, child, np.eye(4), axis)
            parent = child
    else:
        link("base_link", BASE_MASS_KG)
        joint("base_weld", "fixed", parent, "base_link", np.eye(4))
        parent = "base_link"
    for name, fixed, spec in arm_links(model):
        child = f"{name}_link" if spec is not None else EFFECTOR
        link(child, LINK_MASS_KG if spec is not None else 0.01)
        if spec is None:
            joint("tool", "fixed", parent, child, fixed)
        else:
            joint(name, spec.kind, parent, child, fixed, limits=_limits_si(spec))
        parent = child
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def to_mjcf(model: RobotModel, timestep_s: float = 0.002,
            fixed_base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
    """The model as an MJCF document (metres, radians), with a position servo on every joint.

    A fixed base stands at `fixed_base_pose` (x_mm, y_mm, theta_rad) in the world.
    Gravity is on and compensated on every body (gravcomp), collisions are off: the servos see only
    the robot's inertia. Servos: kp per unit of joint value, critically damped (dampratio 1).
    """
    lines = [f"<mujoco model={quoteattr(model.name)}>",
             '  <compiler angle="radian" autolimits="true"/>',
             f'  <option timestep="{timestep_s!r}" integrator="implicitfast" gravity="0 0 -9.81"/>',
             '  <default><geom contype="0" conaffinity="0" density="1000"/></default>',
             "  <worldbody>"]
    actuated = []
    geoms = mjcf_body_geoms(model)
    indent = "    "
    length, width = (v * MM_TO_M / 2 for v in model.base.footprint_mm)
    base_size = f"{max(length, 0.05)!r} {max(width, 0.05)!r} 0.05"
    x_mm, y_mm, theta_rad = (0.0, 0.0, 0.0) if model.base.mobile else fixed_base_pose
    lines.append(f'{indent}<body name="base_link" pos="{_m((x_mm, y_mm, 0.0))}" '
                 f'quat="{_numbers((math.cos(theta_rad / 2), 0.0, 0.0, math.sin(theta_rad / 2)))}" gravcomp="1">')
    if model.base.mobile:
        for name, kind, axis in (("base_x", "slide", "1 0 0"), ("base_y", "slide", "0 1 0"),
                                 ("base_yaw", "hinge", "0 0 1")):
            lines.append(f'{indent}  <joint name="{name}" type="{kind}" axis="{axis}" limited="false"/>')
            actuated.append(name)
    lines.append(f'{indent}  <geom type="box" size="{base_size}" pos="0 0 0.05" mass="{BASE_MASS_KG!r}"/>')
    lines.extend(f"{indent}  {geom}" for geom in geoms.get("base_link", ()))
    depth = 1
    links = arm_links(model)
    for k, (name, fixed, spec) in enumerate(links):
        pad = indent + "  " * depth
        pos = _m(fixed[:3, 3])
        if spec is None:
            lines.append(f'{pad}<site name="{EFFECTOR}" pos="{pos}" quat="{_numbers(quaternion_wxyz(fixed))}"/>')
            break
        lines.append(f'{pad}<body name={quoteattr(name + "_link")} pos="{pos}" '
                     f'quat="{_numbers(quaternion_wxyz(fixed))}" gravcomp="1">')
        lo, hi = _limits_si(spec)
        kind = "slide" if spec.prismatic else "hinge"
        lines.append(f'{pad}  <joint name={quoteattr(name)} type="{kind}" axis="0 0 1" range="{lo!r} {hi!r}" armature="0.1"/>')
        halfway = links[k + 1][1][:3, 3] * MM_TO_M / 2  # the link's mass halfway to the next frame
        lines.append(f'{pad}  <geom type="sphere" size="0.03" mass="{LINK_MASS_KG!r}" pos="{_numbers(halfway)}"/>')
        lines.extend(f"{pad}  {geom}" for geom in geoms.get(f"{name}_link", ()))
        actuated.append(name)
        depth += 1
    for level in range(depth - 1, -1, -1):
        lines.append(indent + "  " * level + "</body>")
    lines.append("  </worldbody>")
    lines.append("  <actuator>")
    for name in actuated:
        lines.append(f'    <position name={quoteattr(name)} joint={quoteattr(name)} kp="{SERVO_KP!r}" dampratio="1"/>')
    lines.append("  </actuator>")
    lines.extend(_mjcf_limits(model))
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"

