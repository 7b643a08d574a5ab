"""The web page's simulator controls on a spade task (SPADE agents, the embedded Prosody), through
the web API: pause holds it at a round, step runs exactly one more, an operator fault breaks a part
from the next round on, the pace changes, stop ends it at its round; the result is what the same
controls give on the direct runtime (momas.api.run_task with a run control)."""

from __future__ import annotations

import pytest

from momas.api import TaskRequest
from run_control_helpers import ControlledRun
from web_helpers import client, held_at, start_task, wait_done  # noqa: F401 (client: a fixture)

pytestmark = pytest.mark.spade


def test_pause_step_fault_pace_stop_on_a_spade_task_give_the_direct_result(client):
    task_id = start_task(client, scenario=2, compat="thesis", runtime="spade", pace_rounds_per_s=20)
    answer = client.post(f"/api/tasks/{task_id}/pause")
    assert answer.status_code == 200 and answer.json()["paused"] is True  # before: 422, "available with the direct runtime only"
    paused = held_at(client, task_id)
    agents = client.get(f"/api/tasks/{task_id}/agents").json()
    assert client.get(f"/api/tasks/{task_id}").json()["round"] == paused  # held: the count cannot change
    assert client.get(f"/api/tasks/{task_id}/agents").json() == agents
    assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint9"}).status_code == 422
    assert client.post(f"/api/tasks/{task_id}/faults", json={"part": "joint3"}).status_code == 200
    assert client.post(f"/api/tasks/{task_id}/step").status_code == 200
    assert held_at(client, task_id, paused) == paused + 1  # one round, never two
    assert client.post(f"/api/tasks/{task_id}/pace", json={"rounds_per_s": 400}).json()["pace_rounds_per_s"] == 400
    assert client.post(f"/api/tasks/{task_id}/stop").status_code == 200
    status = wait_done(client, task_id)
    result = status["result"]
    assert status["status"] == "stopped" and result["rounds"] == paused + 1
    assert result["faults"]["events"] == [{"part": "joint3", "round": paused + 1, "silent": False,
                                           "source": "operator"}]
    joint3 = next(a for a in client.get(f"/api/tasks/{task_id}/agents").json() if a["name"] == "joint3")
    assert joint3["state"] == "failed"

    direct = ControlledRun(TaskRequest(scenario=2, compat="thesis"), "direct")  # the same controls, in process
    direct.step_to(paused)
    direct.control.break_part("joint3")
    direct.step()
    direct.control.stop()
    assert {**result, "runtime": "direct"} == direct.end()
    for action in ("pause", "resume", "step", "stop"):
        assert client.post(f"/api/tasks/{task_id}/{action}").status_code == 409, action
