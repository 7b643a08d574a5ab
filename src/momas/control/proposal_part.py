"""The interface of a contractor's parts: what a feature adds to how an agent answers, hook by hook
(the agents' side of control/round_extension.py).

A contractor (control/agents.py) is the thesis's agent; a task's features reach it as parts, chosen
once per task when it reads the round-1 CFP (again when a restarted agent gets it) by the registry
control/proposal_parts.py, from the CFP's terms: the 3-D scene of the contract terms (control/
solid_obstacles.py SceneCheck), the floor's footprint (control/floor_sensing.py FloorSensing). The
thesis's agents have no part. A hook left at None is never called.

Hooks, for every agent:
- `handle(agent, message, inner)`: a part that reads messages besides the supervisor's (a sensor's)
  sees every message first; `inner(message)` is the agent's own handling; returns the replies;
- `f_obj_offset_mm(inform)`: the mm of the supervisor's f_obj that is not the objective's distance
  (the INFORM's content; the agent compares its moves' distances with f_obj less it, and proposes
  its f_obj plus it);
- `move_free(key, new_key)`: the straight move between two states is allowed (an exact move is
  halved until it is);
- `proposal_terms()`: what the agent's PROPOSE carries besides f_obj (with an offset);
and for the base agent's candidate poses (x_mm, y_mm, theta_rad), world frame:
- `pose_extra_mm(pose)`: mm added to f_obj at the pose; `pose_free(key, pose)`: the pose, and the
  way there, allowed; `chose(pose)`: the pose of the move it proposes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class ProposalPart:
    """A part of a contractor (see the module docstring); every hook optional."""

    __slots__ = ()
    handle: Callable[..., list] | None = None
    f_obj_offset_mm: Callable[[dict[str, Any]], float] | None = None
    move_free: Callable[[tuple, tuple], bool] | None = None
    pose_extra_mm: Callable[[tuple[float, float, float]], float] | None = None
    pose_free: Callable[[tuple, tuple[float, float, float]], bool] | None = None
    chose: Callable[[tuple[float, float, float]], None] | None = None

    def proposal_terms(self) -> dict[str, Any]:
        return {}
