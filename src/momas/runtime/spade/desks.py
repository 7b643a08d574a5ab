"""The per-task bookkeeping of a hosted agent: one agent object per conversation (no I/O:
testable alone).

A contractor host (hosts.py) serves any number of tasks over time, one `ContractorAgent` per
conversation, built from the terms carried by the task's round-1 CFP (`control.contract_terms`):
an agent in another process needs nothing else. To a later round of a task it does not know (it
was restarted) it answers NOT_UNDERSTOOD, and the supervisor sends it the task's CFP again. A
system agent (target localisation, perception) is kept the same way by a `SystemDesk`, which
builds its agent object from the terms of the supervisor's messages (`control.system_agents`).
"""

from __future__ import annotations

import logging
import os
import socket

from momas.acl.message import ACLMessage, Performative
from momas.control.contract_terms import KinematicsPool, contractor_from_terms
from momas.control.moves import SUPERVISOR
from momas.control.system_agents import system_agent_from_terms
from momas.errors import InvalidInput

log = logging.getLogger("momas.runtime.spade")

_INFORM, _CFP, _CANCEL = Performative.INFORM, Performative.CFP, Performative.CANCEL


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
