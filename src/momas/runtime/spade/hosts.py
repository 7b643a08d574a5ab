"""The SPADE agents that host momas's agents: a contractor host per contractor name (and per
system agent), and the supervisor host.

A contractor host is the SPADE agent of one contractor name (joint1..jointn, base) or system agent
(target localisation, perception); its desk (desks.py) keeps one agent object per task. It obeys
only the deployment's supervisor account (the base also accepts the perception agent's INFORMs)
and answers QUERY_REF with what it is doing. The supervisor host runs one `RunTask`
(initiator.py) per task, and hands each message to its task's behaviour by the conversation id.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

from spade.behaviour import CyclicBehaviour
from spade.message import Message
from spade.template import Template

from momas.acl.message import ACLMessage, Performative
from momas.control.contract_terms import KinematicsPool
from momas.control.moves import SUPERVISOR
from momas.control.supervisor import Supervisor
from momas.control.system_agents import informants_of
from momas.runtime.spade.bridge import from_spade
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.desks import ContractorDesk, SystemDesk
from momas.runtime.spade.initiator import RunTask
from momas.runtime.spade.lean_path import AclAgent, LeanMessaging

log = logging.getLogger("momas.runtime.spade")

_CANCEL = Performative.CANCEL
IDLE_RECEIVE_S = 3600.0


class ContractorHost(AclAgent):
    """The SPADE agent of one contractor name, or of a system agent (`desk`: a SystemDesk).

    It obeys the deployment's supervisor; the base also listens to the perception agent."""

    def __init__(self, name: str, deployment: Deployment, pool: KinematicsPool,
                 desk: SystemDesk | None = None):
        super().__init__(name, deployment)
        self.desk = desk or ContractorDesk(name, pool)
        self.supervisor_jid = deployment.jid(SUPERVISOR)
        self.peers = {self.supervisor_jid: SUPERVISOR}  # bare address -> agent name
        for informant in informants_of(name):  # the base: the perception agent
            self.peers[deployment.jid(informant)] = informant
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
