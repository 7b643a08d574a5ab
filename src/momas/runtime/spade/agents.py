"""The SPADE agents of momas: contractor hosts and the supervisor, wrapping the control objects.

A contractor host is the SPADE agent of one contractor name (joint1..jointn, base). It serves any
number of tasks over time, one `ContractorAgent` per conversation, built from the terms carried
by the task's round-1 CFP (`control.contract_terms`): an agent in another process needs nothing
else. It obeys only the deployment's supervisor account, answers QUERY_REF with what it is doing,
and answers NOT_UNDERSTOOD to a later round of a task it does not know (it was restarted): the
supervisor then sends it the task's CFP again. A system agent (target localisation, perception) is
hosted the same way, in the supervisor's process or in another one, with a `SystemDesk` that builds
its agent object from the terms of the supervisor's messages (`control.system_agents`); the base
host also accepts the perception agent's INFORMs.

The supervisor agent runs a `Supervisor` per task (one behaviour per conversation) like JADE's
ContractNetInitiator: it sends the round's messages, collects the answers until every contractor
has answered or the reply-by deadline passes, then calls `on_deadline`; with a moving target it
first waits for the target-localisation agent's INFORM (the supervisor's phase AWAITING_TARGET,
with a deadline of its own). The round's state is the supervisor's `phase`. A contractor
that misses a deadline is lost (logged once): the supervisor invites it every round but no longer
waits for it, until a message from it shows it is back. Senders are named from their authenticated XMPP
address: an answer from outside the task's roster is ignored and logged.
"""

from __future__ import annotations

import asyncio
import logging
import os
import secrets
import socket
from collections.abc import Callable
from xml.etree.ElementTree import Element

from spade.agent import Agent, AuthenticationFailure, DisconnectedException
from spade.behaviour import CyclicBehaviour, OneShotBehaviour
from spade.message import Message
from spade.template import Template

from momas.acl.message import ACLMessage, Performative
from momas.control.contract_terms import KinematicsPool, contractor_from_terms
from momas.control.moves import BASE_AGENT, SUPERVISOR
from momas.control.system_agents import PERCEPTION, TARGET_LOCALISATION, system_agent_from_terms
from momas.control.round_phase import RoundPhase
from momas.control.supervisor import Supervisor
from momas.errors import InvalidInput, PlatformError
from momas.runtime.spade.bridge import AclSpadeMessage, encode_content, from_spade, to_spade
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.lean_check import require_lean_path
from momas.runtime.spade.wire import read_stanza, stanza_text

log = logging.getLogger("momas.runtime.spade")

_INFORM, _CFP, _CANCEL = Performative.INFORM, Performative.CFP, Performative.CANCEL
_ANSWERS = (Performative.PROPOSE, Performative.REFUSE)
IDLE_RECEIVE_S = 3600.0


def set_tcp_nodelay(agent: Agent) -> None:
    """Send small XMPP stanzas at once: Nagle's algorithm meeting delayed ACKs costs ~40 ms a round."""
    transport = getattr(agent.client, "transport", None)
    sock = transport.get_extra_info("socket") if transport is not None else None
    if sock is not None:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


_XMPP_MESSAGE, _XMPP_BODY = "{jabber:client}message", "{jabber:client}body"
_TAKEN = "{urn:momas}taken"  # what slixmpp sees of a message read here; its "in" filter drops it


def _drop_taken(stanza):
    return None if stanza.xml.tag == _TAKEN else stanza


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


def unknown_task(name: str, message: ACLMessage) -> ACLMessage:
    """`name`'s NOT_UNDERSTOOD to the supervisor's `message` of a later round of a task it does not
    know (it was restarted): the supervisor then sends it the task's terms again."""
    return ACLMessage(Performative.NOT_UNDERSTOOD, name, (SUPERVISOR,), message.conversation_id,
                      {"round": message.content["round"], "reason": "unknown-task"}, in_reply_to=message.reply_with)


