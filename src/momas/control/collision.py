"""3-D obstacles and the robot's clearance to them, computed by coal (the successor of hpp-fcl).

Obstacles: the 3-D kinds of momas.control.obstacle_kinds (box, cylinder, sphere, capsule; world
frame R_A, mm; scenario files and the web body, `obstacles` beside the 2-D ones), each giving its
primitive and pose (`solid()`). The robot is its collision shapes (momas.robot.geometry) placed by
the forward kinematics. Both are built by one function, `coal_geometry`, from their primitives.

`CollisionChecker.margin_mm(key)` of a state is min(distance to the nearest obstacle - clearance,
half the distance between the nearest two non-adjacent bodies): the state is allowed when it is
>= 0. Bodies are adjacent when a joint connects them; pairs already in contact at the reference
configuration (every joint at 0, within its limits) are never checked either (as MoveIt's setup
assistant disables its "default" pairs). The distances are coal's signed distances.

A move's swept volume is checked, not only its end state (`move_free`): the move goes in a straight
line in the state space (a joint alone, the base forward or turning in place, an escape's jump: all
coordinates together), and `displacement_mm(a, b)` bounds how far any point of the robot goes between
two states (the base's and each joint's motion times the largest radius of what it carries). The
margin changes by at most that bound (each distance is 1-Lipschitz in the points' displacement; half
the self-distance, whose two bodies may both move, too), so a segment whose ends have margins m_a,
m_b and whose bound is D keeps a margin >= (m_a + m_b - D) / 2 throughout: if that is >= 0 the
segment is free; otherwise it is split at its middle and both halves are checked, down to
SWEEP_RESOLUTION_MM (no point moves more than that between two checked states: the margin between
them is >= -SWEEP_RESOLUTION_MM / 2). `path_report` measures an executed path the same way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from momas.control.obstacle_kinds import Solid, documents, parse_obstacles
from momas.errors import InvalidInput
from momas.robot.geometry import Primitive, body_of
from momas.robot.model import RobotModel
from momas.robot.state_key import base_of, heading_of, joint_of, joints_of
from momas.robot.transforms import joint_motion

DEFAULT_CLEARANCE_MM = 20.0
SWEEP_RESOLUTION_MM = 1.0


def _coal():
    try:
        import coal
    except ImportError:
        raise InvalidInput("obstacles", "3-D obstacles need the collision library coal: pip install 'momas[sim]'") from None
    return coal


def coal_geometry(coal, primitive: Primitive):
    """The coal shape of a primitive (mm; a capsule's or cylinder's axis along its local z): the
    robot's shapes and the 3-D obstacles alike."""
    if primitive.kind == "box":
        return coal.Box(*primitive.size_mm)
    if primitive.kind == "capsule":
        return coal.Capsule(primitive.radius_mm, primitive.length_mm)
    if primitive.kind == "cylinder":
        return coal.Cylinder(primitive.radius_mm, primitive.length_mm)
    return coal.Sphere(primitive.radius_mm)


def _solid_geometry(coal, item: Solid):
    """(the coal shape, its coal transform in the world) of a 3-D obstacle."""
    primitive, pose = item.solid()
    return coal_geometry(coal, primitive), coal.Transform3s(pose[:3, :3].copy(), pose[:3, 3].copy())


