"""The agents' side of the floor obstacles (the supervisor's side: control/obstacle_awareness.py):
a contractor part (control/proposal_part.py), chosen when the round-1 CFP carries the base's
footprint ("footprint_mm": length along the heading, width, mm).

- Every agent: f_obj is the distance plus the base's detour around what it has sensed (the INFORM's
  "detour_mm"), so an agent compares its moves' distances with f_obj less the detour and proposes
  its f_obj plus it (`FloorDetour`).
- The base agent (`FloorSensing`) also waits each round for the perception agent's INFORM, keeps
  every sensed point as its local obstacle estimate (a 10 mm grid: no duplicates), rejects a
  candidate pose whose footprint (grown by SAFETY_MARGIN_MM), at the end or half-way, would contain
  one, and plans on that estimate (control/obstacles.DetourField): a pose's f_obj counts the detour
  from there, relative to the current one, and its PROPOSE states the detour after its move
  ("detour_mm"), so that a way around an obstacle counts as progress.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from momas.acl.message import ACLMessage
from momas.control.moves import BASE_AGENT
from momas.control.obstacles import SAFETY_MARGIN_MM, DetourField, footprint_hits
from momas.control.proposal_part import ProposalPart
from momas.control.system_agents import PERCEPTION
from momas.robot.state_key import BASE_LEN, base_of

Pose = tuple[float, float, float]


class FloorDetour(ProposalPart):
    """Every agent's part with floor obstacles: the INFORM's detour is part of f_obj."""

    def f_obj_offset_mm(self, inform: dict[str, Any]) -> float:
        return inform["detour_mm"]


class FloorSensing(FloorDetour):
    """The base agent's local obstacle estimate (see the module docstring); footprint_mm: the base's
    length along the heading and width (mm)."""

    def __init__(self, footprint_mm: tuple[float, float]):
        self.footprint_mm = footprint_mm
        self._points: dict[tuple[int, int], tuple[float, float]] = {}
        self._obstacles_mm = np.zeros((0, 2))
        self._percept_round = 0
        self._percept: ACLMessage | None = None  # a reading that came before its round's INFORM/CFP
        self._withheld_round = 0  # the round whose answer waits for the reading
        self._detour: DetourField | None = None
        self._chosen: Pose | None = None  # the pose of the move the base agent proposes

    def handle(self, agent, message: ACLMessage, inner) -> list[ACLMessage]:
        """A reading is kept until the agent has its round's INFORM and CFP; the agent's answer to a
        round waits for that round's reading."""
        if message.sender == PERCEPTION:
            self._percept, out = message, []
        else:
            out = inner(message)
            if out and self._percept_round != agent.inform_round:
                self._withheld_round, out = agent.inform_round, []  # wait for the sensor reading
        percept = self._percept
        if percept is not None and agent.has_round(percept.content["round"]):
            self._percept = None
            self._sense(agent, percept)
            if self._withheld_round == self._percept_round:
                out = [agent.answer()]
        return out

    def _sense(self, agent, percept: ACLMessage) -> None:
        """Add the sensed points to the local obstacle estimate (10 mm grid: no duplicates)."""
        before = len(self._points)
        for x, y in percept.content["obstacle_points_mm"]:
            self._points.setdefault((round(x / 10.0), round(y / 10.0)), (x, y))
        self._percept_round = percept.content["round"]
        if len(self._points) != before or self._detour is None:
            self._obstacles_mm = np.array(list(self._points.values())).reshape(-1, 2)
            x_mm, y_mm, _ = base_of(agent.inform_state)
            self._detour = DetourField(self._obstacles_mm, agent.target_mm[:2], (x_mm, y_mm),
                                       self.footprint_mm[1] / 2 + SAFETY_MARGIN_MM)

    def pose_extra_mm(self, pose: Pose) -> float:
        """The detour from `pose` around what has been sensed (mm; 0 before the first reading)."""
        detour = self._detour
        return detour.detour_ahead_mm(*pose) if detour is not None else 0.0

    def pose_free(self, key: tuple[float, ...], pose: Pose) -> bool:
        """No sensed point in the footprint at `pose` nor half-way there from state `key`."""
        x, y, theta = key[:BASE_LEN]
        half = ((x + pose[0]) / 2, (y + pose[1]) / 2, (theta + pose[2]) / 2)  # per proposal: no generator
        return not any(footprint_hits(self._obstacles_mm, *p, self.footprint_mm) for p in (pose, half))

    def chose(self, pose: Pose) -> None:
        self._chosen = pose  # called at each better candidate: the detour is computed once, for the PROPOSE

    def proposal_terms(self) -> dict[str, Any]:
        return {"detour_mm": self.pose_extra_mm(self._chosen) if self._chosen is not None else 0.0}


def floor_sensing(agent, cfp: dict[str, Any]) -> FloorDetour | None:
    """The part of contractor `agent` for a CFP with the base's footprint, None without one."""
    footprint = cfp.get("footprint_mm")
    if footprint is None:
        return None
    return FloorSensing(tuple(footprint)) if agent.name == BASE_AGENT else FloorDetour()