class TaskDesk:
    """One agent object per conversation: opened from a message's terms (`_open`), forgotten at End."""

    def __init__(self, name: str):
        self.name = name
        self.tasks: dict = {}  # conversation id -> the agent object

    def deliver(self, message: ACLMessage) -> list[ACLMessage]:
        conversation = message.conversation_id
        agent = self.tasks.get(conversation)
        if agent is None:
            agent = self._open(message)
            if agent is None:
                return self._unknown(message)
        self._seen(message)
        replies = agent.handle(message)
        if agent.ended:
            self._forget(conversation)
        return replies

    def _seen(self, message: ACLMessage) -> None:
        """A message of a task being served, before the agent handles it."""

    def _forget(self, conversation: str) -> None:
        del self.tasks[conversation]


class ContractorDesk(TaskDesk):
    """The contractor `name` of this process for every task it serves (no I/O: testable alone)."""

    def __init__(self, name: str, pool: KinematicsPool):
        super().__init__(name)
        self.pool = pool
        self.rounds: dict[str, int] = {}  # conversation id -> last round informed
        self._early: dict[str, list[ACLMessage]] = {}  # INFORMs of a task whose CFP has not come yet

    def _seen(self, message: ACLMessage) -> None:
        if message.performative is _INFORM:
            self.rounds[message.conversation_id] = message.content["round"]

    def _forget(self, conversation: str) -> None:
        super()._forget(conversation)
        self.rounds.pop(conversation, None)

    def _open(self, message: ACLMessage):
        if message.performative is not _CFP or "task" not in message.content:
            return None
        try:
            agent = contractor_from_terms(self.name, message.content["task"], self.pool)
        except (ValueError, KeyError, TypeError) as exc:
            log.warning("%s: cannot serve task %s: %s", self.name, message.conversation_id, exc)
            return None
        conversation = message.conversation_id
        self.tasks[conversation] = agent
        for early in self._early.pop(conversation, ()):
            self.rounds[conversation] = early.content["round"]
            agent.handle(early)
        return agent

    def _unknown(self, message: ACLMessage) -> list[ACLMessage]:
        conversation = message.conversation_id
        if message.performative is _CANCEL:
            self._early.pop(conversation, None)
        elif message.performative is _INFORM:
            round_no = message.content.get("round", 1)
            early = [m for m in self._early.get(conversation, ()) if m.content.get("round", 1) >= round_no]
            self._early[conversation] = [*early, message]  # the latest round's (supervisor, perception)
            if round_no > 1 and message.sender == SUPERVISOR:  # the round-1 CFP went to an earlier life of this agent
                return [unknown_task(self.name, message)]
        return []

    def status(self) -> dict:
        """What this contractor is doing: idle, or the tasks it serves and their rounds."""
        doing = ", ".join(f"serving task {c} round {r}" for c, r in self.rounds.items()) or "idle"
        return {"agent": self.name, "host": socket.gethostname(), "pid": os.getpid(),
                "tasks": dict(self.rounds), "doing": doing}


class SystemDesk(TaskDesk):
    """The system agent `name` (target localisation, perception) of this process for every task it
    serves: one agent object per conversation (TargetLocalisationAgent, PerceptionAgent), built from
    the terms ("task") of the supervisor's first message to it (`control.system_agents`), forgotten
    at End (no I/O: testable alone)."""

    def _open(self, message: ACLMessage):
        terms = message.content.get("task")
        if terms is None or message.performative is _CANCEL:
            return None
        try:
            agent = system_agent_from_terms(self.name, terms)
        except (ValueError, KeyError, TypeError, InvalidInput) as exc:
            log.warning("%s: cannot serve task %s: %s", self.name, message.conversation_id, exc)
            return None
        self.tasks[message.conversation_id] = agent
        return agent

    def _unknown(self, message: ACLMessage) -> list[ACLMessage]:
        """A later round of a task this agent does not know (it was restarted): say so, and the
        supervisor sends the terms again (only perception has them in round 1 alone)."""
        if message.performative is _INFORM and message.content.get("round", 1) > 1:
            return [unknown_task(self.name, message)]
        return []

    def status(self) -> dict:
        doing = ", ".join(f"serving task {c}" for c in self.tasks) or "idle"
        return {"agent": self.name, "host": socket.gethostname(), "pid": os.getpid(),
                "tasks": {c: None for c in self.tasks}, "doing": doing}


