"""Honest outcomes: lost agents in the result (name, round lost, round back) and the `degraded`
flag; a degraded run's exit code (5, 0 with --accept-degraded); the XMPP server killed during a
task is a platform failure (exit 4, one line). With real Prosody servers and `momas agents`
processes; the tests wait for conditions, never for times."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from conftest import AgentsProcess, free_port, momas, momas_in_process
from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve
from momas.present.summary import result_summary
from momas.result import result_json
from momas.runtime.direct import run_direct
from momas.runtime.spade.prosody import ProsodyServer
from momas.runtime.spade.xmpp_server import DEFAULT_ACCOUNTS

CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")
WAIT_S = 120.0  # the longest any condition below is waited for before the test fails


class SilentInRounds:
    """A contractor that keeps its state but does not answer in `rounds` (its process was away)."""

    def __init__(self, agent, rounds):
        self.agent, self.name, self.rounds = agent, agent.name, rounds

    def handle(self, message):
        replies = self.agent.handle(message)
        return [] if message.content.get("round") in self.rounds else replies


def run_with_silent(name, rounds, max_rounds=20):
    supervisor, agents = build_agents(resolve(TaskRequest(scenario=1, step_policy="fixed", max_rounds=max_rounds)))
    agents = [SilentInRounds(a, rounds) if a.name == name else a for a in agents]
    run_direct(supervisor, agents)
    return supervisor.result("direct")


def test_a_contractor_lost_and_back_is_in_the_json_with_both_rounds():
    result = run_with_silent("joint2", range(3, 6))
    data = result_json(result)
    assert data["lost_agents"] == [{"name": "joint2", "round_lost": 3, "round_back": 6}]
    assert data["degraded"] is True
    summary = result_summary(result, data)
    assert "joint2 from round 3 (back in round 6)" in summary and "degraded" in summary


def test_a_contractor_lost_twice_has_two_records_and_one_never_back():
    data = result_json(run_with_silent("base", {2, 5, 6, *range(9, 100)}))
    assert data["lost_agents"] == [{"name": "base", "round_lost": 2, "round_back": 3},
                                   {"name": "base", "round_lost": 5, "round_back": 7},
                                   {"name": "base", "round_lost": 9, "round_back": None}]
    assert "never back" in result_summary(run_with_silent("base", range(9, 100)))


def test_a_full_roster_run_is_not_degraded():
    data = result_json(run_with_silent("joint1", ()))
    assert data["lost_agents"] == [] and data["degraded"] is False
    assert "degraded" not in result_summary(run_with_silent("joint1", ()))


# With real servers ---------------------------------------------------------------------------------

class Server:
    """A Prosody of its own (these tests kill it), with the default accounts and a deployment file.
    Its folder is not under pytest's private tmp (the prosody user must reach it)."""

    def __init__(self):
        self.folder = Path(tempfile.mkdtemp(prefix="momas-test-outcomes-"))
        self.server = ProsodyServer(self.folder, free_port())
        self.server.start(watchdog=True)
        deployment = self.server.deployment()
        for name in DEFAULT_ACCOUNTS:
            self.server.register(name, deployment)
        deployment.save(self.server.deployment_file)
        self.options = {"deployment": str(self.server.deployment_file), "xmpp": f"localhost:{self.server.port}"}
        self.args = ("--xmpp", self.options["xmpp"], "--deployment", self.options["deployment"])

    def sessions(self) -> list[str]:
        """The accounts of the client sessions open now, from Prosody's log since it last started
        (one per session)."""
        names, log = {}, (self.folder / "prosody.log").read_text().rsplit("Prosody is using the", 1)[-1]
        for session, event, name in re.findall(r"(c2s\w+)\s+info\s+(Authenticated as (\S+)@|Client disconnected)", log):
            if name:
                names[session] = name
            else:
                names.pop(session, None)
        return sorted(names.values())

    def kill(self) -> None:
        """SIGKILL the server and wait until it is gone (reaped: a child of this process)."""
        pid = self.server.pid()
        os.kill(pid, signal.SIGKILL)
        try:
            os.waitpid(pid, 0)
        except ChildProcessError:  # not our child: wait_for below sees it gone
            pass
        wait_for(lambda: self.server.pid() is None, "the killed server to be gone")

    def close(self) -> None:
        self.server.stop()
        shutil.rmtree(self.folder, ignore_errors=True)


@pytest.fixture
def server():
    s = Server()
    yield s
    s.close()


def wait_for(condition, what):
    deadline = time.monotonic() + WAIT_S
    while not (value := condition()):
        assert time.monotonic() < deadline, f"gave up waiting for {what}"
        time.sleep(0.1)
    return value


