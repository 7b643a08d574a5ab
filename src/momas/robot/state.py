"""A configuration of the robot: base pose in the world frame R_A plus the joint vector."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class RobotState:
    """Base pose (x, y in mm, heading in rad, world frame R_A) and joint angles (rad)."""

    base_x_mm: float
    base_y_mm: float
    base_theta_rad: float
    joints_rad: tuple[float, ...]

    def key(self) -> tuple[float, ...]:
        """A hashable flat tuple (x_mm, y_mm, theta_rad, q1_rad, ..., qn_rad)."""
        return (self.base_x_mm, self.base_y_mm, self.base_theta_rad, *self.joints_rad)

    @classmethod
    def from_key(cls, key: tuple[float, ...] | list[float]) -> "RobotState":
        return cls(key[0], key[1], key[2], tuple(key[3:]))