class ContractorHost(AclAgent):
    """The SPADE agent of one contractor name, or of a system agent (`desk`: a SystemDesk).

    It obeys the deployment's supervisor; the base also listens to the perception agent."""

    def __init__(self, name: str, deployment: Deployment, pool: KinematicsPool,
                 desk: SystemDesk | None = None):
        super().__init__(name, deployment)
        self.desk = desk or ContractorDesk(name, pool)
        self.supervisor_jid = deployment.jid(SUPERVISOR)
        self.peers = {self.supervisor_jid: SUPERVISOR}  # bare address -> agent name
        if name == BASE_AGENT:
            self.peers[deployment.jid(PERCEPTION)] = PERCEPTION
        self.supervisor_of: dict[str, str] = {}  # conversation id -> the supervisor's full address
        self._warned: set[str] = set()

    def address(self, conversation: str, name: str) -> str:
        """Where to send to agent `name` in `conversation`: the task's supervisor (its full address,
        as several may share the account), or NAME@DOMAIN."""
        return self.supervisor_of.get(conversation, self.supervisor_jid) if name == SUPERVISOR \
            else self.deployment.jid(name)

    async def setup(self) -> None:
        self.add_behaviour(ServeTasks())


class ServeTasks(LeanMessaging, CyclicBehaviour):
    """Receive the supervisor's messages, let the contractor answer, send its replies."""

    async def run(self) -> None:
        message = await self.receive(timeout=IDLE_RECEIVE_S)
        if message is None:
            return
        host: ContractorHost = self.agent
        sender = message.sender
        peer = host.peers.get(sender.bare)
        if peer is None:
            if sender.bare not in host._warned:
                host._warned.add(sender.bare)
                log.warning("%s: ignoring messages from %s (not the supervisor)", host.agent_name, sender.bare)
            return
        acl = from_spade(message, peer, host.agent_name)
        if acl is None:
            return
        conversation = acl.conversation_id
        if peer == SUPERVISOR:
            host.supervisor_of[conversation] = str(sender)
        if acl.performative is Performative.QUERY_REF:
            replies = [ACLMessage(Performative.INFORM, host.agent_name, (SUPERVISOR,), conversation,
                                  host.desk.status(), in_reply_to=acl.reply_with)]
        else:
            replies = host.desk.deliver(acl)
        for reply in replies:
            await host.send_acl(self, reply, lambda name: host.address(conversation, name))
        if acl.performative is _CANCEL:
            host.supervisor_of.pop(conversation, None)


class SupervisorHost(AclAgent):
    """The SPADE agent of the supervisor: one `RunTask` behaviour per task.

    A message goes to its task's behaviour by its thread (the conversation id) through a dict, not
    by matching it against every behaviour's template in turn: with N tasks at once, that costs N
    matches a message (docs/performance.md, "Load"). The routing is the same: each RunTask's
    template is its thread."""

    def __init__(self, deployment: Deployment):
        super().__init__(SUPERVISOR, deployment)
        self._tasks: dict[str, RunTask] = {}  # conversation id -> its running behaviour

    def dispatch(self, msg: Message) -> list:
        behaviour = self._tasks.get(msg.thread)
        if behaviour is None:
            return super().dispatch(msg)
        behaviour.queue.put_nowait(msg)
        return []

    async def run_task(self, supervisor: Supervisor, deadline_s: float,
                       observer: Callable[[ACLMessage], None] | None) -> None:
        behaviour = RunTask(supervisor, deadline_s, observer)
        conversation = supervisor.conversation_id
        self.add_behaviour(behaviour, Template(thread=conversation))
        self._tasks[conversation] = behaviour
        try:
            await behaviour.join()
        finally:
            self._tasks.pop(conversation, None)
        if behaviour.error is not None:
            raise behaviour.error


