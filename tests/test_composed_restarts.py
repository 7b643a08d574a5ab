"""The composed policy restarts from a stall (issue 20): the local minima of a joint limit and of a
singularity, where its first-order descent stops short of a reachable target.

The targets are drawn by the solver comparison's generator (forward kinematics of random joint values
within the limits: reachable by construction, with the broken joints at their start values); each
failed before the composed policy escaped (0.0148 mm away on the kuka with joints 3 and 4 locked; the
synthetic:12 targets that stalled 1,200 to 2,100 mm away need no restart since the base's turn then drive)."""

from __future__ import annotations

import pytest

from momas.api import TaskRequest, resolve, run_task
from momas.control.escape import COMPOSED_ESCAPES, escapes_for
from momas.control.virtual_robot import VirtualRobot
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.solver_comparison import parse_robots, start_key
from momas.result import result_json
from factories import make_task

GOAL_MM = 0.01


def _targets(robot: str, n: int, broken: tuple[int, ...] = ()):
    model = parse_robots([robot])[0].model
    start = start_key(model)
    targets, _, _ = random_reachable_targets(model, n, 0, locked={j - 1: start[2 + j] for j in broken})
    return model, targets


def _solve(model, target, broken: tuple[int, ...] = ()):
    request = TaskRequest(target_mm=tuple(float(v) for v in target), tolerance_mm=GOAL_MM, max_rounds=5000,
                          base=(0, 0, 0), joints_q=(0,) * model.n_joints, broken_joints=broken,
                          silent_fault=bool(broken))
    return run_task(resolve(request, robot=model))


@pytest.mark.parametrize("index", [0, 1, 2, 6])  # the base's heading across the target
def test_synthetic_12_on_its_base_reaches_without_a_restart_the_targets_that_stalled(index):
    """These stalled 1,200 to 2,100 mm away and needed a restart until the base agent proposed its
    turn then drive (control/best_move.base_drive); now the first rounds bring the base round."""
    model, targets = _targets("synthetic:12", 30)  # the draw: --n 30 --seed 0
    result = _solve(model, targets[index])
    assert result.status == "reached" and result.trace[-1].error_mm <= GOAL_MM
    assert not result.escapes or result.escapes["tried"] == 0
    assert "escapes" not in result_json(result)


def test_the_kuka_with_joints_3_and_4_silently_locked_reaches_a_target_past_a_singularity():
    model, targets = _targets("kuka_iiwa14-fixed", 100, broken=(3, 4))  # --n 100 --seed 0
    result = _solve(model, targets[51], broken=(3, 4))
    assert result.status == "reached" and result.trace[-1].error_mm <= GOAL_MM
    assert set(result.trace[-1].state_key[5:7]) == {0.0}  # joints 3 and 4 never moved
    assert result.escapes["tried"] >= 1
    assert result_json(result)["escapes"] == result.escapes  # the JSON says so, unasked


def test_the_composed_policy_escapes_at_least_composed_escapes_times_outside_thesis_mode():
    def budget(**fields):
        task = make_task(scenario=1, **fields)
        escapes = escapes_for(task, VirtualRobot(task.initial.key(), task.steps))
        return None if escapes is None else escapes.left

    assert budget() == COMPOSED_ESCAPES  # composed: normal mode's default
    assert "escapes" not in result_json(run_task(TaskRequest(scenario=1)))  # reached without a restart
    assert budget(escapes=COMPOSED_ESCAPES + 5) == COMPOSED_ESCAPES + 5
    assert budget(step_policy="exact") is None
    assert budget(compat="thesis") is None


def test_a_restart_keeps_a_fixed_base_where_it_is():
    import random

    from momas.control.escape import perturbed_key

    model = parse_robots(["kuka_iiwa14-fixed"])[0].model
    key = (0.0, 0.0, 0.0) + (0.0,) * model.n_joints
    restarted = perturbed_key(key, model, (), random.Random(0))
    assert restarted[:3] == key[:3] and restarted[3:] != key[3:]
