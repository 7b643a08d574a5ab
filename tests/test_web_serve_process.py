"""A real `momas serve` process: its Host check, and no sweep process outliving it."""

from __future__ import annotations

import signal
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from conftest import free_port
from web_helpers import wait_for

pytestmark = pytest.mark.slow  # a server process and a sweep's workers


def request(url: str, method: str = "GET", host: str | None = None) -> tuple[int, bytes]:
    headers = {"Content-Type": "application/json", **({"Host": host} if host else {})}
    req = urllib.request.Request(url, method=method, headers=headers, data=b"{}" if method == "POST" else None)
    try:
        with urllib.request.urlopen(req, timeout=10) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read()


def processes() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, state letter) of every process, from /proc."""
    table = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # ended meanwhile
        table[int(stat.parent.name)] = (int(fields[1]), fields[0])
    return table


def descendants(pid: int) -> set[int]:
    table, found, todo = processes(), set(), [pid]
    while todo:
        parent = todo.pop()
        children = {p for p, (ppid, _) in table.items() if ppid == parent}
        found |= children
        todo.extend(children)
    return found


def running(pids: set[int]) -> set[int]:
    """Those of `pids` that still run (a zombie waiting for its parent does not)."""
    table = processes()
    return {p for p in pids if p in table and table[p][1] != "Z"}


@pytest.fixture()
def server(tmp_path):
    port = free_port()
    exe = Path(sys.executable).with_name("momas")
    proc = subprocess.Popen([str(exe), "serve", "--port", str(port), "--data", str(tmp_path / "data"),
                             "--allowed-host", "robot.lan"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"

    def up():
        try:
            return request(url + "/api/health")[0] == 200
        except OSError:
            assert proc.poll() is None, "momas serve exited"
            return False

    wait_for(up, "momas serve answers", 60)
    yield proc, url
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def test_the_real_server_checks_the_host_header(server):
    _, url = server
    assert request(url + "/api/health", host="evil.example")[0] == 421
    assert request(url + "/api/health", host="robot.lan:8000")[0] == 200  # --allowed-host


def test_stopping_the_server_during_a_sweep_leaves_no_process(server):
    proc, url = server
    status, body = request(url + "/api/sweeps", "POST")
    assert status == 201, body
    # The sweep command and its pool workers: a child of the server with children of its own.
    wait_for(lambda: any(descendants(child) for child in descendants(proc.pid)), "the sweep's workers start", 120)
    started = descendants(proc.pid)
    assert len(started) >= 2
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)  # uvicorn shuts down, then ends by the signal it caught (-15)
    wait_for(lambda: not running(started), "every sweep process ends with the server", 30)
