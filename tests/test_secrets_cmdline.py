"""No XMPP password in any process's command line or environment (issue 25, 1): a poller of every
/proc/*/cmdline and /proc/*/environ, as another user (`nobody`) when the tests run as root, sees
none of the deployment's passwords while scripts/xmpp-server starts, registers, restarts and stops
a server, nor during a spade run that logs in with them."""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT, free_port, momas
from secret_poller import Poller


def xmpp_server(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / "scripts" / "xmpp-server"), *args], capture_output=True, text=True, timeout=180)


@pytest.mark.xmpp
@pytest.mark.spade
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["prosody", "ejabberd"])
def test_no_password_is_readable_in_proc_during_the_server_commands_and_a_spade_run(kind):
    folder = Path(tempfile.mkdtemp(prefix=f"momas-test-cmdline-{kind}-"))
    port = free_port()
    canary = "momas-canary-" + next(tempfile._get_candidate_names())
    try:
        with Poller() as poller:
            witness = subprocess.Popen(["sh", "-c", f"sleep 600; : {canary}"])  # the poller must see this one
            try:
                started = xmpp_server("start", "--server", kind, "--folder", str(folder), "--port", str(port))
                assert started.returncode == 0, started.stderr
                assert xmpp_server("register", "joint7", "--folder", str(folder)).returncode == 0
                deployment = str(folder / "deployment.json")
                run = momas("run", "--scenario", "1", "--max-iterations", "5", "--json", "--runtime", "spade",
                            "--xmpp", f"localhost:{port}",
                            "--deployment", deployment, "--deadline-ms", "20000")
                assert run.returncode == 0, run.stderr
                passwords = list(json.loads(Path(deployment).read_text())["accounts"].values())
                assert xmpp_server("stop", "--folder", str(folder)).returncode == 0
                restarted = xmpp_server("start", "--server", kind, "--folder", str(folder), "--port", str(port))
                assert restarted.returncode == 0, restarted.stderr
                passwords += json.loads(Path(deployment).read_text())["accounts"].values()
            finally:
                xmpp_server("stop", "--folder", str(folder))
                witness.kill()
                witness.wait()
        assert poller.found([canary]) == [canary]  # the poller did read the command lines
        assert len(passwords) >= 11 and poller.found(passwords) == []
    finally:
        shutil.rmtree(folder, ignore_errors=True)
