"""The spade runtime across processes through ejabberd, started and stopped by scripts/xmpp-server."""

import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT, AgentsProcess, free_port, momas, momas_in_process
from momas.runtime.spade.xmpp_server import port_open

CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")


def xmpp_server(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / "scripts" / "xmpp-server"), *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def ejabberd():
    """scripts/xmpp-server start --server ejabberd in a fresh folder (the ejabberd user must reach it)."""
    folder = Path(tempfile.mkdtemp(prefix="momas-test-ejabberd-"))
    port = free_port()
    started = xmpp_server("start", "--server", "ejabberd", "--folder", str(folder), "--port", str(port))
    assert started.returncode == 0, started.stderr
    try:
        yield {"folder": folder, "port": port, "xmpp": f"localhost:{port}",
               "deployment": str(folder / "deployment.json")}
    finally:
        xmpp_server("stop", "--folder", str(folder))
        shutil.rmtree(folder, ignore_errors=True)


def test_ejabberd_serves_the_agents_of_other_processes_with_the_direct_result(ejabberd, tmp_path):
    status = xmpp_server("status", "--folder", str(ejabberd["folder"]))
    assert status.returncode == 0 and status.stdout.startswith("ejabberd running"), status.stdout
    assert json.loads((ejabberd["folder"] / "deployment.json").read_text())["port"] == ejabberd["port"]
    agents = AgentsProcess(ejabberd, CONTRACTORS)
    try:
        task = ["--scenario", "2", "--compat", "thesis", "--max-rounds", "120"]
        direct = momas_in_process("run", *task, "--json", "--trace", str(tmp_path / "direct.tsv"), check=True)
        spade = momas("run", *task, "--json", "--trace", str(tmp_path / "spade.tsv"), "--runtime", "spade",
                      "--xmpp", ejabberd["xmpp"], "--deployment", ejabberd["deployment"],
                      "--remote-agents", ",".join(CONTRACTORS))
        assert spade.returncode == 0, spade.stderr
        a, b = json.loads(direct.stdout), json.loads(spade.stdout)
        assert (a.pop("runtime"), b.pop("runtime")) == ("direct", "spade")
        assert a == b and a["rounds"] == 120
        assert (tmp_path / "spade.tsv").read_text() == (tmp_path / "direct.tsv").read_text()
    finally:
        agents.stop()


def test_a_second_server_in_the_same_folder_is_refused_and_stop_frees_the_port(ejabberd):
    again = xmpp_server("start", "--folder", str(ejabberd["folder"]), "--port", str(free_port()))
    assert again.returncode == 1 and "ejabberd server is already running" in again.stderr, again.stderr
    assert xmpp_server("stop", "--folder", str(ejabberd["folder"])).stdout.strip() == "ejabberd stopped"
    assert not port_open("127.0.0.1", ejabberd["port"])
    assert xmpp_server("status", "--folder", str(ejabberd["folder"])).returncode == 1
