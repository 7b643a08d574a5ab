"""Obstacle awareness: what the supervisor adds to a round when the floor has obstacles.

A part of the supervisor (control/round_extension.py; the agents' side is the base agent,
control/agents.py; the sensors are the perception agent, control/system_agents.py):
- the round's INFORM also goes to the perception agent, which reads the robot's state from it and
  sends the base agent what the sensors see; the round-1 INFORM carries the perception agent's
  terms ("task": the obstacles and the footprint), so that it can run in another process;
- the INFORM carries the base's current detour around what it has sensed ("detour_mm"), and f_obj
  is the distance plus that detour (so that a way around an obstacle counts as progress);
- the CFP carries the base footprint ("footprint_mm": length along the heading, width);
- after an accepted move, the detour is the one the winner's PROPOSE stated (the base agent's),
  unchanged for a joint's move;
- a restarted perception agent (its NOT_UNDERSTOOD of a later round's INFORM: runtime/spade) gets
  the open round's INFORM again, with its terms (once a round).
"""

from __future__ import annotations

from typing import Any

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.round_extension import RoundExtension
from momas.control.round_phase import RoundPhase
from momas.control.system_agents import PERCEPTION


class ObstacleAwareness(RoundExtension):
    """detour_mm: the base's current detour (mm), added to the distance in f_obj."""

    inform_receivers = (PERCEPTION,)  # besides the contractors
    system_agent = PERCEPTION

    def __init__(self, footprint_mm: tuple[float, float], perception_terms: dict[str, Any]):
        self.footprint_mm = footprint_mm
        self.perception_terms = perception_terms
        self.detour_mm = 0.0
        self._inform: dict[str, Any] | None = None  # the open round's INFORM content
        self._briefed_round = 0  # the round last sent again to a restarted perception agent

    def add_inform_terms(self, content: dict[str, Any], round_no: int) -> None:
        content["detour_mm"] = self.detour_mm
        if round_no == 1:
            content["task"] = self.perception_terms
        self._inform = content

    def cfp_terms(self) -> dict[str, Any]:
        return {"footprint_mm": self.footprint_mm}

    def f_obj_extra_mm(self) -> float:
        return self.detour_mm

    def on_system_message(self, run, message: ACLMessage) -> list[ACLMessage]:
        """A restarted perception agent (NOT_UNDERSTOOD) gets the open round's INFORM with its terms."""
        inform = self._inform
        if message.performative is not Performative.NOT_UNDERSTOOD or inform is None \
                or run.phase is not RoundPhase.AWAITING_PROPOSALS or self._briefed_round == run.rounds:
            return []
        self._briefed_round = run.rounds
        return [ACLMessage(Performative.INFORM, SUPERVISOR, (PERCEPTION,), run.conversation_id,
                           {**inform, "task": self.perception_terms}, reply_with=run.call_id,
                           reply_by_s=run.deadline_s)]

    def after_move(self, proposal: dict[str, Any]) -> None:
        """The winner's PROPOSE content was accepted: its detour (if it states one) is the new one."""
        detour = proposal.get("detour_mm")
        if detour is not None:
            self.detour_mm = detour


def obstacle_awareness(task, system_terms: dict[str, dict[str, Any]]) -> ObstacleAwareness | None:
    """The obstacle awareness of `task` (a Task), or None on a floor without obstacles."""
    if not task.floor_obstacles:
        return None
    return ObstacleAwareness(task.model.base.footprint_mm, system_terms[PERCEPTION])
