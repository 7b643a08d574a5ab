"""Agents spread over processes through the project's Prosody server: same results as direct,
crash tolerance with SIGKILL, who may speak, agent status; the system agents served remotely too."""

import asyncio
import json
import logging
import math
import re
import shutil
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

import pytest

from conftest import AgentsProcess, free_port, momas, momas_in_process
from momas.acl.message import Performative
from momas.api import TaskRequest, resolve, result_json, run_task
from momas.control.moves import SUPERVISOR
from momas.runtime.options import RuntimeOptions
from momas.scenario_files import load_scenario_file
from momas.trace import trace_text

CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")
GROUPS = (("joint1", "joint2", "joint3"), ("joint4", "joint5", "joint6"), ("base",))
SYSTEM = ("target-localisation", "perception")
BLOCKED_PATH = str(resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml"))


@pytest.fixture(scope="module")
def xmpp():
    """A Prosody started for these tests (as scripts/xmpp-server does), with a rogue account too.
    Its folder is not under pytest's private tmp (the prosody user must reach it)."""
    from momas.runtime.spade.prosody import ProsodyServer
    from momas.runtime.spade.xmpp_server import DEFAULT_ACCOUNTS

    folder = Path(tempfile.mkdtemp(prefix="momas-test-xmpp-"))
    server = ProsodyServer(folder, free_port())
    server.start(watchdog=True)  # gone with its folder if pytest is killed
    try:
        deployment = server.deployment()
        for name in (*DEFAULT_ACCOUNTS, "rogue"):
            server.register(name, deployment)
        deployment.save(server.deployment_file)
        yield {"deployment": str(server.deployment_file), "xmpp": f"localhost:{server.port}"}
    finally:
        server.stop()
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="module")
def agents(xmpp):
    processes = [AgentsProcess(xmpp, group) for group in GROUPS]
    yield processes
    for process in processes:
        process.stop()


def remote_options(xmpp, deadline_ms=20_000, remote=CONTRACTORS):
    return RuntimeOptions(deadline_ms=deadline_ms, xmpp=xmpp["xmpp"], remote_agents=remote,
                          deployment=xmpp["deployment"])


def run_direct_and_remote(xmpp, task, remote, folder):
    """`momas run` of `task` on the direct runtime and on spade with `remote` in other processes:
    both JSON results (without "runtime") and the two trace files' text."""
    direct = momas_in_process("run", *task, "--json", "--trace", str(folder / "direct.tsv"), check=True)
    spade = momas("run", *task, "--json", "--trace", str(folder / "spade.tsv"), "--runtime", "spade",
                  "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"], "--deadline-ms", "20000",
                  "--remote-agents", ",".join(remote))
    assert spade.returncode == 0, spade.stderr
    a, b = json.loads(direct.stdout), json.loads(spade.stdout)
    assert (a.pop("runtime"), b.pop("runtime")) == ("direct", "spade")
    return a, b, (folder / "direct.tsv").read_text(), (folder / "spade.tsv").read_text()


def agent_list(xmpp):
    # A subprocess: it is called from an observer too, on SPADE's loop, where the command cannot run in process.
    proc = momas("agents", "--list", "--json", "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"])
    assert proc.returncode == 0, proc.stderr
    return {row["agent"]: row for row in json.loads(proc.stdout)["agents"]}


def test_supervisor_and_agents_in_four_processes_give_the_direct_result(xmpp, agents, tmp_path):
    listed = agent_list(xmpp)
    for process in agents:
        for name in process.names:
            assert listed[name]["up"] and listed[name]["pid"] == process.pid and listed[name]["doing"] == "idle"
    assert not listed["rogue"]["up"]
    task = ["--scenario", "1", "--broken-joints", "3,4", "--compat", "thesis"]
    a, b, direct_trace, spade_trace = run_direct_and_remote(xmpp, task, CONTRACTORS, tmp_path)
    assert a == b
    assert spade_trace == direct_trace


