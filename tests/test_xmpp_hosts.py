"""Agents on other hosts than the XMPP server's: they connect to the address given (the XMPP domain
need not resolve), verify the server's certificate against the deployment's CA (a server whose
certificate does not verify is refused: one line, exit 4), and each host holds only its own
accounts (per-host credentials files, 0600)."""

import contextlib
import io
import json
import shutil
import socket
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT, AgentsProcess, free_port, momas, momas_in_process
from momas.errors import InvalidInput
from momas.runtime.options import RuntimeOptions
from momas.runtime.spade.certificates import make_ca
from momas.runtime.spade.credentials import accounts_by_host
from momas.runtime.spade.deployment import Deployment, read_deployment
from momas.runtime.spade.prosody import ProsodyServer
from momas.runtime.spade.servers import main
from momas.runtime.spade.xmpp_server import DEFAULT_ACCOUNTS

UNRESOLVABLE_DOMAIN = "momas.test"  # RFC 6761: a name reserved for tests, never in the DNS
CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")
HOSTS = {"agents": CONTRACTORS, "supervisor": ("supervisor",)}


def credentials(folder: Path, out: Path, *hosts: str) -> tuple[int, str]:
    """scripts/xmpp-server credentials (its main, in this process): exit code and stderr."""
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
        code = main(["credentials", "--folder", str(folder), *(a for host in hosts for a in ("--host", host)),
                     "--out", str(out)])
    return code, stderr.getvalue()


def mode(path: Path) -> int:
    return path.stat().st_mode & 0o777


@pytest.fixture(scope="module")
def server():
    """A Prosody for the domain momas.test (which does not resolve) on 127.0.0.1, its accounts in
    var-like folder's deployment.json, and per-host credentials files made from it."""
    folder = Path(tempfile.mkdtemp(prefix="momas-test-hosts-"))
    server = ProsodyServer(folder, free_port(), domain=UNRESOLVABLE_DOMAIN)
    server.start(watchdog=True)  # gone with its folder if pytest is killed
    try:
        deployment = server.deployment()
        for name in DEFAULT_ACCOUNTS:
            server.register(name, deployment)
        deployment.save(server.deployment_file)
        made = subprocess.run([str(ROOT / "scripts" / "xmpp-server"), "credentials", "--folder", str(folder),
                               *(a for h, n in HOSTS.items() for a in ("--host", f"{h}={','.join(n)}")),
                               "--out", str(folder / "hosts")], capture_output=True, text=True, timeout=60)
        assert made.returncode == 0, made.stderr
        yield {"folder": folder, "xmpp": f"127.0.0.1:{server.port}", "deployment": str(server.deployment_file),
               "hosts": folder / "hosts"}
    finally:
        server.stop()
        shutil.rmtree(folder, ignore_errors=True)


def test_the_domain_does_not_resolve_here():
    with pytest.raises(socket.gaierror):
        socket.getaddrinfo(UNRESOLVABLE_DOMAIN, 5222)


@pytest.mark.spade
def test_agents_on_two_hosts_with_their_own_credentials_give_the_direct_result(server):
    """The contractors served from the `agents` host's credentials file, the supervisor from its own,
    both connecting to 127.0.0.1 for the domain momas.test: scenario 1 as on the direct runtime."""
    hosts = server["hosts"]
    agents = AgentsProcess({"xmpp": server["xmpp"], "deployment": str(hosts / "agents.credentials.json")}, CONTRACTORS)
    try:
        spade = momas("run", "--scenario", "1", "--json", "--runtime", "spade", "--xmpp", server["xmpp"],
                      "--deployment", str(hosts / "supervisor.credentials.json"), "--deadline-ms", "20000",
                      "--remote-agents", ",".join(CONTRACTORS))
    finally:
        agents.stop()
    direct = momas_in_process("run", "--scenario", "1", "--json", check=True)
    assert spade.returncode == 0, spade.stderr
    a, b = json.loads(direct.stdout), json.loads(spade.stdout)
    assert (a.pop("runtime"), b.pop("runtime")) == ("direct", "spade")
    assert a == b


