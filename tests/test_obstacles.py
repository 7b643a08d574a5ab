"""Obstacles: sensors, the base agent's collision check, a scenario whose direct path is blocked."""

import math
from importlib import resources

import pytest
from conftest import momas_in_process
from shapely.affinity import rotate, translate
from shapely.geometry import Point, Polygon, box

from momas.acl.message import Performative
from momas.api import build_agents, resolve, result_json, run_task
from momas.control.obstacles import ObstacleMap
from momas.errors import InvalidInput
from momas.schema import TaskRequest
from momas.scenario_files import load_scenario_file
from factories import make_task

BLOCKED = resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml")
FOOTPRINT_MM = (1000.0, 700.0)  # robots/robuter_ulm.yaml base.footprint_mm


def footprint(x, y, theta):
    length, width = FOOTPRINT_MM
    return translate(rotate(box(-length / 2, -width / 2, length / 2, width / 2), theta, origin=(0, 0),
                            use_radians=True), x, y)


def test_the_blocked_path_scenario_reaches_the_target_without_any_collision():
    request = load_scenario_file(BLOCKED)
    (circle,) = [o["circle"] for o in request.obstacles]
    pillar = Point(circle["centre_mm"]).buffer(circle["radius_mm"], quad_segs=64)
    # The direct path is blocked: the footprint sliding straight to the target would hit the pillar.
    assert any(footprint(x, 0.0, 0.0).intersects(pillar) for x in range(0, 4001, 50))
    result = run_task(request)
    assert result.status == "reached" and result.final.error_mm < 0.01
    for row in result.trace:
        assert not footprint(*row.state_key[:3]).intersects(pillar), row.round
    assert result_json(result)["obstacles"] == {"count": 1, "collisions": 0}


def test_without_obstacles_the_same_target_drives_through_the_pillar():
    request = load_scenario_file(BLOCKED)
    from dataclasses import replace

    result = run_task(replace(request, obstacles=()))
    (circle,) = [o["circle"] for o in request.obstacles]
    pillar = Point(circle["centre_mm"]).buffer(circle["radius_mm"])
    assert any(footprint(*row.state_key[:3]).intersects(pillar) for row in result.trace)


def test_the_sensors_see_the_pillar_and_feed_the_base_agent():
    task = resolve(load_scenario_file(BLOCKED))
    obstacle_map = ObstacleMap(task.obstacles, FOOTPRINT_MM)
    (circle,) = [o.document()["circle"] for o in task.obstacles]
    points = obstacle_map.sense(0.0, 0.0, 0.0)
    assert points
    for x, y in points:  # every hit lies on the pillar's edge
        assert math.hypot(x - circle["centre_mm"][0], y - circle["centre_mm"][1]) == pytest.approx(circle["radius_mm"], abs=2)
    # The laser ray straight ahead hits the pillar's near side.
    cx, cy = circle["centre_mm"]
    ahead = min((x for x, y in points if abs(y) < 1e-6), default=None)
    assert ahead == pytest.approx(cx - math.sqrt(circle["radius_mm"] ** 2 - cy ** 2), abs=1)
    seen = []
    supervisor, contractors = build_agents(task)
    from momas.runtime.direct import run_direct

    run_direct(supervisor, contractors, seen.append)
    percepts = [m for m in seen if m.sender == "perception"]
    assert percepts and all(m.receivers == ("base",) and m.performative is Performative.INFORM for m in percepts)
    assert len(percepts) == supervisor.rounds


def test_the_base_agent_answers_once_a_round_whatever_the_order_of_the_reading():
    """Over a network the perception agent's reading of round r may come before the supervisor's
    INFORM (and round-1 CFP) of round r: the base agent must answer as in the direct runtime's order."""
    from dataclasses import replace

    from momas.runtime.direct import run_direct

    task = resolve(replace(load_scenario_file(BLOCKED), max_rounds=25))
    seen = []
    supervisor, contractors = build_agents(task)
    run_direct(supervisor, contractors, seen.append)
    in_order = [m for m in seen if "base" in m.receivers]
    reading_first = []
    for message in in_order:
        if message.sender == "perception":
            r = message.content["round"]
            at = next(k for k, m in enumerate(reading_first) if m.sender == "supervisor" and m.content.get("round") == r)
            reading_first.insert(at, message)
        else:
            reading_first.append(message)
    assert reading_first != in_order

    def answers(messages):
        (base,) = [agent for agent in build_agents(task)[1] if agent.name == "base"]
        return [(reply.performative, reply.content) for message in messages for reply in base.handle(message)]

    expected = answers(in_order)
    assert [content["round"] for _, content in expected] == list(range(1, supervisor.rounds + 1))
    assert answers(reading_first) == expected


@pytest.mark.parametrize("obstacle, pose", [
    ({"circle": {"centre_mm": [600.0, 0.0], "radius_mm": 150.0}}, (0.0, 0.0, 0.0)),  # 100 mm into the front
    ({"polygon": {"points_mm": [[-100.0, 300.0], [100.0, 300.0], [0.0, 600.0]]}}, (0.0, 0.0, 0.0)),  # the side
    ({"circle": {"centre_mm": [0.0, 600.0], "radius_mm": 150.0}}, (0.0, 0.0, 90.0)),  # the front, turned 90 deg
])
def test_an_obstacle_covering_the_start_is_refused_naming_it(obstacle, pose):
    far = {"circle": {"centre_mm": [5000.0, 5000.0], "radius_mm": 100.0}}
    expected = footprint(pose[0], pose[1], math.radians(pose[2]))  # shapely, independently of the code under test
    shape = Point(obstacle["circle"]["centre_mm"]).buffer(obstacle["circle"]["radius_mm"]) if "circle" in obstacle \
        else Polygon(obstacle["polygon"]["points_mm"])
    assert expected.intersects(shape)
    with pytest.raises(InvalidInput, match=r"^obstacles\[1\]: covers the robot's start .*1000 x 700 mm"):
        make_task(target_mm=(3000.0, 0.0, 900.0), base=pose, obstacles=(far, obstacle))


def test_an_obstacle_beside_the_start_is_accepted():
    # 10 mm clear of the footprint's front (x = 500 mm): allowed, and run from there.
    beside = {"circle": {"centre_mm": [660.0, 0.0], "radius_mm": 150.0}}
    assert not footprint(0.0, 0.0, 0.0).intersects(Point(660.0, 0.0).buffer(150.0))
    assert make_task(target_mm=(3000.0, 0.0, 900.0), obstacles=(beside,)).obstacles


@pytest.mark.slow
def test_momas_run_refuses_an_obstacle_on_the_start_in_one_line(tmp_path):
    scenario = tmp_path / "covered.yaml"
    scenario.write_text("scenario: 2\nobstacles:\n  - circle: {centre_mm: [100, 100], radius_mm: 200}\n")
    proc = momas_in_process("run", "--scenario-file", str(scenario), "--trace", str(tmp_path / "t.tsv"))
    assert proc.returncode == 2 and proc.stdout == "" and not (tmp_path / "t.tsv").exists()
    assert proc.stderr.count("\n") == 1 and "obstacles[0]: covers the robot's start" in proc.stderr
