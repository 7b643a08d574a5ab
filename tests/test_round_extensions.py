"""The supervisor as a Contract-Net core: its round phase, FIPA's REJECT rule, and each round extension."""

import math
from collections import defaultdict

import pytest

from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, run_task
from momas.control.escape import STAGNATION_ROUNDS, Escapes
from momas.control.moves import BASE_AGENT
from momas.control.objective import PoseObjective, PositionObjective, objective_from_cfp
from momas.control.obstacle_awareness import ObstacleAwareness
from momas.control.robot_backend import JumpingRobot, RobotBackend
from momas.control.round_phase import RoundPhase
from momas.control.step_policies import step_policy
from momas.control.system_agents import PERCEPTION, TARGET_LOCALISATION
from momas.control.target_source import MovingTarget, StaticTarget
from momas.control.trajectory import Trajectory
from momas.control.virtual_robot import VirtualRobot
from momas.robot.incremental import IncrementalKinematics, rotation_from_euler_rad
from momas.runtime.direct import run_direct
from factories import make_agents, make_task, to_supervisor

ANSWERS = (Performative.PROPOSE, Performative.REFUSE)
ZERO_EFFECTOR_MM = (432.0, -108.49, 434.0)  # docs/spec.md section 1: all joints at 0, base at (0, 0, 0)


def sniffed_run(request, robot=None):
    """Run `request` on the direct runtime; every message with the supervisor's phase and call id
    at the moment the message is delivered."""
    supervisor, agents = build_agents(resolve(request), robot)
    log = []
    assert supervisor.phase is RoundPhase.IDLE and supervisor.call_id is None
    run_direct(supervisor, agents, lambda m: log.append((m, supervisor.phase, supervisor.call_id)))
    return supervisor, log


# The round's phase -----------------------------------------------------------------------------

def test_the_phase_follows_the_contract_net_over_a_run():
    supervisor, log = sniffed_run(TaskRequest(scenario=1, compat="thesis"))
    for message, phase, call in log:
        if message.performative in ANSWERS:  # an answer arrives while its round awaits proposals
            assert phase is RoundPhase.AWAITING_PROPOSALS and call == message.in_reply_to
    assert supervisor.phase is RoundPhase.FINISHED and supervisor.finished and supervisor.call_id is None
    assert log[-1][0].performative is Performative.CANCEL and log[-1][1] is RoundPhase.FINISHED


def test_a_moving_target_round_awaits_its_target_before_the_proposals():
    request = TaskRequest(scenario=1, trajectory="line", trajectory_params={"rounds": 6, "speed": 1.0})
    supervisor, log = sniffed_run(request)
    requests = [(m, phase, call) for m, phase, call in log if m.performative is Performative.REQUEST]
    targets = [(m, phase, call) for m, phase, call in log if m.sender == TARGET_LOCALISATION]
    assert len(requests) == len(targets) == 6
    for (request_message, phase, call), (answer, answer_phase, answer_call) in zip(requests, targets):
        assert phase is answer_phase is RoundPhase.AWAITING_TARGET
        assert call == answer_call == request_message.reply_with == answer.in_reply_to
    assert supervisor.status == "tracked"


def test_a_silent_contractor_closes_each_round_at_the_deadline():
    class Silent:
        name = "joint1"

        def handle(self, message):
            return []

    supervisor, agents = make_agents(scenario=1, max_rounds=3, step_policy="fixed")  # three rounds, none reaching
    agents = [Silent() if agent.name == "joint1" else agent for agent in agents]
    run_direct(supervisor, agents)
    assert supervisor.lost_agent_names == ["joint1"] and supervisor.rounds == 3 and supervisor.finished


# FIPA Contract-Net: REJECT_PROPOSAL only to the other proposers -----------------------------------

def rounds_of(log):
    """Per round: the PROPOSE and REFUSE senders, the ACCEPT and REJECT receivers."""
    rounds = defaultdict(lambda: defaultdict(list))
    for message, _, _ in log:
        if message.performative in (*ANSWERS, Performative.ACCEPT_PROPOSAL, Performative.REJECT_PROPOSAL):
            who = (message.sender,) if message.performative in ANSWERS else message.receivers
            rounds[message.content["round"]][message.performative].extend(who)
    return rounds


