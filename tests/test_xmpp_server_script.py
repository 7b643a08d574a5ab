"""scripts/xmpp-server as a careless operator uses it (issue 25, 4 and 5): `stop` with a stale pid
file never signals the process that now has that pid; a restart keeps every account's password, so
that the agents still running log in again and serve the next task."""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from conftest import ROOT, AgentsProcess, free_port, momas, momas_in_process

CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")
LOGIN_DEADLINE_S = 240  # bounds a broken case only


def xmpp_server(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / "scripts" / "xmpp-server"), *args], capture_output=True, text=True, timeout=180)


@pytest.mark.parametrize("kind", ["prosody", "ejabberd"])
def test_stop_with_a_stale_pid_file_leaves_the_process_of_that_pid_alone(tmp_path, kind):
    bystander = subprocess.Popen(["sleep", "600"])
    try:
        (tmp_path / f"{kind}.pid").write_text(f"{bystander.pid}\n")  # a SIGKILLed server's file, its pid reused
        stopped = xmpp_server("stop", "--folder", str(tmp_path))
        assert stopped.returncode == 0 and stopped.stdout.strip() == "no server was running", stopped
        assert bystander.poll() is None  # not signalled
        assert xmpp_server("status", "--folder", str(tmp_path)).returncode == 1
    finally:
        bystander.kill()
        bystander.wait()


def agents_up(xmpp: dict) -> bool:
    listed = momas_in_process("agents", "--list", "--json", "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"])
    rows = json.loads(listed.stdout)["agents"] if listed.returncode == 0 else []
    return {row["agent"] for row in rows if row["up"]} >= set(CONTRACTORS)


@pytest.mark.xmpp
@pytest.mark.spade
@pytest.mark.slow
def test_a_restart_through_the_script_keeps_the_passwords_and_the_agents_log_in_again():
    folder = Path(tempfile.mkdtemp(prefix="momas-test-restart-"))
    port = free_port()
    xmpp = {"xmpp": f"localhost:{port}", "deployment": str(folder / "deployment.json")}
    agents = None
    try:
        assert xmpp_server("start", "--folder", str(folder), "--port", str(port)).returncode == 0
        assert xmpp_server("register", "joint7", "--folder", str(folder)).returncode == 0
        before = json.loads(Path(xmpp["deployment"]).read_text())["accounts"]
        agents = AgentsProcess(xmpp, CONTRACTORS)
        assert xmpp_server("stop", "--folder", str(folder)).returncode == 0
        restarted = xmpp_server("start", "--folder", str(folder), "--port", str(port))
        assert restarted.returncode == 0, restarted.stderr
        assert json.loads(Path(xmpp["deployment"]).read_text())["accounts"] == before  # joint7's too
        deadline = time.monotonic() + LOGIN_DEADLINE_S
        while not agents_up(xmpp):
            assert agents.proc.poll() is None, agents.proc.stderr.read()
            assert time.monotonic() < deadline, "the agents did not log in again"
        run = momas("run", "--scenario", "1", "--json", "--runtime", "spade", "--xmpp", xmpp["xmpp"],
                    "--deployment", xmpp["deployment"], "--remote-agents", ",".join(CONTRACTORS),
                    "--deadline-ms", "20000")
        assert run.returncode == 0, run.stderr
        direct = json.loads(momas_in_process("run", "--scenario", "1", "--json", check=True).stdout)
        spade = json.loads(run.stdout)
        assert (spade.pop("runtime"), direct.pop("runtime")) == ("spade", "direct") and spade == direct
    finally:
        if agents is not None:
            agents.stop()
        xmpp_server("stop", "--folder", str(folder))
        shutil.rmtree(folder, ignore_errors=True)
