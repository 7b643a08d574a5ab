"""momas itself, one adapter per step policy of the registry (momas.control.step_policy.STEP_POLICIES).

A task per target in normal mode: the problem's start and target, tolerance = the goal, the broken
joints as `fail_joints` (told: the robot reports them; not told: `silent_fault`, the supervisor must
notice). momas always runs closed loop: every accepted move is executed on the (virtual, broken)
robot and the next round starts from it. Steps: the thesis's (1, 5, 1) for `fixed`, (8, 100, 8) for
halving, fuzzy and adaptive (as in `momas evaluate policies`), the task's default steps for any other
policy. Iterations: Contract-Net rounds.
"""

from __future__ import annotations

import math

from momas.api import TaskRequest, resolve, run_task
from momas.experiments.policy_study import ADAPTIVE_STEPS, FIXED_STEPS
from momas.experiments.solvers import Problem
from momas.schema import default_of

MAX_ROUNDS = 5000
POLICY_STEPS = {"fixed": FIXED_STEPS, "halving": ADAPTIVE_STEPS, "fuzzy": ADAPTIVE_STEPS, "adaptive": ADAPTIVE_STEPS}


class MomasPolicy:
    """momas with the step policy `policy`."""

    package = "momas"
    differential = True  # closed loop by construction: the robot executes every accepted move

    def __init__(self, policy: str) -> None:
        self.policy = policy
        self.name = f"momas {policy}"
        default = " (default)" if policy == default_of("step_policy") else ""
        self.steps = POLICY_STEPS.get(policy, default_of("steps"))
        self.title = f"momas {policy}{default}, steps {','.join(f'{s:g}' for s in self.steps)}"

    def prepare(self, model) -> None:
        """Nothing to build ahead: a task builds its agents."""

    def request(self, problem: Problem) -> TaskRequest:
        """The task of `problem` in surface units (mm, deg; joints numbered from 1)."""
        start = problem.start
        joints = tuple(spec.to_surface(q) for q, spec in zip(start[3:], problem.model.joints))
        broken = tuple(j + 1 for j in sorted(problem.broken))
        return TaskRequest(target_mm=problem.target_mm, base=(start[0], start[1], math.degrees(start[2])),
                           joints_deg=joints, tolerance_mm=problem.goal_mm, step_policy=self.policy,
                           steps=self.steps, max_iterations=MAX_ROUNDS, fail_joints=broken,
                           silent_fault=bool(broken) and not problem.locked)

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        result = run_task(resolve(self.request(problem), robot=problem.model))
        return tuple(result.final.state_key), result.rounds
