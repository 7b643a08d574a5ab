"""Classical inverse-kinematics baselines, run (not quoted) beside the agents.

Two methods, both within the joint limits, for the task's position target (and its orientation
target when it has one, `--target-orientation`):

- `base_then_arm`, the thesis's classical scheme (docs/spec.md section 6): turn the base towards the
  target and drive it along that line until the target is inside the arm's reach (the first stop,
  100 mm apart from the arm's full reach inwards, at which the arm alone reaches the target), then
  solve the arm's inverse kinematics numerically;
- `whole_body`: numerical IK of the whole chain (base x, y, heading + the n joints; the RobuTER/ULM's
  9 coordinates).

With an orientation target the residual is the agents' weighted pose error: position (mm) and the
rotation vector of R_target^T R (deg) times the orientation weight (mm per deg), so that
`error_mm` / `orientation_error_deg` say whether the 6-D pose is reachable within the limits. (The
base is holonomic here: the IK proves reachability, not a path.)

Any robot: the chain (forward kinematics and Jacobian) is the model's normal-form chain
(momas.robot.model: a fixed transform, then the joint's motion, per frame; from DH/MDH rows or a
URDF) built as a Robotics Toolbox for Python `ETS` robot; a fixed-base robot solves its joints
only; the solver is SciPy's bounded trust-region least squares
(`scipy.optimize.least_squares(method="trf")`, a Levenberg-Marquardt-family method that keeps every
iterate within the joint limits and returns the closest point when the target is out of reach).
Robotics Toolbox's own `ik_LM` (1.5.0) was tried first, with the joint limits set on the links and
the base bounded to a window around the target: it is fast (0.2-6 ms) and solved scenarios 1, 3, 4
and 5, but not scenario 2 (100 restarts); it enforces the limits only by rejecting a converged
solution and restarting from a random configuration, drawn from a process-wide random state, so a
solve's result depends on the solves made before it in the process (a sweep's rows would depend on
how runs were spread over workers); and it returns no closest point for out-of-reach targets, which
the fault cases need. The bounded least squares here is deterministic (seeded restarts per solve).

Locked parts (fault cases) are *told* to these methods: a broken joint or base becomes a constant
of the chain. The error reported is recomputed with momas's own forward kinematics, never taken
from the solver. Lengths (base x, y, prismatic joints): the solver works in metres (the toolbox's
unit); the result speaks mm, deg.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import least_squares, minimize
from scipy.spatial.transform import Rotation

from momas.api import TaskRequest, resolve
from momas.control.task import Task
from momas.robot.kinematics import effector_pose, effector_position
from momas.robot.model import RobotModel
from momas.robot.state import RobotState
from momas.robot.state_key import BASE_LEN, joint_index

METHODS = ("base_then_arm", "whole_body")
METHOD_TITLES = {
    "base_then_arm": "classical: base towards target, then arm IK",
    "whole_body": "classical: whole-body IK (base and every joint)",
}
SOLVE_TOLERANCE_MM = 1e-4  # stop restarting once the solver is this close
RESTARTS = 8  # further starts (seeded, within limits) when the first one does not reach
RESTARTS_PER_STOP = 1  # base_then_arm: further starts at each base stop before driving closer
APPROACH_STEP_MM = 100.0  # spacing of the base stops tried by base_then_arm
_SEED = 20140601


@dataclass(frozen=True)
class ClassicalResult:
    """A classical solve: final coordinates (mm, rad), error by momas's FK (mm), solver effort."""

    method: str
    task: Task
    final: RobotState
    error_mm: float
    initial_error_mm: float
    iterations: int
    solve_s: float
    locked: tuple[str, ...]
    orientation_error_deg: float | None = None  # with an orientation target: the angle left (deg)

    @property
    def status(self) -> str:
        return "reached" if self.error_mm < self.task.tolerance_mm else "closest"

    def as_json(self) -> dict:
        """The shape of `momas run --json` where it applies (rounds/moves are None)."""
        mode = self.task.mode
        return {
            "method": self.method, "status": self.status, "iterations": self.iterations,
            "rounds": None, "moves": None, "error_mm": self.error_mm, "initial_error_mm": self.initial_error_mm,
            "joints_deg": [spec.to_surface(q) for q, spec in zip(self.final.q, self.task.model.joints)],
            "base": {"x_mm": self.final.base_x_mm, "y_mm": self.final.base_y_mm,
                     "theta": mode.heading_from_rad(self.final.base_theta_rad), "theta_unit": mode.theta_unit},
            "target_mm": list(self.task.target_mm), "solve_s": self.solve_s, "locked": list(self.locked),
            "compat": mode.compat,
        }


