"""The one place that knows the layout of a state key, the hot loop's flat robot state.

A state key is a hashable flat tuple ``(x_mm, y_mm, theta_rad, q1, ..., qn)``: the base pose in
the world frame R_A (x, y in mm, heading theta in rad, counter-clockwise from the world x axis),
then the arm's joint values in chain order, each in its joint's unit (a revolute joint in rad, a
prismatic joint in mm). ``momas.robot.state.RobotState`` is the typed form (``key()`` /
``from_key()``); the per-round code keeps the tuple and reads it only through this module. The
same layout holds for a state difference or rate vector (a numpy array of the same length).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TypeVar

#: How many leading entries are the base pose (x_mm, y_mm, theta_rad); joint j is at BASE_LEN + j.
BASE_LEN = 3

_Seq = TypeVar("_Seq", bound=Sequence)


def base_of(key: _Seq) -> _Seq:
    """The base pose (x_mm, y_mm, theta_rad) in the world frame R_A, as a slice of ``key``."""
    return key[:BASE_LEN]


def joints_of(key: _Seq) -> _Seq:
    """The joint values (revolute in rad, prismatic in mm), in chain order, as a slice of ``key``."""
    return key[BASE_LEN:]


def heading_of(key: Sequence[float]) -> float:
    """The base heading theta (rad, counter-clockwise from the world x axis of R_A)."""
    return key[BASE_LEN - 1]


def joint_index(joint: int) -> int:
    """The position of joint ``joint`` (0-based, chain order) in a state key."""
    return BASE_LEN + joint


def joint_of(key: Sequence[float], joint: int) -> float:
    """The value of joint ``joint`` (0-based): rad for a revolute joint, mm for a prismatic one."""
    return key[BASE_LEN + joint]


def make_key(base: Iterable[float], joints: Iterable[float]) -> tuple[float, ...]:
    """A state key from a base pose (x_mm, y_mm, theta_rad; frame R_A) and joint values."""
    return (*base, *joints)


def with_base(key: Sequence[float], base: Iterable[float]) -> tuple[float, ...]:
    """``key`` with its base pose replaced by ``base`` (x_mm, y_mm, theta_rad; frame R_A)."""
    return (*base, *key[BASE_LEN:])


def with_joint(key: Sequence[float], joint: int, value: float) -> tuple[float, ...]:
    """``key`` with joint ``joint`` (0-based) set to ``value`` (rad, or mm for a prismatic joint)."""
    index = BASE_LEN + joint
    return (*key[:index], value, *key[index + 1:])
