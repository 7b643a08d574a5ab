"""Logging in to a deployment's XMPP server: a stock SPADE agent with the deployment's address,
its TLS context and the reason a login fails.

An `XmppAgent` connects to the deployment's address (HOST:PORT), not to the JID's domain (which
need not resolve), verifies the server's certificate for the domain against the deployment's CA,
and sends its stanzas without Nagle's delay. The agents of momas build on it (lean_path.py);
SPADE's own floor is measured with it as it is (floor.py).
"""

from __future__ import annotations

import socket

from spade.agent import Agent, AuthenticationFailure, DisconnectedException

from momas.errors import PlatformError
from momas.runtime.spade.deployment import Deployment


def set_tcp_nodelay(agent: Agent) -> None:
    """Send small XMPP stanzas at once: Nagle's algorithm meeting delayed ACKs costs ~40 ms a round."""
    transport = getattr(agent.client, "transport", None)
    sock = transport.get_extra_info("socket") if transport is not None else None
    if sock is not None:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


class XmppAgent(Agent):
    """A stock SPADE agent named NAME@DOMAIN of a deployment (SPADE's own floor is measured with these).

    It connects to the deployment's address (HOST:PORT), not to the JID's domain (which need not
    resolve), and verifies the server's certificate for the domain against the deployment's CA
    (`Deployment.tls_context`). A login that does not come to a session raises PlatformError
    with the reason: the certificate not verified, the password refused, the connection closed."""

    def __init__(self, name: str, deployment: Deployment):
        super().__init__(deployment.jid(name), deployment.password(name), port=deployment.port,
                         verify_security=True)
        self.agent_name = name
        self.deployment = deployment

    async def connect(self) -> None:
        await self.start(auto_register=self.deployment.register)
        set_tcp_nodelay(self)

    async def stop(self) -> None:
        """SPADE's stop, with the client's keepalive and connection attempts stopped too.

        SPADE schedules the XMPP ping (every 55 s) for the client's life, not its session's: after
        a stop the next ping goes unanswered, and its timeout (30 s) makes slixmpp log the client in
        again, a session ~85 s later that no one closes (a `momas agents` process's status check,
        logged in as the supervisor, then took the answers meant for a real supervisor)."""
        if self.client is not None:  # made by start()
            self.client["xep_0199"].disable_keepalive()
            self.client.cancel_connection_attempt()
        await super().stop()

    async def _async_connect(self) -> None:
        """SPADE's connect, to the deployment's address and with its TLS context."""
        client, deployment = self.client, self.deployment
        client.ssl_context = deployment.tls_context
        spade_connect = client.connect  # SPADE connects to the JID's domain: to the given address instead
        client.connect = lambda host=None, port=None: spade_connect(host=deployment.host, port=deployment.port)
        refused: list[str] = []

        def invalid_certificate(exc: Exception) -> None:
            trusted = "the deployment's CA" if deployment.ca_cert else "the system's trusted CAs (no ca_cert)"
            why = getattr(exc, "verify_message", None) or getattr(exc, "reason", None) or exc
            refused.append(f"refused the XMPP server at {deployment.address}: its certificate does not "
                           f"verify for {deployment.domain} against {trusted} ({why})")
            client.abort()

        client.add_event_handler("ssl_invalid_chain", invalid_certificate)
        try:
            await super()._async_connect()
        except (AuthenticationFailure, DisconnectedException) as exc:
            why = "the password was refused" if isinstance(exc, AuthenticationFailure) \
                else "the connection closed before the session started"
            raise PlatformError("xmpp", refused[0] if refused else
                                f"cannot log in to the XMPP server at {deployment.address} as {self.jid}: "
                                f"{why}") from None
