"""`momas bench --web-memory`: the peak resident memory of `momas serve` at its limits (docs/limits.md
"The web server's memory", docs/performance.md).

A `momas serve` child process on a fresh data folder that already holds ENDED_TASKS ended tasks
(one real scenario-2 task, copied with new ids, as a server stores them), then
DEFAULT_MAX_RUNNING_TASKS tasks of MAX_WEB_ROUNDS rounds each at once at full speed (an unreachable
target with fixed footsteps: every task runs to the round cap); its peak RSS (`VmHWM` of
/proc/PID/status, MiB) once they have ended. Linux only (/proc). Minutes on a 2-core machine.
"""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

from momas.limits import DEFAULT_MAX_RUNNING_TASKS, MAX_WEB_ROUNDS
from momas.versions import software_versions

ENDED_TASKS = 500
SERVER_RSS_BOUND_MIB = 1536  # docs/limits.md
DEADLINE_S = 3600.0  # bounds a broken server only
POLL_S = 0.5
# The fixed footsteps: a composed task (the default) would end this in a handful of rounds.
UNREACHABLE = {"target_mm": [2000, 0, 900], "steps": [0.001, 0.01, 0.001], "tolerance_mm": 0.0001,
               "step_policy": "fixed"}


class ServeProcess:
    """A `momas serve` child process on `data`, and calls to its API."""

    def __init__(self, data: Path):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.url = f"http://127.0.0.1:{port}"
        self.proc = subprocess.Popen([sys.executable, "-m", "momas", "serve", "--port", str(port), "--data", str(data)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_until(self._answers, "momas serve did not answer")

    def _answers(self) -> bool:
        if self.proc.poll() is not None:
            raise RuntimeError(f"momas serve ended (exit {self.proc.returncode})")
        try:
            return self.call("GET", "/api/health") is not None
        except OSError:
            return False

    def call(self, method: str, path: str, body: dict | None = None) -> Any:
        request = urllib.request.Request(self.url + path, None if body is None else json.dumps(body).encode(),
                                         method=method, headers={"Content-Type": "application/json", "Origin": self.url})
        with urllib.request.urlopen(request, timeout=60) as response:
            return json.loads(response.read())

    def ended(self, task_id: str) -> bool:
        return self.call("GET", f"/api/tasks/{task_id}")["state"] != "running"

    def peak_rss_mib(self) -> float:
        status = Path(f"/proc/{self.proc.pid}/status").read_text()
        return int(next(line for line in status.splitlines() if line.startswith("VmHWM:")).split()[1]) / 1024

    def stop(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=60)


def wait_until(condition, why: str, deadline_s: float = DEADLINE_S) -> None:
    """Poll `condition()` until it is true; RuntimeError(why) after `deadline_s` seconds."""
    deadline = time.monotonic() + deadline_s
    while not condition():
        if time.monotonic() > deadline:
            raise RuntimeError(why)
        time.sleep(POLL_S)


def _seed_ended_tasks(data: Path, count: int) -> None:
    """`count` ended tasks in data/tasks, as a server stored them: one real task, copied with new ids."""
    server = ServeProcess(data)
    try:
        task_id = server.call("POST", "/api/tasks", {"scenario": 2, "max_rounds": 2000})["id"]
        wait_until(lambda: server.ended(task_id), "the seed task did not end")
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


def bench_web_memory(ended_tasks: int = ENDED_TASKS, running_tasks: int = DEFAULT_MAX_RUNNING_TASKS,
                     rounds: int = MAX_WEB_ROUNDS) -> dict[str, Any]:
    """The peak RSS (MiB) of `momas serve` with `ended_tasks` ended tasks on disk and `running_tasks`
    tasks of `rounds` rounds run at once; `within_bound`: under SERVER_RSS_BOUND_MIB."""
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="momas-bench-web-memory-") as folder:
        data = Path(folder) / "data"
        _seed_ended_tasks(data, ended_tasks)
        server = ServeProcess(data)
        try:
            listed = len(server.call("GET", "/api/tasks"))
            ids = [server.call("POST", "/api/tasks", {**UNREACHABLE, "max_rounds": rounds})["id"]
                   for _ in range(running_tasks)]
            wait_until(lambda: all(server.ended(i) for i in ids), "the tasks did not end")
            done = sorted({server.call("GET", f"/api/tasks/{i}")["round"] for i in ids})
            peak = server.peak_rss_mib()
        finally:
            server.stop()
    return {"benchmark": f"momas serve: {ended_tasks} ended tasks, then {running_tasks} tasks of {rounds:,} rounds "
                         "at once (full speed)",
            "ended_tasks_listed": listed, "rounds_done": done, "peak_rss_mib": round(peak, 1),
            "bound_mib": SERVER_RSS_BOUND_MIB, "within_bound": peak < SERVER_RSS_BOUND_MIB,
            "wall_s": round(time.monotonic() - started, 1), "versions": software_versions()}
