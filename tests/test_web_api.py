"""The web API (FastAPI, in-process through an HTTP client): tasks, results, faults, limits, safety."""

from __future__ import annotations

import pytest

from conftest import momas_in_process
from web_helpers import cli_json, client, held_at, start_task, step_to, wait_done, web_app, web_client  # noqa: F401 (client: a fixture)


def test_health(client):
    assert client.get("/api/health").json() == {"status": "ok"}
    assert "/api/tasks" in client.get("/openapi.json").json()["paths"]


def test_scenario_result_equals_the_command_line(client):
    task_id = start_task(client, scenario=2, steps=[1, 5, 1], compat="thesis", broken_joints=[3, 4], broken_base=False,
                    runtime="direct")
    status = wait_done(client, task_id)
    assert status["state"] == "done" and status["status"] == status["result"]["status"]
    assert status["result"] == cli_json("--scenario", "2", "--steps", "1,5,1", "--compat", "thesis", "--broken-joints", "3,4")


def test_target_form_equals_the_command_line(client):
    body = dict(target_mm=[-330, -630, 1080], base=[10, -20, 5], joints_q=[0, 10, 20, 0, 0, 0], steps=[2, 5, 2],
                tolerance_mm=2.5, max_rounds=300)
    status = wait_done(client, start_task(client, **body))
    assert status["result"] == cli_json("--target", "-330,-630,1080", "--base", "10,-20,5", "--joints", "0,10,20,0,0,0",
                                        "--steps", "2,5,2", "--tolerance", "2.5", "--max-rounds", "300")


def test_trace_download_equals_the_command_line_trace(client, tmp_path):
    status = wait_done(client, start_task(client, scenario=1, compat="thesis"))
    response = client.get(f"/api/tasks/{status['id']}/trace.tsv")
    assert response.status_code == 200 and response.headers["content-type"].startswith("text/tab-separated-values")
    path = tmp_path / "cli.tsv"
    proc = momas_in_process("run", "--scenario", "1", "--compat", "thesis", "--trace", str(path))  # the real command line
    assert proc.returncode == 0, proc.stderr
    assert response.text == path.read_text()


def test_figures_are_png_and_named_from_a_fixed_list(client):
    task_id = wait_done(client, start_task(client, scenario=1, max_rounds=40))["id"]
    for name in ("error", "joints", "base", "path3d"):
        response = client.get(f"/api/tasks/{task_id}/figures/{name}.png")
        assert response.status_code == 200 and response.content[:8] == b"\x89PNG\r\n\x1a\n"
    assert client.get(f"/api/tasks/{task_id}/figures/secrets.png").status_code == 404


@pytest.mark.parametrize("body, field", [
    ({"scenario": 9}, "scenario"),
    ({"scenario": 1, "steps": [1, -5, 1]}, "steps"),
    ({"scenario": 1, "steps": [1, 5]}, "steps"),
    ({"scenario": 1, "joints_q": [0, 0, 170, 0, 0, 0]}, "joints_q"),
    ({"scenario": 1, "broken_joints": [7]}, "broken_joints"),
    ({"scenario": 1, "tolerance_mm": 0}, "tolerance_mm"),
    ({"scenario": 1, "max_rounds": -1}, "max_rounds"),
    ({"scenario": 1, "compat": "jade"}, "compat"),
    ({"scenario": 1, "runtime": "threads"}, "runtime"),
    ({"scenario": 1, "pace_rounds_per_s": 0}, "pace_rounds_per_s"),
    ({"scenario": 1, "target_mm": [0, 0, 500]}, "scenario"),
    ({"target_mm": [0, 0]}, "target_mm"),
    ({}, "target_mm"),
    ({"scenario": 1, "colour": "red"}, "colour"),
])
def test_bad_bodies_get_422_naming_the_field(client, body, field):
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail[0]["loc"][:2] == ["body", field] and detail[0]["msg"].startswith(f"{field}: ")
    assert client.get("/api/tasks").json() == []  # nothing started


