"""The capsule obstacle (control/obstacle_kinds/capsule.py): a bar across the base's straight way,
avoided as the table of table_reach.yaml is, checked independently (numpy segment distances for the
arm's capsule links, shapely for the base box), and its bad input refused in one line."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest
from shapely.affinity import rotate, translate
from shapely.geometry import LineString, box

from momas.api import result_json, run_task
from momas.errors import InvalidInput
from momas.robot.kinematics import chain_frame_poses
from momas.scenario_files import load_scenario_file
from factories import make_task

pytestmark = pytest.mark.skipif(importlib.util.find_spec("coal") is None, reason="coal is not installed")

TABLE_REACH = str(resources.files("momas.scenarios").joinpath("examples", "table_reach.yaml"))
# A bar lying across the way at x = 1050 mm, 300 mm above the floor (inside the base box's 0..400 mm):
# the base driving straight to the target (1400, 0, 800) would run into it.
BAR_A_MM, BAR_B_MM, BAR_RADIUS_MM = (1050.0, -1000.0, 300.0), (1050.0, 1000.0, 300.0), 100.0
BAR = {"capsule": {"a_mm": list(BAR_A_MM), "b_mm": list(BAR_B_MM), "radius_mm": BAR_RADIUS_MM}}


def segment_distance_mm(p1, q1, p2, q2) -> float:
    """The distance between the segments p1-q1 and p2-q2 (mm): the closest points by clamping the
    parameters of the two lines (Ericson, Real-Time Collision Detection, 5.1.9)."""
    p1, q1, p2, q2 = (np.asarray(v, dtype=float) for v in (p1, q1, p2, q2))
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a < 1e-12 and e < 1e-12:
        return float(np.linalg.norm(r))
    if a < 1e-12:
        s, t = 0.0, float(np.clip(f / e, 0, 1))
    else:
        c = d1 @ r
        if e < 1e-12:
            s, t = float(np.clip(-c / a, 0, 1)), 0.0
        else:
            b = d1 @ d2
            denom = a * e - b * b
            s = float(np.clip((b * f - c * e) / denom, 0, 1)) if denom > 1e-12 else 0.0
            t = (b * s + f) / e
            if t < 0:
                s, t = float(np.clip(-c / a, 0, 1)), 0.0
            elif t > 1:
                s, t = float(np.clip((b - c) / a, 0, 1)), 1.0
    return float(np.linalg.norm(p1 + s * d1 - (p2 + t * d2)))


def test_the_segment_distance_of_this_test_is_right():
    """Crossing, parallel, end-to-end and degenerate segments, against distances worked by hand."""
    assert segment_distance_mm((0, 0, 0), (10, 0, 0), (5, -5, 3), (5, 5, 3)) == pytest.approx(3)
    assert segment_distance_mm((0, 0, 0), (10, 0, 0), (2, 4, 0), (8, 4, 0)) == pytest.approx(4)
    assert segment_distance_mm((0, 0, 0), (10, 0, 0), (13, 4, 0), (20, 4, 0)) == pytest.approx(5)
    assert segment_distance_mm((0, 0, 0), (0, 0, 0), (3, 4, 0), (3, 4, 0)) == pytest.approx(5)


def clearances_mm(task, keys) -> dict[str, list[float]]:
    """Per state, independently of coal: the distance from the bar to each capsule or sphere of the
    arm (numpy, segment to segment, minus both radii) and to the base box (shapely, in plan: the bar is
    horizontal at a height inside the box, so the closest points lie in one horizontal plane)."""
    model = task.model
    keys = np.asarray(keys, dtype=float)
    frames = chain_frame_poses(model, keys[:, :3], keys[:, 3:])
    out: dict[str, list[float]] = {}
    for shape in model.geometry:
        if shape.kind in ("capsule", "sphere"):
            half = shape.length_mm / 2
            ends = [frames[:, shape.frame] @ shape.pose() @ np.array([0, 0, z, 1.0]) for z in (-half, half)]
            out[shape.name] = [segment_distance_mm(a[:3], b[:3], BAR_A_MM, BAR_B_MM) - shape.radius_mm - BAR_RADIUS_MM
                               for a, b in zip(*ends)]
    length, width = model.base.footprint_mm
    bar = LineString([BAR_A_MM[:2], BAR_B_MM[:2]])
    out["base"] = [translate(rotate(box(-length / 2, -width / 2, length / 2, width / 2), k[2], origin=(0, 0),
                                    use_radians=True), k[0], k[1]).distance(bar) - BAR_RADIUS_MM for k in keys]
    return out


@pytest.fixture(scope="module")
def bar_reach():
    """(the request: table_reach.yaml with the bar for the table, its run, the same task's run without the bar)."""
    request = replace(load_scenario_file(TABLE_REACH), obstacles=(BAR,))
    return request, run_task(request), run_task(replace(request, obstacles=()))


def test_the_bar_is_avoided_as_the_table_is(bar_reach):
    request, with_bar, _ = bar_reach
    out = result_json(with_bar)
    assert out["status"] == "reached" and out["error_mm"] < 1.0
    assert out["collisions"] == 0 and out["min_clearance_mm"] >= request.clearance_mm - 0.5
    measured = clearances_mm(with_bar.task, [row.state_key for row in with_bar.trace])
    lowest = min(min(values) for values in measured.values())
    assert lowest >= request.clearance_mm - 1e-6  # every trace state keeps the clearance, by our own geometry
    assert out["min_clearance_mm"] <= lowest + 1e-6  # coal's minimum covers these shapes and the moves between


def test_without_the_bar_the_same_agents_drive_the_base_through_it(bar_reach):
    """The straight way crosses the bar: the check above can fail."""
    _, with_bar, without = bar_reach
    measured = clearances_mm(with_bar.task, [row.state_key for row in without.trace])
    assert without.status == "reached" and min(measured["base"]) < -50


def test_a_capsule_over_the_start_is_refused_as_a_box_is():
    """The bar through the base at its start: the same one-line refusal as a box in the same place."""
    over = {"capsule": {"a_mm": [0, -1000, 300], "b_mm": [0, 1000, 300], "radius_mm": 100}}
    table = {"box": {"centre_mm": [0, 0, 300], "size_mm": [200, 2000, 200]}}
    for obstacle in (over, table):
        with pytest.raises(InvalidInput, match=r"^obstacles: the initial state is -?[\d.]+ mm from an obstacle, "
                                               r"closer than clearance_mm 20 mm"):
            make_task(target_mm=(1400, 0, 800), obstacles=(obstacle,))


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, 0, 1), (0, 1, 1), (-1, 2, -3)])
def test_a_capsule_lies_along_its_axis_whichever_way_it_points(direction):
    """The capsule from a_mm to b_mm measured against a row of spheres along the same axis, 1 mm apart
    (placed by their centres alone, no orientation): the row lies inside the capsule and leaves at
    most h^2 / (8 r) = 0.0025 mm of it uncovered."""
    from momas.control.collision import CollisionChecker
    from momas.control.obstacle_kinds import parse_obstacles
    from momas.robot.catalog import load_robot

    model = load_robot("robuter_ulm")
    key = (0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0)
    effector = chain_frame_poses(model, np.array([key[:3]]), np.array([key[3:]]))[0, -1, :3, 3]
    unit = np.array(direction, dtype=float) / np.linalg.norm(direction)
    middle = effector + np.array([150.0, 250.0, 100.0])
    a, b = middle - 200 * unit, middle + 200 * unit
    (capsule,) = parse_obstacles([{"capsule": {"a_mm": a.tolist(), "b_mm": b.tolist(), "radius_mm": 50}}])
    row = parse_obstacles([{"sphere": {"centre_mm": (a + t * (b - a)).tolist(), "radius_mm": 50}}
                           for t in np.linspace(0, 1, 401)])
    along = CollisionChecker(model, (capsule,), 0.0).distances_mm(key)[0]
    spheres = CollisionChecker(model, row, 0.0).distances_mm(key)[0]
    assert 0 < along <= spheres <= along + 0.01


