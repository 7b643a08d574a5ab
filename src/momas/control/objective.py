"""The objective f_obj of a task: what every control agent and the supervisor minimise (mm).

- `PositionObjective` (the thesis): f_obj = || effector - target ||, the Euclidean distance in the
  world frame R_A (robot/incremental.py ChainPass).
- `PoseObjective` (beyond the thesis): f_obj = the weighted pose error, position and orientation
  (robot/incremental.py PosePass); the CFP carries the target rotation (3x3, world frame) and the
  weight (mm per deg).

One implementation for both sides of the Contract-Net: the supervisor builds its objective from
the task (`objective_for`), puts its terms in the CFP (`cfp_terms`), and every contractor builds
the same objective from that CFP (`objective_from_cfp`), so that an agent in another process
evaluates exactly what the supervisor does. `evaluate(key, target_mm)` returns the pass whose
`distance_mm` is f_obj and `position_error_mm` the position part.
"""

from __future__ import annotations

from typing import Any

from momas.control.round_extension import RoundExtension
from momas.robot.incremental import ChainPass, IncrementalKinematics, PosePass

Rotation = tuple[tuple[float, ...], ...]


class PositionObjective(RoundExtension):
    """f_obj = the effector's distance to the target position (mm)."""

    __slots__ = ("evaluate",)

    def __init__(self, kinematics: IncrementalKinematics):
        # evaluate(key, target_mm) -> ChainPass: the kinematics' own (cached) pass, no extra call.
        self.evaluate = kinematics.chain_pass


class PoseObjective(RoundExtension):
    """f_obj = sqrt(position error^2 + (weight_mm_per_deg * orientation error in deg)^2) (mm).

    target_rotation: the target orientation of the effector, 3x3, world frame R_A."""

    __slots__ = ("kinematics", "target_rotation", "weight_mm_per_deg")

    def __init__(self, kinematics: IncrementalKinematics, target_rotation: Rotation, weight_mm_per_deg: float):
        self.kinematics = kinematics
        self.target_rotation = target_rotation
        self.weight_mm_per_deg = weight_mm_per_deg

    def evaluate(self, key: tuple[float, ...], target_mm: tuple[float, float, float]) -> PosePass:
        return self.kinematics.pose_pass(key, target_mm, self.target_rotation, self.weight_mm_per_deg)

    def cfp_terms(self) -> dict[str, Any]:
        return {"target_rotation": self.target_rotation, "orientation_weight_mm_per_deg": self.weight_mm_per_deg}

    def orientation_error_deg(self, key: tuple[float, ...], target_mm: tuple[float, float, float]) -> float | None:
        """The angle between the effector's and the target's orientation (deg)."""
        return self.evaluate(key, target_mm).orientation_error_deg

    def result_fields(self, run) -> dict[str, Any]:
        return {"orientation_error_deg": self.orientation_error_deg(run.robot.key, run.target.target_mm)}


Objective = PositionObjective | PoseObjective
Pass = ChainPass | PosePass


def objective_for(task, kinematics: IncrementalKinematics) -> Objective:
    """The objective of `task` (a Task): the pose error when it has a target orientation."""
    if task.target_rotation is None:
        return PositionObjective(kinematics)
    return PoseObjective(kinematics, task.target_rotation, task.orientation_weight_mm_per_deg)


def objective_from_cfp(content: dict[str, Any], kinematics: IncrementalKinematics,
                       position: PositionObjective) -> Objective:
    """The objective a CFP's content states (`position`: the agent's own position objective, reused)."""
    rotation = content.get("target_rotation")
    if rotation is None:
        return position
    return PoseObjective(kinematics, tuple(tuple(row) for row in rotation),
                         content.get("orientation_weight_mm_per_deg", 0.0))
