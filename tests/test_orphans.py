"""No XMPP server nor key folder outlives a momas process (issue 25, 3): SIGKILL of `momas run
--runtime spade`, of `momas sweep --runtime spade --jobs 2` and of a `momas serve` that ran a
spade task; after the kill, no embedded Prosody of theirs runs and no folder of
theirs (ca.key, localhost.key) is left. Each waits for a condition, with a deadline (a bound on a
broken case)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from conftest import free_port

# From the SIGKILL: a bound on a broken case, not a pace the test depends on. The watchdog acts on an
# event (EOF on its stdin, at the kill), so the server and its keys go within milliseconds on an idle
# machine; the 5 s was a wall-clock bound, which a loaded machine can pass.
DEADLINE_S = 60.0
START_DEADLINE_S = 240.0  # bounds a broken case only (a loaded machine imports SPADE slowly)
MOMAS = str(Path(sys.executable).with_name("momas"))
LONG_RUN = ["--target", "2000,0,900", "--steps", "0.001,0.01,0.001", "--tolerance", "0.0001",
            "--max-rounds", "10000000"]


def descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def embedded_servers(pid: int) -> dict[int, Path]:
    """The embedded Prosody servers below process `pid`: server pid -> its folder."""
    servers = {}
    for child in descendants(pid):
        try:
            argv = Path(f"/proc/{child}/cmdline").read_bytes().decode().split("\0")
        except OSError:
            continue
        if "prosody" in " ".join(argv) and "--config" in argv and "runuser" not in argv[0]:
            servers[child] = Path(argv[argv.index("--config") + 1]).parent
    return servers


def wait_for(condition, deadline_s: float, why: str):
    deadline = time.monotonic() + deadline_s
    while not (value := condition()):
        assert time.monotonic() < deadline, why
        time.sleep(0.05)
    return value


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def kill_and_check(proc: subprocess.Popen, servers: dict[int, Path]) -> None:
    assert all((folder / "ca.key").exists() for folder in servers.values())  # the keys are there before
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    wait_for(lambda: not any(alive(pid) for pid in servers) and not any(f.exists() for f in servers.values()),
             DEADLINE_S, f"left behind after {DEADLINE_S} s: {[p for p in servers if alive(p)]} "
                         f"{[str(f) for f in servers.values() if f.exists()]}")


@pytest.mark.spade
@pytest.mark.slow
def test_a_killed_spade_run_leaves_no_server_and_no_keys():
    proc = subprocess.Popen([MOMAS, "run", *LONG_RUN, "--runtime", "spade"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        servers = wait_for(lambda: embedded_servers(proc.pid), START_DEADLINE_S, "no embedded server started")
        kill_and_check(proc, servers)
    finally:
        proc.kill()


@pytest.mark.spade
@pytest.mark.slow
def test_a_killed_spade_sweep_of_two_workers_leaves_no_server_and_no_keys(tmp_path):
    proc = subprocess.Popen([MOMAS, "sweep", "--scenarios", "1-5", "--steps-set", "1,2,3,4,5", "--faults", "none,joints34,base",
                             "--no-progress", "--jobs", "2", "--runtime", "spade", "--out", str(tmp_path / "sweep")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        servers = wait_for(lambda: found if len(found := embedded_servers(proc.pid)) == 2 else None,
                           START_DEADLINE_S, "the two workers did not start their servers")
        kill_and_check(proc, servers)
    finally:
        proc.kill()


@pytest.mark.spade
@pytest.mark.slow
def test_a_killed_server_of_the_web_app_after_a_spade_task_leaves_no_xmpp_server_and_no_keys(tmp_path):
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    proc = subprocess.Popen([MOMAS, "serve", "--port", str(port), "--data", str(tmp_path / "data")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def call(method: str, path: str, body: dict | None = None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(url + path, data=data, method=method,
                                         headers={"Content-Type": "application/json", "Origin": url})
        with urllib.request.urlopen(request, timeout=30) as response:
            return json.loads(response.read())

    def answers():
        try:
            return call("GET", "/api/health") is not None
        except OSError:
            assert proc.poll() is None, "momas serve ended"
            return False

    try:
        wait_for(answers, START_DEADLINE_S, "momas serve did not answer")
        task_id = call("POST", "/api/tasks", {"scenario": 1, "runtime": "spade"})["id"]
        wait_for(lambda: call("GET", f"/api/tasks/{task_id}")["state"] != "running", START_DEADLINE_S,
                 "the spade task did not end")
        servers = embedded_servers(proc.pid)
        assert len(servers) == 1  # the server is kept for the next task
        kill_and_check(proc, servers)
    finally:
        proc.kill()
