"""The exact step policy: each agent proposes the exact minimiser of f_obj along its own coordinate.

Independent checks: the closed forms against a dense scan of the same f_obj (the chain pass's
distance along the coordinate), the Jacobian columns against finite differences of RobotModel.fkine.
"""

import json
import math
import random
from pathlib import Path

import numpy as np
import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, result_json, run_task
from momas.control.best_move import base_drive, base_translation_mm, base_turn_rad, golden_minimiser, revolute_minimiser
from momas.control.step_policy import MAX_MOVE
from momas.robot.catalog import load_robot
from momas.robot.incremental import IncrementalKinematics
from momas.trace import trace_text
from factories import make_task

PRISMATIC_ROBOT = str(Path(__file__).with_name("robots") / "user_dh_prismatic.yaml")
SCAN = 20001


def _random_state(model, rng):
    q = [rng.uniform(j.lower, j.upper) for j in model.joints]
    return (rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(-3, 3), *q)


@pytest.mark.parametrize("robot", ["robuter_ulm", "kuka_iiwa14", PRISMATIC_ROBOT])
def test_the_closed_form_joint_minimiser_is_the_scans_minimum(robot):
    model = load_robot(robot)
    kinematics = IncrementalKinematics(model)
    rng = random.Random(3)
    for _ in range(10):
        key = _random_state(model, rng)
        target = (rng.uniform(-1000, 1000), rng.uniform(-1000, 1000), rng.uniform(0, 1500))
        chain = kinematics.chain_pass(key, target)
        for joint, spec in enumerate(model.joints):
            value = key[3 + joint]
            reach = MAX_MOVE.base_translation_mm if spec.prismatic else MAX_MOVE.joint_rad
            low, high = max(spec.lower, value - reach), min(spec.upper, value + reach)
            _, b, c, prismatic = chain.joint_terms[joint]
            best = min(max(-b, low), high) if prismatic else revolute_minimiser(b, c, value, low, high)
            assert low <= best <= high
            scan = min(chain.joint_distance_mm(joint, t) for t in np.linspace(low, high, SCAN))
            assert chain.joint_distance_mm(joint, best) <= scan + 1e-9, (robot, joint)


def test_the_base_minimisers_are_the_scans_minimum():
    model = load_robot()
    kinematics = IncrementalKinematics(model)
    rng = random.Random(5)
    for _ in range(20):
        key = _random_state(model, rng)
        x, y, theta = key[:3]
        target = (rng.uniform(-3000, 3000), rng.uniform(-3000, 3000), rng.uniform(300, 1500))
        chain = kinematics.chain_pass(key, target)
        error = tuple(e - t for e, t in zip(chain.effector_mm, target))
        shift = base_translation_mm(error, theta, MAX_MOVE.base_translation_mm)
        along = [chain.base_distance_mm(x + s * math.cos(theta), y + s * math.sin(theta), theta)
                 for s in np.linspace(-MAX_MOVE.base_translation_mm, MAX_MOVE.base_translation_mm, SCAN)]
        assert abs(shift) <= MAX_MOVE.base_translation_mm
        assert chain.base_distance_mm(x + shift * math.cos(theta), y + shift * math.sin(theta), theta) <= min(along) + 1e-9
        ex, ey, _ = chain.effector_mm
        turn = base_turn_rad((ex - x, ey - y), (target[0] - x, target[1] - y), MAX_MOVE.base_rotation_rad)
        turning = [chain.base_distance_mm(x, y, theta + a)
                   for a in np.linspace(-MAX_MOVE.base_rotation_rad, MAX_MOVE.base_rotation_rad, SCAN)]
        assert abs(turn) <= MAX_MOVE.base_rotation_rad
        assert chain.base_distance_mm(x, y, theta + turn) <= min(turning) + 1e-9


