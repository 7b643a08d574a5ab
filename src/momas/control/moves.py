"""The virtual moves of the control agents, and how a move changes the robot's state.

State keys are flat tuples (x_mm, y_mm, theta_rad, q1_rad, ..., qn_rad) (see RobotState.key).
Orders matter: they are the tie-breaking order of docs/spec.md section 8.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from momas.robot.state_key import BASE_LEN, joint_index, joint_of, with_joint

JOINT_MOVES = ("MoveUp", "MoveDown")
BASE_MOVES = ("Forward", "Backward", "TurnRight", "TurnLeft")

BASE_AGENT = "base"
SUPERVISOR = "supervisor"


def joint_agent_name(joint: int) -> str:
    """The name of the agent of joint `joint` (0-based): joint1, joint2, ..."""
    return f"joint{joint + 1}"


@functools.cache
def state_slice(agent: str) -> slice:
    """Where the coordinates that agent `agent` moves are in a state key: the base's (x, y, theta),
    a joint agent's q."""
    if agent == BASE_AGENT:
        return slice(0, BASE_LEN)
    index = joint_index(int(agent.removeprefix("joint")) - 1)
    return slice(index, index + 1)


@dataclass(frozen=True, slots=True)
class Footsteps:
    """The fixed move sizes: joint (rad), base translation (mm), base rotation (rad).

    Prismatic joints (0-based indices in `prismatic_joints`) move by the translation step (mm).
    """

    joint_rad: float
    base_translation_mm: float
    base_rotation_rad: float
    prismatic_joints: frozenset[int] = frozenset()

    def joint_step(self, joint: int) -> float:
        """The step of joint `joint` (0-based): rad, or mm for a prismatic joint."""
        return self.base_translation_mm if joint in self.prismatic_joints else self.joint_rad


def joint_target_rad(angle_rad: float, move: str, step_rad: float) -> float:
    """The joint value after MoveUp (+step) or MoveDown (-step) (rad, or mm for a prismatic joint)."""
    return angle_rad + step_rad if move == "MoveUp" else angle_rad - step_rad


def base_target(x_mm: float, y_mm: float, theta_rad: float, move: str,
                steps: Footsteps) -> tuple[float, float, float]:
    """The base pose after a base move: along the heading, or turning in place."""
    if move == "Forward":
        t = steps.base_translation_mm
        return x_mm + t * math.cos(theta_rad), y_mm + t * math.sin(theta_rad), theta_rad
    if move == "Backward":
        t = steps.base_translation_mm
        return x_mm - t * math.cos(theta_rad), y_mm - t * math.sin(theta_rad), theta_rad
    if move == "TurnRight":
        return x_mm, y_mm, theta_rad - steps.base_rotation_rad
    if move == "TurnLeft":
        return x_mm, y_mm, theta_rad + steps.base_rotation_rad
    raise ValueError(f"unknown base move {move!r}")


def apply_move(key: tuple[float, ...], agent: str, move: str, steps: Footsteps) -> tuple[float, ...]:
    """The state key after `agent` performs `move`."""
    if agent == BASE_AGENT:
        return (*base_target(*key[:BASE_LEN], move, steps), *key[BASE_LEN:])  # slices, no call: hot loop
    joint = int(agent.removeprefix("joint")) - 1
    return with_joint(key, joint, joint_target_rad(joint_of(key, joint), move, steps.joint_step(joint)))