def test_task_limit_gives_429_and_stop_ends_a_task(tmp_path):
    with web_client(web_app(tmp_path, max_tasks=1)) as client:
        slow = start_task(client, scenario=2, compat="thesis", paused=True)  # running until told otherwise
        response = client.post("/api/tasks", json={"scenario": 1})
        assert response.status_code == 429 and "limit is 1" in response.json()["detail"]
        step_to(client, slow, 3)
        assert client.post(f"/api/tasks/{slow}/stop").status_code == 200
        status = wait_done(client, slow)
        assert status["status"] == "stopped" and status["result"]["rounds"] == 3  # of its 810
        assert client.post(f"/api/tasks/{slow}/stop").status_code == 409
        wait_done(client, start_task(client, scenario=1))  # a slot is free again


@pytest.mark.slow
def test_breaking_joint3_mid_run_freezes_it_and_the_agents_panel_shows_it(client):
    task_id = start_task(client, scenario=2, compat="thesis", paused=True)
    step_to(client, task_id, 6)  # held at a round: the fault comes mid-run, whatever the machine's speed
    asked_at = held_at(client, task_id)
    assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint9"}).status_code == 422
    assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint3"}).status_code == 200
    client.post(f"/api/tasks/{task_id}/resume")
    assert wait_done(client, task_id)["state"] == "done"
    # The supervisor records the round the fault took effect in.
    supervisor = client.app.state.momas.tasks.get(task_id).supervisor
    (fault_round,) = [e.round for e in supervisor.fault_events if e.part == "joint3"]
    agents = {a["name"]: a for a in client.get(f"/api/tasks/{task_id}/agents").json()}
    assert agents["joint3"]["state"] == "failed" and agents["base"]["won"] > 0
    q3 = [r[2] for r in client.get(f"/api/tasks/{task_id}/trajectory").json()["joints_deg"]]
    # q3[i]: after round i; from the round of the fault on, joint 3 does not move
    assert fault_round >= asked_at and len(q3) > fault_round + 1 and len(set(q3[fault_round - 1:])) == 1


def test_agents_and_sniffer_views_follow_the_messages(client):
    task_id = wait_done(client, start_task(client, scenario=1, compat="thesis"))["id"]
    agents = client.get(f"/api/tasks/{task_id}/agents").json()
    assert [a["name"] for a in agents] == ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base"]
    assert sum(a["won"] for a in agents) == 75  # reached after 75 published iterations, one move each
    window = client.get(f"/api/tasks/{task_id}/messages", params={"first_round": 1, "last_round": 1}).json()
    labels = [m["label"] for m in window["messages"]]
    assert labels[:2] == ["INFORM", "CFP"] and labels.count("PROPOSE") + labels.count("REFUSE") == 7
    assert labels[-2:] == ["ACCEPT", "REJECT"] and window["rounds_logged"] == [1, 75]
    last = client.get(f"/api/tasks/{task_id}/messages", params={"first_round": 75, "last_round": 75}).json()
    assert [m["label"] for m in last["messages"]][-1] == "End"
    assert client.get(f"/api/tasks/{task_id}/messages", params={"first_round": 1, "last_round": 100}).status_code == 422


def test_trajectory_points_are_the_mdh_frames(client, table1):
    # the fixed footsteps: 5 rounds whatever the default policy (composed reaches in fewer)
    task_id = wait_done(client, start_task(client, scenario=2, max_rounds=5, step_policy="fixed"))["id"]
    rows = client.get(f"/api/tasks/{task_id}/trajectory").json()
    assert rows["points_mm"][0][0] == [30.0, 0.0, 640.0]  # R_M: the mount offset (docs/spec.md section 1)
    assert rows["points_mm"][0][-1] == pytest.approx([432, -108.49, 434], abs=0.06)  # all joints at 0
    assert rows["error_mm"][0] == pytest.approx(table1["scenarios"][1]["initial_distance_mm"], abs=1e-4)
    final = client.get(f"/api/tasks/{task_id}").json()["result"]
    assert rows["points_mm"][-1][-1] == pytest.approx(final["effector_mm"], abs=0.06)
    assert rows["round"] == list(range(6))


