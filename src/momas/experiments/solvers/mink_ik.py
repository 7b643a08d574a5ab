"""mink (differential inverse kinematics on MuJoCo; QP solved by daqp), position only.

The model is MuJoCo's reading of momas's MJCF export (momas.robot.export.to_mjcf: the mobile base as
planar x, y slide + yaw hinge joints); joints told locked are frozen by a DofFreezingTask passed as
a constraint (mink then solves exactly as if they were deleted from the chain). One step: solve_ik with a FrameTask on the site
"effector" (position cost 1, orientation cost 0, gain 1), integrated over DT_S; up to MAX_STEPS
steps, each executed (closed loop: on the broken robot, then measured). Iterations: steps.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from momas.experiments.solvers import MM_TO_M, Problem
from momas.robot.export import EFFECTOR, to_mjcf

MAX_STEPS = 300
DT_S = 1.0  # with gain 1, one step removes the whole linearised error
LM_DAMPING = 1e-6


class Mink:
    name = "mink"
    title = "mink (MuJoCo + daqp)"
    package = "mink"
    differential = True

    def __init__(self) -> None:
        self._models: dict = {}

    def prepare(self, model, source: str | None = None) -> None:
        if model not in self._models:
            mj = mujoco.MjModel.from_xml_string(to_mjcf(model))
            self._models[model] = (mj, mink.ConfigurationLimit(mj))

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        q = problem.to_si(problem.start)
        model, limit = self._models[problem.model]
        offset = problem.joint_offset()  # one dof per joint: the export's joints are slides and hinges
        frozen = [mink.DofFreezingTask(model, [offset + j for j in sorted(problem.locked)])] if problem.locked else []
        configuration = mink.Configuration(model, q)
        task = mink.FrameTask(EFFECTOR, "site", position_cost=1.0, orientation_cost=0.0, lm_damping=LM_DAMPING)
        task.set_target(mink.SE3.from_translation(problem.target_m()))
        goal_m, steps, key = problem.goal_mm * MM_TO_M, 0, problem.start
        while steps < MAX_STEPS:
            effector_m = configuration.get_transform_frame_to_world(EFFECTOR, "site").translation()
            if np.linalg.norm(effector_m - problem.target_m()) < goal_m:
                break
            velocity = mink.solve_ik(configuration, [task], DT_S, solver="daqp", limits=[limit],
                                       constraints=frozen)
            steps += 1
            key = execute(problem.from_si(configuration.integrate(velocity, DT_S)))
            configuration.update(problem.to_si(key))
        return key, steps


ADAPTER = Mink
