"""What the supervisor needs of the robot that executes the accepted moves (its only link to it).

`RobotBackend`: the kinematic virtual robot (control/virtual_robot.py) and the simulator backends
(momas.sim) conform. State keys are (x_mm, y_mm, theta_rad, q1..qn) (rad, or mm for a prismatic
joint); parts are named as their agents (joint1..jointn, base). A backend states whether it can be
set to a configuration (`can_jump`, needed by the escapes from local minima, control/escape.py);
one that can is a `JumpingRobot` as well.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Protocol, TypeGuard, runtime_checkable

from momas.control.moves import Footsteps


@runtime_checkable
class RobotBackend(Protocol):
    """key: the actual state; broken: the parts that no longer move; can_jump: whether `jump` exists."""

    @property
    def key(self) -> tuple[float, ...]: ...

    @property
    def broken(self) -> Collection[str]: ...

    @property
    def can_jump(self) -> bool: ...

    def execute(self, agent: str, move: str, steps: Footsteps | None = None) -> tuple[float, ...]:
        """Perform `agent`'s `move` (with `steps`, default the robot's); return the new state key
        (unchanged if the part is broken)."""
        ...

    def break_part(self, part: str) -> None:
        """From now on `part` does not move."""
        ...


@runtime_checkable
class JumpingRobot(RobotBackend, Protocol):
    """A backend that can be set to any configuration (broken parts keep their values)."""

    def jump(self, key: tuple[float, ...]) -> tuple[float, ...]: ...


def can_jump(robot: RobotBackend) -> TypeGuard[JumpingRobot]:
    """The backend's own statement of its capability (no probing of its attributes)."""
    return robot.can_jump
