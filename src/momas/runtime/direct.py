"""The direct runtime: a deterministic in-process scheduler for the ACL messages.

Messages are delivered in FIFO order to the agent objects, one receiver at a time; there is no
network and no clock. When no message is left in flight while a round is open (the supervisor's
`phase`: awaiting the target or the proposals), the round's reply-by deadline has passed: the
supervisor decides with what it has (a contractor that did not answer counts as having no
proposal; a round whose target did not come goes without one). The supervisor's run control, if
it has one (runtime/run_control.py: pace, pause, single rounds), waits in this thread around the
observer's sight of the INFORM that opens a round, before any agent has it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from typing import Protocol

from momas.acl.message import ACLMessage
from momas.control.robot_backend import RobotBackend
from momas.control.round_phase import RoundPhase
from momas.runtime.run_control import RunControl
from momas.control.supervisor import Supervisor
from momas.control.task import Task, TaskResult
from momas.control.task_agents import build_agents
from momas.control.trace_log import TraceLog
from momas.runtime.options import RuntimeOptions


class Agent(Protocol):
    name: str

    def handle(self, message: ACLMessage) -> list[ACLMessage]: ...


def run_direct_task(task: Task, observer, options: RuntimeOptions, robot: RobotBackend | None = None,
                    on_supervisor=None, control: RunControl | None = None, trace: TraceLog | None = None,
                    agents=build_agents) -> TaskResult:
    """Run `task` on the direct runtime (its runner: see momas.api.run_task for the arguments;
    `options` has nothing for it). agents(task, robot, trace, control) -> (supervisor, contractors):
    who runs it (default: fresh agent objects; the warm momas.Controller reuses its contractors)."""
    supervisor, contractors = agents(task, robot, trace, control)
    if on_supervisor is not None:
        on_supervisor(supervisor)
    run_direct(supervisor, contractors, observer)
    return supervisor.result("direct")


def run_direct(supervisor: Supervisor, contractors: Iterable[Agent],
               observer: Callable[[ACLMessage], None] | None = None) -> None:
    """Run the task to its end; `observer` (a sniffer) sees every message once, before delivery."""
    if supervisor.control is not None:
        observer = supervisor.control.observing(observer)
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