def solve_classical(method: str, request: TaskRequest | Task) -> ClassicalResult:
    """Solve `request`'s target with a classical method (the task's faults are known to it)."""
    task = resolve(request) if isinstance(request, TaskRequest) else request
    if method not in METHODS:
        raise ValueError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
    start = time.perf_counter()
    if method == "whole_body":
        final, iterations = _solve(task, task.initial, free_base=_base_moves(task))
    else:
        final, iterations = _base_then_arm(task)
    solve_s = time.perf_counter() - start
    locked = tuple(f"q{j + 1}" for j in sorted(task.broken_joints)) + (("base",) if task.base_broken else ())
    return ClassicalResult(method, task, final, _error_mm(task, final), _error_mm(task, task.initial),
                           iterations, solve_s, locked, _orientation_error_deg(task, final))


def _error_mm(task: Task, state: RobotState) -> float:
    return float(np.linalg.norm(effector_position(task.model, state) - np.asarray(task.target_mm)))


def _orientation_error_deg(task: Task, state: RobotState) -> float | None:
    """The rotation angle between the effector's and the target's orientation (deg), by momas's FK."""
    if task.target_rotation is None:
        return None
    rotation = effector_pose(task.model, state)[:3, :3]
    cos_angle = (np.trace(np.asarray(task.target_rotation).T @ rotation) - 1.0) / 2.0
    return math.degrees(math.acos(min(max(cos_angle, -1.0), 1.0)))


def _base_moves(task: Task) -> bool:
    return task.model.base.mobile and not task.base_broken


def _base_then_arm(task: Task) -> tuple[RobotState, int]:
    """Drive towards the target until the arm reaches it, then solve the arm alone."""
    if not _base_moves(task):
        return _solve(task, task.initial, free_base=False)
    x0, y0 = task.initial.base_x_mm, task.initial.base_y_mm
    tx, ty = task.target_mm[0], task.target_mm[1]
    heading = math.atan2(ty - y0, tx - x0) if (tx, ty) != (x0, y0) else task.initial.base_theta_rad
    mount_x = task.model.mount_mm[0]
    # Arm base (joint 1 axis) at horizontal distance d before the target, along the heading.
    start_d = math.hypot(tx - x0, ty - y0) - mount_x
    reach = min(horizontal_reach_mm(task.model), max(start_d, 0.0))
    iterations = 0
    best: tuple[float, RobotState] | None = None
    d = reach
    while True:
        bx = tx - (d + mount_x) * math.cos(heading)
        by = ty - (d + mount_x) * math.sin(heading)
        stop = RobotState(bx, by, heading, task.initial.q)
        state, its = _solve(task, stop, free_base=False, restarts=RESTARTS_PER_STOP if d > 0.0 else RESTARTS)
        iterations += its
        error = _error_mm(task, state)
        if best is None or error < best[0]:
            best = (error, state)
        if error < SOLVE_TOLERANCE_MM or d <= 0.0:
            return best[1], iterations
        d = max(d - APPROACH_STEP_MM, 0.0)


@lru_cache(maxsize=8)
def horizontal_reach_mm(model: RobotModel) -> float:
    """The largest horizontal distance from joint 1's axis to the effector within the limits (mm)."""
    lows, highs = model.lower_limits, model.upper_limits
    mount = np.asarray(model.mount_mm)

    def minus_reach(q: np.ndarray) -> float:
        p = effector_position(model, RobotState(0.0, 0.0, 0.0, tuple(q))) - mount
        return -math.hypot(p[0], p[1])

    starts = [np.clip(np.zeros(len(lows)), lows, highs), (lows + highs) / 2]
    return max(-minimize(minus_reach, s, method="L-BFGS-B", bounds=list(zip(lows, highs))).fun for s in starts)


