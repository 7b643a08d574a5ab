"""Faults during a run (--fault-at) and silent faults (--silent-fault) detected by the supervisor."""

import json

from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, run_task
from momas.runtime.direct import run_direct
from conftest import momas


def test_a_mid_run_fault_freezes_exactly_that_joint_from_that_round():
    free = run_task(TaskRequest(scenario=1, compat="thesis"))
    result = run_task(TaskRequest(scenario=1, compat="thesis", fail_joints=(2,), fault_at_round=20))
    # Up to round 19 the run is the fault-free one.
    assert [r.state_key for r in result.trace if r.iteration < 20] == [r.state_key for r in free.trace if r.iteration < 20]
    q2_at_fault = [r for r in result.trace if r.iteration < 20][-1].state_key[4]
    after = [r for r in result.trace if r.iteration >= 20]
    assert {r.state_key[4] for r in after} == {q2_at_fault}
    assert len({r.state_key[3] for r in after}) > 1  # the others keep working
    assert any(r.state_key[4] != 0.0 for r in free.trace if r.iteration >= 20)


def test_silent_fault_is_detected_at_the_first_move_without_effect_and_does_not_loop():
    # A far target: the base is the agent that wins the rounds.
    args = ("run", "--target", "4000,0,900", "--fail-base", "--fault-at", "10", "--silent-fault", "--step-policy", "fixed",
            "--json")
    proc = momas(*args)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    (detected,) = data["fault_timing"]["detected"]
    assert detected["part"] == "base"
    assert data["fault_timing"] == {"at_round": 10, "silent": True, "detected": [detected]}
    assert data["status"] in ("reached", "stalled") and data["rounds"] < 5000
    # The base stayed where it was when the fault came; the arm went on alone.
    seen = []
    supervisor, contractors = build_agents(resolve(TaskRequest(target_mm=(4000, 0, 900), fail_base=True,
                                                               fault_at_round=10, silent_fault=True,
                                                               step_policy="fixed")))
    run_direct(supervisor, contractors, seen.append)
    # Detected in the first round from 10 on in which a base move was accepted (and had no effect) ...
    accepted = [m.content["round"] for m in seen
                if m.performative is Performative.ACCEPT_PROPOSAL and m.receivers == ("base",)]
    first = min(r for r in accepted if r >= 10)
    assert supervisor.detected_faults == [("base", first)] and detected["round"] == first
    assert supervisor.trace[-1].state_key[:3] == [r for r in supervisor.trace if r.iteration < 10][-1].state_key[:3]
    # ... listed from the next round on, and the base agent stops proposing: no endless loop.
    informs = [m for m in seen if m.performative is Performative.INFORM]
    assert all(m.content["failed"] == () for m in informs[:first])
    assert all(m.content["failed"] == ("base",) for m in informs[first:])
    proposals = [m for m in seen if m.performative is Performative.PROPOSE and m.sender == "base"]
    assert max(m.content["round"] for m in proposals) == first


def test_silent_joint_fault_from_the_start():
    result = run_task(TaskRequest(scenario=1, fail_joints=(1,), silent_fault=True))
    assert [part for part, _ in result.detected_faults] == ["joint1"]
    assert {r.state_key[3] for r in result.trace} == {0.0}
    assert result.status in ("reached", "stalled")


def test_fault_options_need_a_part():
    proc = momas("run", "--scenario", "1", "--fault-at", "5")
    assert proc.returncode == 2 and proc.stderr.startswith("momas run: error: --fault-at: name the broken parts")
