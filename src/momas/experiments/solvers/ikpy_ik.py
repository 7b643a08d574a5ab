"""ikpy (pure-Python inverse kinematics: scipy's optimiser on ikpy's own forward kinematics), position only.

The chain is ikpy's reading of momas's URDF export (solvers.solver_urdf: the mobile base as planar
x, y prismatic + yaw revolute joints), from the link "world" to the link "effector"; joints told
locked are inactive links (ikpy keeps them at their start values). ikpy reports no iteration count.
"""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
from ikpy.chain import Chain

from momas.experiments.solvers import Problem, solver_urdf

MAX_ITERATIONS = 200


class Ikpy:
    name = "ikpy"
    title = "ikpy (scipy optimiser)"
    package = "ikpy"
    differential = False

    def __init__(self) -> None:
        self._chains: dict = {}

    def prepare(self, model) -> None:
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
        initial = np.zeros(len(chain.links))
        initial[links] = problem.to_si(problem.start)
        q = chain.inverse_kinematics(problem.target_m(), initial_position=initial, max_iter=MAX_ITERATIONS)
        return problem.from_si(np.asarray(q)[links]), None


ADAPTER = Ikpy