class CollisionChecker:
    """The clearance of the robot `model` to the 3-D obstacles `solids` (parsed), and its own
    self-contacts; `clearance_mm`: the margin a state must keep to every obstacle."""

    def __init__(self, model: RobotModel, solids: tuple[Solid, ...], clearance_mm: float):
        coal = self._coal = _coal()
        if not model.geometry:
            raise InvalidInput("obstacles", f"robot {model.name} has no collision geometry (robot file key "
                               "'geometry'; docs/features/geometry.md): 3-D obstacles need one")
        self.model = model
        self.clearance_mm = clearance_mm
        self._frames = [s.frame for s in model.geometry]
        self._fixed = [f.matrix() for f in model.frames]
        self._local = np.array([s.pose() for s in model.geometry])
        self._robot = [coal_geometry(coal, s.primitive) for s in model.geometry]
        self._solids = [_solid_geometry(coal, item) for item in solids]
        self._request, self._result = coal.DistanceRequest(), coal.DistanceResult()
        self._reach_base_mm, self._reach_joint_mm = _reach_bounds(model)
        n = model.n_joints
        bodies = [body_of(s.frame, n) for s in model.geometry]
        reference = self._placed(_reference_key(model))
        self._pairs = [(i, j) for i in range(len(bodies)) for j in range(i + 1, len(bodies))
                       if abs(bodies[i] - bodies[j]) > 1
                       and self._distance(self._robot[i], reference[i], self._robot[j], reference[j]) > 0]
        self._margins: dict[tuple[float, ...], float] = {}

    def _placed(self, key) -> list:
        """The coal transforms of the robot's shapes at state `key` (x_mm, y_mm, theta_rad, q...)."""
        model = self.model
        t = model.arm_base_pose(base_of(key))
        frames = [t]
        for frame, fixed in zip(model.frames, self._fixed):
            t = t @ fixed
            if frame.joint is not None:
                t = t @ joint_motion(model.joints[frame.joint].prismatic, joint_of(key, frame.joint))
            frames.append(t)
        transform = self._coal.Transform3s
        out = []
        for index, local in zip(self._frames, self._local):
            p = frames[index] @ local
            out.append(transform(np.ascontiguousarray(p[:3, :3]), p[:3, 3].copy()))
        return out

    def _distance(self, g1, t1, g2, t2) -> float:
        self._result.clear()
        return self._coal.distance(g1, t1, g2, t2, self._request, self._result)

    def distances_mm(self, key) -> tuple[float, float]:
        """(the distance from the robot to the nearest obstacle, the distance between the nearest two
        checked bodies of the robot) at state `key`, mm (negative: penetration; inf: nothing to check)."""
        placed, distance, robot = self._placed(key), self._distance, self._robot
        obstacle = min((distance(g, t, og, ot) for g, t in zip(robot, placed) for og, ot in self._solids),
                       default=math.inf)
        own = min((distance(robot[i], placed[i], robot[j], placed[j]) for i, j in self._pairs), default=math.inf)
        return obstacle, own

    def margin_mm(self, key) -> float:
        """How far state `key` is from being refused (mm): min(obstacle distance - clearance,
        self distance / 2); >= 0 is allowed."""
        key = tuple(key)
        margin = self._margins.get(key)
        if margin is None:
            obstacle, own = self.distances_mm(key)
            margin = min(obstacle - self.clearance_mm, own / 2)
            if len(self._margins) > 4096:
                self._margins.clear()
            self._margins[key] = margin
        return margin

    def displacement_mm(self, a, b) -> float:
        """An upper bound of how far any point of the robot moves on the straight line from state `a`
        to state `b` (mm)."""
        d = np.abs(np.asarray(b, dtype=float) - np.asarray(a, dtype=float))
        return float(math.hypot(d[0], d[1]) + heading_of(d) * self._reach_base_mm + joints_of(d) @ self._reach_joint_mm)

    def move_free(self, a, b) -> bool:
        """The move from state `a` to state `b` keeps a margin >= 0 all along (see the module docstring)."""
        ma, mb = self.margin_mm(a), self.margin_mm(b)
        return ma >= 0 and mb >= 0 and self._lowest(a, b, ma, mb, self.margin_mm, 0.0) >= 0

    def _lowest(self, a, b, fa: float, fb: float, f, target: float | None) -> float:
        """The lowest value of `f` (a state's distance or margin, mm, 1-Lipschitz in the displacement)
        found on the segment from state `a` to state `b` (values fa, fb at the ends), halving the
        parts whose lower bound (fa + fb - D) / 2 is below `target` (None: below the lowest value
        found), down to SWEEP_RESOLUTION_MM; it returns as soon as a value below `target` is found."""
        lowest = min(fa, fb)
        stack = [(np.asarray(a, dtype=float), np.asarray(b, dtype=float), fa, fb, self.displacement_mm(a, b))]
        while stack:
            a, b, fa, fb, moved = stack.pop()
            bar = lowest if target is None else target
            if (fa + fb - moved) / 2 >= bar or moved <= SWEEP_RESOLUTION_MM:
                continue
            middle = (a + b) / 2
            fm = f(middle)
            lowest = min(lowest, fm)
            if target is not None and fm < target:
                break
            stack.extend(((a, middle, fa, fm, moved / 2), (middle, b, fm, fb, moved / 2)))
        return lowest

    def path_report(self, keys) -> dict[str, Any]:
        """An executed path (the trace's states in order) measured: `min_clearance_mm`, the smallest
        distance from the robot to an obstacle along it (the moves between the states included,
        within SWEEP_RESOLUTION_MM), and `collisions`, the number of states and moves along which the
        robot penetrates an obstacle or two checked bodies penetrate each other."""
        keys = [np.asarray(k, dtype=float) for k in keys]

        def obstacle(key) -> float:
            return self.distances_mm(key)[0]

        def contact(key) -> float:
            o, own = self.distances_mm(key)
            return min(o, own / 2)

        at = [self.distances_mm(k) for k in keys]
        lowest = min(o for o, _ in at)
        collisions = sum(min(o, own) < 0 for o, own in at)
        for k in range(1, len(keys)):
            a, b, (oa, sa), (ob, sb) = keys[k - 1], keys[k], at[k - 1], at[k]
            lowest = min(lowest, self._lowest(a, b, oa, ob, obstacle, lowest))
            if min(oa, sa, ob, sb) >= 0:
                collisions += self._lowest(a, b, min(oa, sa / 2), min(ob, sb / 2), contact, 0.0) < 0
        return {"min_clearance_mm": lowest, "collisions": collisions}