@pytest.mark.parametrize("request_", [
    TaskRequest(scenario=1, broken_joints=(3, 4), compat="thesis"),  # broken parts REFUSE ("failed")
    TaskRequest(scenario=2, steps=(1, 5, 1), compat="thesis"),     # joints at their limits REFUSE
], ids=["failed joints", "joint limits"])
def test_rejects_go_to_the_other_proposers_only(request_):
    _, log = sniffed_run(request_)
    rounds = rounds_of(log)
    refusals = lone_winners = 0
    for r, sent in rounds.items():
        proposers, refusers = sent[Performative.PROPOSE], sent[Performative.REFUSE]
        assert len(proposers) + len(refusers) == 7
        accepted, rejected = sent[Performative.ACCEPT_PROPOSAL], sent[Performative.REJECT_PROPOSAL]
        if not accepted:
            assert not rejected
            continue
        assert len(accepted) == 1 and accepted[0] in proposers
        assert sorted(rejected) == sorted(p for p in proposers if p != accepted[0]), r
        assert not set(rejected) & set(refusers)
        refusals += bool(refusers)
        lone_winners += len(proposers) == 1
    assert refusals > 0  # the case in question happened
    if request_.broken_joints:
        assert all({"joint3", "joint4"} <= set(sent[Performative.REFUSE]) for sent in rounds.values())
    else:
        assert lone_winners > 0  # a winner alone gets no company: no REJECT at all


def test_silent_and_refusing_contractors_are_not_rejected():
    supervisor, _ = make_agents(scenario=1, step_policy="fixed")  # the thesis's proposals
    call = supervisor.start()[0].reply_with

    def answer(name, performative, **content):
        return supervisor.handle(to_supervisor(performative, name, {"round": 1, **content}, supervisor.conversation_id,
                                               in_reply_to=call))

    answer("joint1", Performative.PROPOSE, move="MoveUp", f_obj_mm=100.0)
    answer("joint2", Performative.REFUSE, reason="no-improvement")
    answer("joint3", Performative.PROPOSE, move="MoveDown", f_obj_mm=90.0)
    answer("base", Performative.PROPOSE, move="Forward", f_obj_mm=95.0)
    out = supervisor.on_deadline()  # joint4..joint6 silent
    by_kind = {m.performative: m.receivers for m in out}
    assert by_kind[Performative.ACCEPT_PROPOSAL] == ("joint3",)
    assert by_kind[Performative.REJECT_PROPOSAL] == ("joint1", "base")  # roster order
    assert supervisor.lost_agent_names == ["joint4", "joint5", "joint6"]


# Target sources ---------------------------------------------------------------------------------

def test_a_static_target_is_reached_below_the_tolerance():
    target = StaticTarget((1.0, 2.0, 3.0), tolerance_mm=1.0)
    assert target.standing and target.round_closed is None and target.trace_target_mm is None
    assert target.status(5, 0.999) == "reached" and target.status(5, 1.0) is None
    assert target.request(1, "round-1", "c") is None
    inform = to_supervisor(Performative.INFORM, TARGET_LOCALISATION, {"target_mm": [0, 0, 0]})
    assert not target.take(inform) and target.target_mm == (1.0, 2.0, 3.0)


def test_a_moving_target_is_requested_every_round_and_ends_tracked():
    trajectory = Trajectory("line", (100.0, 0.0, 500.0), speed_mm_per_round=2.0, rounds=4)
    target = MovingTarget(trajectory, {"trajectory": {"kind": "line"}})
    assert not target.standing and target.target_mm == (100.0, 0.0, 500.0)
    request = target.request(3, "round-3", "c")
    assert request.performative is Performative.REQUEST and request.receivers == (TARGET_LOCALISATION,)
    assert request.reply_with == "round-3" and request.content["round"] == 3
    assert request.content["task"] == {"trajectory": {"kind": "line"}}
    other = to_supervisor(Performative.INFORM, PERCEPTION, {"target_mm": [9, 9, 9]})
    assert not target.take(other)
    assert target.take(to_supervisor(Performative.INFORM, TARGET_LOCALISATION, {"round": 3, "target_mm": [106.0, 0.0, 500.0]}))
    assert target.target_mm == target.trace_target_mm == (106.0, 0.0, 500.0)
    assert target.status(3, 0.0) is None and target.status(4, 1e6) == "tracked"
    class Run:  # the supervisor's view a hook gets: the position error after the round
        def evaluated(self):
            return type("Pass", (), {"position_error_mm": 2.5})()

    assert target.round_closed(Run(), False, False)  # a round without a move does not stall
    assert target.tracking_errors_mm == [2.5] and target.result_fields(Run()) == {"tracking_errors_mm": [2.5]}


# Objectives ------------------------------------------------------------------------------------

