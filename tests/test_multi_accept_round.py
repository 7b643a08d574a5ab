"""Composed rounds (the composed policy): a round may accept the proposals of several agents.

The Jacobian columns the proposals carry are checked against finite differences of
RobotModel.fkine (the reference 4x4 chain, independent of the incremental pass)."""

import math

import numpy as np
import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, run_task
from momas.control.composition import Composition
from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics
from factories import make_task


def _exchange(request):
    seen = []
    return run_task(request, observer=seen.append), seen


def _rounds(seen, performative):
    by_round = {}
    for m in seen:
        if m.performative is performative:
            by_round.setdefault(m.content["round"], []).append(m)
    return by_round


def test_a_composed_round_accepts_each_moving_proposer_and_rejects_the_others():
    result, seen = _exchange(TaskRequest(scenario=1, step_policy="composed", tolerance_mm=0.01))
    assert result.status == "reached"
    proposals, refusals = _rounds(seen, Performative.PROPOSE), _rounds(seen, Performative.REFUSE)
    accepts, rejects = _rounds(seen, Performative.ACCEPT_PROPOSAL), _rounds(seen, Performative.REJECT_PROPOSAL)
    composed = [r for r, ms in accepts.items() if len(ms) > 1]
    assert composed, "no round accepted several proposals"
    for r, accepted in accepts.items():
        proposers = {m.sender for m in proposals[r]}
        winners = [name for m in accepted for name in m.receivers]
        losers = [name for m in rejects.get(r, []) for name in m.receivers]
        assert set(winners) | set(losers) == proposers and not set(winners) & set(losers), r
        assert not {m.sender for m in refusals.get(r, [])} & (set(winners) | set(losers)), r  # FIPA: not the refusers
        if len(accepted) > 1:
            assert all(m.content["moves"] for m in accepted)


def test_the_proposals_columns_are_the_effector_sensitivities():
    model = load_robot()
    _, seen = _exchange(TaskRequest(scenario=2, step_policy="composed", max_rounds=1))
    inform = next(m for m in seen if m.performative is Performative.INFORM)
    key = tuple(inform.content["state"])
    x, y, theta = key[:3]
    q = np.array(key[3:])

    def effector(x, y, theta, q):
        return model.fkine(q, base=(x, y, theta))[:3, 3]

    h = 1e-6
    here = effector(x, y, theta, q)
    for m in seen:
        if m.performative is not Performative.PROPOSE:
            continue
        columns = m.content["columns"]
        if m.sender == "base":
            forward = (effector(x + h * math.cos(theta), y + h * math.sin(theta), theta, q) - here) / h
            turn = (effector(x, y, theta + h, q) - here) / h
            expected = [forward, turn]
        else:
            j = int(m.sender[5:]) - 1
            dq = np.zeros_like(q)
            dq[j] = h
            expected = [(effector(x, y, theta, q + dq) - here) / h]
        assert np.allclose(np.array(columns), np.array(expected), atol=1e-3), m.sender


def test_no_composed_round_in_thesis_mode_nor_with_an_orientation_target():
    supervisor, _ = build_agents(make_task(scenario=1, compat="thesis", step_policy="composed"))
    assert not any(isinstance(part, Composition) for part in supervisor.parts)
    result, seen = _exchange(TaskRequest(scenario=1, step_policy="composed", target_orientation_deg=(90, 90, 90),
                                         max_rounds=200))
    assert all(len(ms) == 1 for ms in _rounds(seen, Performative.ACCEPT_PROPOSAL).values())


@pytest.mark.parametrize("robot", ["kuka_iiwa14", "robuter_ulm"])
def test_composed_rounds_reach_random_targets_to_a_hundredth_of_a_mm(robot):
    model = load_robot(robot)
    kinematics = IncrementalKinematics(model)
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = [rng.uniform(j.lower, j.upper) for j in model.joints]
        base = tuple(rng.uniform(-2000, 2000, 2)) + (rng.uniform(-3, 3),) if model.base.mobile else (0.0, 0.0, 0.0)
        target = kinematics.chain_pass((*base, *q), (0.0, 0.0, 0.0)).effector_mm
        if target[2] < 0:
            continue
        result = run_task(TaskRequest(robot=robot, target_mm=tuple(float(v) for v in target), tolerance_mm=0.01))
        assert result.task.step_policy == "composed"  # the default
        assert result.status == "reached" and result.final.error_mm < 0.01, target
