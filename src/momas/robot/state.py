"""A configuration of the robot: base pose in the world frame R_A plus the joint vector.

The typed form of a state; the hot loop's flat tuple (the state key) is laid out and read by
momas.robot.state_key.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from momas.robot.state_key import base_of, joints_of, make_key


@dataclass(frozen=True, slots=True)
class RobotState:
    """Base pose (x, y in mm, heading in rad, world frame R_A) and the joint values q in chain order
    (rad for a revolute joint, mm for a prismatic one: a neutral name, docs/cli.md Vocabulary)."""

    base_x_mm: float
    base_y_mm: float
    base_theta_rad: float
    q: tuple[float, ...]

    @property
    def base_pose(self) -> tuple[float, float, float]:
        """(x_mm, y_mm, theta_rad), world frame R_A."""
        return (self.base_x_mm, self.base_y_mm, self.base_theta_rad)

    def key(self) -> tuple[float, ...]:
        """The hashable flat state key (x_mm, y_mm, theta_rad, q1, ..., qn) (see state_key)."""
        return make_key(self.base_pose, self.q)

    @classmethod
    def from_key(cls, key: Sequence[float]) -> "RobotState":
        """The state of a state key (a tuple, list or array laid out as state_key says)."""
        x_mm, y_mm, theta_rad = base_of(key)
        return cls(x_mm, y_mm, theta_rad, tuple(joints_of(key)))
