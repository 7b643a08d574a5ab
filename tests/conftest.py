"""Shared fixtures: the published vectors in ../shared/vectors (read-only, beside the clone); the
markers a test gets from the fixtures it uses (registered in pyproject.toml, `make test-fast`)."""

from __future__ import annotations

import importlib.util
import inspect
import json
import os
import select
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("MOMAS_SHARED", ROOT.parent / "shared"))
VECTORS = SHARED / "vectors"

# The suite starts hundreds of Python processes (xdist workers, momas commands, agents, servers, sweep
# workers); under PYTHONDONTWRITEBYTECODE each one compiled every module it imports from source, each
# time (about 2 s of CPU for the web app and SPADE; the lock's install writes no bytecode). The tests
# let Python keep its bytecode (the gitignored __pycache__ folders) for this process and its children.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

# The suite started in the background by a shell (`make test &`, nohup, a hunt run from a script)
# inherits SIGINT ignored, and so would every momas it starts: Python keeps an ignored SIGINT, and
# the tests that send SIGINT saw exit 0. The commands the tests start get SIGINT's default.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

# A test that uses one of these fixtures (directly or through another) needs what the markers say:
# xmpp = an XMPP server (Prosody, ejabberd), spade = SPADE agents, web = the browser (Chromium),
# slow = a long run (seconds, on a 2-core machine).
FIXTURE_MARKERS = {
    "xmpp": ("xmpp", "spade"),  # test_distributed_agents: a Prosody for the module
    "ejabberd": ("xmpp", "spade"),  # test_ejabberd
    "browser": ("web",),  # test_web_e2e: Chromium through Playwright
    "report_dir": ("slow",),  # test_report: a sweep and its report, built once for the module
    "comparison": ("slow",),  # test_compare: momas compare over the thesis cases
    "small_sweep": ("slow",), "planar_sweep": ("slow",),  # test_sweep: sweeps built once for the module
}


# pybullet has no wheels past Python 3.11 (the sim extra installs it only there).
PYBULLET = importlib.util.find_spec("pybullet") is not None


def _uses_pybullet(item) -> bool:
    """A test of pybullet: parametrized with it, named for it, or importing it."""
    function = getattr(item, "function", None)
    return "pybullet" in item.nodeid or (function is not None and "import pybullet" in inspect.getsource(function))


# The seconds each test file took in a `make test` run (scripts/file-durations remakes the file).
FILE_SECONDS: dict[str, float] = json.loads((Path(__file__).parent / "baselines" / "file-durations.json").read_text())


def pytest_collection_modifyitems(items):
    """Mark every test by the fixtures it uses; SPADE agents always need an XMPP server (the spade
    runtime starts its own Prosody), so `spade` implies `xmpp`. Skip the tests of pybullet where it
    is not installed. The files in the order of their measured cost, longest first
    (FILE_SECONDS): pytest-xdist hands a worker its next file in that order, so that no long file
    is left alone at the end."""
    for item in items:
        if not PYBULLET and _uses_pybullet(item):
            item.add_marker(pytest.mark.skip(reason="pybullet is not installed (no wheels past Python 3.11)"))
        names = {name for fixture in item.fixturenames for name in FIXTURE_MARKERS.get(fixture, ())}
        if item.get_closest_marker("spade"):
            names.add("xmpp")
        for name in sorted(names - {mark.name for mark in item.iter_markers()}):
            item.add_marker(name)
    items.sort(key=lambda item: -FILE_SECONDS.get(item.nodeid.split("::", 1)[0], 0.0))  # stable: a file's own order


@pytest.fixture(autouse=True)
def _an_xmpp_server_needs_the_marker(request, monkeypatch):
    """A test not marked `xmpp` (nor `spade`) fails if it starts an XMPP server in this process, so
    that `make test-fast` (no servers) never runs it."""
    if request.node.get_closest_marker("xmpp"):
        return
    from momas.runtime.spade.xmpp_server import XmppServer

    def refuse(server):
        pytest.fail(f"{request.node.nodeid} starts {server.kind}: mark it @pytest.mark.spade (SPADE agents) "
                    "or @pytest.mark.xmpp (a server only)", pytrace=False)

    monkeypatch.setattr(XmppServer, "start", refuse)


