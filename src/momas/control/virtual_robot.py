"""The "virtual robot": stands for the real RobuTER/ULM and executes the accepted moves."""

from __future__ import annotations

from momas.control.moves import BASE_AGENT, Footsteps, apply_move, joint_agent_name


class VirtualRobot:
    """Holds the actual state (key: x_mm, y_mm, theta_rad, q_rad...); broken parts do not move."""

    def __init__(self, key: tuple[float, ...], steps: Footsteps, failed_joints: frozenset[int],
                 base_failed: bool):
        self.key = key
        self.steps = steps
        self._broken = {joint_agent_name(j) for j in failed_joints} | ({BASE_AGENT} if base_failed else set())

    def execute(self, agent: str, move: str) -> tuple[float, ...]:
        """Perform `agent`'s `move` and return the new state key."""
        if agent not in self._broken:
            self.key = apply_move(self.key, agent, move, self.steps)
        return self.key
