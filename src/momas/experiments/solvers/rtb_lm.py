"""Robotics Toolbox for Python's `ik_LM` (its C++ Levenberg-Marquardt, Chan's damping: the defaults), position only.

The chain is momas.experiments.classical's ETS (solved as an ETS: its joints' qlim are what the C++
solver reads; a Robot's `qlim` setter does not reach them); the qlim are the joint limits, a mobile
base's x and y bounded to a window of BASE_WINDOW_M around the target and its yaw to +-BASE_YAW_RAD
(ik_LM needs finite limits to draw its restarts from). ik_LM enforces the limits by rejecting a converged answer outside
them and restarting from a random configuration (up to `slimit` searches); the restarts are drawn
from numpy's process-wide random state, seeded here before every solve so that a run is repeatable.
Iterations: ik_LM's total iterations over its searches.
"""

from __future__ import annotations

import copy

import numpy as np

from momas.experiments.solvers import MM_TO_M, Problem, free_chain

SEARCHES = 100  # ik_LM's slimit: searches (restarts) per solve
ITERATIONS = 30  # ik_LM's ilimit: iterations per search
BASE_WINDOW_M = 2.5
BASE_YAW_RAD = 20.0  # a few turns: a converged yaw is not rejected for having wrapped
SEED = 20140601


class RtbLevenbergMarquardt:
    name = "ik_LM"
    title = "Robotics Toolbox ik_LM (C++, 100 searches)"
    package = "roboticstoolbox-python"
    differential = False

    def prepare(self, model) -> None:
        """Nothing to build: the chain is cached per (model, locked joints)."""

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        chain = free_chain(problem)
        target_m = problem.target_m()
        lows, highs = chain.lows.copy(), chain.highs.copy()
        base = [i for i in range(3) if chain.free[i]]
        for i in base[:2]:
            lows[i], highs[i] = target_m[i] - BASE_WINDOW_M, target_m[i] + BASE_WINDOW_M
        if len(base) == 3:
            lows[2], highs[2] = -BASE_YAW_RAD, BASE_YAW_RAD
        ets = copy.deepcopy(chain.robot.ets())  # a fresh ETS: the C++ solver keeps the qlim an ETS first had
        for et, low, high in zip((et for et in ets if et.isjoint), lows, highs):
            et.qlim = [low, high]
        pose = np.eye(4)
        pose[:3, 3] = target_m
        np.random.seed(SEED)
        # ik_LM's tol is on E = 0.5 e^T e (m^2): the goal's distance squared, halved, with a margin.
        tol = 0.5 * (0.5 * problem.goal_mm * MM_TO_M) ** 2
        solution = ets.ik_LM(pose, q0=np.clip(chain.to_free(problem.start), lows, highs),
                       ilimit=ITERATIONS, slimit=SEARCHES, tol=tol,
                       mask=np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), joint_limits=True)
        return chain.to_key(problem.start, solution.q), int(solution.iterations)


ADAPTER = RtbLevenbergMarquardt
