"""The supervisor (momas.control.supervisor): a round's messages, the choice among the proposals,
agents that do not answer or are not on the roster, faults it is told of or detects, and a stop
asked from outside the round loop (Supervisor.request_stop); faults during a run (--fault-round) and
silent faults (--silent-fault) it detects. The contractors' side: test_agents.py."""

from conftest import momas_in_process, run_acting_at_round
from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, result_json, run_task
from momas.runtime.direct import run_direct
from factories import make_agents, make_task, proposal
from web_helpers import cli_json


def test_stop_requested_mid_run_ends_the_task_before_the_next_round():
    supervisor, seen = run_acting_at_round(TaskRequest(scenario=2, compat="thesis"), 25,
                                           lambda supervisor: supervisor.request_stop())
    result = supervisor.result("direct")
    assert result.status == "stopped" and result.rounds == 25 and result.moves == 25
    assert seen[-1].performative is Performative.CANCEL and seen[-1].content == {"status": "stopped"}
    assert max(m.content["round"] for m in seen if m.performative is Performative.INFORM) == 25
    assert result_json(result)["status"] == "stopped"


def test_stop_before_the_start_runs_no_round():
    supervisor, contractors = make_agents(scenario=1)
    supervisor.request_stop()
    run_direct(supervisor, contractors)
    assert supervisor.status == "stopped" and supervisor.rounds == 0 and len(supervisor.trace) == 1


def test_ties_between_agents_go_to_the_first_in_roster_order():
    task = make_task(scenario=1, step_policy="fixed")  # the thesis's proposals
    supervisor, contractors = build_agents(task)
    messages = supervisor.start()
    assert [m.performative for m in messages] == [Performative.INFORM, Performative.CFP]
    call = messages[0].reply_with
    same = {"round": 1, "move": "MoveUp", "f_obj_mm": 100.0}
    out = []
    for name in reversed(supervisor.roster):  # arrival order must not matter
        out = supervisor.handle(proposal(name, same["move"], same["f_obj_mm"], in_reply_to=call))
    accept = [m for m in out if m.performative is Performative.ACCEPT_PROPOSAL]
    reject = [m for m in out if m.performative is Performative.REJECT_PROPOSAL]
    assert accept[0].receivers == ("joint1",)
    assert set(reject[0].receivers) == set(supervisor.roster) - {"joint1"}


class SilentAgent:
    """A contractor that never answers (crashed, or too slow for the deadline)."""

    def __init__(self, name):
        self.name = name
        self.received = 0

    def handle(self, message):
        self.received += 1
        return []


def test_a_non_answering_agent_is_skipped():
    task = make_task(scenario=1, compat="thesis")
    supervisor, contractors = build_agents(task)
    silent = SilentAgent("joint3")
    contractors = [silent if a.name == "joint3" else a for a in contractors]
    run_direct(supervisor, contractors)
    result = supervisor.result("direct")
    assert result.status in ("reached", "stalled")
    assert supervisor.lost_agent_names == ["joint3"]
    assert silent.received > 10
    assert {row.state_key[5] for row in result.trace} == {0.0}  # joint 3 never moved
    # ... and the outcome is that of a broken joint 3.
    broken = run_task(TaskRequest(scenario=1, compat="thesis", broken_joints=(3,)))
    assert [r.state_key for r in result.trace] == [r.state_key for r in broken.trace]


def test_answers_from_outside_the_roster_are_ignored():
    task = make_task(scenario=1)
    supervisor, _ = build_agents(task)
    call = supervisor.start()[0].reply_with
    rogue = proposal("rogue", "Forward", 0.0, in_reply_to=call)
    assert supervisor.handle(rogue) == []
    assert supervisor.ignored == [rogue]


def test_message_sequence_of_a_round():
    seen = []
    task = make_task(scenario=1, compat="thesis", max_rounds=2)
    supervisor, contractors = build_agents(task)
    run_direct(supervisor, contractors, seen.append)
    kinds = [m.performative for m in seen]
    assert kinds[:2] == [Performative.INFORM, Performative.CFP]
    assert kinds.count(Performative.CFP) == 1
    assert kinds.count(Performative.INFORM) == 2
    assert kinds.count(Performative.PROPOSE) + kinds.count(Performative.REFUSE) == 14
    assert kinds.count(Performative.ACCEPT_PROPOSAL) == 2
    assert kinds[-1] is Performative.CANCEL and seen[-1].receivers == supervisor.roster
    assert len({m.conversation_id for m in seen}) == 1


