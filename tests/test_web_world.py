"""The web API's world beyond the thesis: obstacles in the body, the shipped scenario files, a moving target."""

from __future__ import annotations

import csv
import io
import json
import math
from importlib import resources

import pytest

from momas.control.obstacle_kinds import parse_obstacles
from momas.control.obstacles import ObstacleMap
from web_helpers import cli_json, client, wait_done  # noqa: F401 (client: a fixture)

LIVE = "ws://127.0.0.1/api/live"  # the page's address: Host 127.0.0.1
EXAMPLES = resources.files("momas.scenarios").joinpath("examples")
FOOTPRINT_MM = (1000.0, 700.0)  # robots/robuter_ulm.yaml base.footprint_mm
PILLAR = {"circle": {"centre_mm": [2000, 0], "radius_mm": 300}}
BLOCKED = {"target_mm": [4000, 0, 900], "steps": [8, 100, 8], "step_policy": "halving", "tolerance_mm": 0.01}


def run(client, body) -> dict:
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 201, response.text
    status = wait_done(client, response.json()["id"])
    assert status["state"] == "done", status
    return status


def trace_rows(client, task_id: str) -> list[dict]:
    response = client.get(f"/api/tasks/{task_id}/trace.tsv")
    assert response.status_code == 200
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(response.text), delimiter="\t")]


def collisions(rows: list[dict], obstacles: list[dict]) -> int:
    """Rows whose base footprint overlaps an obstacle (control/obstacles.py's check)."""
    world = ObstacleMap(parse_obstacles(obstacles), FOOTPRINT_MM)
    return sum(world.collides(r["X_Base"], r["Y_Base"], math.radians(r["Theta_Base"])) for r in rows)


def test_obstacles_in_the_body_are_avoided_on_every_row(client):
    status = run(client, {**BLOCKED, "obstacles": [PILLAR]})
    result = status["result"]
    assert result["status"] == "reached" and result["error_mm"] < 0.01
    assert result["obstacles"]["count"] == 1
    rows = trace_rows(client, status["id"])
    assert len(rows) == result["moves"] + 1 and collisions(rows, [PILLAR]) == 0
    world = client.get(f"/api/tasks/{status['id']}/world").json()
    assert world["obstacles"] == [{"circle": {"centre_mm": [2000.0, 0.0], "radius_mm": 300.0}}]
    assert world["footprint_mm"] == list(FOOTPRINT_MM) and world["target_path_mm"] is None
    # Without the obstacle the same task drives the base through the pillar: the check above can fail.
    free = run(client, BLOCKED)
    assert collisions(trace_rows(client, free["id"]), [PILLAR]) > 0


@pytest.mark.parametrize("obstacles, loc", [
    ({"circle": {}}, ["body", "obstacles"]),  # not a list
    (["pillar"], ["body", "obstacles", "0"]),
    ([{"circle": {"centre_mm": [0, 0], "radius_mm": 0}}], ["body", "obstacles", "0", "circle"]),
    ([PILLAR, {"circle": {"centre_mm": [0], "radius_mm": 100}}], ["body", "obstacles", "1", "circle"]),
    ([{"square": {"side_mm": 3}}], ["body", "obstacles", "0"]),
    ([{"polygon": {"points_mm": [[0, 0], [1, 0]]}}], ["body", "obstacles", "0", "polygon", "points_mm"]),
    ([{"polygon": {"points_mm": [[0, 0], [1, 1], [1, 0], [0, 1]]}}],  # crosses itself
     ["body", "obstacles", "0", "polygon", "points_mm"]),
])
def test_bad_obstacles_get_422_naming_the_field(client, obstacles, loc):
    response = client.post("/api/tasks", json={**BLOCKED, "obstacles": obstacles})
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"] == loc and detail["msg"].startswith("obstacles")
    assert client.get("/api/tasks").json() == []  # nothing started


