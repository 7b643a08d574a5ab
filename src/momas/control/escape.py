"""Escaping local minima: random restarts of the working parts, keeping the best state seen.

When the smallest footsteps cannot improve and the target is not reached, the supervisor (with
`escapes` > 0) records the state as a candidate minimum and restarts the descent from a perturbed
configuration: every working joint drawn uniformly within its limits and, if the base works, a
random heading (the base keeps its position; a fixed base keeps its heading too). Broken parts keep their values. When the escapes are
used up, the supervisor backtracks to the best minimum it found. With 3-D obstacles
(control/collision.py) a restart, and the way back to the best minimum, must be free along the
straight line in the state space (else up to FREE_DRAWS draws; no restart, or no backtrack, if none is). The perturbation is drawn from a
seeded generator: the same task and seed give the same run. `Escapes` keeps the budget, the best
minimum and the counters of one task: a part of the supervisor (control/round_extension.py: its
hooks `round_closed`, `on_finish`, `result_fields`). It escapes only from a round no other part
keeps going (a moving target's rounds never stall).

A descent that crawls counts as stopped too: when f_obj has fallen by less than
(1 - STAGNATION_RATIO) over the last STAGNATION_ROUNDS rounds (a narrow valley or the slope of a
joint limit, where every accepted move gains almost nothing), the supervisor escapes as from a
stall. (At 5 % per 1,000 rounds, a descent would need some 90,000 rounds per factor 100.)
"""

from __future__ import annotations

import itertools
import math
import random

from collections.abc import Collection

from momas.control.agents import IMPROVEMENT_MM
from momas.control.collision import CollisionChecker, task_checker
from momas.control.moves import BASE_AGENT, joint_agent_name
from momas.control.robot_backend import JumpingRobot, RobotBackend, can_jump
from momas.control.round_extension import RoundExtension
from momas.robot.model import RobotModel
from momas.robot.state_key import base_of, heading_of, joints_of, make_key

STAGNATION_ROUNDS = 1000
COMPOSED_ESCAPES = 10  # the composed policy's restarts when the task asks for fewer (see escapes_for)
FREE_DRAWS = 100  # with 3-D obstacles: perturbations drawn until one is reached along a free line
STAGNATION_RATIO = 0.95  # f_obj must fall below this fraction of its value STAGNATION_ROUNDS rounds earlier


def perturbed_key(key: tuple[float, ...], model: RobotModel, broken: Collection[str],
                  rng: random.Random) -> tuple[float, ...]:
    """A restart configuration (state key; see module docstring) from `key`."""
    heading_rad = rng.uniform(-math.pi, math.pi)  # drawn for every base: the joints' draws do not depend on it
    theta = heading_of(key) if BASE_AGENT in broken or not model.base.mobile else heading_rad  # a fixed base stays put
    joints = [q if joint_agent_name(j) in broken else rng.uniform(spec.lower, spec.upper)
              for j, (q, spec) in enumerate(zip(joints_of(key), model.joints))]
    x_mm, y_mm, _ = base_of(key)
    return make_key((x_mm, y_mm, theta), joints)


