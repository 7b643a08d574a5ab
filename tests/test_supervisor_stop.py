"""Stopping a task from outside the round loop (Supervisor.request_stop)."""

from conftest import run_acting_at_round
from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, result_json
from momas.runtime.direct import run_direct


def test_stop_requested_mid_run_ends_the_task_before_the_next_round():
    supervisor, seen = run_acting_at_round(TaskRequest(scenario=2, compat="thesis"), 25,
                                           lambda supervisor: supervisor.request_stop())
    result = supervisor.result("direct")
    assert result.status == "stopped" and result.rounds == 25 and result.moves == 25
    assert seen[-1].performative is Performative.CANCEL and seen[-1].content == {"status": "stopped"}
    assert max(m.content["round"] for m in seen if m.performative is Performative.INFORM) == 25
    assert result_json(result)["status"] == "stopped"


def test_stop_before_the_start_runs_no_round():
    supervisor, contractors = build_agents(resolve(TaskRequest(scenario=1)))
    supervisor.request_stop()
    run_direct(supervisor, contractors)
    assert supervisor.status == "stopped" and supervisor.rounds == 0 and len(supervisor.trace) == 1