@pytest.fixture(scope="session")
def table1() -> dict:
    return json.loads((VECTORS / "table1_scenarios.json").read_text())


def read_published_trace(path: Path) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a published trace (comment lines start with '#')."""
    lines = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
    return lines[0].split("\t"), [line.split("\t") for line in lines[1:]]


@pytest.fixture(scope="session")
def annex_b() -> tuple[list[str], list[list[str]]]:
    return read_published_trace(VECTORS / "annexB_scenario1.tsv")


TEST_PORTS_FLOOR = 20000


def free_port() -> int:
    """A TCP port of 127.0.0.1 that nothing listens on now, for a server a test starts: at random
    (the app's picker, `xmpp_server.free_port`) from TEST_PORTS_FLOOR up to the ports the app picks
    for its own servers, and below the kernel's ephemeral range (a port picked there and closed
    again can be taken as the source port of any connection, or handed to the other xdist worker's
    next bind(0), before the test's server binds it)."""
    from momas.runtime.spade.xmpp_server import PRIVATE_PORTS_FLOOR, ephemeral_ports
    from momas.runtime.spade.xmpp_server import free_port as pick

    return pick(range(TEST_PORTS_FLOOR, min(ephemeral_ports().start, PRIVATE_PORTS_FLOOR)))


def momas(*args: str, check: bool = False) -> subprocess.CompletedProcess:
    """Run the installed `momas` command line in a subprocess."""
    exe = Path(sys.executable).with_name("momas")
    return subprocess.run([str(exe), *args], capture_output=True, text=True, check=check, timeout=300)


def momas_in_process(*args: str, check: bool = False) -> subprocess.CompletedProcess:
    """`momas ARGS` through the command line's own entry point (momas.cli.main.main), in this
    process: its exit code, stdout and stderr, as `momas` gives them (check=True: an exit code not
    0 raises, as in `momas`). For every command whose process is not what a test checks (no signal,
    no kill, no SPADE agents): a subprocess would only add its start-up (about 2 s on a loaded
    2-core machine); the signal handlers and the logging the command sets are put back after it."""
    import contextlib
    import io
    import logging

    from momas.cli.interrupts import TERMINATING
    from momas.cli.main import main

    handlers = {signum: signal.getsignal(signum) for signum in (signal.SIGINT, *TERMINATING)}
    hook, levels = sys.unraisablehook, {name: logging.getLogger(name).level for name in logging.root.manager.loggerDict}
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as exc:  # argparse's refusals
                code = exc.code if isinstance(exc.code, int) else 1
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
        sys.unraisablehook = hook
        for name, level in levels.items():
            logging.getLogger(name).setLevel(level)
    done = subprocess.CompletedProcess(["momas", *args], code, out.getvalue(), err.getvalue())
    if check:
        done.check_returncode()
    return done


class AgentsProcess:
    """`momas agents --agents ...` in its own process, waited for until it serves."""

    def __init__(self, xmpp, names, *options: str):
        self.names = names
        self.proc = subprocess.Popen([str(Path(sys.executable).with_name("momas")), "agents", "--xmpp", xmpp["xmpp"], "--deployment", xmpp["deployment"],
                                      "--agents", ",".join(names), *options], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)
        ready, _, _ = select.select([self.proc.stdout], [], [], 180)  # a loaded 2-core machine is slow to import
        line = self.proc.stdout.readline() if ready else ""
        assert "serving" in line, (line, self.proc.poll())
        self.pid = self.proc.pid

    def kill(self):
        os.kill(self.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self):
        if self.proc.poll() is None:
            os.kill(self.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.kill()


def run_acting_at_round(request, round_no: int, action):
    """Run `request` on the direct runtime, calling action(supervisor) when round `round_no`'s INFORM
    goes out (before delivery); returns the supervisor and every message seen, in order."""
    from momas.acl.message import Performative
    from momas.api import build_agents, resolve
    from momas.runtime.direct import run_direct

    supervisor, contractors = build_agents(resolve(request))
    seen = []

    def observer(message):
        seen.append(message)
        if message.performative is Performative.INFORM and message.sender == supervisor.name \
                and message.content["round"] == round_no:
            action(supervisor)

    run_direct(supervisor, contractors, observer)
    return supervisor, seen
