"""The web server's memory is bounded (issue 25, 2; docs/limits.md): a task may not ask for more
than MAX_WEB_ROUNDS rounds, ended tasks stay on disk with their summaries in memory, and the
server's peak RSS with 500 ended tasks and 20 tasks run at the request limits at once stays under
SERVER_RSS_BOUND_MB. A measure of memory, not of time (the deadlines only bound a broken case)."""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from momas.limits import DEFAULT_MAX_RUNNING_TASKS, MAX_WEB_ROUNDS

SERVER_RSS_BOUND_MB = 1536  # docs/limits.md (measured: 1,122 and 1,181 MB on the 2-core machine)
ENDED_TASKS = 500
DEADLINE_S = 1800.0  # bounds a broken case only
# The fixed footsteps: a composed task (the default) would end this in a handful of rounds.
UNREACHABLE = {"target_mm": [2000, 0, 900], "steps": [0.001, 0.01, 0.001], "tolerance_mm": 0.0001,
               "step_policy": "fixed"}


class Server:
    def __init__(self, data: Path):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.url = f"http://127.0.0.1:{s.getsockname()[1]}"
        self.proc = subprocess.Popen([str(Path(sys.executable).with_name("momas")), "serve", "--port",
                                      self.url.rsplit(":", 1)[1], "--data", str(data)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_for(self._answers, "momas serve did not answer")

    def _answers(self) -> bool:
        assert self.proc.poll() is None, "momas serve ended"
        try:
            return self.call("GET", "/api/health") is not None
        except OSError:
            return False

    def call(self, method: str, path: str, body: dict | None = None):
        request = urllib.request.Request(self.url + path, None if body is None else json.dumps(body).encode(),
                                         method=method, headers={"Content-Type": "application/json", "Origin": self.url})
        with urllib.request.urlopen(request, timeout=60) as response:
            return json.loads(response.read())

    def peak_rss_mb(self) -> float:
        status = Path(f"/proc/{self.proc.pid}/status").read_text()
        return int(next(line for line in status.splitlines() if line.startswith("VmHWM:")).split()[1]) / 1024

    def stop(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=60)


def wait_for(condition, why: str):
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        assert time.monotonic() < deadline, why
        time.sleep(0.2)


def seed_ended_tasks(data: Path, count: int) -> None:
    """`count` ended tasks on disk, as a server stored them: one real task, copied with new ids."""
    server = Server(data)
    try:
        task_id = server.call("POST", "/api/tasks", {"scenario": 2, "max_iterations": 2000})["id"]
        wait_for(lambda: server.call("GET", f"/api/tasks/{task_id}")["state"] != "running", "the task did not end")
    finally:
        server.stop()
    tasks = data / "tasks"
    record = json.loads((tasks / f"{task_id}.json").read_text())
    for n in range(count - 1):
        copy = f"{n:012x}"
        record["status"]["id"] = copy
        (tasks / f"{copy}.json").write_text(json.dumps(record))
        for suffix in (".trace.tsv", ".trajectory.json"):
            shutil.copyfile(tasks / f"{task_id}{suffix}", tasks / f"{copy}{suffix}")


def test_a_web_task_over_the_rounds_limit_is_refused_naming_the_field(tmp_path):
    from fastapi.testclient import TestClient

    from momas.web.app import create_app

    with TestClient(create_app(tmp_path / "data"), base_url="http://127.0.0.1") as client:
        for rounds in (MAX_WEB_ROUNDS + 1, 10 ** 12):
            response = client.post("/api/tasks", json={"scenario": 1, "max_iterations": rounds})
            assert response.status_code == 422 and "max_iterations" in response.text, response.text
        assert client.post("/api/tasks", json={"scenario": 1, "max_iterations": MAX_WEB_ROUNDS}).status_code == 201


@pytest.mark.slow
def test_the_server_rss_stays_under_the_bound_with_500_ended_and_20_tasks_at_the_limits(tmp_path):
    data = tmp_path / "data"
    seed_ended_tasks(data, ENDED_TASKS)
    server = Server(data)
    try:
        assert len(server.call("GET", "/api/tasks")) == ENDED_TASKS
        ids = [server.call("POST", "/api/tasks", {**UNREACHABLE, "max_iterations": MAX_WEB_ROUNDS})["id"]
               for _ in range(DEFAULT_MAX_RUNNING_TASKS)]
        wait_for(lambda: all(server.call("GET", f"/api/tasks/{i}")["state"] != "running" for i in ids),
                 "the tasks did not end")
        rounds = {server.call("GET", f"/api/tasks/{i}")["round"] for i in ids}
        assert rounds == {MAX_WEB_ROUNDS}  # every task ran at the limit
        for i in ids[:3]:  # ended tasks are still served whole, from disk
            assert server.call("GET", f"/api/tasks/{i}")["result"]["rounds"] == MAX_WEB_ROUNDS
        peak = server.peak_rss_mb()
        print(f"momas serve peak RSS: {peak:.0f} MB (bound {SERVER_RSS_BOUND_MB} MB)")
        assert peak < SERVER_RSS_BOUND_MB
    finally:
        server.stop()