def _reference_key(model: RobotModel) -> tuple[float, ...]:
    """The reference configuration: the base at the origin, every joint at 0 (within its limits)."""
    return (0.0, 0.0, 0.0, *(min(max(0.0, j.lower), j.upper) for j in model.joints))


def _reach_bounds(model: RobotModel) -> tuple[float, np.ndarray]:
    """(the largest distance from the base's vertical axis to a point of the robot, and per joint
    the largest distance from its axis to a point it carries), mm: upper bounds from the chain's
    lengths and the shapes' extents."""
    n = model.n_joints
    step = [float(np.linalg.norm(np.array(f.fixed_mm)[:3, 3])) for f in model.frames]
    slide = [max(abs(j.lower), abs(j.upper)) if j.prismatic else 0.0 for j in model.joints]
    for k, frame in enumerate(model.frames):  # a prismatic joint moves the next frames' origins
        if frame.joint is not None:
            step[k] += slide[frame.joint]

    def chain_mm(start: int, stop: int) -> float:  # from frame index `start` to index `stop`
        return sum(step[start:stop])

    far = [(s.frame, float(np.linalg.norm(s.pose()[:3, 3])) + s.extent_mm) for s in model.geometry]
    base = float(np.linalg.norm(model.mount_mm)) + max(chain_mm(0, f) + r for f, r in far)
    joints = np.array([0.0 if model.joints[j].prismatic else
                       max((chain_mm(j + 1, f) + r for f, r in far if f >= j + 1), default=0.0)
                       for j in range(n)])
    joints += np.array([1.0 if j.prismatic else 0.0 for j in model.joints])
    return base, joints


def scene_document(solids: tuple[Solid, ...], clearance_mm: float) -> dict[str, Any]:
    """The scene the contract terms carry (control/solid_obstacles.py): {"obstacles": [...],
    "clearance_mm": c} (world frame, mm)."""
    return {"obstacles": documents(solids), "clearance_mm": clearance_mm}


def task_checker(task) -> CollisionChecker | None:
    """The collision checker of `task`'s robot and 3-D obstacles, None without them."""
    return checker_for(task.model, scene_document(task.solids, task.clearance_mm)) if task.solids else None


_CHECKERS: dict[tuple[int, str], tuple[RobotModel, CollisionChecker]] = {}


def checker_for(model: RobotModel, scene: dict | None) -> CollisionChecker | None:
    """The checker of a task's scene (its contract terms' "scene") for `model`, shared by the agents
    of a process (and by the supervisor: one margin cache); None when the task has no scene."""
    if scene is None:
        return None
    key = (id(model), repr(scene))
    found = _CHECKERS.get(key)
    if found is None or found[0] is not model:
        if len(_CHECKERS) > 16:
            _CHECKERS.clear()
        solids = parse_obstacles(list(scene["obstacles"]))
        found = _CHECKERS[key] = (model, CollisionChecker(model, solids, float(scene["clearance_mm"])))  # type: ignore[arg-type]
    return found[1]
