"""The interface of the supervisor's parts: what each adds to the Contract-Net core, hook by hook.

The supervisor (control/supervisor.py) runs the thesis's rounds and names no feature: every part
it is built with implements this interface, and the core calls the hooks each part fills in. The
parts are the three every task has (its target source, its objective, its step policy) and the
features the task asks for (escapes, obstacle awareness, the 3-D scene, composed rounds), chosen
once per task by control/round_extensions.py. A hook left at None is never called: the thesis's
task calls none but `cfp_terms` and `task_terms`, once, when the supervisor is built.

`run` in a hook is the supervisor (`rounds`, `f_obj_mm`, `robot`, `roster`, `lost_now`, `policy`,
`record`, `evaluated`, `call_id`, `conversation_id`, `deadline_s`, `finished`). Order matters where
several parts fill the same hook: the target source first, then the objective, the policy and the
features in the registry's order.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class RoundExtension:
    """A part of the supervisor (see the module docstring); every hook optional.

    inform_receivers: the agents outside the roster that also get the round's INFORM (a system
    agent that reads the state); system_agent: the system agent whose messages to the supervisor
    this part answers (`on_system_message`), None for none."""

    __slots__ = ()
    inform_receivers: tuple[str, ...] = ()
    system_agent: str | None = None

    def cfp_terms(self) -> dict[str, Any]:
        """What every CFP carries for this part (JSON-ready; {}: nothing)."""
        return {}

    def task_terms(self) -> dict[str, Any]:
        """What the round-1 CFP's "task" (the contract terms, control/contract_terms.py) carries for
        this part: once per task, and again to a restarted contractor ({}: nothing)."""
        return {}

    # add_inform_terms(content, round_no): put this part's terms in the round's INFORM content.
    add_inform_terms: Callable[[dict[str, Any], int], None] | None = None
    # f_obj_extra_mm(): mm added to the objective's distance in the supervisor's f_obj (the detour).
    f_obj_extra_mm: Callable[[], float] | None = None
    # compose_round(run, answers, proposers, best): a move of several proposers that beats `best`
    # (the best single PROPOSE, or None), as a control.composition.ComposedMove, or None.
    compose_round: Callable[..., Any] | None = None
    # after_move(proposal): the accepted PROPOSE's content (a single proposal).
    after_move: Callable[[dict[str, Any]], None] | None = None
    # round_closed(run, moved, settled) -> settled: after each round's decision (moved: a move was
    # accepted; settled: an earlier part, or the policy's repeat, already keeps the task going); a
    # round without a move stalls the task unless some part returns True.
    round_closed: Callable[[Any, bool, bool], bool] | None = None
    # on_finish(run, status): the task ends with `status`, before End goes out.
    on_finish: Callable[[Any, str], None] | None = None
    # on_system_message(run, message) -> messages: a message from `system_agent` to the supervisor.
    on_system_message: Callable[[Any, Any], list] | None = None

    def result_fields(self, run) -> dict[str, Any]:
        """This part's fields of the TaskResult (control/task.py), {}: none."""
        return {}