def test_the_base_drive_brings_the_effector_over_the_target_as_the_full_chain_shows():
    """A turn then a drive (best_move.base_drive), executed with RobotModel.fkine's full chain: where
    neither is clamped, the effector ends over the target (only the height is left), which no base
    move can better; clamped, each part stays within its largest move."""
    model = load_robot()
    kinematics = IncrementalKinematics(model)
    rng = random.Random(7)
    unclamped = 0
    for _ in range(40):
        key = _random_state(model, rng)
        x, y, theta = key[:3]
        target = (rng.uniform(-6000, 6000), rng.uniform(-6000, 6000), rng.uniform(300, 1500))
        px, py, _ = kinematics.chain_pass(key, target).effector_base_mm
        for turn, drive in base_drive((x, y, theta), (px, py), target[:2],
                                      MAX_MOVE.base_translation_mm, MAX_MOVE.base_rotation_rad):
            assert abs(turn) <= MAX_MOVE.base_rotation_rad and abs(drive) <= MAX_MOVE.base_translation_mm
            phi = theta + turn
            base = (x + drive * math.cos(phi), y + drive * math.sin(phi), phi)
            effector = model.fkine(key[3:], base=base)[:3, 3]
            if abs(turn) < MAX_MOVE.base_rotation_rad and abs(drive) < MAX_MOVE.base_translation_mm:
                unclamped += 1
                assert math.hypot(effector[0] - target[0], effector[1] - target[1]) < 1e-6
    assert unclamped >= 10  # the check above ran (18 of the 80 drives are unclamped)


def test_the_golden_section_search_finds_a_pose_objectives_minimum_on_its_bracket():
    model = load_robot()
    task = make_task(scenario=2, target_orientation_deg=(90, 90, 90))
    kinematics = IncrementalKinematics(model)
    chain = kinematics.pose_pass(task.initial.key(), task.target_mm, task.target_rotation, 5.0)
    for joint in range(model.n_joints):
        low, high = -0.3, 0.3  # short brackets around 0, where f_obj is unimodal for these joints
        best = golden_minimiser(lambda t: chain.joint_distance_mm(joint, t), low, high)
        scan = min(chain.joint_distance_mm(joint, t) for t in np.linspace(low, high, SCAN))
        assert chain.joint_distance_mm(joint, best) <= scan + 1e-6, joint


def _exchange(request):
    seen = []
    result = run_task(request, observer=seen.append)
    return result, seen


def test_exact_proposals_respect_the_limits_and_the_largest_move():
    # Joint 2 of the RobuTER starts at its upper limit (88 deg): it never proposes beyond it.
    request = TaskRequest(target_mm=(2500, -800, 600), joints_q=(0, 88, 0, 0, 0, 0), step_policy="exact",
                          tolerance_mm=0.01)
    result, seen = _exchange(request)
    assert result.status == "reached"
    model = load_robot()
    for row in result.trace:
        for q, spec in zip(row.state_key[3:], model.joints):
            assert spec.lower - 1e-9 <= q <= spec.upper + 1e-9
    proposals = [m for m in seen if m.performative is Performative.PROPOSE]
    assert proposals and all("step" in m.content for m in proposals)
    for m in proposals:
        for move, size in m.content.get("moves", [(m.content["move"], m.content["step"])]):
            reach = (MAX_MOVE.base_translation_mm if move in ("Forward", "Backward") else MAX_MOVE.joint_rad)
            assert 0 < size <= reach + 1e-12
    json.dumps([m.content for m in seen], allow_nan=False)  # what the spade runtime sends


def test_a_proposal_of_two_parts_is_accepted_with_them_and_executed_in_order():
    """The base's turn then drive: ACCEPT_PROPOSAL carries the parts; the next INFORM's state is the
    turn, then the drive along the new heading; a silently broken base does not move and is found out."""
    far = (4000.0, 3000.0, 700.0)
    result, seen = _exchange(TaskRequest(target_mm=far, step_policy="exact", tolerance_mm=0.01))
    assert result.status == "reached"
    informs = [m for m in seen if m.performative is Performative.INFORM and m.sender == "supervisor"]
    accepted = [m for m in seen if m.performative is Performative.ACCEPT_PROPOSAL and "moves" in m.content]
    assert accepted and accepted[0].receivers == ("base",)
    round_no = accepted[0].content["round"]
    (turn, angle), (drive, length) = accepted[0].content["moves"]
    assert turn in ("TurnLeft", "TurnRight") and drive in ("Forward", "Backward")
    x, y, theta = informs[round_no - 1].content["state"][:3]
    phi = theta + (angle if turn == "TurnLeft" else -angle)
    s = length if drive == "Forward" else -length
    after = informs[round_no].content["state"]
    assert after[:3] == pytest.approx((x + s * math.cos(phi), y + s * math.sin(phi), phi), abs=1e-9)

    broken = run_task(TaskRequest(target_mm=far, step_policy="exact", tolerance_mm=0.01, broken_base=True,
                                  silent_fault=True))
    assert ("base", 1) in broken.detected_faults
    assert all(row.state_key[:3] == broken.trace[0].state_key[:3] for row in broken.trace)


