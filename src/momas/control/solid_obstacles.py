"""The 3-D obstacles of a task as the contractors learn them: a part of the supervisor
(control/round_extension.py).

The scene (the solids, world frame R_A, mm, and the clearance) is static task knowledge, as the
robot is: it goes in the contract terms of the round-1 CFP (`"task": {..., "scene": {"obstacles":
[...], "clearance_mm": c}}`, control/contract_terms.py), once per task and again to a restarted
contractor, and each agent builds its collision checker from it once per task
(control/collision.py `checker_for`).
"""

from __future__ import annotations

from typing import Any

from momas.control.collision import scene_document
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
