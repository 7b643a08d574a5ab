"""Ended tasks of the web app kept on disk under --data: listed, served after a restart, retention."""

from __future__ import annotations

import json

import pytest

from conftest import momas_in_process
from web_helpers import start_task, wait_done, web_app, web_client

# Subprocesses of momas, each a second or two: in `make test`, not in `make test-fast`.
pytestmark = pytest.mark.slow


def test_more_tasks_than_were_kept_in_memory_all_stay_reachable(tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        ids = [wait_done(client, start_task(client, scenario=1, max_rounds=0))["id"] for _ in range(55)]
        assert [t["id"] for t in client.get("/api/tasks").json()] == ids
        for task_id in ids:  # with 50 kept, the 5 oldest answered 404
            status = client.get(f"/api/tasks/{task_id}")
            assert status.status_code == 200 and status.json()["result"]["rounds"] == 0, task_id
            assert client.get(f"/api/tasks/{task_id}/trace.tsv").status_code == 200


def test_ended_tasks_survive_a_restart_with_the_command_lines_result(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        task_id = wait_done(client, start_task(client, scenario=2, compat="thesis", max_rounds=60))["id"]
        failed_id = wait_done(client, start_task(client, scenario=1, max_rounds=3, broken_base=True))["id"]
        before = {path: client.get(path) for path in (
            "/api/tasks", f"/api/tasks/{task_id}", f"/api/tasks/{task_id}/trace.tsv",
            f"/api/tasks/{task_id}/world", f"/api/tasks/{task_id}/trajectory", f"/api/tasks/{task_id}/agents",
            f"/api/tasks/{failed_id}")}
    with web_client(web_app(data)) as client:  # a new server on the same data folder
        for path, response in before.items():
            again = client.get(path)
            assert again.status_code == 200 and again.content == response.content, path
        status = client.get(f"/api/tasks/{task_id}").json()
        cli = momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--max-rounds", "60", "--json")
        assert json.dumps(status["result"]) == cli.stdout.strip()  # byte for byte
        for name in ("error", "joints", "base", "path3d"):
            png = client.get(f"/api/tasks/{task_id}/figures/{name}.png")
            assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
        with client.websocket_connect("ws://127.0.0.1/api/live") as ws:  # served live as ended, no states
            ws.send_text(json.dumps({"watch": task_id, "next": 0}))
            while "watched" not in (frame := json.loads(ws.receive_text())):
                pass
        assert frame["watched"]["state"] == "done" and "rows" not in frame["watched"]
        assert client.get(f"/api/tasks/{task_id}/messages").json()["messages"] == []  # not stored
        assert client.post(f"/api/tasks/{task_id}/stop").status_code == 409
        assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint1"}).status_code == 409
        assert client.get("/api/tasks/000000000000").status_code == 404


def test_the_retention_deletes_the_oldest_and_they_answer_410(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data, keep_tasks=2)) as client:
        ids = [wait_done(client, start_task(client, scenario=1, max_rounds=0))["id"] for _ in range(4)]
        assert [t["id"] for t in client.get("/api/tasks").json()] == ids[2:]
        gone = client.get(f"/api/tasks/{ids[0]}")
        assert gone.status_code == 410 and "--keep-tasks" in gone.json()["detail"]
        assert client.get(f"/api/tasks/{ids[1]}/trace.tsv").status_code == 410
    assert sorted(p.name for p in (data / "tasks").glob("*.json") if not p.name.endswith(".trajectory.json")) == \
        sorted(f"{i}.json" for i in ids[2:])
    with web_client(web_app(data, keep_tasks=2)) as client:
        assert client.get(f"/api/tasks/{ids[0]}").status_code == 410
        assert client.get(f"/api/tasks/{ids[3]}").status_code == 200


@pytest.mark.parametrize("value", ["0", "-1"])
def test_keep_tasks_must_be_positive(value):
    proc = momas_in_process("serve", "--keep-tasks", value)
    assert proc.returncode == 2 and "--keep-tasks: must be an integer >= 1" in proc.stderr
