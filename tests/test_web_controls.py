"""The web API's simulator controls (pause, resume, step, pace), the task list, deleting a task, and
the page's one live connection (/api/live, a WebSocket), in process through an HTTP client."""

from __future__ import annotations

import json

import pytest

from web_helpers import cli_json, client, held_at, start_task, wait_done, wait_round, web_app, web_client  # noqa: F401 (client: a fixture)

LIVE = "ws://127.0.0.1/api/live"  # the page's address: Host 127.0.0.1


@pytest.mark.slow  # the command line's run, in a subprocess
def test_pause_holds_the_round_step_adds_exactly_one_and_the_result_is_the_command_lines(client):
    task_id = start_task(client, scenario=2, compat="thesis", pace_rounds_per_s=20)  # 40 s to its end: paused long before
    wait_round(client, task_id, 3)
    answer = client.post(f"/api/tasks/{task_id}/pause").json()
    assert answer["paused"] is True and answer["pace_rounds_per_s"] == 20
    paused = held_at(client, task_id)
    agents = client.get(f"/api/tasks/{task_id}/agents").json()
    assert client.get(f"/api/tasks/{task_id}").json()["round"] == paused  # held: the count cannot change
    assert client.get(f"/api/tasks/{task_id}/agents").json() == agents
    for k in (1, 2, 3):
        assert client.post(f"/api/tasks/{task_id}/step").status_code == 200
        assert held_at(client, task_id, paused + k - 1) == paused + k  # one round, never two
    assert client.post(f"/api/tasks/{task_id}/pace", json={"rounds_per_s": None}).json()["pace_rounds_per_s"] is None
    assert client.post(f"/api/tasks/{task_id}/resume").json()["paused"] is False
    status = wait_done(client, task_id)
    assert status["result"] == cli_json("--scenario", "2", "--compat", "thesis")  # controls never change the result
    for action in ("pause", "resume", "step"):
        assert client.post(f"/api/tasks/{task_id}/{action}").status_code == 409, action
    assert client.post(f"/api/tasks/{task_id}/pace", json={"rounds_per_s": 10}).status_code == 409


def test_a_task_started_paused_is_held_before_round_1_and_steps_from_there(client):
    task_id = start_task(client, scenario=1, compat="thesis", paused=True)  # full speed once resumed
    assert held_at(client, task_id) == 1  # held when round 1 opens: no agent asked yet
    assert client.get(f"/api/tasks/{task_id}").json()["paused"] is True
    for k in (1, 2):
        assert client.post(f"/api/tasks/{task_id}/step").status_code == 200
        assert held_at(client, task_id, k) == k + 1
    assert client.post(f"/api/tasks/{task_id}/resume").json()["paused"] is False
    status = wait_done(client, task_id)
    assert status["result"] == cli_json("--scenario", "1", "--compat", "thesis")
    listed = next(t for t in client.get("/api/tasks").json() if t["id"] == task_id)
    assert listed["request"]["paused"] is True and not listed["paused"]  # as asked; not paused once ended


def test_step_needs_a_pause_pace_is_checked_and_stop_ends_a_paused_task_at_its_round(client):
    task_id = start_task(client, scenario=2, compat="thesis", pace_rounds_per_s=10)  # 81 s to its end
    response = client.post(f"/api/tasks/{task_id}/step")
    assert response.status_code == 409 and "not paused" in response.json()["detail"]
    for bad, field in (({"rounds_per_s": 0}, "rounds_per_s"), ({"rounds_per_s": 1e9}, "rounds_per_s"),
                       ({"rounds_per_s": "fast"}, "rounds_per_s"), ({}, "rounds_per_s"), ({"pace": 10}, "pace")):
        response = client.post(f"/api/tasks/{task_id}/pace", json=bad)
        assert response.status_code == 422, bad
        assert any(d["msg"].startswith(f"{field}: ") for d in response.json()["detail"]), (bad, response.json())
    client.post(f"/api/tasks/{task_id}/pause")  # before the faster pace: held, whatever the machine's speed
    paused = held_at(client, task_id)
    assert client.post(f"/api/tasks/{task_id}/pace", json={"rounds_per_s": 2000}).json()["pace_rounds_per_s"] == 2000
    assert client.get(f"/api/tasks/{task_id}").json()["round"] == paused
    client.post(f"/api/tasks/{task_id}/stop")
    status = wait_done(client, task_id)
    assert status["status"] == "stopped" and status["result"]["rounds"] == paused
    assert client.post("/api/tasks/nope/pause").status_code == 404


