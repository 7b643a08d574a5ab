"""ikpy (pure-Python inverse kinematics: scipy's optimiser on ikpy's own forward kinematics), position only.

The optimiser is ikpy's default (scipy least_squares, bounded), at most EVALUATIONS evaluations.
The chain is ikpy's reading of momas's URDF export (solvers.solver_urdf: the mobile base as planar
x, y prismatic + yaw revolute joints), from the link "world" to the link "effector"; joints told
locked are inactive links (ikpy keeps them at their start values). A solve that does not reach the
goal (by ikpy's own forward kinematics) is followed by up to RESTARTS seeded random starts, as for
scipy (experiments.classical.random_start). ikpy reports no iteration count.
"""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
from ikpy.chain import Chain

from momas.experiments.solvers import MM_TO_M, Problem, free_chain, solver_urdf
from momas.experiments.classical import random_start
from momas.experiments.solvers.scipy_lsq import RESTARTS, SEED

EVALUATIONS = 200  # ikpy's optimizer_budget: scipy least_squares' max_nfev
TOLERANCE = 1e-12  # its ftol and xtol (the default stops at about 1 um)


class Ikpy:
    name = "ikpy"
    title = "ikpy (scipy optimiser)"
    package = "ikpy"
    differential = False

    def __init__(self) -> None:
        self._chains: dict = {}

    def prepare(self, model, source: str | None = None) -> None:
        self._chain(model, frozenset())

    def _chain(self, model, locked: frozenset[int]):
        """ikpy's chain of `model` with the `locked` joints inactive, and the index of each coordinate's link."""
        key = (model, locked)
        if key not in self._chains:
            with tempfile.TemporaryDirectory() as folder:
                path = Path(folder) / f"{model.name}.urdf"
                path.write_text(solver_urdf(model))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # ikpy warns about the fixed links it makes inactive
                    chain = Chain.from_urdf_file(str(path), base_elements=["world"], symbolic=False)
            names = (["base_x", "base_y", "base_yaw"] if model.base.mobile else []) + [j.name for j in model.joints]
            locked_names = {model.joints[j].name for j in locked}
            links = [next(i for i, link in enumerate(chain.links) if link.name == name) for name in names]
            chain.active_links_mask = np.array([link.name in names and link.name not in locked_names
                                                for link in chain.links])
            self._chains[key] = (chain, links)
        return self._chains[key]

    def solve(self, problem: Problem, execute) -> tuple[tuple[float, ...], None]:
        chain, links = self._chain(problem.model, problem.locked)
        target_m, goal_m = problem.target_m(), problem.goal_mm * MM_TO_M
        free = [i for i in range(len(links)) if i - problem.joint_offset() not in problem.locked]
        bounds = free_chain(problem)  # the free coordinates' limits, for the restarts
        rng = np.random.default_rng(SEED)
        initial = np.zeros(len(chain.links))
        initial[links] = problem.to_si(problem.start)
        best, best_m = initial, float("inf")
        for _ in range(RESTARTS + 1):
            q = chain.inverse_kinematics(target_m, initial_position=initial, optimizer_budget=EVALUATIONS,
                                         tol=TOLERANCE)
            distance_m = float(np.linalg.norm(chain.forward_kinematics(q)[:3, 3] - target_m))
            if distance_m < best_m:
                best, best_m = q, distance_m
            if best_m < goal_m:
                break
            initial = initial.copy()
            initial[np.asarray(links)[free]] = random_start(rng, bounds.lows, bounds.highs, target_m)
        return problem.from_si(np.asarray(best)[links]), None


ADAPTER = Ikpy
