"""The success-rule step policy (control/success_rule_policy.py): the one-fifth rule's factors
(exp(0.8) after a round with a move, exp(-0.2) after one without), the steps within [minimum,
initial], the INFORM's steps, and a task that reaches its target."""

import math

import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, run_task
from momas.control.moves import Footsteps
from momas.control.step_policies import STEP_POLICIES, step_policy
from factories import make_agents

ROSTER = ("joint1", "base")
INITIAL = Footsteps(0.1, 10.0, 0.1)
MINIMUM = Footsteps(0.001, 0.1, 0.001)


def joint_rad(policy) -> float:
    return policy.steps_of("joint1").joint_rad


def test_four_rounds_without_a_move_are_undone_by_one_with_a_move():
    policy = step_policy("success-rule", INITIAL, MINIMUM, ROSTER)
    assert "success-rule" in STEP_POLICIES
    for k in range(1, 5):
        assert policy.after_round({}, 100.0, False)  # repeated with smaller steps
        assert joint_rad(policy) == pytest.approx(0.1 * math.exp(-0.2 * k))
    assert not policy.after_round({}, 100.0, True)
    assert joint_rad(policy) == pytest.approx(0.1)  # exp(-0.8) * exp(0.8)
    assert policy.steps_of("base").base_translation_mm == pytest.approx(10.0)


def test_the_steps_stay_within_the_minimum_and_the_initial_steps():
    policy = step_policy("success-rule", INITIAL, MINIMUM, ROSTER)
    policy.after_round({}, 100.0, True)
    assert policy.steps_of("base") == INITIAL  # never above the initial steps
    rounds = 0
    while policy.after_round({}, 100.0, False):
        rounds += 1
    assert policy.steps_of("base") == MINIMUM  # the task stalls only at the smallest steps
    assert rounds == math.ceil(math.log(0.1 / 0.001) / 0.2)  # the joint step's 100-fold shrink decides


def test_the_inform_carries_the_steps_and_a_task_reaches_its_target():
    supervisor, _ = make_agents(scenario=1, step_policy="success-rule")
    inform = supervisor.start()[0]
    assert inform.performative is Performative.INFORM and set(inform.content["steps"]) == set(supervisor.roster)
    result = run_task(TaskRequest(scenario=1, step_policy="success-rule", steps=(8, 100, 8), tolerance_mm=0.01))
    assert result.status == "reached" and result.trace[-1].error_mm < 0.01
