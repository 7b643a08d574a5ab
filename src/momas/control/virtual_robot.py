"""The "virtual robot": stands for the real RobuTER/ULM and executes the accepted moves."""

from __future__ import annotations

from momas.control.moves import BASE_AGENT, Footsteps, apply_move, joint_agent_name
from momas.robot.state_key import base_of, joint_of, joints_of, with_base, with_joint


class VirtualRobot:
    """Holds the actual state (key: x_mm, y_mm, theta_rad, q_rad...); broken parts do not move.

    Parts are named as their agents: joint1..jointn, base. A `JumpingRobot`
    (control/robot_backend.py): it can be set to any configuration (escapes, backtracks).
    """

    can_jump = True

    def __init__(self, key: tuple[float, ...], steps: Footsteps, broken: frozenset[str] = frozenset()):
        self.key = key
        self.steps = steps
        self.broken = set(broken)

    def break_part(self, part: str) -> None:
        """From now on `part` does not move (it keeps its angle, or the base its pose)."""
        self.broken.add(part)

    def execute(self, agent: str, move: str, steps: Footsteps | None = None) -> tuple[float, ...]:
        """Perform `agent`'s `move` (with `steps`, default the robot's) and return the new state key."""
        if agent not in self.broken:
            self.key = apply_move(self.key, agent, move, self.steps if steps is None else steps)
        return self.key

    def jump(self, key: tuple[float, ...]) -> tuple[float, ...]:
        """Go to the configuration `key`, broken parts keeping their values (an escape or a backtrack)."""
        new = tuple(key)
        if BASE_AGENT in self.broken:
            new = with_base(new, base_of(self.key))
        for j in range(len(joints_of(key))):
            if joint_agent_name(j) in self.broken:
                new = with_joint(new, j, joint_of(self.key, j))
        self.key = new
        return self.key