@pytest.mark.spade
def test_every_remote_agent_down_is_degraded_and_exits_5(server):
    task = ("run", "--scenario", "1", "--runtime", "spade", *server.args, "--deadline-ms", "300",
            "--remote-agents", ",".join(CONTRACTORS), "--json")
    proc = momas(*task)
    assert proc.returncode == 5, proc.stderr
    data = json.loads(proc.stdout)
    assert data["status"] == "stalled" and data["moves"] == 0 and data["degraded"] is True
    assert data["lost_agents"] == [{"name": n, "round_lost": 1, "round_back": None} for n in CONTRACTORS]
    accepted = momas(*task, "--accept-degraded")
    assert accepted.returncode == 0 and json.loads(accepted.stdout)["degraded"] is True


@pytest.mark.spade
def test_the_xmpp_server_killed_during_a_task_exits_4_with_one_line(server):
    agents = AgentsProcess(server.options, CONTRACTORS)
    run = subprocess.Popen([str(Path(sys.executable).with_name("momas")), "run", "--scenario", "2",
                            "--steps", "0.01,0.05,0.01", "--step-policy", "fixed", "--runtime", "spade", *server.args,
                            "--deadline-ms", "1500", "--remote-agents", ",".join(CONTRACTORS), "--json"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        def serving():
            listed = momas_in_process("agents", "--list", "--json", *server.args)
            rows = json.loads(listed.stdout)["agents"] if listed.returncode == 0 else []
            return any(row["doing"].startswith("serving task") for row in rows if row["up"])

        wait_for(serving, "the agents to serve the task")
        server.kill()
        out, err = run.communicate(timeout=WAIT_S)
    finally:
        run.kill() if run.poll() is None else None
        agents.stop()
    assert run.returncode == 4 and out == "", (run.returncode, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert "connection to the XMPP server" in line and "was lost in round" in line, line


# `momas agents` when the server goes away ------------------------------------------------------------

def stderr_lines(process: AgentsProcess, until: str) -> list[str]:
    """The agents process's stderr lines up to the first one containing `until` (blocks until then)."""
    lines = []
    while until not in (lines[-1] if lines else ""):
        line = process.proc.stderr.readline()
        assert line, f"the agents process ended before saying {until!r}: {lines}"
        lines.append(line)
    return lines


@pytest.mark.spade
def test_agents_log_in_again_when_the_server_is_back(server):
    agents = AgentsProcess(server.options, CONTRACTORS)
    try:  # one session per agent served, none under another name (the check at start is closed)
        wait_for(lambda: server.sessions() == sorted(CONTRACTORS), "one session per agent")
        server.kill()
        lost = stderr_lines(agents, "lost the XMPP server")
        server.server.start(watchdog=True)
        back = stderr_lines(agents, "logged in again")
        assert len(lost) == 1 and len(back) == 1, (lost, back)  # one line each, nothing per message
        wait_for(lambda: server.sessions() == sorted(CONTRACTORS), "one session per agent after the restart")
        task = ("--scenario", "1", "--compat", "thesis", "--json")
        remote = momas("run", *task, "--runtime", "spade", *server.args, "--deadline-ms", "20000",
                       "--remote-agents", ",".join(CONTRACTORS))
        assert remote.returncode == 0, remote.stderr
        a, b = json.loads(remote.stdout), json.loads(momas_in_process("run", *task, check=True).stdout)
        assert (a.pop("runtime"), b.pop("runtime")) == ("spade", "direct") and a == b
        wait_for(lambda: server.sessions() == sorted(CONTRACTORS), "the run's supervisor session closed")
    finally:
        agents.stop()


@pytest.mark.spade
def test_agents_end_with_one_line_after_the_server_timeout(server):
    agents = AgentsProcess(server.options, ("joint1",), "--server-timeout-s", "2")
    server.kill()
    agents.proc.wait(timeout=WAIT_S)
    err = agents.proc.stderr.read().strip().splitlines()
    assert agents.proc.returncode == 4
    assert "lost the XMPP server" in err[0] and len(err) == 2, err
    assert "no XMPP server at" in err[1] and "for 2 s; giving up" in err[1], err


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_server_timeout_not_above_0_is_one_line_and_exit_2(value):
    proc = momas_in_process("agents", "--agents", "joint1", "--server-timeout-s", value)
    assert proc.returncode == 2 and proc.stdout == ""
    line, = proc.stderr.strip().splitlines()
    assert line.startswith("momas agents: error: --server-timeout-s: must be > 0 (s)"), line