def test_a_capsule_with_coincident_ends_is_a_sphere():
    from momas.control.collision import CollisionChecker
    from momas.control.obstacle_kinds import parse_obstacles
    from momas.robot.catalog import load_robot

    model = load_robot("robuter_ulm")
    key = (0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0)
    point = [900.0, 300.0, 1000.0]
    capsule, sphere = parse_obstacles([{"capsule": {"a_mm": point, "b_mm": point, "radius_mm": 80}},
                                       {"sphere": {"centre_mm": point, "radius_mm": 80}}])
    assert (CollisionChecker(model, (capsule,), 0.0).distances_mm(key)
            == CollisionChecker(model, (sphere,), 0.0).distances_mm(key))


@pytest.mark.parametrize("capsule, message", [
    ({"a_mm": [0, 0], "b_mm": [1, 2, 3], "radius_mm": 5},
     "obstacles[0].capsule.a_mm: must be three finite numbers [x, y, z] within +-100000 mm"),
    ({"a_mm": [0, 0, 0], "b_mm": [1e6, 2, 3], "radius_mm": 5},
     "obstacles[0].capsule.b_mm: must be three finite numbers [x, y, z] within +-100000 mm"),
    ({"a_mm": [0, 0, 0], "b_mm": [1, 2, float("nan")], "radius_mm": 5},
     "obstacles[0].capsule.b_mm: must be three finite numbers [x, y, z] within +-100000 mm"),
    ({"a_mm": [0, 0, 0], "b_mm": [1, 2, 3], "radius_mm": 0},
     "obstacles[0].capsule.radius_mm: must be a number in 0.001..100000 mm, got 0"),
    ({"a_mm": [0, 0, 0], "b_mm": [1, 2, 3]}, "obstacles[0].capsule.radius_mm: must be a number in 0.001..100000 mm, got None"),
    ({"a_mm": [0, 0, 0], "b_mm": [1, 2, 3], "radius_mm": 5, "length_mm": 3},
     "obstacles[0].capsule.length_mm: unknown key (allowed: a_mm, b_mm, radius_mm)"),
])
def test_bad_capsules_are_refused_naming_the_key_and_the_range(capsule, message):
    with pytest.raises(InvalidInput) as caught:
        make_task(target_mm=(1000, 0, 800), obstacles=({"capsule": capsule},))
    assert str(caught.value) == message


def test_momas_run_refuses_a_bad_capsule_in_one_line(tmp_path):
    scenario = tmp_path / "bar.yaml"
    scenario.write_text("target_mm: [1000, 0, 800]\nobstacles:\n"
                        "  - capsule: {a_mm: [0, 0, 0], b_mm: [1, 2, 3], radius_mm: -4}\n")
    proc = subprocess.run([sys.executable, "-m", "momas", "run", "--scenario-file", str(scenario)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert proc.stderr.endswith(f"{scenario}: obstacles[0].capsule.radius_mm: must be a number in 0.001..100000 mm, "
                                "got -4\n")
