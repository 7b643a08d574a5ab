"""`momas agents`: serve contractors and system agents from this process, or list the agents that are up.

Serving: the contractor and system agent hosts log in to the deployment's XMPP server and serve every task any
supervisor of the deployment runs, until SIGTERM or SIGINT. When the server goes away they log it
once and log in again as soon as it is back (retrying with a backoff from RECONNECT_FIRST_S doubling
to RECONNECT_MAX_S); after `server_timeout_s` without a server the process ends with one line
(PlatformError, exit 4). Listing: like JADE's RMA, ask every
account of the deployment (QUERY_REF) what it is doing; an agent that does not answer within the
wait is down.
"""

from __future__ import annotations

import asyncio
import logging
import signal
import uuid
from collections.abc import Callable

from spade.behaviour import OneShotBehaviour
from spade.template import Template

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.system_agents import SYSTEM_AGENTS
from momas.errors import InvalidInput, PlatformError
from momas.runtime.options import DEFAULT_SERVER_TIMEOUT_S
from momas.runtime.spade.agents import AclAgent, LeanMessaging
from momas.runtime.spade.bridge import from_spade
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.platform import SpadePlatform, event_loop, run_on_loop

log = logging.getLogger("momas.runtime.spade")
LIST_WAIT_S = 2.0
RECONNECT_FIRST_S = 0.5
RECONNECT_MAX_S = 10.0
ALREADY_SERVED_WAIT_S = 0.5  # an agent that is up answers a status query within milliseconds


def serve(deployment: Deployment, names: tuple[str, ...], ready: Callable[[], None],
          server_timeout_s: float = DEFAULT_SERVER_TIMEOUT_S) -> None:
    """Run the contractors and system agents `names` until SIGTERM/SIGINT; `ready()` once they are
    logged in. Logs in again when the server comes back; PlatformError after `server_timeout_s`
    (s) without one."""
    if SUPERVISOR in names:
        raise InvalidInput("agents", "the supervisor is not a contractor (it runs in momas run)")
    for name in names:
        deployment.password(name)
    # Asked as the supervisor (the only account the agents answer); a host's credentials file
    # without the supervisor's account cannot ask, and serves without the check.
    served = [row for row in agent_status(deployment, names, ALREADY_SERVED_WAIT_S) if row["up"]] \
        if SUPERVISOR in deployment.accounts else []
    if served:  # both would get the messages sent to the name
        raise InvalidInput("agents", "; ".join(f"{row['agent']} is already served (pid {row['pid']} on {row['host']})"
                                                  for row in served))
    platform = SpadePlatform(deployment, contractors=names, supervisor=False)
    platform.start()
    stop = asyncio.Event()  # set on SPADE's loop, from the signal handler of this (the main) thread
    loop = event_loop()
    previous = {sig: signal.signal(sig, lambda *_: loop.call_soon_threadsafe(stop.set))
                for sig in (signal.SIGTERM, signal.SIGINT)}
    where = deployment.address
    try:
        ready()
        while platform is not None and not run_on_loop(_stopped_or_disconnected(platform, stop)):
            log.warning("agents: lost the XMPP server at %s; logging in again when it is back (giving up after %g s)",
                        where, server_timeout_s)
            platform.stop()
            platform = run_on_loop(_reconnect(deployment, names, stop, server_timeout_s))
            if platform is not None:
                log.warning("agents: logged in again to the XMPP server at %s", where)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if platform is not None:
            platform.stop()


async def _stopped_or_disconnected(platform: SpadePlatform, stop: asyncio.Event) -> bool:
    """Wait for SIGTERM/SIGINT (True) or the loss of any agent's XMPP connection (False)."""
    waits = [asyncio.ensure_future(stop.wait()),
             *(asyncio.ensure_future(host.client.disconnected_event.wait()) for host in platform.contractors.values())]
    try:
        await asyncio.wait(waits, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for wait in waits:
            wait.cancel()
    return stop.is_set()


async def _reconnect(deployment: Deployment, names: tuple[str, ...], stop: asyncio.Event,
                     server_timeout_s: float) -> SpadePlatform | None:
    """Log the agents in again, retrying with a backoff; None if stopped (SIGTERM/SIGINT) first."""
    loop = asyncio.get_running_loop()
    give_up, wait_s = loop.time() + server_timeout_s, RECONNECT_FIRST_S
    while True:
        platform = SpadePlatform(deployment, contractors=names, supervisor=False)
        try:
            await platform.start_async()
            return platform
        except PlatformError:
            pass
        remaining = give_up - loop.time()
        if remaining <= 0:
            raise PlatformError("xmpp", f"no XMPP server at {deployment.address} for "
                                f"{server_timeout_s:g} s; giving up (--server-timeout-s)") from None
        try:
            await asyncio.wait_for(stop.wait(), min(wait_s, remaining))
            return None
        except TimeoutError:
            wait_s = min(2 * wait_s, RECONNECT_MAX_S)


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
    platform = SpadePlatform(deployment, supervisor=False)
    behaviour = QueryAll(names, f"status-{uuid.uuid4().hex[:8]}", wait_s)

    async def ask() -> None:
        asker = AclAgent(SUPERVISOR, deployment)  # made on SPADE's loop, as every agent
        await platform._connect([asker])
        try:
            asker.add_behaviour(behaviour, Template(thread=behaviour.conversation))
            await behaviour.join()
        finally:
            await platform._stop_agents([asker])

    run_on_loop(ask())
    rows = []
    for name in names:
        status = behaviour.answers.get(name)
        doing = status.get("doing") if status else ("beside a supervisor when a task needs it"
                                                     if name in SYSTEM_AGENTS else None)
        rows.append({"agent": name, "up": status is not None, "host": status and status.get("host"),
                     "pid": status and status.get("pid"), "doing": doing,
                     "tasks": status.get("tasks", {}) if status else {}})
    return rows