def test_the_list_shows_every_task_and_delete_removes_it_and_its_files(tmp_path):
    with web_client(web_app(tmp_path, max_tasks=4)) as client:
        running = start_task(client, scenario=2, paused=True)  # held: it runs until stopped, however slow the machine is
        ended = wait_done(client, start_task(client, scenario=1, compat="thesis"))
        listed = {t["id"]: t for t in client.get("/api/tasks").json()}
        assert set(listed) == {running, ended["id"]}
        entry = listed[ended["id"]]
        assert entry["state"] == "done" and entry["status"] == "reached" and entry["round"] == ended["round"]
        assert entry["error_mm"] == ended["result"]["error_mm"]
        assert entry["initial_error_mm"] == ended["result"]["initial_error_mm"]
        assert entry["request"]["scenario"] == 1 and "result" not in entry and "rows" not in entry
        files = sorted(p.name for p in (tmp_path / "tasks").glob(f"{ended['id']}*"))
        assert files == [f"{ended['id']}.json", f"{ended['id']}.trace.tsv", f"{ended['id']}.trajectory.json"]
        response = client.delete(f"/api/tasks/{running}")
        assert response.status_code == 409 and "stop it first" in response.json()["detail"]
        assert client.delete(f"/api/tasks/{ended['id']}").json() == {"id": ended["id"], "deleted": True}
        assert list((tmp_path / "tasks").glob(f"{ended['id']}*")) == []
        assert [t["id"] for t in client.get("/api/tasks").json()] == [running]
        for response in (client.get(f"/api/tasks/{ended['id']}"), client.delete(f"/api/tasks/{ended['id']}")):
            assert response.status_code == 410 and "was deleted" in response.json()["detail"]
        assert client.delete("/api/tasks/nope").status_code == 404
        client.post(f"/api/tasks/{running}/stop")
        wait_done(client, running)
    with web_client(web_app(tmp_path)) as client:  # after a restart: still deleted, the other one listed
        assert [t["id"] for t in client.get("/api/tasks").json()] == [running]
        assert client.get(f"/api/tasks/{ended['id']}").status_code == 410


def test_downloads_are_named_for_what_they_are(client):
    task_id = wait_done(client, start_task(client, scenario=1, compat="thesis"))["id"]
    trace = client.get(f"/api/tasks/{task_id}/trace.tsv").headers["content-disposition"]
    assert trace == f'attachment; filename="momas-scenario1-thesis-reached-trace-{task_id}.tsv"'
    figure = client.get(f"/api/tasks/{task_id}/figures/error.png").headers["content-disposition"]
    assert figure == f'attachment; filename="momas-scenario1-thesis-reached-error-figure-{task_id}.png"'
    other = wait_done(client, start_task(client, robot="planar3", target_mm=[500, 200, 300], max_rounds=5,
                                    step_policy="fixed"))["id"]
    assert client.get(f"/api/tasks/{other}/trace.tsv").headers["content-disposition"] == \
        f'attachment; filename="momas-planar3-target500_200_300-normal-max_iterations-trace-{other}.tsv"'


def frames(ws, until, limit: int = 400) -> list[dict]:
    """The live connection's frames until `until(frames)` is true."""
    got = []
    while not until(got):
        assert len(got) < limit, "the live connection did not send what was expected"
        got.append(json.loads(ws.receive_text()))
    return got


def test_one_live_connection_carries_every_task_and_the_watched_ones_states(client):
    done = wait_done(client, start_task(client, scenario=1, compat="thesis"))["id"]
    with client.websocket_connect(LIVE) as ws:
        first = json.loads(ws.receive_text())  # the whole list at once, whoever started the tasks
        assert set(first["requests"]) == {done} and [t["id"] for t in first["tasks"]] == [done]
        assert first["console"][done][0].startswith("started: scenario 1") and "watched" not in first
        running = start_task(client, scenario=2, compat="thesis", pace_rounds_per_s=400)  # another client's task
        ws.send_text(json.dumps({"watch": running, "next": 0}))
        got = frames(ws, lambda fs: any(f.get("watched", {}).get("state") == "done" for f in fs))
        assert any(running in f.get("requests", {}) for f in got)
        rows = [f["watched"]["rows"] for f in got if "rows" in f["watched"]]
        from momas.web.live import LIVE_ROWS_PER_UPDATE

        assert all(len(r["round"]) <= LIVE_ROWS_PER_UPDATE for r in rows)
        seen = [i for r in rows for i in r["round"]]
        assert seen == sorted(seen) and len(set(seen)) == len(seen) and seen[0] == 0  # each state once, in order
        assert [f["watched"]["id"] for f in got] == [running] * len(got)
        ended = [t for f in got for t in f.get("tasks", []) if t["id"] == running and t["state"] == "done"]
        assert ended and ended[-1]["status"] == "stalled" and ended[-1]["round"] == 810
        ws.send_text(json.dumps({"watch": done, "next": 0}))  # an ended task: its views once, no states
        (final,) = [f["watched"] for f in frames(ws, lambda fs: any("watched" in f for f in fs))]
        assert final["id"] == done and "rows" not in final and len(final["agents"]) == 7
        client.delete(f"/api/tasks/{done}")
        assert frames(ws, lambda fs: any(f.get("removed") for f in fs))[-1]["removed"] == [done]
        ws.send_text("not json")  # ignored, the connection stays
        ws.send_text(json.dumps({"watch": None}))


@pytest.mark.parametrize("headers", [{"origin": "http://evil.example"}, {"host": "evil.example"}])
def test_the_live_connection_refuses_other_sites(client, headers):
    from starlette.websockets import WebSocketDisconnect

    with pytest.raises(WebSocketDisconnect) as refused:
        with client.websocket_connect(LIVE, headers=headers):
            pass
    assert refused.value.code == 1008
