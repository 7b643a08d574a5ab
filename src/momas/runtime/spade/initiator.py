"""JADE's ContractNetInitiator over SPADE: the behaviour that runs one task's rounds.

It sends the supervisor's messages, collects the answers until every contractor has answered or
the reply-by deadline passes, then calls `on_deadline`; with a moving target it first waits for
the target-localisation agent's INFORM (the supervisor's phase AWAITING_TARGET, with a deadline of
its own). The round's state is the supervisor's `phase`. A contractor that misses a deadline is
lost (logged once): the supervisor invites it every round but no longer waits for it, until a
message from it shows it is back. Senders are named from their authenticated XMPP address: an
answer from outside the task's roster is ignored and logged. A restarted contractor gets the
task's CFP again; a system agent's message goes to the supervisor, whose part for that agent
answers (the round's target; a restarted perception agent's terms again). Pace and pause
(the supervisor's run control) are awaited between rounds, on the loop, as the direct runtime waits.
"""

from __future__ import annotations

import asyncio
import logging

from spade.behaviour import OneShotBehaviour

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.round_phase import RoundPhase
from momas.runtime.run_control import opens_round
from momas.control.supervisor import Supervisor
from momas.control.system_agents import SYSTEM_AGENTS, TARGET_LOCALISATION
from momas.errors import PlatformError
from momas.runtime.spade.bridge import from_spade
from momas.runtime.spade.lean_path import LeanMessaging

log = logging.getLogger("momas.runtime.spade")

_CFP = Performative.CFP
_ANSWERS = (Performative.PROPOSE, Performative.REFUSE)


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

    async def run(self) -> None:
        try:
            await self._run_task()
        except Exception as exc:  # reported to the caller by SupervisorHost.run_task
            self.error = exc

    async def _run_task(self) -> None:
        supervisor, host = self.supervisor, self.agent
        loop = asyncio.get_running_loop()
        names = {host.deployment.jid(name): name for name in (*supervisor.roster, *SYSTEM_AGENTS)}
        roster, system_agents = frozenset(supervisor.roster), frozenset(SYSTEM_AGENTS)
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
            if name in system_agents:  # e.g. the round's target: the supervisor opens the call
                await self._send(supervisor.handle(acl))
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

    def _address(self, name: str) -> str:
        """A contractor's full address in another process once known, else NAME@DOMAIN."""
        return self._full_jids.get(name) or self.agent.deployment.jid(name)

    async def _send(self, messages: list[ACLMessage]) -> None:
        """Send the supervisor's messages; when its phase changed (a round opened, or its target
        came: the call for proposals went out), the reply-by deadline starts once they are sent.
        The supervisor's run control (runtime/run_control.py) waits around the observer's sight of
        the INFORM that opens a round, as the direct runtime does."""
        host, observer, supervisor = self.agent, self.observer, self.supervisor
        control = supervisor.control
        for message in messages:
            opens = control is not None and opens_round(message)
            if opens:  # the pace, on this loop: the other tasks' behaviours go on meanwhile
                await control.before_round_async()
            if observer is not None:
                observer(message)
            if opens:  # a paused task is held here: its round open, its agents not asked yet
                await control.at_round_async()
            if message.performative is _CFP and "task" in message.content and self._cfp is None:
                self._cfp = message  # kept for a restarted contractor
            await host.send_acl(self, message, self._address)
        timed = (supervisor.rounds, supervisor.phase)
        if timed != self._timed and timed[1].open:
            self._timed = timed
            self._deadline = asyncio.get_running_loop().time() + self.deadline_s