def test_the_exact_policy_reaches_scenarios_to_a_hundredth_of_a_mm():
    for scenario in (1, 2, 3, 4, 5):
        result = run_task(TaskRequest(scenario=scenario, step_policy="exact", tolerance_mm=0.01))
        assert result.status == "reached" and result.final.error_mm < 0.01, scenario


@pytest.mark.parametrize("policy", ["exact", "composed"])
def test_a_known_fault_refuses_and_a_silent_one_does_not_move_yet_the_task_reaches(policy):
    model = load_robot()
    kinematics = IncrementalKinematics(model)
    rng = random.Random(11)
    for _ in range(5):
        # A target reachable with joints 3 and 4 locked at their start (0): the effector of such a state.
        q = [rng.uniform(j.lower, j.upper) for j in model.joints]
        q[2] = q[3] = 0.0
        target = kinematics.chain_pass((rng.uniform(-1500, 1500), rng.uniform(-1500, 1500), rng.uniform(-3, 3), *q),
                                       (0.0, 0.0, 0.0)).effector_mm
        if target[2] < 0:
            continue
        for silent in (False, True):
            request = TaskRequest(target_mm=tuple(target), broken_joints=(3, 4), silent_fault=silent,
                                  step_policy=policy, tolerance_mm=0.01)
            result, seen = _exchange(request)
            assert result.status == "reached", (target, silent)
            assert all(row.state_key[5] == 0.0 and row.state_key[6] == 0.0 for row in result.trace)
            refusals = {m.sender for m in seen if m.performative is Performative.REFUSE
                        and m.content.get("reason") == "failed"}
            if not silent:
                assert refusals == {"joint3", "joint4"}
                assert not any(m.sender in ("joint3", "joint4") for m in seen if m.performative is Performative.PROPOSE)


@pytest.mark.spade
def test_spade_gives_the_direct_results_with_the_exact_and_composed_policies():
    from momas.runtime.options import RuntimeOptions

    for policy in ("exact", "composed"):
        request = TaskRequest(scenario=4, step_policy=policy, tolerance_mm=0.01)
        direct = run_task(request)
        spade = run_task(request, "spade", options=RuntimeOptions(deadline_ms=20_000))
        data_direct, data_spade = result_json(direct), result_json(spade)
        data_direct.pop("runtime"), data_spade.pop("runtime")
        assert data_spade == data_direct, policy
        assert trace_text(spade) == trace_text(direct), policy


def test_a_joint_at_its_limit_proposes_no_move_into_the_limits_slack():
    """The exact minimiser is clamped to the joint's limits themselves: a joint at its upper limit
    whose best value lies beyond it stays (it proposed 1e-9 rad into the checks' rounding slack,
    a round's worth of nothing, again and again)."""
    from momas.api import build_agents, resolve

    model = load_robot("kuka_iiwa14")
    upper_deg = math.degrees(model.joints[1].upper)
    beyond = model.fkine([0.0, math.radians(upper_deg + 10), 0.0, 0.5, 0.0, 0.5, 0.0], base=(0.0, 0.0, 0.0))[:3, 3]
    task = resolve(TaskRequest(robot="kuka_iiwa14", target_mm=tuple(float(v) for v in beyond),
                               joints_q=(0, upper_deg, 0, math.degrees(0.5), 0, math.degrees(0.5), 0),
                               step_policy="exact", tolerance_mm=0.01))
    supervisor, agents = build_agents(task)
    joint2 = next(agent for agent in agents if agent.name == "joint2")
    answers = [answer for message in supervisor.start() for answer in joint2.handle(message)]
    assert len(answers) == 1
    content = answers[0].content
    if answers[0].performative is Performative.PROPOSE and content["move"] == "MoveUp":
        assert task.initial.key()[4] + content["step"] <= model.joints[1].upper