def _solve(task: Task, initial: RobotState, free_base: bool, restarts: int = RESTARTS) -> tuple[RobotState, int]:
    """Bounded least squares of the effector position (pose, with an orientation target) from
    `initial` and seeded restarts.

    The coordinates solved are the base (x, y in m, heading in rad) when `free_base`, and the
    joints not in task.broken_joints (rad, or m if prismatic); everything else stays at its value
    in `initial`. Returns the best state found and the solver iterations (Jacobian evaluations) spent.
    """
    model = task.model
    to_solver = np.array([1e-3, 1e-3, 1.0] + [1e-3 if j.prismatic else 1.0 for j in model.joints])  # mm -> m
    key = np.array(initial.key(), dtype=float) * to_solver
    free = np.array([free_base] * BASE_LEN + [j not in task.broken_joints for j in range(model.n_joints)])
    chain = solver_chain(model, tuple(free), tuple(np.where(free, 0.0, key)))
    target_m = np.asarray(task.target_mm) / 1000.0
    lows = (np.concatenate([[-np.inf] * BASE_LEN, model.lower_limits]) * to_solver)[free]
    highs = (np.concatenate([[np.inf] * BASE_LEN, model.upper_limits]) * to_solver)[free]

    def residual(x: np.ndarray) -> np.ndarray:
        return chain.fkine(x).A[:3, 3] - target_m

    def jacobian(x: np.ndarray) -> np.ndarray:
        return chain.jacob0(x)[:3]

    if task.target_rotation is not None:  # the weighted pose error, in m like the position
        r_target_t = np.asarray(task.target_rotation).T
        weight_m_per_rad = task.orientation_weight_mm_per_deg * math.degrees(1.0) / 1000.0

        def residual(x: np.ndarray) -> np.ndarray:
            pose = chain.fkine(x).A
            rotvec = Rotation.from_matrix(r_target_t @ pose[:3, :3]).as_rotvec()
            return np.concatenate([pose[:3, 3] - target_m, weight_m_per_rad * rotvec])

        jacobian = "2-point"  # type: ignore[assignment]

    rng = np.random.default_rng(_SEED)
    x = np.clip(key[free], lows, highs)
    best_x, best_cost, iterations = x, math.inf, 0
    for _ in range(restarts + 1):
        fit = least_squares(residual, x, jac=jacobian, bounds=(lows, highs), method="trf",
                            xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100)
        iterations += fit.njev or fit.nfev
        if fit.cost < best_cost:
            best_x, best_cost = fit.x, fit.cost
        if math.sqrt(2 * best_cost) * 1000.0 < SOLVE_TOLERANCE_MM:
            break
        x = random_start(rng, lows, highs, target_m)
    full = np.array(initial.key(), dtype=float)
    full[free] = best_x / to_solver[free]
    full[2] = math.remainder(full[2], 2 * math.pi)  # the heading in (-pi, pi]
    return RobotState.from_key(tuple(float(v) for v in full)), iterations


def random_start(rng: np.random.Generator, lows: np.ndarray, highs: np.ndarray, target_m: np.ndarray) -> np.ndarray:
    """A start within the limits; unbounded base coordinates near the target (x, y) or any heading."""
    x = np.empty(len(lows))
    for i, (lo, hi) in enumerate(zip(lows, highs)):
        if np.isfinite(lo) and np.isfinite(hi):
            x[i] = rng.uniform(lo, hi)
        elif i < 2:
            x[i] = target_m[i] + rng.uniform(-1.0, 1.0)
        else:
            x[i] = rng.uniform(-math.pi, math.pi)
    return x


@lru_cache(maxsize=64)
def solver_chain(model: RobotModel, free: tuple[bool, ...], fixed: tuple[float, ...]):
    """The mobile manipulator as a Robotics Toolbox robot whose joints are the `free` coordinates.

    Coordinates: base x (m), base y (m), heading (rad), q1..qn (rad, or m if prismatic); a coordinate
    that is not free is the constant `fixed[i]`. Chain: tx ty Rz (base) . mount . [fixed SE3 . Rz(q) or tz(q)]... (momas.robot.model's normal form)
    """
    import roboticstoolbox as rtb
    from roboticstoolbox import ET

    index = iter(range(len(free)))
    jindex = [next(index) if f else None for f in free]

    def coordinate(kind, i: int):
        if free[i]:
            return kind(jindex=jindex[i])
        return kind(fixed[i])

    ets = coordinate(ET.tx, 0) * coordinate(ET.ty, 1) * coordinate(ET.Rz, 2)
    mx, my, mz = (v / 1000.0 for v in model.mount_mm)
    ets = ets * ET.tx(mx) * ET.ty(my) * ET.tz(mz)
    for frame in model.frames:  # the normal-form chain: a fixed transform, then the joint's motion
        transform = frame.matrix()
        transform[:3, 3] /= 1000.0
        ets = ets * ET.SE3(transform)
        if frame.joint is not None:
            motion = ET.tz if model.joints[frame.joint].prismatic else ET.Rz
            ets = ets * coordinate(motion, joint_index(frame.joint))
    return rtb.Robot(ets, name=f"{model.name}-classical")
