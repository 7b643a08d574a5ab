"""Adaptive footsteps (halving, fuzzy), escapes from local minima, the steps carried by INFORM."""

import math

import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, run_task
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.classical import solve_classical
from momas.robot.catalog import load_robot
from momas.runtime.direct import run_direct
from factories import make_agents, make_task

ADAPTIVE = dict(steps=(8, 100, 8), tolerance_mm=0.01)


@pytest.mark.parametrize("policy", ["halving", "fuzzy"])
def test_adaptive_steps_reach_a_hundredth_of_a_mm_on_the_five_scenarios(policy):
    for scenario in (1, 2, 3, 4, 5):
        result = run_task(TaskRequest(scenario=scenario, step_policy=policy, **ADAPTIVE))
        assert result.status == "reached" and result.final.error_mm < 0.01, scenario
        assert result.rounds <= 150, scenario
        fixed = run_task(TaskRequest(scenario=scenario, step_policy="fixed", tolerance_mm=0.01))
        assert fixed.final.error_mm > 0.1  # the thesis's fixed steps stall far above


def test_with_joints_3_4_failed_halving_reaches_or_stops_at_what_is_reachable():
    for scenario in (1, 2, 3, 4, 5):
        request = TaskRequest(scenario=scenario, step_policy="halving", broken_joints=(3, 4), **ADAPTIVE)
        result = run_task(request)
        assert {row.state_key[5:7] for row in result.trace} == {(0.0, 0.0)}
        if result.final.error_mm >= 0.01:
            # The classical whole-body IK (scipy, same joints locked) finds no better: out of reach.
            reachable = solve_classical("whole_body", request).error_mm
            assert reachable > 0.01 and result.final.error_mm < reachable + 0.01


def test_escape_finds_the_better_minimum_with_the_base_broken():
    # Scenario 1, base failed: the thesis stops at 54.06 mm; scipy's bounded IK finds 34.07 mm.
    plain = run_task(TaskRequest(scenario=1, broken_base=True, step_policy="halving", **ADAPTIVE))
    assert plain.final.error_mm > 50
    request = TaskRequest(scenario=1, broken_base=True, step_policy="halving", escapes=10, **ADAPTIVE)
    escaped = run_task(request)
    reachable = solve_classical("whole_body", request).error_mm
    assert reachable < 35
    assert escaped.final.error_mm < reachable + 0.05
    assert escaped.escapes["tried"] == 10 and escaped.final.state_key[:3] == (0.0, 0.0, 0.0)


def test_halving_on_a_sample_of_random_reachable_targets():
    targets, _, _ = random_reachable_targets(load_robot(), 60, seed=3)
    solved = sum(run_task(TaskRequest(target_mm=tuple(map(float, t)), step_policy="halving", max_rounds=3000,
                                      **ADAPTIVE)).final.error_mm < 0.01 for t in targets)
    assert solved >= 58


def test_fixed_policy_sends_no_steps_and_halving_sends_the_halved_steps():
    seen = []
    supervisor, contractors = make_agents(scenario=1, max_rounds=3)
    run_direct(supervisor, contractors, seen.append)
    assert all("steps" not in m.content for m in seen if m.performative is Performative.INFORM)

    seen = []
    supervisor, contractors = make_agents(scenario=1, step_policy="halving", **ADAPTIVE)
    run_direct(supervisor, contractors, seen.append)
    joint_steps = sorted({m.content["steps"]["joint1"][0] for m in seen if m.performative is Performative.INFORM},
                         reverse=True)
    assert joint_steps[0] == pytest.approx(math.radians(8))
    assert all(b == pytest.approx(a / 2) or b == pytest.approx(math.radians(1e-4))
               for a, b in zip(joint_steps, joint_steps[1:]))
    # The agents moved by the steps of the INFORM: every joint change is one of those steps.
    trace = supervisor.result("direct").trace
    for before, after in zip(trace, trace[1:]):
        changes = [abs(b - a) for a, b in zip(before.state_key[3:], after.state_key[3:]) if a != b]
        assert all(any(abs(c - s) < 1e-12 for s in joint_steps) for c in changes)


def test_bad_step_policy_input():
    from momas.errors import InvalidInput

    with pytest.raises(InvalidInput, match="step_policy"):
        make_task(scenario=1, step_policy="bisect")
    with pytest.raises(InvalidInput, match="min_steps"):
        make_task(scenario=1, step_policy="halving", min_steps=(2, 1, 1))
