"""A task running when `momas serve` is stopped or killed is kept (issue 25, 8): after SIGTERM or
SIGKILL and a restart on the same data folder, its id answers with status `interrupted` (state
failed; or, after a SIGTERM that let it end, `stopped`) and the rounds it had done at its last
checkpoint."""

from __future__ import annotations

import signal

import pytest

from momas.bench_web_memory import UNREACHABLE, ServeProcess, wait_until
from momas.web.tasks import CHECKPOINT_ROUNDS

DEADLINE_S = 300.0  # bounds a broken case only


@pytest.mark.slow
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_a_task_running_when_the_server_stops_is_kept_as_interrupted(tmp_path, how):
    data = tmp_path / "data"
    server = ServeProcess(data)
    try:
        task_id = server.call("POST", "/api/tasks", {**UNREACHABLE, "pace_rounds_per_s": 2000})["id"]
        wait_until(lambda: server.call("GET", f"/api/tasks/{task_id}")["round"] > CHECKPOINT_ROUNDS + 10,
                   "the task did not pass its first checkpoint", DEADLINE_S)
        server.proc.send_signal(how)
        server.proc.wait(timeout=120)
    finally:
        server.proc.kill()
    again = ServeProcess(data)
    try:
        status = again.call("GET", f"/api/tasks/{task_id}")
        assert status["status"] in (("interrupted",) if how == signal.SIGKILL else ("interrupted", "stopped"))
        if status["status"] == "interrupted":
            assert status["state"] == "failed" and status["round"] >= CHECKPOINT_ROUNDS
            assert "interrupted" in status["error"]
        else:
            assert status["state"] == "done"
        assert task_id in {t["id"] for t in again.call("GET", "/api/tasks")}
        assert not list((data / "tasks").glob("*.running.json"))
    finally:
        again.stop()
