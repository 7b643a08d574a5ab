"""`momas agents`: serve contractors and system agents from this process, or list the agents that are up.

Serving: the contractor and system agent hosts log in to the deployment's XMPP server and serve every task any
supervisor of the deployment runs, until SIGTERM or SIGINT. Listing: like JADE's RMA, ask every
account of the deployment (QUERY_REF) what it is doing; an agent that does not answer within the
wait is down.
"""

from __future__ import annotations

import asyncio
import signal
import uuid
from collections.abc import Callable

from spade.behaviour import OneShotBehaviour
from spade.template import Template

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.system_agents import SYSTEM_AGENTS
from momas.errors import InvalidInput
from momas.runtime.spade.agents import AclAgent, LeanMessaging
from momas.runtime.spade.bridge import from_spade
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.platform import SpadePlatform, event_loop, run_on_loop

LIST_WAIT_S = 2.0
ALREADY_SERVED_WAIT_S = 0.5  # an agent that is up answers a status query within milliseconds


def serve(deployment: Deployment, names: tuple[str, ...], ready: Callable[[], None]) -> None:
    """Run the contractors and system agents `names` until SIGTERM/SIGINT; `ready()` once they are
    logged in."""
    if SUPERVISOR in names:
        raise InvalidInput("agents: the supervisor is not a contractor (it runs in momas run)")
    for name in names:
        deployment.password(name)
    served = [row for row in agent_status(deployment, names, ALREADY_SERVED_WAIT_S) if row["up"]]
    if served:  # both would get the messages sent to the name
        raise InvalidInput("agents: " + "; ".join(f"{row['agent']} is already served (pid {row['pid']} on {row['host']})"
                                                  for row in served))
    platform = SpadePlatform(deployment, contractors=names, supervisor=False)
    platform.start()
    stop = asyncio.Event()
    loop = event_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    try:
        ready()
        run_on_loop(stop.wait())
    finally:
        for sig in (signal.SIGTERM, signal.SIGINT):
            loop.remove_signal_handler(sig)
        platform.stop()


class QueryAll(LeanMessaging, OneShotBehaviour):
    """Send QUERY_REF to each name, collect the INFORM answers for `wait_s`."""

    def __init__(self, names: tuple[str, ...], conversation: str, wait_s: float):
        super().__init__()
        self.names, self.conversation, self.wait_s = names, conversation, wait_s
        self.answers: dict[str, dict] = {}

    async def run(self) -> None:
        agent: AclAgent = self.agent
        query = ACLMessage(Performative.QUERY_REF, SUPERVISOR, self.names, self.conversation, {"query": "status"},
                           reply_with="status")
        await agent.send_acl(self, query, agent.deployment.jid)
        by_jid = {agent.deployment.jid(n): n for n in self.names}
        loop = asyncio.get_running_loop()
        end = loop.time() + self.wait_s
        while len(self.answers) < len(self.names) and (remaining := end - loop.time()) > 0:
            message = await self.receive(timeout=remaining)
            if message is None:
                break
            name = by_jid.get(message.sender.bare)
            acl = from_spade(message, name or message.sender.bare, SUPERVISOR)
            if name is not None and acl is not None and acl.performative is Performative.INFORM:
                self.answers[name] = acl.content


def agent_status(deployment: Deployment, names: tuple[str, ...] | None = None,
                 wait_s: float = LIST_WAIT_S) -> list[dict]:
    """One row per agent account of the deployment (or of `names`): up or down, host, pid, what it
    does. A system agent is up only while a supervisor's process runs a task that needs it."""
    names = names or tuple(n for n in deployment.accounts if n != SUPERVISOR)
    asker = AclAgent(SUPERVISOR, deployment)
    platform = SpadePlatform(deployment, supervisor=False)
    run_on_loop(platform._connect([asker]))
    behaviour = QueryAll(names, f"status-{uuid.uuid4().hex[:8]}", wait_s)
    async def ask() -> None:
        asker.add_behaviour(behaviour, Template(thread=behaviour.conversation))
        await behaviour.join()

    try:
        run_on_loop(ask())
    finally:
        run_on_loop(platform._stop_agents([asker]))
    rows = []
    for name in names:
        status = behaviour.answers.get(name)
        doing = status.get("doing") if status else ("beside a supervisor when a task needs it"
                                                     if name in SYSTEM_AGENTS else None)
        rows.append({"agent": name, "up": status is not None, "host": status and status.get("host"),
                     "pid": status and status.get("pid"), "doing": doing,
                     "tasks": status.get("tasks", {}) if status else {}})
    return rows
