"""Contractor agents (momas.control.agents): limits, faults, tie-breaking within an agent (the supervisor: test_supervisor.py)."""

import math

import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, run_task
from momas.control.agents import BaseAgent, JointAgent
from momas.control.moves import Footsteps
from momas.control.proposal_part import ProposalPart
from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics
from factories import from_supervisor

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


def test_broken_joints_and_base_never_move():
    result = run_task(TaskRequest(scenario=2, broken_joints=(3, 4), compat="thesis"))
    assert {row.state_key[5] for row in result.trace} == {0.0}
    assert {row.state_key[6] for row in result.trace} == {0.0}
    result = run_task(TaskRequest(scenario=1, broken_base=True))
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


class NorthOnly(ProposalPart):
    """A user's feature (docs/extending.md): the base keeps to y >= 0 (world frame, mm)."""

    __slots__ = ()

    def pose_free(self, key, pose):
        return pose[1] >= 0.0


class Toll(ProposalPart):
    """A user's feature that weighs the base's poses, as floor sensing does."""

    __slots__ = ()

    def pose_extra_mm(self, pose):
        return 0.0


def with_user_part(monkeypatch, part):
    """Register `part` for the base agent after the built-in parts (control/proposal_parts.py)."""
    from momas.control import proposal_parts

    monkeypatch.setattr(proposal_parts, "_PARTS", (*proposal_parts._PARTS,
                                                   lambda agent, cfp: part if isinstance(agent, BaseAgent) else None))


def test_two_parts_that_check_the_base_poses_are_both_obeyed(monkeypatch):
    from importlib import resources

    from shapely.geometry import Point

    from momas.scenario_files import load_scenario_file
    from test_obstacles import footprint

    request = load_scenario_file(resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml"))
    (circle,) = [o["circle"] for o in request.obstacles]
    pillar = Point(circle["centre_mm"]).buffer(circle["radius_mm"], quad_segs=64)
    south = run_task(request)
    assert min(row.state_key[1] for row in south.trace) < -100  # alone, floor sensing goes round it to the south
    with_user_part(monkeypatch, NorthOnly())
    north = run_task(request)  # it stalls before the pillar: the way round to the north is not found
    assert max(row.state_key[0] for row in north.trace) > 300  # it drove towards it
    assert all(row.state_key[1] >= 0.0 for row in north.trace)  # the user's part's check
    assert not any(footprint(*row.state_key[:3]).intersects(pillar) for row in north.trace)  # floor sensing's


def test_two_parts_that_fill_a_hook_only_one_may_fill_are_refused(monkeypatch):
    from importlib import resources

    from momas.scenario_files import load_scenario_file

    with_user_part(monkeypatch, Toll())  # floor sensing weighs the poses too
    with pytest.raises(ValueError, match="two parts fill the same hook"):
        run_task(load_scenario_file(resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml")))
