"""System agents (docs/spec.md section 2: the sensor side): they inform, they never move the robot.

- `TargetLocalisationAgent` ("target-localisation"): answers the supervisor's REQUEST of round r
  with an INFORM of the target's position at that round (here read from a `Trajectory`; on a real
  robot, from vision).
- `PerceptionAgent` ("perception"): the range sensors, feeding the base agent's local obstacle
  estimate.

Like a contractor (control/contract_terms.py), a system agent learns its task from the
supervisor's messages, so that it can run in another process: `system_terms` gives what each needs
(JSON-ready), carried by the supervisor ("task" in every REQUEST to target localisation, in the
round-1 INFORM for perception), and `system_agent_from_terms` builds the agent object from them.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import BASE_AGENT, SUPERVISOR
from momas.control.obstacle_kinds import documents, floor_obstacles, parse_obstacles
from momas.control.obstacles import ObstacleMap
from momas.control.trajectory import TRAJECTORY_KINDS, Trajectory
from momas.robot.state_key import base_of

TARGET_LOCALISATION = "target-localisation"
PERCEPTION = "perception"
SYSTEM_AGENTS = (TARGET_LOCALISATION, PERCEPTION)  # the names of _KINDS, below


class TargetLocalisationAgent:
    """Publishes the moving target, round by round, to the supervisor."""

    name = TARGET_LOCALISATION
    informs: tuple[str, ...] = ()  # the contractors it sends to (besides the supervisor)

    @staticmethod
    def terms_of(task) -> dict[str, Any] | None:
        """For a moving target: "trajectory", the `Trajectory` fields (mm and rounds)."""
        if task.trajectory is None:
            return None
        return {"trajectory": {key: list(value) if isinstance(value, tuple) else value
                               for key, value in dataclasses.asdict(task.trajectory).items()}}

    @classmethod
    def from_terms(cls, terms: dict[str, Any]) -> TargetLocalisationAgent:
        t = terms["trajectory"]
        if t["kind"] not in TRAJECTORY_KINDS:
            raise ValueError(f"trajectory: unknown kind {t['kind']!r}")
        return cls(Trajectory(
            t["kind"], _triple(t["centre_mm"]), float(t["radius_mm"]), float(t["amplitude_mm"]),
            float(t["period_rounds"]), float(t["speed_mm_per_round"]), _triple(t["direction"]), int(t["rounds"])))

    def __init__(self, trajectory: Trajectory):
        self.trajectory = trajectory
        self.ended = False

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        if message.performative is Performative.REQUEST:
            round_no = message.content["round"]
            return [ACLMessage(Performative.INFORM, self.name, (SUPERVISOR,), message.conversation_id,
                               {"round": round_no, "target_mm": self.trajectory.target_mm(round_no)},
                               in_reply_to=message.reply_with)]
        if message.performative is Performative.CANCEL:
            self.ended = True
        return []


class PerceptionAgent:
    """Simulates the 24 ultrasonic sensors and the front laser from the obstacle map.

    It listens to the round's INFORM (the robot's actual state) and sends the base agent an INFORM
    of what the sensors see: `obstacle_points_mm`, the hit points in the world frame (mm).
    """

    name = PERCEPTION
    informs = (BASE_AGENT,)

    @staticmethod
    def terms_of(task) -> dict[str, Any] | None:
        """With floor obstacles: "obstacles" (the scenario-file list, world frame, mm) and
        "footprint_mm" (the base's length and width)."""
        if not task.floor_obstacles:
            return None
        return {"obstacles": documents(task.floor_obstacles), "footprint_mm": list(task.model.base.footprint_mm)}

    @classmethod
    def from_terms(cls, terms: dict[str, Any]) -> PerceptionAgent:
        length_mm, width_mm = terms["footprint_mm"]
        obstacles = floor_obstacles(parse_obstacles(list(terms["obstacles"])))
        return cls(ObstacleMap(obstacles, (float(length_mm), float(width_mm))))

    def __init__(self, obstacle_map):
        self.obstacle_map = obstacle_map
        self.ended = False

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        if message.performative is Performative.INFORM and message.sender == SUPERVISOR:
            x_mm, y_mm, theta_rad = base_of(message.content["state"])
            return [ACLMessage(Performative.INFORM, self.name, (BASE_AGENT,), message.conversation_id,
                               {"round": message.content["round"],
                                "obstacle_points_mm": self.obstacle_map.sense(x_mm, y_mm, theta_rad)},
                               in_reply_to=message.reply_with)]
        if message.performative is Performative.CANCEL:
            self.ended = True
        return []


# The system agents, in order: each with its name, `terms_of(task)` (None: the task does not need
# it), `from_terms(terms)` and `informs`. Adding one: its class, its line here (its name in
# SYSTEM_AGENTS), its test and its doc page.
_KINDS = {kind.name: kind for kind in (TargetLocalisationAgent, PerceptionAgent)}


def informants_of(contractor: str) -> tuple[str, ...]:
    """The system agents whose messages `contractor` takes (besides the supervisor's)."""
    return tuple(name for name, kind in _KINDS.items() if contractor in kind.informs)


def system_terms(task) -> dict[str, dict[str, Any]]:
    """The system agents a task needs (outside its roster; none for a thesis task), each with the
    terms it needs (JSON-ready; see each kind's `terms_of`)."""
    return {name: terms for name, kind in _KINDS.items() if (terms := kind.terms_of(task)) is not None}


def system_agent_from_terms(name: str, terms: dict[str, Any]) -> TargetLocalisationAgent | PerceptionAgent:
    """The system agent `name` for a task with these terms (its entry of `system_terms`); raises
    ValueError, KeyError, TypeError or InvalidInput (obstacles) on terms it cannot use."""
    kind = _KINDS.get(name)
    if kind is None:
        raise ValueError(f"agent: {name!r} is not a system agent ({', '.join(SYSTEM_AGENTS)})")
    return kind.from_terms(terms)


def _triple(values) -> tuple[float, float, float]:
    x, y, z = values
    return float(x), float(y), float(z)


def system_agents(task) -> list:
    """The system agent objects a task needs (see `system_terms`), for a runtime that hosts them
    beside the supervisor."""
    return [system_agent_from_terms(name, terms) for name, terms in system_terms(task).items()]