def test_the_position_objective_is_the_distance_to_the_target():
    task = make_task(target_mm=(100.0, 200.0, 300.0), joints_q=(0,) * 6)
    objective = PositionObjective(IncrementalKinematics(task.model))
    evaluated = objective.evaluate(task.initial.key(), task.target_mm)
    assert evaluated.distance_mm == pytest.approx(math.dist(ZERO_EFFECTOR_MM, task.target_mm), abs=1e-9)
    assert evaluated.position_error_mm == evaluated.distance_mm
    assert objective.cfp_terms() == {} and objective.result_fields(None) == {}


def test_the_agents_rebuild_the_supervisors_pose_objective_from_the_cfp():
    task = make_task(scenario=1, target_orientation_deg=(10.0, 80.0, -20.0))
    supervisor, _ = build_agents(task)
    assert isinstance(supervisor.objective, PoseObjective)
    cfp = next(m for m in supervisor.start() if m.performative is Performative.CFP)
    kinematics = IncrementalKinematics(task.model)
    position = PositionObjective(kinematics)
    theirs = objective_from_cfp(cfp.content, kinematics, position)
    key, target = task.initial.key(), task.target_mm
    mine, agents = supervisor.objective.evaluate(key, target), theirs.evaluate(key, target)
    assert agents.distance_mm == mine.distance_mm and agents.orientation_error_deg == mine.orientation_error_deg
    # f_obj is the norm of (position error, weight x orientation error)
    weight = task.orientation_weight_mm_per_deg
    assert mine.distance_mm == pytest.approx(math.hypot(mine.position_error_mm, weight * mine.orientation_error_deg))
    assert objective_from_cfp({"target_mm": [0, 0, 0]}, kinematics, position) is position


def test_a_pose_objective_with_no_weight_is_the_position_objective():
    task = make_task(target_mm=(100.0, 200.0, 300.0), joints_q=(0,) * 6)
    kinematics = IncrementalKinematics(task.model)
    pose = PoseObjective(kinematics, rotation_from_euler_rad(0.3, 1.0, -0.2), 0.0)
    evaluated = pose.evaluate(task.initial.key(), task.target_mm)
    assert evaluated.distance_mm == pytest.approx(math.dist(ZERO_EFFECTOR_MM, task.target_mm), abs=1e-9)
    assert evaluated.orientation_error_deg > 1.0


# Escapes ---------------------------------------------------------------------------------------

class FixedRobot:
    """A backend that states it cannot be set to a configuration (as a simulator)."""

    can_jump = False

    def __init__(self, key, steps):
        self._robot = VirtualRobot(key, steps)

    @property
    def key(self):
        return self._robot.key

    @property
    def broken(self):
        return self._robot.broken

    def execute(self, agent, move, steps=None):
        return self._robot.execute(agent, move, steps)

    def break_part(self, part):
        self._robot.break_part(part)


def test_escapes_restart_the_working_parts_and_backtrack_to_the_best_minimum():
    task = make_task(scenario=1, broken_base=True, broken_joints=(2,), escapes=2)
    robot = VirtualRobot(task.initial.key(), task.steps, frozenset({BASE_AGENT, "joint2"}))
    escapes = Escapes(2, task.model, task.tolerance_mm, seed=3, robot=robot)
    start = robot.key
    assert not escapes.restart(task.tolerance_mm / 2)  # the target is reached: no escape
    assert escapes.restart(50.0)
    first = robot.key
    assert first[:3] == start[:3] and first[4] == start[4]  # broken base and joint 2 keep their values
    assert all(spec.lower <= q <= spec.upper for q, spec in zip(first[3:], task.model.joints))
    assert first != start
    assert escapes.restart(80.0)  # a worse minimum: not an improvement
    assert not escapes.restart(10.0)  # the budget is spent
    assert escapes.counts == {"tried": 2, "improved": 0, "backtracked": 0}
    assert escapes.backtrack(80.0) and robot.key == start  # back to the best minimum (f_obj 50)
    assert escapes.counts["backtracked"] == 1


def test_a_crawling_descent_is_noticed_every_stagnation_period():
    task = make_task(scenario=1)
    escapes = Escapes(1, task.model, task.tolerance_mm, 0, VirtualRobot(task.initial.key(), task.steps))
    assert not escapes.crawling(STAGNATION_ROUNDS - 1, 100.0)
    assert not escapes.crawling(STAGNATION_ROUNDS, 100.0)  # the first check sets the reference
    assert not escapes.crawling(2 * STAGNATION_ROUNDS - 1, 99.0)
    assert escapes.crawling(2 * STAGNATION_ROUNDS, 96.0)  # fell by 4 % < 5 %
    assert not escapes.crawling(3 * STAGNATION_ROUNDS, 50.0)


