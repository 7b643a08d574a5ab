"""The inverse-kinematics solvers of `momas evaluate solvers`, one small adapter module each.

Every adapter solves a `Problem` (a robot, a position target, a start, the joints it is told are
locked, the joints the robot cannot move) and returns the coordinates it commands; it never reports
its own error: momas.experiments.solver_comparison checks every answer with momas's forward model
and limits. Coordinates are momas's state keys: (x_mm, y_mm, theta_rad, q1..qn) with revolute
joints in rad and prismatic ones in mm (momas.robot.state.RobotState.key), whatever the solver's
own units (SI for all the external ones: m, rad).

An adapter is a class with:
- `name` (the table's row and `--solvers`), `title`, `package` (the PyPI package named when it is missing);
- `differential`: True if one `solve` call runs a loop of differential-IK steps, each passed to
  `execute` (closed loop: the robot runs each step; the next is computed from what it measured);
  False for a whole solve (closed loop then re-plans from what the robot did: solver_comparison);
- `prepare(model, source)`: builds the solver's own model once per robot (outside the timed solve, as
  an IK solver object is built once and kept); `source`: what momas.robot.catalog.load_robot read
  the model from (a built-in name, synthetic:N or a robot file);
- `solve(problem, execute) -> (key, iterations)`.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from momas.robot.model import RobotModel
from momas.robot.state_key import BASE_LEN, base_of, joint_of, joints_of, make_key

MM_TO_M = 1e-3
Key = tuple[float, ...]
Execute = Callable[[Key], Key]

# Module of each external adapter, in the table's order (momas's policies come first).
EXTERNAL_SOLVERS = {
    "ik_LM": "momas.experiments.solvers.rtb_lm",
    "pink": "momas.experiments.solvers.pink_ik",
    "mink": "momas.experiments.solvers.mink_ik",
    "scipy": "momas.experiments.solvers.scipy_lsq",
    "ikpy": "momas.experiments.solvers.ikpy_ik",
}


@dataclass(frozen=True)
class Problem:
    """One target for one solver: reach `target_mm` (world frame R_A, mm) from `start` (a state key).

    `locked`: 0-based joints the solver is told are locked (it must keep them at their start values);
    `broken`: 0-based joints the robot cannot move (an executed command keeps them at their start
    values); `goal_mm`: the distance at which a solver may stop."""

    model: RobotModel
    target_mm: tuple[float, float, float]
    start: Key
    locked: frozenset[int]
    broken: frozenset[int]
    goal_mm: float

    def execute(self, key: Key) -> Key:
        """What the robot does with the command `key`: the broken joints stay where they started."""
        return make_key(base_of(key), (joint_of(self.start, j) if j in self.broken else q
                                       for j, q in enumerate(joints_of(key))))

    def si_scale(self) -> np.ndarray:
        """Per coordinate of the solver's chain, the factor from momas's units to SI (mm -> m)."""
        model = self.model
        base = [MM_TO_M, MM_TO_M, 1.0] if model.base.mobile else []
        return np.array(base + [MM_TO_M if j.prismatic else 1.0 for j in model.joints])

    def to_si(self, key: Key) -> np.ndarray:
        """The solver's coordinates (SI: base x, y, yaw if the base is mobile, then the joints) of `key`."""
        values = np.asarray(key if self.model.base.mobile else joints_of(key), dtype=float)
        return values * self.si_scale()

    def from_si(self, q_si) -> Key:
        """The state key of the solver's coordinates `q_si` (a fixed base stays at the start's pose)."""
        values = np.asarray(q_si, dtype=float) / self.si_scale()
        if self.model.base.mobile:
            values[2] = math.remainder(values[2], 2 * math.pi)
            return tuple(float(v) for v in values)
        return make_key(base_of(self.start), (float(v) for v in values))

    def target_m(self) -> np.ndarray:
        return np.asarray(self.target_mm, dtype=float) * MM_TO_M

    def joint_offset(self) -> int:
        """Index of q1 among the solver's coordinates (3 with a mobile base, else 0)."""
        return 3 if self.model.base.mobile else 0


def load_adapter(name: str):
    """The adapter class `name` of EXTERNAL_SOLVERS; ImportError if its package is not installed."""
    return importlib.import_module(EXTERNAL_SOLVERS[name]).ADAPTER


@dataclass(frozen=True)
class FreeChain:
    """The robot as a Robotics Toolbox robot whose joints are the coordinates a solver may move.

    `free`: which of the state key's coordinates are the chain's joints (the base's if it is mobile,
    the joints not locked); the others are constants at their start values. `scale`: momas's units to
    SI per key coordinate. `lows`, `highs`: the free coordinates' limits (SI; the base unbounded)."""

    robot: object
    free: np.ndarray
    scale: np.ndarray
    lows: np.ndarray
    highs: np.ndarray

    def to_free(self, key: Key) -> np.ndarray:
        return (np.asarray(key, dtype=float) * self.scale)[self.free]

    def to_key(self, start: Key, q_free) -> Key:
        full = np.array(start, dtype=float)
        full[self.free] = np.asarray(q_free, dtype=float) / self.scale[self.free]
        full[2] = math.remainder(full[2], 2 * math.pi)
        return tuple(float(v) for v in full)


def free_chain(problem: Problem) -> FreeChain:
    """The problem's FreeChain (momas.experiments.classical.solver_chain: the model's normal-form chain)."""
    from momas.experiments.classical import solver_chain

    model = problem.model
    scale = np.array([MM_TO_M, MM_TO_M, 1.0] + [MM_TO_M if j.prismatic else 1.0 for j in model.joints])
    free = np.array([model.base.mobile] * BASE_LEN + [j not in problem.locked for j in range(model.n_joints)])
    key_si = np.asarray(problem.start, dtype=float) * scale
    robot = solver_chain(model, tuple(bool(f) for f in free), tuple(float(v) for v in np.where(free, 0.0, key_si)))
    lows = (np.concatenate([[-np.inf] * BASE_LEN, model.lower_limits]) * scale)[free]
    highs = (np.concatenate([[np.inf] * BASE_LEN, model.upper_limits]) * scale)[free]
    return FreeChain(robot, free, scale, lows, highs)


def solver_urdf(model: RobotModel) -> str:
    """momas's URDF export of `model` (momas.robot.export) with the mobile base's yaw a revolute joint
    of range +-PLANAR_RANGE_M rad instead of a continuous one, so that every coordinate is one number
    (Pinocchio and ikpy give a continuous joint two: cos, sin)."""
    from momas.robot.export import to_urdf

    return to_urdf(model).replace('<joint name="base_yaw" type="continuous">', '<joint name="base_yaw" type="revolute">')
