"""The lean message path of momas's SPADE agents, through SPADE's and slixmpp's internals.

SPADE's stock path costs, per message, two asyncio tasks, a debug line, two trace entries and,
over XMPP, slixmpp's stanza plugins. `AclAgent` hands a received message straight to the
behaviours whose template matches and writes a message to another process in SPADE's wire format
itself (wire.py); `LeanMessaging` is the behaviours' side. Same routing, templates and wire
format as SPADE's. The hooks used are checked once per process (lean_check.py): the `spade` extra
pins the versions they are tested with.
"""

from __future__ import annotations

import asyncio
import logging
import secrets
from collections.abc import Callable
from xml.etree.ElementTree import Element

from spade.message import Message

from momas.acl.message import ACLMessage
from momas.runtime.spade.bridge import AclSpadeMessage, encode_content, to_spade
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.lean_check import require_lean_path
from momas.runtime.spade.login import XmppAgent
from momas.runtime.spade.wire import read_stanza, stanza_text

log = logging.getLogger("momas.runtime.spade")

_XMPP_MESSAGE, _XMPP_BODY = "{jabber:client}message", "{jabber:client}body"
_TAKEN = "{urn:momas}taken"  # what slixmpp sees of a message read here; its "in" filter drops it


def _drop_taken(stanza):
    return None if stanza.xml.tag == _TAKEN else stanza


class AclAgent(XmppAgent):
    """A SPADE agent of momas, sending momas ACL messages, with a lean message path.

    SPADE's stock path costs, per message, two asyncio tasks (dispatch, then enqueue), a debug line
    formatted whether or not debug logging is on, two entries in the agent's trace store (what
    SPADE's web view shows; momas has its sniffer instead) and, over XMPP, slixmpp's stanza
    plugins (`wire`). Here a received message goes straight into the mailbox of each behaviour whose
    template matches, and a message to another process is written in SPADE's wire format directly:
    same routing (SPADE's container), same templates, same wire format.
    """

    def __init__(self, name: str, deployment: Deployment):
        require_lean_path()  # once per process: the SPADE/slixmpp hooks used below are live
        super().__init__(name, deployment)
        self._stanza_ids = f"{name}-{secrets.token_hex(4)}-"
        self._outbox: list[str] = []  # stanzas written at the end of this turn of the event loop
        self._unsent = 0  # messages not sent since the XMPP connection went (logged once per outage)
        self._bare_jid = str(self.jid.bare)

    def dispatch(self, msg: Message) -> list:
        matched = False
        for behaviour in self.behaviours:
            if behaviour.match(msg):
                behaviour.queue.put_nowait(msg)
                matched = True
        if not matched:
            log.warning("%s: no behaviour takes a message from %s (thread %s)", self.agent_name, msg.sender, msg.thread)
        return []

    async def connect(self) -> None:
        await super().connect()
        self.client.incoming_filter = self._take_message  # slixmpp's hook for incoming XML
        self.client.add_filter("in", _drop_taken)  # before slixmpp matches its handlers

    def _take_message(self, xml: Element) -> Element:
        """Deliver a received message from its XML; slixmpp gets an element that it then drops."""
        if xml.tag == _XMPP_MESSAGE and xml.get("type") != "error" and xml.find(_XMPP_BODY) is not None:
            self.dispatch(read_stanza(xml, Message()))
            return Element(_TAKEN)
        return xml

    def _message_received(self, stanza) -> list:
        """What slixmpp still hands over: bounces (type error) of messages sent to an agent that has
        gone, not answers. A contractor that has gone is found by its deadline."""
        return []

    def xmpp_send(self, msg: Message) -> None:
        """Send `msg` to another process: its SPADE wire format, written to the XMPP stream.

        The messages an agent sends in one turn of the event loop (a round's ACCEPT, REJECTs and
        next INFORMs) go out in one write: one TCP segment, one wake-up of the server."""
        client = self.client
        if not client.is_connected() or not isinstance(msg, AclSpadeMessage):
            msg.prepare(client).send()  # slixmpp queues it until the session is up again
            return
        if not self._outbox:
            asyncio.get_running_loop().call_soon(self._flush)
        self._outbox.append(stanza_text(str(msg.to), self._bare_jid, msg.body or "", msg.thread, msg.fields,
                                        self._stanza_ids))

    def _flush(self) -> None:
        stanzas, self._outbox = self._outbox, []
        if self.client.is_connected():
            self.client.send_raw("".join(stanzas))
            self._unsent = 0
        else:  # the receivers miss their deadline, as for any message lost with a connection
            if not self._unsent:  # once per outage
                log.warning("%s: the XMPP connection is gone; messages are not sent until it is back", self.agent_name)
            self._unsent += len(stanzas)

    def local_peer(self, jid: str) -> AclAgent | None:
        """The agent at `jid` if it lives in this process on the same deployment (SPADE's container
        keys agents by address alone: two platforms of a process on servers of the same domain share
        names)."""
        container = self.container
        if not container.has_agent(jid):
            return None
        peer = container.get_agent(jid)
        return peer if getattr(peer, "deployment", None) is self.deployment else None

    async def send_acl(self, behaviour, message: ACLMessage, jids: Callable[[str], str | None]) -> None:
        """Send `message` to each of its receivers (XMPP address from `jids`); the JSON body is
        made only when a receiver lives outside this process."""
        body = None
        for receiver in message.receivers:
            jid = jids(receiver)
            if jid is None:
                continue
            if body is None and self.local_peer(jid) is None:
                body = encode_content(message)
            await behaviour.send(to_spade(message, jid, body or ""))


class LeanMessaging:
    """Behaviour mix-in of `AclAgent`'s lean path: send through SPADE's container (or `xmpp_send`),
    without trace entries; receive without an extra task when a message is waiting."""

    async def send(self, msg: Message) -> None:
        agent = self.agent
        if msg.empty_sender():
            msg.sender = agent.jid
        peer = agent.local_peer(str(msg.to))
        if peer is not None:
            peer.dispatch(msg)
        else:
            agent.xmpp_send(msg)
        msg.sent = True

    async def receive(self, timeout: float | None = None) -> Message | None:
        queue = self.queue
        if not queue.empty() or not timeout:
            return queue.get_nowait() if not queue.empty() else None
        try:
            async with asyncio.timeout(timeout):
                return await queue.get()
        except TimeoutError:
            return None