@pytest.mark.slow
def test_four_tasks_at_once_stay_independent(client):
    requests = {1: ["--broken-base"], 3: [], 4: ["--broken-joints", "3,4"], 5: []}
    ids = {}
    for scenario, extra in requests.items():
        ids[scenario] = start_task(client, scenario=scenario, compat="thesis", broken_base="--broken-base" in extra,
                              broken_joints=[3, 4] if extra[:1] == ["--broken-joints"] else [], paused=True)
    for task_id in ids.values():  # all four at once: each held before its round 1
        held_at(client, task_id)
    assert sum(t["state"] == "running" for t in client.get("/api/tasks").json()) == 4
    for task_id in ids.values():
        client.post(f"/api/tasks/{task_id}/resume")
    for scenario, extra in requests.items():
        result = wait_done(client, ids[scenario])["result"]
        assert result == cli_json("--scenario", str(scenario), "--compat", "thesis", *extra)


def test_no_request_reaches_a_path(client):
    task_id = start_task(client, scenario=1, compat="thesis")
    wait_done(client, task_id)
    assert client.get(f"/api/tasks/{task_id}/figures/error.png").status_code == 200  # the route itself serves
    for path in ("/api/tasks/..%2F..%2Fetc%2Fpasswd/trace.tsv", "/api/tasks/nope/trace.tsv",
                 f"/api/tasks/{task_id}/figures/..%2F..%2Fetc%2Fpasswd.png", f"/api/tasks/{task_id}/figures/passwd.png",
                 "/api/sweeps/nope/figures/..%2F..%2Fetc%2Fpasswd", "/static/..%2F..%2Fapi.py"):
        assert client.get(path).status_code == 404, path


def test_running_task_has_no_trace_yet(client):
    task_id = start_task(client, scenario=2, compat="thesis", paused=True)
    assert client.get(f"/api/tasks/{task_id}/trace.tsv").status_code == 409
    client.post(f"/api/tasks/{task_id}/stop")
    assert wait_done(client, task_id)["status"] == "stopped"


@pytest.mark.slow
def test_serve_warns_off_loopback_and_checks_its_options(tmp_path):
    from momas.cli.serve_cmd import exposure_warning

    assert exposure_warning("127.0.0.1") is None and exposure_warning("::1") is None
    assert exposure_warning("localhost") is None and exposure_warning("127.0.0.2") is None
    assert "warning" in exposure_warning("0.0.0.0") and "warning" in exposure_warning("my-host.example")
    proc = momas_in_process("serve", "--port", "70000", "--data", str(tmp_path))
    assert proc.returncode == 2 and proc.stderr.strip() == "momas serve: error: --port: must be in 1..65535, got 70000"
    proc = momas_in_process("serve", "--max-tasks", "0", "--data", str(tmp_path))
    assert proc.returncode == 2 and "--max-tasks: must be an integer >= 1" in proc.stderr


def test_a_fault_injected_through_the_api_is_in_the_result_like_a_scheduled_one(client):
    task_id = start_task(client, scenario=2, compat="thesis", paused=True)
    step_to(client, task_id, 6)  # held: the fault comes mid-run, whatever the machine's speed
    assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint3", "silent": True}).status_code == 200
    client.post(f"/api/tasks/{task_id}/resume")
    status = wait_done(client, task_id)
    faults = status["result"]["faults"]
    assert faults["joints"] == [3] and faults["base"] is False
    (event,) = faults["events"]
    assert event["part"] == "joint3" and event["silent"] is True and event["source"] == "operator"
    assert 6 < event["round"] <= status["result"]["rounds"]  # from the round after the request
    # Silent: the supervisor noticed it from the state feedback, at or after the round it broke.
    assert [d["part"] for d in faults["detected"]] == ["joint3"] and faults["detected"][0]["round"] >= event["round"]
    # The trace agrees: joint 3 does not move from the event's round on.
    q3 = [r[2] for r in client.get(f"/api/tasks/{task_id}/trajectory").json()["joints_deg"]]
    assert len(set(q3[event["round"] - 1:])) == 1
    assert "joint3 broken from round" in status["summary"]
    assert status["result"]["lost_agents"] == []