def test_a_rogue_agent_is_not_heard(xmpp, agents, caplog):
    request = TaskRequest(scenario=1, compat="thesis")
    seen = []

    def observer(message):
        seen.append(message)
        if message.performative is Performative.INFORM and message.content["round"] == 10:
            subprocess.run([sys.executable, str(Path(__file__).with_name("rogue_agent.py")), xmpp["deployment"],
                            message.conversation_id, "10", "40"], check=True, timeout=60, capture_output=True)

    with caplog.at_level(logging.WARNING, logger="momas"):
        result = run_task(request, "spade", observer, remote_options(xmpp))
    rogue = [m for m in seen if m.sender == "rogue@localhost"]
    assert len(rogue) == 31 and all(m.performative is Performative.PROPOSE for m in rogue)
    direct = run_task(request)
    a, b = result_json(result), result_json(direct)
    a.pop("runtime"), b.pop("runtime")
    assert a == b  # its f_obj 0 proposals never won
    assert sum("ignored a PROPOSE from rogue@localhost" in r.getMessage() for r in caplog.records) == 31


def test_a_killed_agent_process_is_carried_on_without_and_used_again_when_back(xmpp, agents, caplog):
    first = agents[0]
    assert first.names == ("joint1", "joint2", "joint3")
    status_during_task = {}

    def observer(message):
        if message.performative is not Performative.INFORM:
            return
        round_no = message.content["round"]
        if round_no == 8:
            status_during_task.update(agent_list(xmpp))
        elif round_no == 20:
            first.kill()
        elif round_no == 60:
            agents[0] = AgentsProcess(xmpp, first.names)

    with caplog.at_level(logging.INFO, logger="momas"):
        result = run_task(TaskRequest(scenario=2, compat="thesis", max_rounds=150), "spade", observer,
                          remote_options(xmpp, deadline_ms=1500))
    conversation = None
    for name in CONTRACTORS:
        assert status_during_task[name]["up"]
        (conversation, round_no), = status_during_task[name]["tasks"].items()
        assert round_no == 7 and status_during_task[name]["doing"] == f"serving task {conversation} round 7"
    assert result.status == "max_iterations" and result.rounds == 150
    # The trace is complete and consistent: one row per move, each a single agent's move.
    trace = result.trace
    assert [row.round for row in trace][:2] == [0, 1] and len(trace) == result.moves + 1
    for before, after in zip(trace, trace[1:]):
        changed = {i for i in range(9) if before.state_key[i] != after.state_key[i]}
        assert changed and (len(changed) == 1 or changed <= {0, 1, 2}) and after.error_mm < before.error_mm
    by_round = {row.round: row.state_key for row in trace}
    # Lost from round 20 (logged once, not again while it is down), joints 1-3 stuck until the agents
    # came back ... (whether a restarted agent misses a later deadline on a loaded machine is not asserted)
    for name in first.names:
        logged = [r.getMessage() for r in caplog.records if f"{name} did not answer round " in r.getMessage()]
        down = [line for line in logged if int(re.search(r"answer round (\d+)", line).group(1)) in range(20, 61)]
        assert name in {lost.name for lost in result.lost_agents} and len(down) == 1 and "round 20 " in down[0]
        assert any(f"{name} is back" in r.getMessage() for r in caplog.records)
    stuck = {by_round[i][3:6] for i in range(19, 60) if i in by_round}
    assert len(stuck) == 1
    # ... and used again after (joint 3 goes on rising towards the target, as in the direct run).
    later = {key[3:6] for i, key in by_round.items() if i > 60}
    assert later - stuck
    direct = run_task(TaskRequest(scenario=2, compat="thesis", max_rounds=150))
    assert {r.state_key[5] for r in direct.trace[19:60]} != {by_round[19][5]}
    assert math.isfinite(result.final.error_mm)


def test_no_server_at_the_given_address_is_one_line_and_exit_4(xmpp):

    proc = momas("run", "--scenario", "1", "--runtime", "spade", "--xmpp", f"localhost:{free_port()}",
                 "--deployment", xmpp["deployment"])
    assert proc.returncode == 4 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--xmpp" in lines[0] and "no XMPP server" in lines[0], proc.stderr


def test_the_perception_agent_feeds_a_base_agent_in_another_process(xmpp, agents):
    """Obstacles with every contractor remote: the perception agent (beside the supervisor) sends
    its readings over XMPP to the base agent's process; the result is that of the direct run."""
    request = load_scenario_file(BLOCKED_PATH)
    spade, direct = run_task(request, "spade", options=remote_options(xmpp)), run_task(request)
    a, b = result_json(spade), result_json(direct)
    assert (a.pop("runtime"), b.pop("runtime")) == ("spade", "direct")
    assert a == b and a["obstacles"]["collisions"] == 0
    assert trace_text(spade) == trace_text(direct)
    assert spade.lost_agents == []


