"""Normal mode and the thesis-compatible mode (`--compat thesis`, docs/spec.md section 8).

The compatibility mode copies the original program's quirks, each named here and nowhere else:
  1. the base rotation footstep and the initial heading are plain numbers used as radians
     (a "1 deg" turn is 1 rad); the heading is reported in those units ("thesis");
  2. joint 2's upper limit is 87 deg (88 in the robot file);
  3. the published iteration count is the number of Contract-Net rounds, including a last round
     in which no agent could improve (normal mode counts the moves the robot made);
  4. traces print numbers to 4 decimals (2 for the base coordinates); see momas.trace.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from momas.robot.model import RobotModel

THESIS_JOINT2_MAX_DEG = 87.0


@dataclass(frozen=True, slots=True)
class Mode:
    """How the controller interprets headings, limits and iteration counts."""

    compat: str | None  # None (normal) or "thesis"

    @property
    def thesis(self) -> bool:
        return self.compat == "thesis"

    @property
    def theta_unit(self) -> str:
        """The unit of headings on the surfaces (CLI, JSON, traces): "deg" or "thesis"."""
        return "thesis" if self.thesis else "deg"

    def heading_to_rad(self, value: float) -> float:
        """A heading or heading step given on the surfaces, in rad."""
        return float(value) if self.thesis else math.radians(value)

    def heading_from_rad(self, value_rad: float) -> float:
        """A heading in rad, in the surfaces' unit."""
        return value_rad if self.thesis else math.degrees(value_rad)

    def robot(self, model: RobotModel) -> RobotModel:
        """The robot as this mode sees it (joint limits)."""
        if self.thesis and model.name == "robuter_ulm":
            return model.with_joint_max(1, math.radians(THESIS_JOINT2_MAX_DEG))
        return model

    def iterations(self, rounds: int, moves: int) -> int:
        """The iteration count reported for a task that ran `rounds` rounds and made `moves` moves."""
        return rounds if self.thesis else moves


NORMAL = Mode(None)
THESIS = Mode("thesis")


def mode_named(compat: str | None) -> Mode:
    return THESIS if compat == "thesis" else NORMAL
