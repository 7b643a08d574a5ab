"""pink (differential inverse kinematics on Pinocchio; QP solved by daqp), position only.

The model is Pinocchio's reading of momas's URDF export (solvers.solver_urdf: the mobile base as
planar x, y prismatic + yaw revolute joints); with joints told locked, Pinocchio's reduced model
(buildReducedModel: those joints become fixed at their start values) is solved. One step: solve_ik with a
FrameTask on the link "effector" (position cost 1, orientation cost 0, gain 1), integrated over
DT_S; up to MAX_STEPS steps, each executed (closed loop: on the broken robot, then measured).
Iterations: steps.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pink
from pink.tasks import FrameTask

from momas.experiments.solvers import MM_TO_M, Problem, solver_urdf
from momas.robot.export import EFFECTOR

MAX_STEPS = 300
DT_S = 1.0  # with gain 1, one step removes the whole linearised error
LM_DAMPING = 1e-6


class Pink:
    name = "pink"
    title = "pink (Pinocchio + daqp)"
    package = "pin-pink"
    differential = True

    def __init__(self) -> None:
        self._models: dict = {}
        self._reduced_models: dict = {}

    def prepare(self, model, source: str | None = None) -> None:
        if model not in self._models:
            self._models[model] = pin.buildModelFromXML(solver_urdf(model))

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        q_full = problem.to_si(problem.start)
        free = np.array([i - problem.joint_offset() not in problem.locked for i in range(len(q_full))])
        model = self._reduced(problem.model, problem.locked, tuple(q_full))
        configuration = pink.Configuration(model, model.createData(), q_full[free])
        task = FrameTask(EFFECTOR, position_cost=1.0, orientation_cost=0.0, lm_damping=LM_DAMPING)
        task.set_target(pin.SE3(np.eye(3), problem.target_m()))
        goal_m, steps = problem.goal_mm * MM_TO_M, 0
        key = problem.start
        while steps < MAX_STEPS:
            if np.linalg.norm(configuration.get_transform_frame_to_world(EFFECTOR).translation
                              - problem.target_m()) < goal_m:
                break
            velocity = solve_velocity(configuration, task)
            if velocity is None:
                break
            steps += 1
            q_full[free] = pin.integrate(model, configuration.q, velocity * DT_S)
            key = execute(problem.from_si(q_full))
            q_full = problem.to_si(key)
            configuration.update(q_full[free])
        return key, steps

    def _reduced(self, model, locked: frozenset[int], q_si: tuple[float, ...]):
        """Pinocchio's model of `model` with the `locked` joints fixed at their values in `q_si` (cached)."""
        full = self._models[model]
        if not locked:
            return full
        offset = len(q_si) - model.n_joints
        key = (model, locked, tuple(q_si[offset + j] for j in sorted(locked)))
        if key not in self._reduced_models:
            ids = [full.getJointId(model.joints[j].name) for j in sorted(locked)]
            self._reduced_models[key] = pin.buildReducedModel(full, ids, np.asarray(q_si))
        return self._reduced_models[key]


def solve_velocity(configuration, task):
    """pink's step, or None when its QP has no solution (the configuration at its limits)."""
    try:
        return pink.solve_ik(configuration, [task], DT_S, solver="daqp", safety_break=False)
    except pink.exceptions.PinkError:
        return None


ADAPTER = Pink