def test_a_contractor_already_served_elsewhere_is_refused(xmpp, agents):
    proc = momas_in_process("agents", "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"], "--agents", "joint6,base")
    assert proc.returncode == 2 and proc.stdout == ""
    line, = proc.stderr.strip().splitlines()
    assert f"joint6 is already served (pid {agents[1].pid}" in line and f"base is already served (pid {agents[2].pid}" in line


# The system agents in another process (these tests come last: a system agent served remotely and
# one beside an in-process supervisor would share an account).

@pytest.fixture(scope="module")
def system_agents(xmpp, agents):
    from momas.runtime.spade.platform import shutdown

    shutdown()  # the in-process platforms of the tests above host the system agents beside their supervisor
    processes = [AgentsProcess(xmpp, SYSTEM)]
    yield processes
    for process in processes:
        process.stop()


def test_a_moving_target_from_a_target_localisation_agent_in_another_process(xmpp, agents, system_agents, tmp_path):
    task = ["--scenario", "1", "--trajectory", "circle", "--trajectory-params", "radius=150", "speed=6", "rounds=25"]
    a, b, direct_trace, spade_trace = run_direct_and_remote(xmpp, task, (*CONTRACTORS, "target-localisation"), tmp_path)
    assert a == b and a["status"] == "tracked" and a["rounds"] == 25
    assert spade_trace == direct_trace
    listed = agent_list(xmpp)
    for name in SYSTEM:  # served by that process, which End has made forget the task
        assert listed[name]["up"] and listed[name]["pid"] == system_agents[0].pid and listed[name]["doing"] == "idle"


def test_the_blocked_path_with_a_perception_agent_in_another_process(xmpp, agents, system_agents, tmp_path):
    task = ["--scenario-file", BLOCKED_PATH]
    a, b, direct_trace, spade_trace = run_direct_and_remote(xmpp, task, (*CONTRACTORS, "perception"), tmp_path)
    assert a == b and a["status"] == "reached" and a["obstacles"]["collisions"] == 0
    assert spade_trace == direct_trace


def test_remote_agents_that_the_task_does_not_have_are_one_line_and_exit_2(xmpp, system_agents):
    for task, bad in [(["--scenario", "1", "--trajectory", "line"], "perception"),
                      (["--scenario-file", BLOCKED_PATH], "target-localisation")]:
        proc = momas_in_process("run", *task, "--runtime", "spade", "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"],
                     "--remote-agents", f"joint1,{bad}")
        assert proc.returncode == 2 and proc.stdout == ""
        line, = proc.stderr.strip().splitlines()
        assert "--remote-agents" in line and f"{bad} not in the task's roster" in line, line


def restart_at(xmpp, processes, performative, kill_round, start_round):
    """An observer that kills the system agents' process when the supervisor sends round
    `kill_round`'s `performative` and serves them again from a new one at `start_round`."""
    def observer(message):
        if message.sender == "supervisor" and message.performative is performative:
            if message.content["round"] == kill_round and message.receivers[0] != "perception":
                processes[0].kill()
            if message.content["round"] == start_round and message.receivers[0] != "perception":
                processes[0] = AgentsProcess(xmpp, SYSTEM)
    return observer


def test_a_restarted_target_localisation_agent_answers_again(xmpp, agents, system_agents, caplog):
    """Killed as round 8's REQUEST goes out, served again from a new process at round 9's: round 8
    goes without a target, and every round it answers has the trajectory's target. How many rounds
    the new process misses while it starts depends on the machine's load: not asserted."""
    request = TaskRequest(scenario=1, trajectory="circle", trajectory_params={"radius": 150, "speed": 6, "rounds": 20})
    observer = restart_at(xmpp, system_agents, Performative.REQUEST, 8, 9)
    with caplog.at_level(logging.WARNING, logger="momas"):
        result = run_task(request, "spade", observer, remote_options(xmpp, 1500, (*CONTRACTORS, "target-localisation")))
    assert result.status == "tracked" and result.rounds == 20
    missed = [r.getMessage() for r in caplog.records if "target-localisation did not answer" in r.getMessage()]
    assert all("goes without a target" in line for line in missed)
    missed_rounds = [int(re.search(r"did not answer round (\d+)", line).group(1)) for line in missed]
    assert missed_rounds[:1] == [8] and 8 not in missed_rounds[1:]  # the round of the kill, logged once
    trajectory = resolve(request).trajectory
    answered = [row for row in result.trace if row.round > 8 and row.round not in missed_rounds]
    assert answered and all(row.target_mm == trajectory.target_mm(row.round) for row in answered)


