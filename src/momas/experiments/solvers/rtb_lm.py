"""Robotics Toolbox for Python's `ik_LM` (its C++ Levenberg-Marquardt, Chan's damping: the defaults), position only.

The chain is momas.experiments.classical's ETS, solved as an ETS whose joints' qlim are the joint
limits (a Robot's `qlim` setter does not reach what the C++ solver reads, and the C++ solver keeps
the qlim an ETS had at its first solve: they are set once, on a copy). ik_LM needs finite limits to
draw its restarts from: a mobile base's x and y are solved relative to the target (the world shifted
so that the target is above the origin), within +-BASE_WINDOW_M, its yaw within +-BASE_YAW_RAD.
ik_LM enforces the limits by rejecting a converged answer outside them and restarting from a random
configuration (up to `slimit` searches), drawn from numpy's process-wide random state, seeded here
before every solve so that a run is repeatable. Iterations: ik_LM's total over its searches.
"""

from __future__ import annotations

import copy

import numpy as np

from momas.experiments.solvers import MM_TO_M, FreeChain, Problem, free_chain
from momas.robot.state_key import base_of

SEARCHES = 100  # ik_LM's slimit: searches (restarts) per solve
ITERATIONS = 30  # ik_LM's ilimit: iterations per search
BASE_WINDOW_M = 2.5  # more than any robot's reach here
BASE_YAW_RAD = 20.0  # a few turns: a converged yaw is not rejected for having wrapped
SEED = 20140601


class RtbLevenbergMarquardt:
    name = "ik_LM"
    title = "Robotics Toolbox ik_LM (C++, 100 searches)"
    package = "roboticstoolbox-python"
    differential = False

    def __init__(self) -> None:
        self._ets: dict = {}

    def prepare(self, model, source: str | None = None) -> None:
        """Nothing to build ahead: the ETS is made per (model, locked joints) at its first solve."""

    def _limited_ets(self, chain: FreeChain):
        """A copy of the chain's ETS with the solver's qlim (cached: the C++ solver keeps the first ones)."""
        key = id(chain.robot)
        if key not in self._ets:
            lows, highs = chain.lows.copy(), chain.highs.copy()
            base = int(np.count_nonzero(base_of(chain.free)))
            lows[:min(base, 2)], highs[:min(base, 2)] = -BASE_WINDOW_M, BASE_WINDOW_M
            if base == 3:
                lows[2], highs[2] = -BASE_YAW_RAD, BASE_YAW_RAD
            ets = copy.deepcopy(chain.robot.ets())
            for et, low, high in zip((et for et in ets if et.isjoint), lows, highs):
                et.qlim = [low, high]
            self._ets[key] = (chain.robot, ets, lows, highs)  # the robot kept alive: its id stays its own
        return self._ets[key][1:]

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], int]:
        chain = free_chain(problem)
        ets, lows, highs = self._limited_ets(chain)
        target_m = problem.target_m()
        shift = np.zeros(len(lows))  # the base x, y relative to the target's
        if chain.free[0]:
            shift[:2] = target_m[:2]
        pose = np.eye(4)
        pose[:3, 3] = target_m - np.append(shift[:2], 0.0)
        np.random.seed(SEED)
        # ik_LM's tol is on E = 0.5 e^T e (m^2): the goal's distance squared, halved, with a margin.
        tol = 0.5 * (0.5 * problem.goal_mm * MM_TO_M) ** 2
        solution = ets.ik_LM(pose, q0=np.clip(chain.to_free(problem.start) - shift, lows, highs),
                             ilimit=ITERATIONS, slimit=SEARCHES, tol=tol,
                             mask=np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), joint_limits=True)
        return chain.to_key(problem.start, solution.q + shift), int(solution.iterations)


ADAPTER = RtbLevenbergMarquardt
