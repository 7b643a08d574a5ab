"""System agents (SYSTEM.md section 2: the sensor side): they inform, they never move the robot.

- `TargetLocalisationAgent` ("target-localisation"): answers the supervisor's REQUEST of round r
  with an INFORM of the target's position at that round (here read from a `Trajectory`; on a real
  robot, from vision).
"""

from __future__ import annotations

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.control.trajectory import Trajectory

TARGET_LOCALISATION = "target-localisation"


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