def test_a_restarted_perception_agent_gets_its_terms_again(xmpp, agents, system_agents):
    """Restarted between rounds 9 and 10: round 10's INFORM (without the terms) is not understood,
    the supervisor sends the current round's INFORM again with them, and the run is the direct one.
    The supervisor does not wait for perception: on a loaded machine its NOT_UNDERSTOOD of round 10
    can arrive after round 11's INFORM went out, not understood either; each round is briefed once."""
    seen = []
    restart = restart_at(xmpp, system_agents, Performative.INFORM, 10, 10)

    def observer(message):
        seen.append(message)
        restart(message)

    request = load_scenario_file(BLOCKED_PATH)
    result = run_task(request, "spade", observer, remote_options(xmpp, 20_000, (*CONTRACTORS, "perception")))
    asked = [m for m in seen if m.sender == "perception" and m.performative is Performative.NOT_UNDERSTOOD]
    briefed = [m for m in seen if m.receivers == ("perception",) and "task" in m.content]
    asked_rounds, briefed_rounds = [m.content["round"] for m in asked], [m.content["round"] for m in briefed]
    assert {m.content["reason"] for m in asked} == {"unknown-task"}
    assert asked_rounds == list(range(10, 10 + len(asked_rounds))) and asked_rounds, asked_rounds  # until briefed
    assert briefed_rounds == sorted(set(briefed_rounds)) and briefed_rounds[0] >= 10, briefed_rounds
    assert asked_rounds[-1] <= briefed_rounds[-1]  # not asked again after its last briefing
    direct = run_task(request)
    a, b = result_json(result), result_json(direct)
    assert (a.pop("runtime"), b.pop("runtime")) == ("spade", "direct")
    assert a == b and trace_text(result) == trace_text(direct)



def test_a_stopped_agent_does_not_log_in_again_later(xmpp):
    """Issue 25, 6: the supervisor account that `momas agents` logs in as for its start-up check
    (`agent_status`) came back ~85 s later (SPADE's 55 s keepalive ping, unanswered for its 30 s
    timeout, makes slixmpp log in again) and held a supervisor session no one closed. With a
    0.2 s keepalive and timeout, a stopped agent does not try to connect again while a connected
    agent's keepalive goes round 10 times (the stray attempt came after 2)."""
    from momas.runtime.spade.lean_path import AclAgent
    from momas.runtime.spade.deployment import load_deployment
    from momas.runtime.spade.platform import SpadePlatform, run_on_loop

    deployment = load_deployment(xmpp["deployment"])
    platform = SpadePlatform(deployment, supervisor=False)

    async def connect_stop_and_watch():
        asker, control = AclAgent(SUPERVISOR, deployment), AclAgent("rogue", deployment)
        await platform._connect([asker, control])
        for agent in (asker, control):
            agent.client["xep_0199"].disable_keepalive()  # SPADE's 55 s one
            agent.client["xep_0199"].enable_keepalive(interval=0.2, timeout=0.2)
        attempts, keepalives, ten = [], [], asyncio.Event()
        asker.client.add_event_handler("connecting", attempts.append)
        ping = control.client["xep_0199"]
        keepalive = ping._keepalive

        async def counted(event=None):
            keepalives.append(event)
            if len(keepalives) >= 10:
                ten.set()
            await keepalive(event)

        ping._keepalive = counted
        await platform._stop_agents([asker])
        await ten.wait()
        await platform._stop_agents([control])
        return attempts, "Ping keepalive" in asker.client.scheduled_events

    attempts, scheduled = run_on_loop(connect_stop_and_watch())
    assert attempts == []
    assert not scheduled
