"""momas.Controller: the task resolved and the agents built once, kept warm between targets."""

import pytest

import momas
from momas.api import TaskRequest, result_json, run_task
from momas.errors import InvalidInput
from momas.trace import trace_text

TARGETS = ((-330.0, -630.0, 1080.0), (1500.0, 400.0, 700.0), (600.0, 0.0, 900.0), (-330.0, -630.0, 1080.0))


@pytest.mark.parametrize("fields", [{}, {"step_policy": "fixed", "steps": (2, 10, 2)},
                                    {"step_policy": "adaptive", "steps": (8, 100, 8)},
                                    {"broken_joints": (3, 4), "silent_fault": True}])
def test_a_warm_controller_gives_the_results_of_fresh_runs(fields):
    controller = momas.Controller(tolerance_mm=0.01, max_rounds=3000, **fields)
    for target in TARGETS:
        warm = controller.solve(target)
        fresh = run_task(TaskRequest(target_mm=target, tolerance_mm=0.01, max_rounds=3000, **fields))
        assert isinstance(warm, momas.RunResult)
        assert result_json(warm) == result_json(fresh), target
        assert trace_text(warm) == trace_text(fresh), target


def test_solve_from_another_start_and_on_another_robot():
    controller = momas.Controller("kuka_iiwa14", tolerance_mm=0.01)
    start = (10, 20, 30, -40, 50, 20, 0)
    warm = controller.solve((400, 200, 700), joints_q=start)
    fresh = run_task(TaskRequest(robot="kuka_iiwa14", target_mm=(400, 200, 700), joints_q=start, tolerance_mm=0.01))
    assert warm.status == "reached" and trace_text(warm) == trace_text(fresh)


def test_bad_input_names_the_field():
    with pytest.raises(InvalidInput, match="^target_mm: a Controller takes the target"):
        momas.Controller(target_mm=(1, 2, 3))
    controller = momas.Controller()
    with pytest.raises(InvalidInput, match="^target_mm: must be 3 finite numbers"):
        controller.solve((1.0, float("nan"), 3.0))
    with pytest.raises(InvalidInput, match="^joints_q: q2 = 100 deg is outside its limits"):
        controller.solve((1.0, 2.0, 900.0), joints_q=(0, 100, 0, 0, 0, 0))
