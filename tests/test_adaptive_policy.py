"""The adaptive (Rprop-like) step policy: its rule, its bounds, and what it buys the controller."""

import pytest

from momas.acl.message import ACLMessage, Performative
from momas.api import TaskRequest, run_task
from momas.control.moves import Footsteps
from momas.control.step_policies import step_policy
from momas.control.step_policy import GROW_FACTOR, SHRINK_FACTOR
from momas.experiments.tracking import tracking_request, tracking_stats
from factories import proposal, refusal

ROSTER = ("joint1", "joint2", "base")
INITIAL = Footsteps(0.1, 100.0, 0.1)
MINIMUM = Footsteps(1e-4, 1e-3, 1e-4)


def propose(agent: str, move: str) -> ACLMessage:
    return proposal(agent, move, 1.0)


def refuse(agent: str, reason: str = "no-improvement") -> ACLMessage:
    return refusal(agent, reason)


def improved_round(policy, *answers: ACLMessage) -> None:
    assert policy.after_round({a.sender: a for a in answers}, 10.0, True) is False


def test_a_repeated_proposal_grows_its_step_a_reversal_or_a_refusal_halves_it():
    policy = step_policy("adaptive", INITIAL, MINIMUM, ROSTER)
    assert policy.after_round({}, 10.0, False) is True  # nobody improves: every step halved, round repeated
    half = Footsteps(0.05, 50.0, 0.05)
    assert all(policy.steps_of(name) == half for name in ROSTER)
    improved_round(policy, propose("joint1", "MoveUp"), refuse("joint2"), propose("base", "Forward"))
    assert policy.steps_of("joint1") == half  # a first proposal sets the direction only
    assert policy.steps_of("joint2") == Footsteps(0.025, 25.0, 0.025)  # refused: its step overshoots
    improved_round(policy, propose("joint1", "MoveUp"), refuse("joint2", "failed"), propose("base", "TurnLeft"))
    assert policy.steps_of("joint1").joint_rad == pytest.approx(0.05 * GROW_FACTOR)
    assert policy.steps_of("joint2") == Footsteps(0.025, 25.0, 0.025)  # a broken part's refusal changes nothing
    assert policy.steps_of("base") == half  # the rotation step has its own direction, not yet set
    improved_round(policy, propose("joint1", "MoveDown"), propose("base", "Backward"), propose("joint2", "MoveUp"))
    assert policy.steps_of("joint1").joint_rad == pytest.approx(0.05 * GROW_FACTOR * SHRINK_FACTOR)
    base = policy.steps_of("base")  # Forward then Backward: the translation halves, the rotation stays
    assert (base.base_translation_mm, base.base_rotation_rad) == (pytest.approx(25.0), 0.05)
    # The INFORM carries each agent's own steps.
    content = policy.content()
    assert content["base"] == [0.05, pytest.approx(25.0), 0.05]
    assert content["joint1"][0] == policy.steps_of("joint1").joint_rad


def test_steps_stay_within_the_minimum_and_the_initial_steps_and_an_escape_resets_them():
    policy = step_policy("adaptive", INITIAL, MINIMUM, ROSTER)
    for _ in range(30):
        improved_round(policy, propose("joint1", "MoveUp"), refuse("joint2"))
    assert policy.steps_of("joint1") == INITIAL and policy.steps_of("joint2") == MINIMUM
    while policy.after_round({}, 10.0, False):
        pass  # halved until every step is at the minimum: then the task stalls
    assert all(policy.steps_of(name) == MINIMUM for name in ROSTER)
    policy.reset()
    assert all(policy.steps_of(name) == INITIAL for name in ROSTER)
    improved_round(policy, propose("joint1", "MoveUp"))
    assert policy.steps_of("joint1") == INITIAL  # the direction was forgotten too: no growth yet


def test_adaptive_steps_reach_a_hundredth_of_a_mm_on_the_five_scenarios_in_under_100_rounds():
    for scenario in (1, 2, 3, 4, 5):
        result = run_task(TaskRequest(scenario=scenario, steps=(8, 100, 8), tolerance_mm=0.01, step_policy="adaptive"))
        assert result.status == "reached" and result.final.error_mm < 0.01, scenario
        assert result.rounds <= 100, scenario


def test_steps_grow_back_so_a_moving_target_is_not_lost():
    # Halving only shrinks: once close it loses a target on a line (RMS > 100 mm); adaptive keeps up.
    halving = tracking_stats(run_task(tracking_request("line", "halving")))
    adaptive = tracking_stats(run_task(tracking_request("line", "adaptive")))
    assert halving["rms_mm"] > 50.0
    assert adaptive["rms_mm"] < 3.0 and adaptive["max_mm"] < 5.0