def test_escapes_on_a_backend_that_cannot_jump_are_never_tried():
    # The exact policy: the composed one escapes at least COMPOSED_ESCAPES times (tested apart).
    request = TaskRequest(scenario=1, broken_base=True, escapes=3, seed=7, tolerance_mm=0.001, step_policy="exact")
    task = resolve(request)
    robot = FixedRobot(task.initial.key(), task.steps)
    assert isinstance(robot, RobotBackend) and not isinstance(robot, JumpingRobot)
    supervisor, agents = build_agents(task, robot)
    run_direct(supervisor, agents)
    plain = run_task(TaskRequest(scenario=1, broken_base=True, tolerance_mm=0.001, step_policy="exact"))
    result = supervisor.result("direct")
    assert result.escapes == {"tried": 0, "improved": 0, "backtracked": 0}
    assert result.status == plain.status == "stalled"
    assert [row.state_key for row in result.trace] == [row.state_key for row in plain.trace]
    with_jumps = run_task(request)
    assert with_jumps.escapes["tried"] == 3  # the same task on the virtual robot does escape


# Obstacle awareness and step policies -----------------------------------------------------------

def test_obstacle_awareness_adds_perception_the_detour_and_the_footprint():
    awareness = ObstacleAwareness((1000.0, 700.0), {"obstacles": []})
    assert awareness.inform_receivers == (PERCEPTION,) and awareness.system_agent == PERCEPTION
    first, later = {}, {}
    awareness.add_inform_terms(first, 1)
    awareness.add_inform_terms(later, 2)
    assert first == {"detour_mm": 0.0, "task": {"obstacles": []}} and later == {"detour_mm": 0.0}
    assert awareness.cfp_terms() == {"footprint_mm": (1000.0, 700.0)}
    awareness.after_move({"move": "Forward", "f_obj_mm": 10.0, "detour_mm": 42.0})  # the base's
    awareness.after_move({"move": "MoveUp", "f_obj_mm": 9.0})  # a joint's: the detour stays
    assert awareness.detour_mm == awareness.f_obj_extra_mm() == 42.0


def test_a_restarted_perception_agent_gets_the_open_rounds_inform_with_its_terms_once():
    from importlib import resources

    from momas.runtime.run_control import opens_round
    from momas.scenario_files import load_scenario_file

    blocked = resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml")
    supervisor, _ = build_agents(resolve(load_scenario_file(blocked)))
    opening = supervisor.start()[0]
    assert opening.receivers[-1] == PERCEPTION and "task" in opening.content and opens_round(opening)
    restarted = to_supervisor(Performative.NOT_UNDERSTOOD, PERCEPTION, {"round": 1, "reason": "unknown-task"},
                              supervisor.conversation_id, in_reply_to=supervisor.call_id)
    (again,) = supervisor.handle(restarted)
    assert again.receivers == (PERCEPTION,) and again.reply_with == supervisor.call_id
    assert again.content == {**opening.content, "task": supervisor.system_terms[PERCEPTION]}
    assert not opens_round(again)  # a brief, not a new round: no pace nor pause around it
    assert supervisor.handle(restarted) == []  # once a round
    assert supervisor.handle(to_supervisor(Performative.INFORM, PERCEPTION, {"round": 1})) == []


def test_only_an_adaptive_policy_puts_steps_in_the_inform():
    task = make_task(scenario=1)
    roster = ("joint1", "base")
    halving = step_policy("halving", task.steps, task.steps, roster)
    content = {}
    halving.add_inform_terms(content, 1)
    assert set(content["steps"]) == set(roster)
    assert step_policy("fixed", task.steps, task.steps, roster).add_inform_terms is None
    supervisor, _ = build_agents(task)
    assert "steps" not in supervisor.start()[0].content


# The robot backend protocol ---------------------------------------------------------------------

def test_the_virtual_robot_is_a_jumping_robot_backend():
    task = make_task(scenario=1)
    robot = VirtualRobot(task.initial.key(), task.steps)
    assert isinstance(robot, RobotBackend) and isinstance(robot, JumpingRobot) and robot.can_jump


@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_the_simulator_backends_are_robot_backends_that_cannot_jump(backend):
    from momas.sim import SimulatorBackend, make_robot

    robot = make_robot(backend, make_task(scenario=1))
    try:
        assert isinstance(robot, RobotBackend) and isinstance(robot, SimulatorBackend)
        assert not robot.can_jump and not isinstance(robot, JumpingRobot)
    finally:
        robot.close()

