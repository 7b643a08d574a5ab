"""Composed rounds: an agent at its best along its own coordinate proposes its share (its columns)
instead of refusing, so that a round composes where only one agent could improve by itself."""

from momas.acl.message import Performative
from momas.api import TaskRequest, run_task
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.solver_comparison import parse_robots, start_key


def test_an_agent_at_its_best_proposes_its_share_and_is_never_accepted_alone():
    seen = []
    result = run_task(TaskRequest(scenario=1, tolerance_mm=0.01), observer=seen.append)
    assert result.task.step_policy == "composed" and result.status == "reached"
    f_obj_of_round = {m.content["round"]: m.content["f_obj_mm"] for m in seen if m.performative is Performative.INFORM}
    shares = [m for m in seen if m.performative is Performative.PROPOSE and m.content["move"] is None]
    assert shares, "no agent proposed its share"
    for m in shares:
        assert m.content["f_obj_mm"] == f_obj_of_round[m.content["round"]] and "step" not in m.content
        assert len(m.content["columns"]) == (2 if m.sender == "base" else 1)
    share_of = {(m.sender, m.content["round"]) for m in shares}
    for m in seen:
        if m.performative is Performative.ACCEPT_PROPOSAL and (m.receivers[0], m.content["round"]) in share_of:
            assert "moves" in m.content and "move" not in m.content  # its part of a composed move only
    refusals = [m for m in seen if m.performative is Performative.REFUSE]
    assert all(m.content["reason"] == "failed" for m in refusals)


def test_no_share_proposal_without_composed_rounds():
    seen = []
    run_task(TaskRequest(scenario=1, step_policy="exact", tolerance_mm=0.01), observer=seen.append)
    assert all(m.content["move"] is not None for m in seen if m.performative is Performative.PROPOSE)


def test_the_locked_kuka_arm_does_not_crawl_one_joint_at_a_time():
    """kuka_iiwa14 on a fixed base, joints 3 and 4 broken (told): this target took 2,314 rounds when
    only the agents with an improving move of their own proposed (one a round, a zigzag along a
    narrow valley); with the shares every round composes."""
    robot = parse_robots(["kuka_iiwa14-fixed"])[0]
    start = start_key(robot.model)
    targets, _, _ = random_reachable_targets(robot.model, 100, 0, locked={2: start[5], 3: start[6]})
    result = run_task(TaskRequest(robot=robot.source, target_mm=tuple(float(v) for v in targets[84]),
                                  base=(0.0, 0.0, 0.0), joints_q=(0.0,) * 7, broken_joints=(3, 4),
                                  tolerance_mm=0.01, max_rounds=5000))
    assert result.status == "reached" and result.final.error_mm < 0.01
    assert result.rounds < 100
