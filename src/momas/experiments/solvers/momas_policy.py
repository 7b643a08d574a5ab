"""momas itself, one adapter per step policy of the registry (momas.control.step_policies.STEP_POLICIES).

A task per target in normal mode: the problem's start and target, tolerance = the goal, the broken
joints as `broken_joints` (told: the robot reports them; not told: `silent_fault`, the supervisor must
notice). momas always runs closed loop: every accepted move is executed on the (virtual, broken)
robot and the next round starts from it. Steps: the thesis's (1, 5, 1) for `fixed`, (8, 100, 8) for
halving, fuzzy and adaptive (as in `momas evaluate policies`), the task's default steps for any other
policy. Iterations: Contract-Net rounds.

With a `controller` class (momas.Controller, given by the CLI: the facade is above the experiments'
layer), one warm controller per robot and case solves every target, as a user would keep one;
without, each target is a `momas.api.run_task` (its resolve and agents built per target).
"""

from __future__ import annotations

import math

from momas.api import TaskRequest, resolve, run_task
from momas.experiments.policy_study import ADAPTIVE_STEPS, FIXED_STEPS
from momas.experiments.solvers import Problem
from momas.robot.state import RobotState
from momas.schema import DEFAULT_STEP_POLICY, default_of

MAX_ROUNDS = 5000
POLICY_STEPS = {"fixed": FIXED_STEPS, "halving": ADAPTIVE_STEPS, "fuzzy": ADAPTIVE_STEPS, "adaptive": ADAPTIVE_STEPS}


class MomasPolicy:
    """momas with the step policy `policy`."""

    package = "momas"
    differential = True  # closed loop by construction: the robot executes every accepted move

    def __init__(self, policy: str, controller=None) -> None:
        self.policy = policy
        self.controller = controller
        self._sources: dict = {}
        self._controllers: dict = {}
        self.name = f"momas {policy}"
        default = " (default)" if policy == DEFAULT_STEP_POLICY else ""
        self.steps = POLICY_STEPS.get(policy, default_of("steps"))
        self.title = f"momas {policy}{default}, steps {','.join(f'{s:g}' for s in self.steps)}"

    def prepare(self, model, source: str | None = None) -> None:
        """Remember where the model comes from (a Controller loads its robot by name or file)."""
        self._sources[model] = source

    def fields(self, problem: Problem) -> dict:
        """The task fields of `problem` but its target, in surface units (mm, deg; joints numbered from 1)."""
        start = RobotState.from_key(problem.start)
        joints = tuple(spec.to_surface(q) for q, spec in zip(start.q, problem.model.joints))
        broken = tuple(j + 1 for j in sorted(problem.broken))
        return {"base": (start.base_x_mm, start.base_y_mm, math.degrees(start.base_theta_rad)), "joints_q": joints,
                "tolerance_mm": problem.goal_mm, "step_policy": self.policy, "steps": self.steps,
                "max_rounds": MAX_ROUNDS, "broken_joints": broken, "silent_fault": bool(broken) and not problem.locked}

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        if self.controller is not None and self._sources.get(problem.model) is not None:
            key = (problem.model, problem.start, problem.broken, problem.locked, problem.goal_mm)
            if key not in self._controllers:
                self._controllers[key] = self.controller(self._sources[problem.model], **self.fields(problem))
            result = self._controllers[key].solve(problem.target_mm)
        else:
            request = TaskRequest(target_mm=problem.target_mm, **self.fields(problem))
            result = run_task(resolve(request, robot=problem.model))
        return tuple(result.final.state_key), result.rounds
