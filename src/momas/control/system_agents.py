"""System agents (SYSTEM.md section 2: the sensor side): they inform, they never move the robot.

- `TargetLocalisationAgent` ("target-localisation"): answers the supervisor's REQUEST of round r
  with an INFORM of the target's position at that round (here read from a `Trajectory`; on a real
  robot, from vision).
- `PerceptionAgent` ("perception"): the range sensors, feeding the base agent's local obstacle
  estimate.
"""

from __future__ import annotations

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import BASE_AGENT, SUPERVISOR
from momas.control.obstacles import ObstacleMap
from momas.control.trajectory import Trajectory

TARGET_LOCALISATION = "target-localisation"
PERCEPTION = "perception"
SYSTEM_AGENTS = (TARGET_LOCALISATION, PERCEPTION)


def system_agents(task) -> list:
    """The system agents a task needs (outside its roster; none for a thesis task): target
    localisation for a moving target, perception with obstacles. Every runtime hosts these."""
    agents: list = []
    if task.trajectory is not None:
        agents.append(TargetLocalisationAgent(task.trajectory))
    if task.obstacles:
        agents.append(PerceptionAgent(ObstacleMap(task.obstacles, task.model.base.footprint_mm)))
    return agents


class TargetLocalisationAgent:
    """Publishes the moving target, round by round, to the supervisor."""

    name = TARGET_LOCALISATION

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

    def __init__(self, obstacle_map):
        self.obstacle_map = obstacle_map
        self.ended = False

    def handle(self, message: ACLMessage) -> list[ACLMessage]:
        if message.performative is Performative.INFORM and message.sender == SUPERVISOR:
            x_mm, y_mm, theta_rad = message.content["state"][:3]
            return [ACLMessage(Performative.INFORM, self.name, (BASE_AGENT,), message.conversation_id,
                               {"round": message.content["round"],
                                "obstacle_points_mm": self.obstacle_map.sense(x_mm, y_mm, theta_rad)},
                               in_reply_to=message.reply_with)]
        if message.performative is Performative.CANCEL:
            self.ended = True
        return []