class Escapes(RoundExtension):
    """The escapes of one task: their budget, the best minimum seen, and the counters.

    `budget` restarts; the perturbations drawn from `seed` (see `perturbed_key`). counts: "tried"
    (restarts), "improved" (a minimum better than the best one before it), "backtracked" (the end
    went back to the best minimum). `robot`: the backend to set to a configuration; None for one
    that cannot (control/robot_backend.py `can_jump`): then no escape is ever tried.
    """

    def __init__(self, budget: int, model: RobotModel, tolerance_mm: float, seed: int, robot: JumpingRobot | None,
                 collision: CollisionChecker | None = None):
        self.left = budget if robot is not None else 0
        self.counts = {"tried": 0, "improved": 0, "backtracked": 0}
        self._model = model
        self._tolerance_mm = tolerance_mm
        self._rng = random.Random(seed)
        self._robot = robot
        self._collision = collision  # with 3-D obstacles: jumps only along free straight lines
        self._best: tuple[float, tuple[float, ...]] | None = None  # (f_obj, state) of the best minimum
        self._next_check_round = STAGNATION_ROUNDS
        self._f_obj_at_check_mm = math.inf

    def round_closed(self, run, moved: bool, settled: bool) -> bool:
        """After a move: escape from a crawling descent; after a round without one: escape from the
        local minimum (True: the task goes on); nothing when another part keeps the task going."""
        if settled:
            return True
        if moved:
            if self.crawling(run.rounds, run.f_obj_mm):
                self._escape(run)
            return True
        return self._escape(run)

    def on_finish(self, run, status: str) -> None:
        """A stalled task, or one at its round limit, goes back to the best minimum seen."""
        if status in ("stalled", "max_iterations") and self.backtrack(run.f_obj_mm):
            run.record(run.rounds)

    def result_fields(self, run) -> dict:
        return {"escapes": dict(self.counts)}

    def _escape(self, run) -> bool:
        """Restart from a perturbed configuration, with the initial steps; False if no escape is
        left, or if every contractor is lost (nobody would move the robot on from there)."""
        if all(name in run.lost_now for name in run.roster) or not self.restart(run.f_obj_mm):
            return False
        run.policy.reset()
        run.record(run.rounds)
        self.watch(run.rounds, run.f_obj_mm)
        return True

    def crawling(self, rounds: int, f_obj_mm: float) -> bool:
        """After an accepted move: the descent crawls (checked every STAGNATION_ROUNDS rounds while
        escapes are left): f_obj fell by less than 1 - STAGNATION_RATIO since the last check."""
        if self.left <= 0 or rounds < self._next_check_round:
            return False
        stagnant = f_obj_mm > STAGNATION_RATIO * self._f_obj_at_check_mm
        self.watch(rounds, f_obj_mm)
        return stagnant

    def watch(self, rounds: int, f_obj_mm: float) -> None:
        """Check the descent STAGNATION_ROUNDS rounds from now, against `f_obj_mm`."""
        self._next_check_round, self._f_obj_at_check_mm = rounds + STAGNATION_ROUNDS, f_obj_mm

    def restart(self, f_obj_mm: float) -> bool:
        """At a local minimum (f_obj_mm, the robot's state): remember it if it is the best one, and
        set the robot to a perturbed configuration. False when no escape is left or the target is
        reached (the robot is untouched)."""
        robot = self._robot
        if self.left <= 0 or robot is None or f_obj_mm < self._tolerance_mm:
            return False
        if self._best is None or f_obj_mm < self._best[0] - IMPROVEMENT_MM:
            if self._best is not None:
                self.counts["improved"] += 1
            self._best = (f_obj_mm, robot.key)
        key = perturbed_key(robot.key, self._model, robot.broken, self._rng)
        collision = self._collision
        if collision is not None:  # a restart whose way there is free (FREE_DRAWS tries)
            draws = (perturbed_key(robot.key, self._model, robot.broken, self._rng) for _ in range(FREE_DRAWS - 1))
            key = next((k for k in itertools.chain((key,), draws) if collision.move_free(robot.key, k)), None)
            if key is None:
                return False
        self.left -= 1
        self.counts["tried"] += 1
        robot.jump(key)
        return True

    def backtrack(self, f_obj_mm: float) -> bool:
        """At the end of the task: go back to the best minimum if the last one is worse; True if the
        robot was moved."""
        best, robot = self._best, self._robot
        if best is None or robot is None:
            return False
        if f_obj_mm < best[0] - IMPROVEMENT_MM:
            self.counts["improved"] += 1
        elif f_obj_mm > best[0] and (self._collision is None or self._collision.move_free(robot.key, best[1])):
            robot.jump(best[1])
            self.counts["backtracked"] += 1
            return True
        return False


def escapes_for(task, robot: RobotBackend) -> Escapes | None:
    """The escapes of `task` (a Task) on `robot`, or None when the task asks for none (the composed
    policy, outside thesis mode, asks for COMPOSED_ESCAPES at least: its descent stops at the local
    minima of a joint limit or of a singularity, where a restart finds the way)."""
    budget = task.escapes
    if task.step_policy == "composed" and not task.mode.thesis:
        budget = max(budget, COMPOSED_ESCAPES)
    if not budget:
        return None
    return Escapes(budget, task.model, task.tolerance_mm, task.seed, robot if can_jump(robot) else None,
                   task_checker(task))
