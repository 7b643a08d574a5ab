"""Obstacle awareness: what the supervisor adds to a round when the floor has obstacles.

A round extension of the supervisor (the agents' side is the base agent, control/agents.py; the
sensors are the perception agent, control/system_agents.py):
- the round's INFORM also goes to the perception agent, which reads the robot's state from it and
  sends the base agent what the sensors see; the round-1 INFORM carries the perception agent's
  terms ("task": the obstacles and the footprint), so that it can run in another process;
- the INFORM carries the base's current detour around what it has sensed ("detour_mm"), and f_obj
  is the distance plus that detour (so that a way around an obstacle counts as progress);
- the CFP carries the base footprint ("footprint_mm": length along the heading, width);
- after an accepted move, the detour is the one the winner's PROPOSE stated (the base agent's),
  unchanged for a joint's move.
"""

from __future__ import annotations

from typing import Any

from momas.control.system_agents import PERCEPTION


class ObstacleAwareness:
    """detour_mm: the base's current detour (mm), added to the distance in f_obj."""

    def __init__(self, footprint_mm: tuple[float, float], perception_terms: dict[str, Any]):
        self.footprint_mm = footprint_mm
        self.perception_terms = perception_terms
        self.detour_mm = 0.0

    def inform_receivers(self, roster: tuple[str, ...]) -> tuple[str, ...]:
        """The INFORM's receivers: the contractors and the perception agent."""
        return (*roster, PERCEPTION)

    def add_inform_terms(self, content: dict[str, Any], round_no: int) -> None:
        content["detour_mm"] = self.detour_mm
        if round_no == 1:
            content["task"] = self.perception_terms

    def cfp_terms(self) -> dict[str, Any]:
        return {"footprint_mm": self.footprint_mm}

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
