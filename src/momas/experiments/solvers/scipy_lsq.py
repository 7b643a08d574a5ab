"""scipy `least_squares` (bounded trust-region reflective, SciPy) on the position error.

The chain is momas.experiments.classical's (a Robotics Toolbox ETS robot: fkine and the analytic
Jacobian jacob0, in m). Each iterate stays within the joint limits; a start that does not reach the
goal is followed by up to RESTARTS seeded random starts within the limits (the base near the target).
Iterations: Jacobian evaluations, summed over the starts.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from momas.experiments.classical import random_start
from momas.experiments.solvers import MM_TO_M, Problem, free_chain

RESTARTS = 8
MAX_EVALUATIONS = 100  # per start
SEED = 20140601


class ScipyLeastSquares:
    name = "scipy"
    title = "scipy least_squares (bounded TRF)"
    package = "scipy"
    differential = False

    def prepare(self, model, source: str | None = None) -> None:
        """Nothing to build: the chain is cached per (model, locked joints)."""

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        chain = free_chain(problem)
        target_m, goal_m = problem.target_m(), problem.goal_mm * MM_TO_M

        def residual(q: np.ndarray) -> np.ndarray:
            return chain.robot.fkine(q).A[:3, 3] - target_m

        def jacobian(q: np.ndarray) -> np.ndarray:
            return chain.robot.jacob0(q)[:3]

        rng = np.random.default_rng(SEED)
        q = np.clip(chain.to_free(problem.start), chain.lows, chain.highs)
        best_q, best_m, iterations = q, math.inf, 0
        for _ in range(RESTARTS + 1):
            fit = least_squares(residual, q, jac=jacobian, bounds=(chain.lows, chain.highs), method="trf",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=MAX_EVALUATIONS)
            iterations += fit.njev or fit.nfev
            distance_m = float(np.linalg.norm(fit.fun))
            if distance_m < best_m:
                best_q, best_m = fit.x, distance_m
            if best_m < goal_m:
                break
            q = random_start(rng, chain.lows, chain.highs, target_m)
        return chain.to_key(problem.start, best_q), iterations


ADAPTER = ScipyLeastSquares
