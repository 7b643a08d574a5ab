"""An XMPP server the project starts (`runtime/spade/xmpp_server.py`) is ready only when it listens
itself: a port another program holds is a clear error, never a start that connects the agents to
that program; the embedded server of a process picks another port then; its ports are outside the
kernel's ephemeral range."""

from __future__ import annotations

import shutil
import socket
import tempfile
from pathlib import Path

import pytest

from conftest import free_port

pytestmark = pytest.mark.xmpp


@pytest.fixture
def folder():
    """A server folder outside pytest's private tmp (as root, the prosody user must reach it)."""
    path = Path(tempfile.mkdtemp(prefix="momas-test-server-"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture
def held_port():
    """A port another program listens on (this test's socket) for the test's duration."""
    with socket.socket() as holder:
        holder.bind(("127.0.0.1", free_port()))
        holder.listen()
        yield holder.getsockname()[1]


def test_a_port_another_program_listens_on_is_refused_before_the_server_starts(folder, held_port):
    from momas.runtime.spade.prosody import ProsodyServer
    from momas.runtime.spade.xmpp_server import PortInUse

    server = ProsodyServer(folder, held_port)
    with pytest.raises(PortInUse, match=f"port {held_port} on 127.0.0.1 is in use by another program"):
        server.start()
    assert server.pid() is None and not (folder / "prosody.cfg.lua").exists()


def test_a_port_taken_after_the_check_is_not_mistaken_for_the_server(folder, held_port, monkeypatch):
    """The race the check cannot close: the port is taken between the check and Prosody's bind.
    Prosody then runs on without its port, and the holder answers connections: without the
    ownership check, start() returned as if the server were up."""
    from momas.runtime.spade import xmpp_server
    from momas.runtime.spade.prosody import ProsodyServer

    checks = iter([False])  # the check before the start sees a free port; later probes are real
    monkeypatch.setattr(xmpp_server, "port_open", lambda host, port, timeout_s=0.5: next(checks, True))
    monkeypatch.setattr(xmpp_server, "START_TIMEOUT_S", 1.0)  # waited out: the server never gets its port
    server = ProsodyServer(folder, held_port)
    with pytest.raises(xmpp_server.PortInUse, match=f"port {held_port}"):
        server.start()
    assert server.pid() is None  # stopped, not left running without its port


def test_a_started_server_is_the_one_listening_on_its_port(folder):
    from momas.runtime.spade.prosody import ProsodyServer
    from momas.runtime.spade.xmpp_server import listens_on

    server = ProsodyServer(folder, free_port())
    server.start()
    try:
        assert listens_on(server.pid(), server.port)
        assert not listens_on(server.pid(), server.port + 1)
    finally:
        server.stop()


def test_the_embedded_server_takes_another_port_when_its_pick_is_taken(monkeypatch, held_port):
    from momas.runtime.spade import platform
    from momas.runtime.spade.xmpp_server import listens_on

    picks = [held_port]
    monkeypatch.setattr(platform, "free_port", lambda: picks.pop() if picks else free_port())
    embedded = platform.EmbeddedServer()
    try:
        assert embedded.server.port != held_port and listens_on(embedded.server.pid(), embedded.server.port)
        assert embedded.deployment().port == embedded.server.port
    finally:
        embedded.stop()
    assert not embedded.folder.exists()


def test_a_port_for_a_server_of_this_process_is_below_the_ephemeral_range():
    from momas.runtime.spade.xmpp_server import EPHEMERAL_RANGE_FILE, PRIVATE_PORTS_FLOOR, free_port as server_port

    ephemeral_low = int(EPHEMERAL_RANGE_FILE.read_text().split()[0])
    assert ephemeral_low > PRIVATE_PORTS_FLOOR  # this machine's range leaves room (else bind(0) is used)
    ports = {server_port() for _ in range(20)}
    assert all(PRIVATE_PORTS_FLOOR <= port < ephemeral_low for port in ports)
    assert len(ports) > 1  # at random: two processes starting at once do not try the same ports in turn


def test_a_range_with_no_free_port_is_an_error_naming_it(held_port):
    from momas.runtime.spade.xmpp_server import XmppServerError, free_port as server_port

    with pytest.raises(XmppServerError, match=f"no free port in {held_port}..{held_port}"):
        server_port(range(held_port, held_port + 1))