@pytest.mark.slow
def test_the_shipped_scenario_files_run_as_the_command_line_runs_them(client):
    examples = {e["name"]: e for e in client.get("/api/examples").json()}
    assert set(examples) == {p.name.removesuffix(".yaml") for p in EXAMPLES.iterdir() if p.name.endswith(".yaml")}
    assert examples["blocked_path"]["body"]["obstacles"] == [PILLAR]
    assert "pillar" in examples["blocked_path"]["description"]
    for name, example in examples.items():
        result = run(client, example["body"])["result"]
        assert result == cli_json("--scenario-file", str(EXAMPLES.joinpath(f"{name}.yaml"))), name


def test_a_moving_target_is_in_the_rows_live_and_after_the_end(client):
    centre, radius = [-330, -630, 980], 100
    body = {"target_mm": [-330, -630, 1080], "trajectory": "circle", "pace_rounds_per_s": 200,
            "trajectory_params": {"radius": radius, "rounds": 60, "centre": centre}}
    response = client.post("/api/tasks", json=body)
    task_id = response.json()["id"]
    assert client.post(f"/api/tasks/{task_id}/pause").status_code == 200  # still running when watched
    live = []
    with client.websocket_connect(LIVE) as ws:  # the page's live connection (web/live.py)
        ws.send_text(json.dumps({"watch": task_id, "next": 0}))
        client.post(f"/api/tasks/{task_id}/resume")
        while (watched := json.loads(ws.receive_text()).get("watched", {})).get("state") in (None, "running"):
            live.extend(watched.get("rows", {}).get("target_mm", []))
    assert len({tuple(t) for t in live}) > 10  # the live states carry their round's target: it moves
    world = client.get(f"/api/tasks/{task_id}/world").json()
    rows = client.get(f"/api/tasks/{task_id}/trajectory").json()
    for x, y, z in [*world["target_path_mm"], *live, *rows["target_mm"]]:  # all on the circle
        assert math.hypot(x - centre[0], y - centre[1]) == pytest.approx(radius, abs=0.02) and z == centre[2]
    assert len(world["target_path_mm"]) == 61
    trace = trace_rows(client, task_id)
    assert rows["target_mm"] == [[round(r["X_T"], 2), round(r["Y_T"], 2), round(r["Z_T"], 2)] for r in trace]


def test_the_sniffer_shows_the_system_agents_messages(client):
    status = run(client, {"target_mm": [-330, -630, 1080], "trajectory": "line", "trajectory_params": {"rounds": 5}})
    messages = client.get(f"/api/tasks/{status['id']}/messages", params={"first_round": 2, "last_round": 2}).json()
    labels = [(m["label"], m["sender"]) for m in messages["messages"]]
    assert labels[:2] == [("REQUEST", "supervisor"), ("INFORM", "target-localisation")]
    status = run(client, {**BLOCKED, "obstacles": [PILLAR], "max_rounds": 3})
    messages = client.get(f"/api/tasks/{status['id']}/messages", params={"first_round": 1, "last_round": 1}).json()
    perception = [m for m in messages["messages"] if m["sender"] == "perception"]
    assert len(perception) == 1 and perception[0]["receivers"] == ["base"]
    assert perception[0]["content"]["obstacle_points_mm"]  # the sensors see the pillar


def test_3d_obstacles_in_the_body_are_kept_clear(client):
    """The web body takes the table of table_reach.yaml as the scenario file does (one schema)."""
    pytest.importorskip("coal")
    table = {"box": {"centre_mm": [1250, 0, 360], "size_mm": [500, 1000, 720], "yaw_deg": 0}}
    body = {"target_mm": [1400, 0, 800], "joints_q": [0, 30, 30, 0, 0, 0], "steps": [8, 100, 8],
            "step_policy": "halving", "tolerance_mm": 0.5, "clearance_mm": 20, "obstacles": [table]}
    status = run(client, body)
    result = status["result"]
    assert result["status"] == "reached" and result["collisions"] == 0 and result["min_clearance_mm"] >= 19.5
    assert client.get(f"/api/tasks/{status['id']}/world").json()["obstacles"] == [
        {"box": {"centre_mm": [1250.0, 0.0, 360.0], "size_mm": [500.0, 1000.0, 720.0], "yaw_deg": 0.0}}]
    response = client.post("/api/tasks", json={**body, "obstacles": [{"sphere": {"centre_mm": [0, 0, 0]}}]})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "obstacles", "0", "sphere", "radius_mm"]