def test_fault_injected_during_a_run_freezes_that_part_from_the_next_round():
    supervisor, seen = run_acting_at_round(TaskRequest(scenario=2, compat="thesis"), 40,
                                           lambda supervisor: supervisor.inject_fault("base"))
    trace = supervisor.result("direct").trace
    assert trace[40].state_key[:3] != trace[0].state_key[:3]  # the base moved before
    assert {row.state_key[:3] for row in trace[41:]} == {trace[41].state_key[:3]}
    informs = [m for m in seen if m.performative is Performative.INFORM]
    assert informs[40].content["failed"] == ("base",) and informs[39].content["failed"] == ()


def test_silent_fault_is_not_reported_but_the_part_does_not_move():
    task = make_task(scenario=2, compat="thesis", max_rounds=30)
    supervisor, contractors = build_agents(task)
    supervisor.inject_fault("base", silent=True)
    seen = []
    run_direct(supervisor, contractors, seen.append)
    assert supervisor.robot.key[:3] == (0.0, 0.0, 0.0)
    # The robot does not report it; the supervisor notices the first accepted base move that had
    # no effect and lists the base from the next round on.
    (part, round_no), = supervisor.detected_faults
    informs = [m for m in seen if m.performative is Performative.INFORM]
    accepted = [m for m in seen if m.performative is Performative.ACCEPT_PROPOSAL]
    assert part == "base" and accepted[round_no - 1].receivers == ("base",)
    assert all(m.content["failed"] == () for m in informs[:round_no])
    assert all(m.content["failed"] == ("base",) for m in informs[round_no:])


def test_a_mid_run_fault_freezes_exactly_that_joint_from_that_round():
    free = run_task(TaskRequest(scenario=1, compat="thesis"))
    result = run_task(TaskRequest(scenario=1, compat="thesis", broken_joints=(2,), fault_round=20))
    # Up to round 19 the run is the fault-free one.
    assert [r.state_key for r in result.trace if r.round < 20] == [r.state_key for r in free.trace if r.round < 20]
    q2_at_fault = [r for r in result.trace if r.round < 20][-1].state_key[4]
    after = [r for r in result.trace if r.round >= 20]
    assert {r.state_key[4] for r in after} == {q2_at_fault}
    assert len({r.state_key[3] for r in after}) > 1  # the others keep working
    assert any(r.state_key[4] != 0.0 for r in free.trace if r.round >= 20)


def test_silent_fault_is_detected_at_the_first_move_without_effect_and_does_not_loop():
    # A far target: the base is the agent that wins the rounds.
    data = cli_json("--target", "4000,0,900", "--broken-base", "--fault-round", "10", "--silent-fault", "--step-policy", "fixed")
    (detected,) = data["fault_timing"]["detected"]
    assert detected["part"] == "base"
    assert data["fault_timing"] == {"round": 10, "at_round": 10, "silent": True, "detected": [detected]}
    assert data["status"] in ("reached", "stalled") and data["rounds"] < 5000
    # The base stayed where it was when the fault came; the arm went on alone.
    seen = []
    supervisor, contractors = make_agents(target_mm=(4000, 0, 900), broken_base=True, fault_round=10,
                                            silent_fault=True, step_policy="fixed")
    run_direct(supervisor, contractors, seen.append)
    # Detected in the first round from 10 on in which a base move was accepted (and had no effect) ...
    accepted = [m.content["round"] for m in seen
                if m.performative is Performative.ACCEPT_PROPOSAL and m.receivers == ("base",)]
    first = min(r for r in accepted if r >= 10)
    assert supervisor.detected_faults == [("base", first)] and detected["round"] == first
    assert supervisor.trace[-1].state_key[:3] == [r for r in supervisor.trace if r.round < 10][-1].state_key[:3]
    # ... listed from the next round on, and the base agent stops proposing: no endless loop.
    informs = [m for m in seen if m.performative is Performative.INFORM]
    assert all(m.content["failed"] == () for m in informs[:first])
    assert all(m.content["failed"] == ("base",) for m in informs[first:])
    proposals = [m for m in seen if m.performative is Performative.PROPOSE and m.sender == "base"]
    assert max(m.content["round"] for m in proposals) == first


def test_silent_joint_fault_from_the_start():
    result = run_task(TaskRequest(scenario=1, broken_joints=(1,), silent_fault=True))
    assert [part for part, _ in result.detected_faults] == ["joint1"]
    assert {r.state_key[3] for r in result.trace} == {0.0}
    assert result.status in ("reached", "stalled")


def test_fault_options_need_a_part():
    proc = momas_in_process("run", "--scenario", "1", "--fault-round", "5")
    assert proc.returncode == 2 and proc.stderr.startswith("momas run: error: --fault-round: name the broken parts")
