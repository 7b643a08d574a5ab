"""The direct runtime: a deterministic in-process scheduler for the ACL messages.

Messages are delivered in FIFO order to the agent objects, one receiver at a time; there is no
network and no clock. When no message is left in flight while a round is open (the supervisor's
`phase`: awaiting the target or the proposals), the round's reply-by deadline has passed: the
supervisor decides with what it has (a contractor that did not answer counts as having no
proposal; a round whose target did not come goes without one).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from typing import Protocol

from momas.acl.message import ACLMessage
from momas.control.round_phase import RoundPhase
from momas.control.supervisor import Supervisor


class Agent(Protocol):
    name: str

    def handle(self, message: ACLMessage) -> list[ACLMessage]: ...


def run_direct(supervisor: Supervisor, contractors: Iterable[Agent],
               observer: Callable[[ACLMessage], None] | None = None) -> None:
    """Run the task to its end; `observer` (a sniffer) sees every message once, before delivery."""
    handlers: dict[str, Callable[[ACLMessage], list[ACLMessage]]] = {agent.name: agent.handle for agent in contractors}
    handlers[supervisor.name] = supervisor.handle
    queue = deque(supervisor.start())
    pop, extend, handler_of = queue.popleft, queue.extend, handlers.get
    while True:
        while queue:
            message = pop()
            if observer is not None:
                observer(message)
            for receiver in message.receivers:
                handle = handler_of(receiver)
                if handle is not None:
                    replies = handle(message)
                    if replies:
                        extend(replies)
        phase = supervisor.phase
        if phase is RoundPhase.FINISHED:
            return
        if not phase.open:
            raise RuntimeError(f"the supervisor neither finished nor opened a round (phase {phase.value})")
        extend(supervisor.on_deadline())
