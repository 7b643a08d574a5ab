"""The registry of a contractor's parts (control/proposal_part.py): which ones an agent gets for a
task, chosen once when it reads the task's round-1 CFP. In this order (the order their hooks are
called):
  control/floor_sensing.py     FloorSensing   floor obstacles (the footprint; the base: perception's readings)
  control/solid_obstacles.py   SceneCheck     3-D obstacles (the scene of the contract terms)
Adding a feature: its part's module, its line in `_PARTS`, its test and its doc page.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from momas.control.floor_sensing import floor_sensing
from momas.control.proposal_part import ProposalPart
from momas.control.solid_obstacles import scene_check

# Each feature's factory: (the agent, the round-1 CFP's content) -> its part, or None.
_PARTS: tuple[Callable[[Any, dict[str, Any]], ProposalPart | None], ...] = (floor_sensing, scene_check)


def proposal_parts(agent, cfp: dict[str, Any]) -> tuple[ProposalPart, ...]:
    """The parts of contractor `agent` (control/agents.py) for the task of this round-1 CFP content."""
    return tuple(part for make in _PARTS if (part := make(agent, cfp)) is not None)