@pytest.mark.spade
@pytest.mark.parametrize("trust, command", [
    ("another CA", ("run", "--scenario", "1", "--runtime", "spade")),
    ("no ca_cert", ("agents", "--agents", "joint1", "--server-timeout-s", "5")),
])
def test_a_server_whose_certificate_does_not_verify_is_refused_with_one_line_and_exit_4(server, tmp_path, trust,
                                                                                        command):
    """The deployment trusts another CA (or, without ca_cert, the system's CAs): `momas run` and
    `momas agents` refuse the server, naming its address and why, with exit code 4."""
    deployment = read_deployment(Path(server["deployment"]))
    if trust == "another CA":
        make_ca(tmp_path / "other-ca.crt", tmp_path / "other-ca.key")
        deployment.ca_cert = (tmp_path / "other-ca.crt").read_text()
    else:
        deployment.ca_cert = None
    deployment.save(tmp_path / "deployment.json")
    proc = momas(*command, "--xmpp", server["xmpp"], "--deployment", str(tmp_path / "deployment.json"))
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 4 and proc.stdout == "", proc.stderr
    assert len(lines) == 1 and f"refused the XMPP server at {server['xmpp']}" in lines[0], proc.stderr
    assert f"does not verify for {UNRESOLVABLE_DOMAIN}" in lines[0]
    assert "unable to get local issuer certificate" in lines[0], lines[0]


@pytest.mark.xmpp
def test_an_account_that_a_host_does_not_hold_is_one_line(server):
    """The supervisor's host holds no contractor's password: running the contractors there is
    refused before anything logs in."""
    from momas.runtime.spade.platform import platform_for

    options = RuntimeOptions(xmpp=server["xmpp"], deployment=str(server["hosts"] / "supervisor.credentials.json"))
    with pytest.raises(InvalidInput, match=r"supervisor\.credentials\.json holds no account for agent 'joint1'"):
        platform_for(options, CONTRACTORS)


def test_per_host_credentials_files_hold_exactly_their_accounts_and_are_0600(tmp_path):
    everyone = {name: f"password-of-{name}" for name in DEFAULT_ACCOUNTS}
    Deployment("momas.test", "10.0.0.1", 5222, everyone, ca_cert=None).save(tmp_path / "deployment.json")
    hosts = {"agents-a": ("joint1", "joint2", "joint3"),
             "agents-b": ("joint4", "joint5", "joint6", "base", "target-localisation", "perception"),
             "supervisor": ("supervisor",)}
    code, stderr = credentials(tmp_path, tmp_path / "out", *(f"{h}={','.join(n)}" for h, n in hosts.items()))
    assert code == 0, stderr
    out = tmp_path / "out"
    assert mode(out) == 0o700
    assert sorted(p.name for p in out.iterdir()) == [f"{h}.credentials.json" for h in sorted(hosts)]
    for host, names in hosts.items():
        path = out / f"{host}.credentials.json"
        assert mode(path) == 0o600
        data = json.loads(path.read_text())
        assert data["accounts"] == {name: everyone[name] for name in names}
        assert (data["domain"], data["host"], data["port"]) == ("momas.test", "10.0.0.1", 5222)
        others = [pw for name, pw in everyone.items() if name not in names]
        assert not [pw for pw in others if pw in path.read_text()]
    assert accounts_by_host(out) == {host: sorted(names) for host, names in hosts.items()}


@pytest.mark.parametrize("hosts, message", [
    (("a=joint1", "b=joint1"), "joint1 is given to both a and b"),
    (("a=joint1,joint9",), "holds no account for agent 'joint9'"),
    (("a b=joint1",), "expected HOST=NAME[,NAME...]"),
    (("a=",), "expected HOST=NAME[,NAME...]"),
])
def test_bad_credentials_requests_are_one_line_and_write_nothing(tmp_path, hosts, message):
    Deployment("momas.test", "10.0.0.1", 5222, {"joint1": "pw", "supervisor": "pw2"}).save(tmp_path / "deployment.json")
    code, stderr = credentials(tmp_path, tmp_path / "out", *hosts)
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0], stderr
    assert not (tmp_path / "out").exists()
