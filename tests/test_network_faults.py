"""The spade runtime when the network misbehaves (docs/failures.md): an agents process cut off for
3 s in the middle of a task (SIGSTOP/SIGCONT; its messages wait in the server and the kernel, as
behind a dead link), and the XMPP server restarted mid-task. Real Prosody servers, real `momas
agents` processes; every wait has a deadline and waits for a condition."""

import logging
import os
import re
import signal
import threading
from dataclasses import replace

import pytest

from conftest import AgentsProcess
from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, result_json, run_task
from momas.errors import PlatformError
from momas.runtime.options import RuntimeOptions
from factories import to_supervisor
from test_outcomes import CONTRACTORS, WAIT_S, Server, stderr_lines, wait_for

GROUP_A, GROUP_B = CONTRACTORS[:3], CONTRACTORS[3:]  # the multi-host rig's agents-a and agents-b
PARTITION_ROUND = 20
DEADLINE_MS = 2500  # the lost round's wait: the partition lasts at least this long


@pytest.fixture
def server():
    s = Server()
    yield s
    s.close()


class Partition:
    """An observer that cuts the agents process `pid` off (SIGSTOP) when round PARTITION_ROUND's
    INFORM goes out, and lets it go on (SIGCONT) when the next round's goes out: the supervisor has
    then decided round PARTITION_ROUND without its agents (its deadline passed). A condition of the
    protocol, not a time: with a timer, a loaded machine that sent the round late let the process
    back before the deadline, and some of its agents answered in time. It notes the round open then."""

    def __init__(self, pid: int):
        self.pid, self.round, self.resumed_in_round = pid, 0, None
        self._stopped = False

    def __call__(self, message) -> None:
        if message.performative is Performative.INFORM and message.sender == "supervisor":
            self.round = message.content["round"]
            if self.round == PARTITION_ROUND and not self._stopped:
                self._stopped = True
                os.kill(self.pid, signal.SIGSTOP)
            elif self._stopped and self.resumed_in_round is None:
                self.resumed_in_round = self.round
                os.kill(self.pid, signal.SIGCONT)

    def close(self) -> None:
        os.kill(self.pid, signal.SIGCONT)


def test_only_an_answer_to_the_open_round_shows_a_lost_agent_is_back():
    from momas.runtime.spade.initiator import _in_time

    supervisor, contractors = build_agents(resolve(TaskRequest(scenario=1)))
    messages = supervisor.start()
    for contractor in contractors:  # round 1 without joint1's answer
        if contractor.name != "joint1":
            for reply in [r for m in messages if contractor.name in m.receivers for r in contractor.handle(m)]:
                supervisor.handle(reply)
    supervisor.on_deadline()  # joint1 lost in round 1; round 2 open
    assert supervisor.call_id == "round-2" and "joint1" in supervisor.lost_now

    def answer(performative, call):
        return to_supervisor(performative, "joint1", {"round": 1}, supervisor.conversation_id, in_reply_to=call)

    assert not _in_time(answer(Performative.PROPOSE, "round-1"), supervisor)  # its backlog: still catching up
    assert not _in_time(answer(Performative.REFUSE, "round-1"), supervisor)
    assert _in_time(answer(Performative.PROPOSE, "round-2"), supervisor)
    assert _in_time(answer(Performative.REFUSE, "round-2"), supervisor)
    assert _in_time(answer(Performative.NOT_UNDERSTOOD, None), supervisor)  # restarted: it gets the CFP again
    assert not _in_time(answer(Performative.INFORM, "round-2"), supervisor)


@pytest.mark.spade
@pytest.mark.slow
def test_an_agents_process_cut_off_for_a_round_mid_task_is_lost_once_and_back(server, caplog):
    a, b = AgentsProcess(server.options, GROUP_A), AgentsProcess(server.options, GROUP_B)
    partition = Partition(a.pid)
    options = RuntimeOptions(deadline_ms=DEADLINE_MS, xmpp=server.options["xmpp"],
                             deployment=server.options["deployment"], remote_agents=CONTRACTORS)
    request = TaskRequest(scenario=2, compat="thesis")
    outcome = {}
    task = threading.Thread(target=lambda: outcome.update(result=run_task(request, "spade", partition, options)))
    try:
        with caplog.at_level(logging.INFO, logger="momas"):
            task.start()
            task.join(WAIT_S)  # nothing hangs: every wait of the runtime has a deadline
            assert not task.is_alive(), f"the task did not end within {WAIT_S:g} s (round {partition.round})"
    finally:
        partition.close()
        a.stop(), b.stop()
    result = outcome["result"]
    assert partition.resumed_in_round is not None and result.rounds > partition.resumed_in_round
    data = result_json(result)
    assert data["status"] in ("stalled", "reached") and data["degraded"] is True
    lines = [r.getMessage() for r in caplog.records]
    for name in GROUP_A:  # a missed round is no proposal; one line lost, one line back, per agent
        records = [lost for lost in data["lost_agents"] if lost["name"] == name]
        assert records == [{"name": name, "round_lost": PARTITION_ROUND, "round_back": records[0]["round_back"]}]
        assert partition.resumed_in_round <= records[0]["round_back"] < result.rounds
        lost_lines = [line for line in lines if f"{name} did not answer" in line]
        assert len(lost_lines) == 1 and f"did not answer round {PARTITION_ROUND} " in lost_lines[0], lost_lines
        assert sum(f"{name} is back" in line for line in lines) == 1


@pytest.mark.spade
@pytest.mark.slow
def test_the_xmpp_server_restarted_mid_task_breaks_it_off_in_one_line_and_the_next_task_runs(server):
    from momas.runtime.spade.platform import shutdown

    agents = AgentsProcess(server.options, CONTRACTORS)
    options = RuntimeOptions(deadline_ms=1500, xmpp=server.options["xmpp"], deployment=server.options["deployment"],
                             remote_agents=CONTRACTORS)
    under_way, outcome = threading.Event(), {}

    def observer(message):
        if message.performative is Performative.INFORM and message.content["round"] == 3:
            under_way.set()

    def first_task():
        try:
            run_task(TaskRequest(scenario=2, compat="thesis"), "spade", observer, options)
        except PlatformError as exc:
            outcome["error"] = exc

    task = threading.Thread(target=first_task)
    try:
        task.start()
        assert under_way.wait(WAIT_S), "the task did not get under way"
        server.kill()
        server.server.start(watchdog=True)  # back at once, on the same port
        task.join(WAIT_S)  # never a hang: the round's deadline ends it
        assert not task.is_alive(), "the task did not end after the server restart"
        back = stderr_lines(agents, "logged in again")  # the agents process: lost once, in again once
        assert sum("lost the XMPP server" in line for line in back) == 1 and len(back) == 2, back
        wait_for(lambda: server.sessions() == sorted(CONTRACTORS), "one session per agent after the restart")
        request = TaskRequest(scenario=1, compat="thesis")
        again = run_task(request, "spade", None, replace(options, deadline_ms=20_000))
    finally:
        agents.stop()
        shutdown()
    error = outcome["error"]  # PlatformError: one line on the command line, exit 4
    assert error.exit_code == 4 and "\n" not in str(error)
    assert re.search(r"connection to the XMPP server at localhost:\d+ was lost in round \d+", str(error)), error
    a, b = result_json(again), result_json(run_task(request))
    assert (a.pop("runtime"), b.pop("runtime")) == ("spade", "direct") and a == b