def _in_time(acl: ACLMessage, supervisor: Supervisor) -> bool:
    """A message from a lost contractor that shows it is back in time: an answer to the open
    round's call, or a NOT_UNDERSTOOD (it was restarted). An answer to an earlier round is not: a
    process that was stopped or cut off answers its backlog first, and waiting for it again then
    would lose it a second time (a partition: docs/failures.md)."""
    if acl.performative is Performative.NOT_UNDERSTOOD:
        return True
    return acl.performative in _ANSWERS and acl.in_reply_to == supervisor.call_id


class RunTask(LeanMessaging, OneShotBehaviour):
    """JADE's ContractNetInitiator for one task: rounds until the supervisor finishes.

    The round's state is the supervisor's (`phase`, `call_id`, `answered`): this behaviour only
    adds the clock (the reply-by deadline of each phase) and the network (lost and restarted
    agents)."""

    def __init__(self, supervisor: Supervisor, deadline_s: float, observer):
        super().__init__()
        self.supervisor = supervisor
        self.deadline_s = deadline_s
        self.observer = observer
        self.error: BaseException | None = None
        self._full_jids: dict[str, str] = {}  # contractor in another process -> its full XMPP address
        self._deadline = 0.0
        self._timed: tuple[int, RoundPhase] = (0, RoundPhase.IDLE)  # the (round, phase) the deadline is for
        self._cfp: ACLMessage | None = None
        self._inform: ACLMessage | None = None  # the current round's INFORM
        self._briefed: ACLMessage | None = None  # the INFORM last sent again to perception with its terms

    async def run(self) -> None:
        try:
            await self._run_task()
        except Exception as exc:  # reported to the caller by SupervisorHost.run_task
            self.error = exc

    async def _run_task(self) -> None:
        supervisor, host = self.supervisor, self.agent
        loop = asyncio.get_running_loop()
        names = {host.deployment.jid(name): name for name in (*supervisor.roster, TARGET_LOCALISATION, PERCEPTION)}
        roster = frozenset(supervisor.roster)
        observer = self.observer
        await self._send(supervisor.start())
        while not supervisor.finished:
            if not supervisor.phase.open:
                raise RuntimeError(f"the supervisor neither finished nor opened a round (phase {supervisor.phase.value})")
            # Past the deadline, the answers already received still count (a flood of late ones,
            # from an agent back from a partition, must not make the others miss it).
            message = await self.receive(timeout=max(self._deadline - loop.time(), 0.0))
            if message is None:
                if loop.time() >= self._deadline:
                    await self._deadline_passed()
                continue
            sender = message.sender.bare
            acl = from_spade(message, names.get(sender, sender), SUPERVISOR)
            if acl is None:
                continue
            if observer is not None:
                observer(acl)
            name = acl.sender
            if name == TARGET_LOCALISATION:  # the round's target: the supervisor opens the call
                await self._send(supervisor.handle(acl))
                continue
            if name == PERCEPTION:
                if acl.performative is Performative.NOT_UNDERSTOOD:
                    await self._brief_perception_again()
                continue
            if name not in roster:
                log.warning("%s: ignored a %s from %s: not in the task's roster",
                            supervisor.conversation_id, acl.performative.value.upper(), sender)
                supervisor.handle(acl)  # the supervisor records it as ignored
                continue
            if host.local_peer(sender) is None:
                self._full_jids[name] = str(message.sender)  # its latest resource
            if name in supervisor.lost_now and _in_time(acl, supervisor):
                supervisor.agent_back(name)
                log.info("%s: %s is back; it takes part again from the next round", supervisor.conversation_id, name)
            if acl.performative is Performative.NOT_UNDERSTOOD:
                await self._send_cfp_again(name)
                continue
            out = supervisor.handle(acl)
            if out:  # the round closed (and the next one opened, or End)
                await self._send(out)
            elif supervisor.lost_now and supervisor.phase is RoundPhase.AWAITING_PROPOSALS \
                    and supervisor.answered >= roster - supervisor.lost_now:
                await self._send(supervisor.on_deadline())  # only the lost ones are missing

    async def _deadline_passed(self) -> None:
        supervisor = self.supervisor
        self._check_connection()
        if supervisor.phase is RoundPhase.AWAITING_TARGET:
            log.warning("%s: %s did not answer round %d within %g ms; the round goes without a target",
                        supervisor.conversation_id, TARGET_LOCALISATION, supervisor.rounds, self.deadline_s * 1000)
            await self._send(supervisor.on_deadline())
            return
        answered = supervisor.answered
        missing = [name for name in supervisor.roster if name not in answered and name not in supervisor.lost_now]
        for name in missing:
            log.warning("%s: %s did not answer round %d within %g ms; carrying on without it",
                        supervisor.conversation_id, name, supervisor.rounds, self.deadline_s * 1000)
        for name in missing:  # it may come back under another resource: its bare address finds it
            self._full_jids.pop(name, None)
        await self._send(supervisor.on_deadline())

    def _check_connection(self) -> None:
        """An agent of the task in another process cannot be reached without the XMPP server: the
        platform failed (the deadline would otherwise count every remote agent lost)."""
        host = self.agent
        if host.client.is_connected():
            return
        deployment = host.deployment
        names = (*self.supervisor.roster, *self.supervisor.system_terms)
        if any(host.local_peer(deployment.jid(name)) is None for name in names):
            raise PlatformError("xmpp", f"the connection to the XMPP server at {deployment.address} "
                                f"was lost in round {self.supervisor.rounds}; the agents in other processes "
                                f"cannot be reached")

    async def _send_cfp_again(self, name: str) -> None:
        """A restarted contractor missed the task's CFP: send it again, for the current round."""
        cfp, supervisor = self._cfp, self.supervisor
        if cfp is None or supervisor.finished:
            return
        await self._send([ACLMessage(_CFP, SUPERVISOR, (name,), cfp.conversation_id,
                                     {**cfp.content, "round": supervisor.rounds}, reply_with=supervisor.call_id,
                                     reply_by_s=cfp.reply_by_s)])

    async def _brief_perception_again(self) -> None:
        """A restarted perception agent missed the round-1 INFORM and its terms: send it the current
        round's INFORM with them."""
        inform, supervisor = self._inform, self.supervisor
        if inform is None or supervisor.finished or PERCEPTION not in supervisor.system_terms \
                or inform is self._briefed:
            return
        self._briefed = inform  # once a round (it may have missed several)
        message = ACLMessage(_INFORM, SUPERVISOR, (PERCEPTION,), inform.conversation_id,
                             {**inform.content, "task": supervisor.system_terms[PERCEPTION]},
                             reply_with=inform.reply_with, reply_by_s=inform.reply_by_s)
        if self.observer is not None:
            self.observer(message)
        await self.agent.send_acl(self, message, self.agent.deployment.jid)

    def _address(self, name: str) -> str:
        """A contractor's full address in another process once known, else NAME@DOMAIN."""
        return self._full_jids.get(name) or self.agent.deployment.jid(name)

    async def _send(self, messages: list[ACLMessage]) -> None:
        """Send the supervisor's messages; when its phase changed (a round opened, or its target
        came: the call for proposals went out), the reply-by deadline starts once they are sent."""
        host, observer, supervisor = self.agent, self.observer, self.supervisor
        for message in messages:
            if observer is not None:
                observer(message)
            if message.performative is _INFORM:
                self._inform = message  # kept to brief a restarted perception agent again
            elif message.performative is _CFP and "task" in message.content and self._cfp is None:
                self._cfp = message  # kept for a restarted contractor
            await host.send_acl(self, message, self._address)
        timed = (supervisor.rounds, supervisor.phase)
        if timed != self._timed and timed[1].open:
            self._timed = timed
            self._deadline = asyncio.get_running_loop().time() + self.deadline_s
