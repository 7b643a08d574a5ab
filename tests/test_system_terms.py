"""The system agents' terms: through JSON they rebuild agents that answer as the task's own, and a
SystemDesk (the SPADE host's logic, no I/O) serves tasks from them."""

import json
import logging
from importlib import resources

from momas.acl.message import Performative
from momas.api import resolve
from momas.control.obstacles import ObstacleMap
from momas.control.system_agents import (PERCEPTION, SYSTEM_AGENTS, PerceptionAgent, TARGET_LOCALISATION, informants_of,
                                         system_agent_from_terms, system_terms)
from momas.scenario_files import load_scenario_file
from factories import from_supervisor, make_task

BLOCKED_PATH = resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml")


def through_json(terms):
    return json.loads(json.dumps(terms, allow_nan=False))


def test_a_thesis_task_needs_no_system_agent():
    assert system_terms(make_task(scenario=1, compat="thesis")) == {}


def test_every_system_agent_is_built_from_the_terms_of_a_task_that_needs_it():
    task = resolve(load_scenario_file(BLOCKED_PATH))
    moving = make_task(scenario=2, trajectory="circle")
    terms = {**system_terms(task), **system_terms(moving)}
    assert set(terms) == set(SYSTEM_AGENTS) == {TARGET_LOCALISATION, PERCEPTION}
    for name in SYSTEM_AGENTS:
        assert system_agent_from_terms(name, through_json(terms[name])).name == name
    assert informants_of("base") == (PERCEPTION,) and informants_of("joint1") == ()


def test_the_trajectory_terms_rebuild_the_same_targets():
    task = make_task(scenario=1, trajectory="zigzag", trajectory_params={"amplitude": 80, "period": 30})
    terms = system_terms(task)
    assert list(terms) == [TARGET_LOCALISATION]
    agent = system_agent_from_terms(TARGET_LOCALISATION, through_json(terms[TARGET_LOCALISATION]))
    assert agent.trajectory == task.trajectory
    assert [agent.trajectory.target_mm(r) for r in range(0, 300, 7)] == [task.trajectory.target_mm(r) for r in range(0, 300, 7)]


def test_the_obstacle_terms_rebuild_the_same_readings():
    task = resolve(load_scenario_file(BLOCKED_PATH))
    terms = system_terms(task)
    assert list(terms) == [PERCEPTION]
    assert terms[PERCEPTION]["footprint_mm"] == list(task.model.base.footprint_mm)
    remote = system_agent_from_terms(PERCEPTION, through_json(terms[PERCEPTION]))
    local = PerceptionAgent(ObstacleMap(task.obstacles, task.model.base.footprint_mm))  # the task's own, no terms
    for pose in [(0.0, 0.0, 0.0), (1500.0, -300.0, 0.4), (2500.0, 200.0, -1.2)]:
        assert remote.obstacle_map.sense(*pose) == local.obstacle_map.sense(*pose)
    assert any(local.obstacle_map.sense(*pose) for pose in [(1500.0, -300.0, 0.4), (2500.0, 200.0, -1.2)])


def request(round_no, terms=None):
    content = {"round": round_no, "query": "target_mm", **({"task": terms} if terms is not None else {})}
    return from_supervisor(Performative.REQUEST, (TARGET_LOCALISATION,), content, "task-1", reply_with=f"round-{round_no}")


def test_a_system_desk_serves_from_the_terms_and_forgets_at_end(caplog):
    task = make_task(scenario=1, trajectory="circle")
    terms = through_json(system_terms(task)[TARGET_LOCALISATION])
    from momas.runtime.spade.desks import SystemDesk

    desk = SystemDesk(TARGET_LOCALISATION)
    (reply,) = desk.deliver(request(3, terms))
    assert reply.performative is Performative.INFORM and reply.in_reply_to == "round-3"
    assert reply.content == {"round": 3, "target_mm": task.trajectory.target_mm(3)}
    assert list(desk.tasks) == ["task-1"]
    desk.deliver(from_supervisor(Performative.CANCEL, (TARGET_LOCALISATION,), {"status": "tracked"}, "task-1"))
    assert desk.tasks == {}
    assert desk.deliver(request(4)) == []  # no terms: nothing to answer with
    with caplog.at_level(logging.WARNING, logger="momas"):
        assert desk.deliver(request(5, {**terms, "trajectory": {**terms["trajectory"], "kind": "spiral"}})) == []
    assert desk.tasks == {} and "cannot serve task task-1" in caplog.text and "spiral" in caplog.text


def test_a_perception_desk_that_missed_the_terms_says_so():
    from momas.runtime.spade.desks import SystemDesk

    desk = SystemDesk(PERCEPTION)
    inform = from_supervisor(Performative.INFORM, ("joint1", PERCEPTION), {"round": 7, "state": [0.0] * 9}, "task-2",
                             reply_with="round-7")
    (reply,) = desk.deliver(inform)
    assert reply.performative is Performative.NOT_UNDERSTOOD and reply.receivers == ("supervisor",)
    assert reply.content == {"round": 7, "reason": "unknown-task"} and reply.in_reply_to == "round-7"
