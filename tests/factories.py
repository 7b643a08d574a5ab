"""Test factories: the ACL messages of a round and the tasks and agents of a request, written once
(tests/factories.py).

`to_supervisor` is an agent's answer (PROPOSE, REFUSE, INFORM...) to the supervisor; `from_supervisor`
a message of the supervisor (CFP, INFORM, REQUEST, CANCEL...). Both default to conversation "c" and
the supervisor's name of the protocol ("supervisor"); `proposal` and `refusal` are round answers.
`make_task(**request)` is resolve(TaskRequest(**request)); `make_agents(**request)` its supervisor and
contractors."""

from __future__ import annotations

from momas.acl.message import ACLMessage, Performative
from momas.api import TaskRequest, build_agents, resolve
from momas.control.supervisor import Supervisor
from momas.control.task import Task

SUPERVISOR = "supervisor"


def to_supervisor(performative: Performative, sender: str, content: dict, conversation: str = "c",
                  **options) -> ACLMessage:
    """`sender`'s `performative` to the supervisor (options: in_reply_to, reply_with, reply_by_s)."""
    return ACLMessage(performative, sender, (SUPERVISOR,), conversation, content, **options)


def from_supervisor(performative: Performative, receivers: tuple[str, ...], content: dict, conversation: str = "c",
                    **options) -> ACLMessage:
    """The supervisor's `performative` to `receivers` (options: reply_with, reply_by_s...)."""
    return ACLMessage(performative, SUPERVISOR, receivers, conversation, content, **options)


def proposal(sender: str, move: str, f_obj_mm: float, round_no: int = 1, **options) -> ACLMessage:
    """`sender`'s PROPOSE of `move` with the objective it gives (mm), in round `round_no`."""
    return to_supervisor(Performative.PROPOSE, sender, {"round": round_no, "move": move, "f_obj_mm": f_obj_mm},
                         **options)


def refusal(sender: str, reason: str = "no-improvement", round_no: int = 1, **options) -> ACLMessage:
    """`sender`'s REFUSE of round `round_no`, for `reason`."""
    return to_supervisor(Performative.REFUSE, sender, {"round": round_no, "reason": reason}, **options)


def make_task(**request) -> Task:
    """The resolved task of TaskRequest(**request) (a scenario or a target, and every option)."""
    return resolve(TaskRequest(**request))


def make_agents(**request) -> tuple[Supervisor, list]:
    """The supervisor and the contractors of make_task(**request), as the runtimes get them."""
    return build_agents(make_task(**request))
