"""The 3-D obstacles of a task: a part of the supervisor (control/round_extension.py) and one of
each contractor (control/proposal_part.py).

The scene (the solids, world frame R_A, mm, and the clearance) is static task knowledge, as the
robot is: it goes in the contract terms of the round-1 CFP (`"task": {..., "scene": {"obstacles":
[...], "clearance_mm": c}}`, control/contract_terms.py), once per task and again to a restarted
contractor, and each agent builds its collision check from it once per task (`SceneCheck`, with
control/collision.py `checker_for`: one checker per scene in a process).
"""

from __future__ import annotations

from typing import Any

from momas.control.collision import CollisionChecker, checker_for, scene_document
from momas.control.proposal_part import ProposalPart
from momas.control.round_extension import RoundExtension


class SolidObstacles(RoundExtension):
    """The contract terms of a task's 3-D obstacles."""

    def __init__(self, solids: tuple, clearance_mm: float):
        self._scene = scene_document(solids, clearance_mm)

    def task_terms(self) -> dict[str, Any]:
        return {"scene": self._scene}


def solid_obstacles(task) -> SolidObstacles | None:
    """The part for `task`'s 3-D obstacles (a Task), or None without them."""
    return SolidObstacles(task.solids, task.clearance_mm) if task.solids else None


class SceneCheck(ProposalPart):
    """An agent's part with 3-D obstacles: a move whose swept volume comes closer than the clearance
    to an obstacle, or brings two bodies of the robot into contact, is not allowed (control/collision.py)."""

    __slots__ = ("move_free",)

    def __init__(self, checker: CollisionChecker):
        self.move_free = checker.move_free


def scene_check(agent, cfp: dict[str, Any]) -> SceneCheck | None:
    """The part of contractor `agent` for a round-1 CFP whose contract terms carry a scene, else None."""
    scene = cfp["task"].get("scene")
    return None if scene is None else SceneCheck(checker_for(agent.kinematics.model, scene))
