"""The spade runtime under concurrent tasks (the web app's threads) and from inside a running event
loop (a Jupyter notebook): one embedded server for the process, every task the direct result, no
server left running after shutdown."""

import asyncio
import os

import pytest

import momas.api
from momas.api import TaskRequest, resolve, result_json, run_task, run_task_async
from momas.control.contract_terms import contractor_roster
from momas.runtime.options import RuntimeOptions
from momas.runtime.run_control import RunControl
from web_helpers import cli_json, client, wait_done  # noqa: F401 (client: a fixture)

pytestmark = pytest.mark.spade
TASKS = [{"scenario": n, "compat": "thesis"} for n in (1, 2, 3)]
PATIENT = RuntimeOptions(deadline_ms=60_000)  # no round missed on a loaded machine


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def without_runtime(data: dict) -> dict:
    return {k: v for k, v in data.items() if k != "runtime"}


@pytest.fixture
def patient_deadline(monkeypatch):
    """The web API's spade tasks with a reply-by deadline that no loaded machine misses (the
    default 250 ms can be missed on a busy 2-core machine: then the result is, rightly, degraded)."""
    monkeypatch.setattr(momas.api, "RuntimeOptions", lambda: PATIENT)


def test_three_spade_tasks_at_once_through_the_web_api_give_the_command_line_results(client, patient_deadline):
    from momas.runtime.spade import platform

    platform.shutdown()
    ids = [client.post("/api/tasks", json={**body, "runtime": "spade"}).json()["id"] for body in TASKS]
    statuses = [wait_done(client, task_id) for task_id in ids]
    for body, status in zip(TASKS, statuses):
        assert status["state"] == "done", status.get("error")
        assert status["result"]["runtime"] == "spade"
        expected = cli_json("--scenario", str(body["scenario"]), "--compat", "thesis")
        assert without_runtime(status["result"]) == without_runtime(expected)
    assert len(platform._embedded) == 1  # one server for the process, whatever ran at once
    server = platform._embedded[0]
    pid, folder = server.server.pid(), server.folder
    assert pid is not None and alive(pid)
    platform.shutdown()
    assert not alive(pid) and not folder.exists()


def test_the_sync_api_from_inside_a_running_event_loop():
    async def cell():  # what a notebook cell does: its loop is running
        return run_task(TaskRequest(scenario=1, compat="thesis"), "spade", options=PATIENT)

    result = asyncio.run(cell())
    assert without_runtime(result_json(result)) == without_runtime(result_json(run_task(TaskRequest(scenario=1, compat="thesis"))))


def test_run_task_async_lets_the_callers_loop_go_on():
    """The caller's loop acts while the task is in progress: it sees the (paused) task held at
    round 1, lets it go, and only then does the task end, with the direct result."""
    request = TaskRequest(scenario=2, compat="thesis")
    control = RunControl(contractor_roster(resolve(request).model))
    control.pause()

    async def main():
        running = asyncio.create_task(run_task_async(request, "spade", options=PATIENT, control=control))
        deadline = asyncio.get_running_loop().time() + 120  # a bound on a broken test only
        while not control.held:
            assert not running.done(), running.exception()
            assert asyncio.get_running_loop().time() < deadline, "the task was never held at round 1"
            await asyncio.sleep(0.01)
        held_while_running = not running.done()
        control.resume()
        return await running, held_while_running

    result, held_while_running = asyncio.run(main())
    assert held_while_running  # the loop ran (and controlled the task) while the task did
    direct = run_task(request)
    assert without_runtime(result_json(result)) == without_runtime(result_json(direct))


def test_a_spade_task_from_an_observer_is_refused_not_a_deadlock():
    refused = []

    def observer(message):
        if not refused:
            try:
                run_task(TaskRequest(scenario=1), "spade")
            except RuntimeError as exc:
                refused.append(str(exc))

    result = run_task(TaskRequest(scenario=1, compat="thesis", max_rounds=3), "spade", observer)
    assert result.rounds == 3 and refused and "await the coroutine instead" in refused[0]
