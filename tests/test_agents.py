"""Agent logic: limits, faults, tie-breaking, deadlines."""

import math

import pytest

from conftest import run_acting_at_round
from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, run_task
from momas.control.agents import BaseAgent, JointAgent
from momas.control.moves import Footsteps
from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics
from momas.runtime.direct import run_direct
from factories import from_supervisor, proposal

MODEL = load_robot()
STEPS = Footsteps(math.radians(1.0), 5.0, math.radians(1.0))


def inform(state, f_obj, round_no=1, failed=()):
    return from_supervisor(Performative.INFORM, ("x",), {"round": round_no, "state": state, "f_obj_mm": f_obj,
                                                         "failed": failed}, reply_with=f"round-{round_no}")


def cfp(target):
    return from_supervisor(Performative.CFP, ("x",), {"round": 1, "target_mm": target, "standing": True},
                           reply_with="round-1")


def answer(agent, state, target, f_obj, failed=()):
    assert agent.handle(inform(state, f_obj, failed=failed)) == []
    (reply,) = agent.handle(cfp(target))
    return reply


def distance(state, target):
    return IncrementalKinematics(MODEL).chain_pass(state, target).distance_mm


def test_joint_at_its_limit_does_not_move_past_it():
    spec = MODEL.joints[1]  # joint 2, max 88 deg
    state = (0.0, 0.0, 0.0, 0.0, spec.max_rad, 0.0, 0.0, 0.0, 0.0)
    target = (0.0, 0.0, 5000.0)  # would like to go further up
    agent = JointAgent(1, spec, IncrementalKinematics(MODEL), Footsteps(math.radians(5), 5, 0.1))
    reply = answer(agent, state, target, distance(state, target))
    assert not (reply.performative is Performative.PROPOSE and reply.content["move"] == "MoveUp")


def test_every_run_respects_the_joint_limits():
    for scenario in (1, 2, 3, 4, 5):
        result = run_task(TaskRequest(scenario=scenario, steps=(10, 10, 10)))
        for row in result.trace:
            for q, spec in zip(row.state_key[3:], result.task.model.joints):
                assert spec.min_rad - 1e-9 <= q <= spec.max_rad + 1e-9


def test_failed_joints_and_base_never_move():
    result = run_task(TaskRequest(scenario=2, fail_joints=(3, 4), compat="thesis"))
    assert {row.state_key[5] for row in result.trace} == {0.0}
    assert {row.state_key[6] for row in result.trace} == {0.0}
    result = run_task(TaskRequest(scenario=1, fail_base=True))
    assert {row.state_key[:3] for row in result.trace} == {(0.0, 0.0, 0.0)}


def test_failed_agent_refuses():
    state = (0.0,) * 9
    target = (-330.0, -630.0, 1080.0)
    agent = JointAgent(0, MODEL.joints[0], IncrementalKinematics(MODEL), STEPS)
    assert answer(agent, state, target, distance(state, target)).performative is Performative.PROPOSE
    agent = JointAgent(0, MODEL.joints[0], IncrementalKinematics(MODEL), STEPS)
    reply = answer(agent, state, target, distance(state, target), failed=("joint1", "base"))
    assert reply.performative is Performative.REFUSE and reply.content["reason"] == "failed"


def test_agent_refuses_when_no_move_improves():
    # Joint 6 turns the effector about its own axis: the position never changes.
    state = (0.0,) * 9
    target = (-330.0, -630.0, 1080.0)
    agent = JointAgent(5, MODEL.joints[5], IncrementalKinematics(MODEL), STEPS)
    reply = answer(agent, state, target, distance(state, target))
    assert reply.performative is Performative.REFUSE and reply.content["reason"] == "no-improvement"


def test_ties_within_an_agent_go_to_moveup_and_forward():
    kin = IncrementalKinematics(MODEL)
    state = (0.0,) * 9
    # A target on joint 1's axis (the mount is at x = 30 mm): MoveUp and MoveDown tie.
    chain = kin.chain_pass(state, (30.0, 0.0, 3000.0))
    up = chain.joint_distance_mm(0, STEPS.joint_rad)
    assert up == pytest.approx(chain.joint_distance_mm(0, -STEPS.joint_rad), abs=1e-9)
    assert JointAgent(0, MODEL.joints[0], kin, STEPS).best_move(chain, state, up + 1.0)[0] == "MoveUp"
    # A target straight above the effector (at 432, -108.49, 434): Forward and Backward tie.
    chain = kin.chain_pass(state, (432.0, -108.49, 1434.0))
    base = BaseAgent(kin, STEPS)
    forward = chain.base_distance_mm(5.0, 0.0, 0.0)
    assert forward == pytest.approx(chain.base_distance_mm(-5.0, 0.0, 0.0), abs=1e-9)
    assert base.best_move(chain, state, forward + 1.0)[0] == "Forward"


def test_ties_between_agents_go_to_the_first_in_roster_order():
    task = resolve(TaskRequest(scenario=1, step_policy="fixed"))  # the thesis's proposals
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
    task = resolve(TaskRequest(scenario=1, compat="thesis"))
    supervisor, contractors = build_agents(task)
    silent = SilentAgent("joint3")
    contractors = [silent if a.name == "joint3" else a for a in contractors]
    run_direct(supervisor, contractors)
    result = supervisor.result("direct")
    assert result.status in ("reached", "stalled")
    assert supervisor.silent_agents == ["joint3"]
    assert silent.received > 10
    assert {row.state_key[5] for row in result.trace} == {0.0}  # joint 3 never moved
    # ... and the outcome is that of a broken joint 3.
    broken = run_task(TaskRequest(scenario=1, compat="thesis", fail_joints=(3,)))
    assert [r.state_key for r in result.trace] == [r.state_key for r in broken.trace]


def test_answers_from_outside_the_roster_are_ignored():
    task = resolve(TaskRequest(scenario=1))
    supervisor, _ = build_agents(task)
    call = supervisor.start()[0].reply_with
    rogue = proposal("rogue", "Forward", 0.0, in_reply_to=call)
    assert supervisor.handle(rogue) == []
    assert supervisor.ignored == [rogue]


def test_message_sequence_of_a_round():
    seen = []
    task = resolve(TaskRequest(scenario=1, compat="thesis", max_iterations=2))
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
    task = resolve(TaskRequest(scenario=2, compat="thesis", max_iterations=30))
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
