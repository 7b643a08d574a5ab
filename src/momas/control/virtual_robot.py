"""The "virtual robot": stands for the real RobuTER/ULM and executes the accepted moves."""

from __future__ import annotations

from momas.control.moves import Footsteps, apply_move


class VirtualRobot:
    """Holds the actual state (key: x_mm, y_mm, theta_rad, q_rad...); broken parts do not move.

    Parts are named as their agents: joint1..jointn, base.
    """

    def __init__(self, key: tuple[float, ...], steps: Footsteps, broken: frozenset[str] = frozenset()):
        self.key = key
        self.steps = steps
        self.broken = set(broken)

    def break_part(self, part: str) -> None:
        """From now on `part` does not move (it keeps its angle, or the base its pose)."""
        self.broken.add(part)

    def execute(self, agent: str, move: str) -> tuple[float, ...]:
        """Perform `agent`'s `move` and return the new state key."""
        if agent not in self.broken:
            self.key = apply_move(self.key, agent, move, self.steps)
        return self.key
