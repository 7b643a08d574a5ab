"""Reading a serial arm from a URDF file (parsed with yourdfpy).

URDF speaks metres and radians; the chain is converted to mm here. A joint with origin T_o and unit
axis a moves as T_o R_a Motion_z(q) R_a^T, with R_a a rotation taking z onto a: each joint becomes
one `ChainFrame` (see momas.robot.model) and R_a^T is carried into the next frame. The arm is the
path of joints from the root link to the tip link (given, or the leaf with the most actuated
joints). Revolute, continuous, prismatic and fixed joints are accepted; continuous joints get the
limits [-180, 180] deg. Each actuated joint's `<limit velocity=... effort=...>` (rad/s or m/s; N m
or N) is kept in `RobotSource.urdf_limits` (0 or absent: not known), for the robot's motion limits.

The primitive `<collision>` elements (box, cylinder, sphere; not meshes) of the links on that path
become the model's collision shapes (momas.robot.geometry), each attached to the chain frame of the
body it moves with: a link after joint k sits at R_a^T (and any fixed joints after it) in frame k.
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from momas.errors import RobotFileError
from momas.limits import MAX_ANGLE_DEG, MAX_JOINTS, MAX_LENGTH_MM, MAX_TRAVEL_MM, check_file_size
from momas.robot.geometry import CollisionShape, rows
from momas.robot.model import JointSpec, RobotSource, compile_chain
from momas.robot.motion_limits import JointMotionLimits
from momas.robot.transforms import z_to_axis

M_TO_MM = 1000.0
_ACTUATED = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}


def load_urdf_chain(path: str | Path, tip_link: str | None, fail):
    """(frames, joints, RobotSource, collision shapes) of the arm in the URDF at `path`; `fail(key, why)` makes errors."""
    import yourdfpy

    path = Path(path)
    if not path.is_file():
        raise fail("urdf", f"no URDF file at {path}")
    check_file_size("robot", path)
    _check_xml(path, fail)
    try:
        urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises lxml, Value and Key errors on malformed files
        raise fail("urdf", f"cannot parse {path.name}: {exc.__class__.__name__}: {exc}") from None
    robot = urdf.robot
    by_child = {j.child: j for j in robot.joints}
    links = {link.name for link in robot.links}
    for joint in robot.joints:
        for end in (joint.parent, joint.child):
            if end not in links:
                raise fail(f"joint {joint.name}", f"refers to a missing link {end!r}")
    path_joints = _path_to_tip(robot, by_child, links, tip_link, fail)

    steps = []
    joints: list[JointSpec] = []
    ratings: list[JointMotionLimits] = []
    carry = np.eye(4)
    links_by_name = {link.name: link for link in robot.links}
    root = path_joints[0].parent if path_joints else tip_link
    to_link = np.eye(4)  # the current URDF link's frame in the current chain frame (index len(joints))
    shapes = _collision_shapes(links_by_name.get(root), 0, to_link)
    for joint in path_joints:
        origin = np.array(joint.origin, dtype=float) if joint.origin is not None else np.eye(4)
        origin[:3, 3] *= M_TO_MM
        if not np.all(np.isfinite(origin)) or np.abs(origin[:3, 3]).max() > MAX_LENGTH_MM:
            raise fail(f"joint {joint.name}.origin", f"xyz must be finite numbers within +-{MAX_LENGTH_MM / M_TO_MM:g} m")
        kind = _ACTUATED.get(joint.type)
        if joint.type != "fixed" and kind is None:
            raise fail(f"joint {joint.name}", f"type {joint.type!r} is not supported (revolute, continuous, prismatic, fixed)")
        if kind is None:
            steps.append((joint.name, carry @ origin, None))
            carry = np.eye(4)
            to_link = to_link @ origin
            shapes += _collision_shapes(links_by_name[joint.child], len(joints), to_link)
            continue
        if joint.mimic is not None:
            raise fail(f"joint {joint.name}", "mimic joints are not supported")
        axis = np.array(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float).ravel()
        if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-12:
            raise fail(f"joint {joint.name}.axis", f"must be a non-zero vector of 3 finite numbers (xyz), "
                                                   f"got {axis.tolist()}")
        joints.append(_limits(joint, kind, fail))
        ratings.append(_rating(joint, kind))
        align = z_to_axis(axis)
        steps.append((joint.name, carry @ origin @ align, len(joints) - 1))
        carry = align.T.copy()
        to_link = align.T.copy()
        shapes += _collision_shapes(links_by_name[joint.child], len(joints), to_link)
    if len(joints) > MAX_JOINTS:
        raise fail("urdf", f"{len(joints)} actuated joints: at most {MAX_JOINTS} are allowed")
    if not joints:
        raise fail("urdf", f"no actuated joint between the root link and {tip_link or 'the tip'}")
    steps.append(("tool", carry, None))
    tip = path_joints[-1].child if path_joints else tip_link
    return (compile_chain(steps), tuple(joints), RobotSource("urdf", urdf_path=str(path.resolve()), tip_link=tip,
                                                                   urdf_limits=tuple(ratings)),
            tuple(shapes))


def _collision_shapes(link, frame: int, to_link: np.ndarray) -> list[CollisionShape]:
    """The primitive collision shapes of a URDF link (mm), in chain frame `frame` where the link's
    frame is `to_link`; meshes are left out."""
    out: list[CollisionShape] = []
    for k, collision in enumerate(link.collisions if link is not None else ()):
        origin = np.array(collision.origin, dtype=float) if collision.origin is not None else np.eye(4)
        origin[:3, 3] *= M_TO_MM
        pose, geometry, name = rows(to_link @ origin), collision.geometry, f"{link.name}[{k}]"
        if geometry.box is not None:
            size = tuple(float(v) * M_TO_MM for v in geometry.box.size)
            out.append(CollisionShape(name, "box", frame, pose, size_mm=size))  # type: ignore[arg-type]
        elif geometry.cylinder is not None:
            out.append(CollisionShape(name, "cylinder", frame, pose, float(geometry.cylinder.radius) * M_TO_MM,
                                      float(geometry.cylinder.length) * M_TO_MM))
        elif geometry.sphere is not None:
            out.append(CollisionShape(name, "sphere", frame, pose, float(geometry.sphere.radius) * M_TO_MM))
    return out


def _path_to_tip(robot, by_child, links, tip_link, fail):
    def path_to(link):
        chain = []
        while link in by_child:
            joint = by_child[link]
            chain.append(joint)
            link = joint.parent
            if len(chain) > len(links):
                raise fail("urdf", "the kinematic tree has a loop")
        return chain[::-1]

    if tip_link is not None:
        if tip_link not in links:
            raise fail("urdf.tip", f"no link named {tip_link!r} (links: {', '.join(sorted(links))})")
        return path_to(tip_link)
    parents = {j.parent for j in robot.joints}
    leaves = sorted(links - parents)
    if not leaves:
        raise fail("urdf", "the kinematic tree has a loop (every link is some joint's parent)")
    scored = sorted(((sum(j.type in _ACTUATED for j in path_to(leaf)), leaf) for leaf in leaves), reverse=True)
    if len(scored) > 1 and scored[0][0] == scored[1][0]:
        raise fail("urdf.tip", f"several tips have {scored[0][0]} joints ({scored[0][1]}, {scored[1][1]}): name one")
    return path_to(scored[0][1])


def _check_xml(path: Path, fail) -> None:
    """Refuse a file that is not well-formed XML in one line (yourdfpy would log the parser's error
    on stderr and try again)."""
    try:
        ElementTree.parse(path)
    except ElementTree.ParseError as exc:
        raise fail("urdf", f"{path.name} is not well-formed XML: {exc}") from None


def _limits(joint, kind: str, fail) -> JointSpec:
    if joint.type == "continuous":
        return JointSpec(joint.name, -math.pi, math.pi, kind)
    limit = joint.limit
    if limit is None or limit.lower is None or limit.upper is None:
        raise fail(f"joint {joint.name}.limit", "a revolute or prismatic joint needs lower and upper limits")
    lower, upper = float(limit.lower), float(limit.upper)
    bound, unit = (MAX_TRAVEL_MM / M_TO_MM, "m") if kind == "prismatic" else (math.radians(MAX_ANGLE_DEG), "rad")
    if not (math.isfinite(lower) and math.isfinite(upper)) or max(abs(lower), abs(upper)) > bound:
        raise fail(f"joint {joint.name}.limit", f"limits must be finite numbers within +-{bound:g} {unit}")
    if lower > upper:
        raise fail(f"joint {joint.name}.limit", f"lower {lower:g} > upper {upper:g}")
    scale = M_TO_MM if kind == "prismatic" else 1.0
    return JointSpec(joint.name, lower * scale, upper * scale, kind)


def _rating(joint, kind: str) -> JointMotionLimits:
    """The joint's URDF velocity (internal units: rad/s, mm/s) and effort; 0, absent or not finite: None."""
    limit = joint.limit

    def known(value, scale: float = 1.0):
        return float(value) * scale if value is not None and math.isfinite(float(value)) and value > 0 else None

    if limit is None:
        return JointMotionLimits()
    return JointMotionLimits(velocity=known(limit.velocity, M_TO_MM if kind == "prismatic" else 1.0),
                             effort=known(limit.effort))


def urdf_file_error(path: Path):
    """The `fail` function for a bare URDF file given on the command line."""
    return lambda key, why: RobotFileError(key, why, file=path)
