"""Helpers of the web app tests: an in-process client, polling, the CLI's answer for a request."""

from __future__ import annotations

import json
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import pytest

POLL_S = 0.05
SERVE_START_S = 120.0  # the server's imports take seconds, more on a loaded machine


def web_client(app):
    """An HTTP client of `app` (a fastapi TestClient) that asks for it as the page does: Host
    127.0.0.1, JSON requests. FastAPI is imported here, not at collection."""
    from fastapi.testclient import TestClient

    return TestClient(app, base_url="http://127.0.0.1", headers={"Content-Type": "application/json"})


# How long a browser assertion waits for the page by default (Playwright's own: 5 s): a bound on a
# broken test, not a pace. A loaded machine renders the page at a few frames a second, with long tasks
# of hundreds of ms back to back: a change the page shows in a second when idle took more than 5 s.
EXPECT_TIMEOUT_MS = 30_000


def expect(*args, **kwargs):
    """playwright.sync_api.expect, imported when a browser test first asserts, not at collection;
    its assertions wait up to EXPECT_TIMEOUT_MS unless given a timeout."""
    from playwright.sync_api import expect as playwright_expect

    playwright_expect.set_options(timeout=EXPECT_TIMEOUT_MS)
    return playwright_expect(*args, **kwargs)


def web_app(data_dir: Path, **options):
    """momas.web.app.create_app(data_dir, **options), imported here, not at collection."""
    from momas.web.app import create_app

    return create_app(data_dir, **options)


@pytest.fixture()
def client(tmp_path):
    """The web app in process, behind an HTTP client (a fixture: import it into the test module)."""
    with web_client(web_app(tmp_path / "data", max_tasks=6)) as c:
        yield c


def wait_done(client, task_id: str, timeout_s: float = 120.0) -> dict:
    """Poll GET /api/tasks/{id} until the task is no longer running."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        status = client.get(f"/api/tasks/{task_id}").json()
        if status["state"] != "running":
            return status
        time.sleep(POLL_S)
    raise AssertionError(f"task {task_id} still running after {timeout_s} s")


def start_task(client, **body) -> str:
    """POST /api/tasks with this body (201 expected); the new task's id."""
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 201, response.text
    return response.json()["id"]


def held_at(client, task_id: str, after_round: int = -1) -> int:
    """Wait until the task is held (paused) at a round beyond `after_round`; that round."""
    status = wait_for(lambda: (s := client.get(f"/api/tasks/{task_id}").json())["held"]
                      and s["round"] > after_round and s, f"task {task_id} held after round {after_round}")
    return status["round"]


def step_to(client, task_id: str, round_no: int) -> None:
    """Take a paused task to `round_no` one round at a time (+1 round), held there."""
    held = held_at(client, task_id)
    while held < round_no:
        assert client.post(f"/api/tasks/{task_id}/step").status_code == 200
        held = held_at(client, task_id, held)


def wait_round(client, task_id: str, round_no: int, timeout_s: float = 60.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        status = client.get(f"/api/tasks/{task_id}").json()
        if status["round"] >= round_no or status["state"] != "running":
            return status
        time.sleep(POLL_S)
    raise AssertionError(f"task {task_id} did not reach round {round_no}")


def wait_for(condition, what: str, timeout_s: float = 60.0):
    """Poll `condition()` until it returns something true, and return that."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if value := condition():
            return value
        time.sleep(POLL_S)
    raise AssertionError(f"{what}: not within {timeout_s} s")


def cli_result(*args: str):
    """The result of `momas run ARGS`, in process: the command line's own parser and options give
    the request and runtime options (cmd_run's first steps), run_task runs it with the trace the
    command keeps. Where the command line itself is the subject, tests run the real one (conftest's
    `momas`: test_cli.py, test_interrupts.py...); here it is only the reference result."""
    from momas.api import resolve, run_task
    from momas.cli.args import join_negative_values
    from momas.cli.main import COMMANDS, build_parser
    from momas.cli.runtime_args import runtime_options
    from momas.cli.task_options import request_from_args
    from momas.control.trace_log import TraceLog

    value_options = set().union(*(getattr(c, "VALUE_OPTIONS", set()) for c in COMMANDS))
    parsed = build_parser().parse_args(join_negative_values(["run", *args], value_options))
    task = resolve(request_from_args(parsed))
    trace = TraceLog(keep_all=bool(task.obstacles))
    return run_task(task, parsed.runtime, None, runtime_options(parsed), parsed.robot_backend, trace=trace)


def cli_json(*args: str) -> dict:
    """The JSON of `momas run ARGS --json` (in process: cli_result)."""
    from momas.result import result_json

    return json.loads(json.dumps(result_json(cli_result(*args))))


def cli_summary(*args: str) -> str:
    """What `momas run ARGS` prints (in process: cli_result)."""
    from momas.present.summary import result_summary
    from momas.result import result_json

    result = cli_result(*args)
    return result_summary(result, result_json(result)).strip()


@contextmanager
def momas_serve(data_dir: Path, *options: str):
    """`momas serve --data DATA_DIR OPTIONS` on a free port of 127.0.0.1 in a subprocess, until it
    answers; yields its URL."""
    from conftest import free_port

    port = free_port()
    exe = Path(sys.executable).with_name("momas")
    proc = subprocess.Popen([str(exe), "serve", "--port", str(port), "--data", str(data_dir), *options],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + SERVE_START_S
    while True:
        try:
            urllib.request.urlopen(url + "/api/health", timeout=1)
            break
        except OSError:
            if time.monotonic() > deadline or proc.poll() is not None:
                proc.kill()
                raise AssertionError(f"momas serve did not start: {proc.stderr.read().decode()}")
            time.sleep(0.1)
    try:
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=30)
