"""The terms of a task that a contractor needs, carried by the round-1 CFP.

An agent in another process knows nothing of the task beforehand: the CFP's "task" field gives it
the robot (as a robot document, so no file is needed on the agent's host), the mode and the
footsteps. `contractor_from_terms` builds the same agent object that `momas.api.build_agents`
builds in-process.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from momas.control.agents import BaseAgent, ContractorAgent, JointAgent
from momas.control.moves import BASE_AGENT, Footsteps, joint_agent_name
from momas.control.task import Task
from momas.robot.document import model_from_document, robot_document
from momas.robot.incremental import IncrementalKinematics
from momas.robot.model import RobotModel


def contract_terms(task: Task) -> dict[str, Any]:
    """What a contractor needs to know of `task` (JSON-serialisable; lengths mm, angles rad). The robot
    document is shared by the tasks of one model (read-only: a warm controller's solves would build
    it again for every target)."""
    steps = task.steps
    return {
        "robot": _shared_document(task.model),
        "compat": task.mode.compat,
        "steps": {"joint_rad": steps.joint_rad, "base_translation_mm": steps.base_translation_mm,
                  "base_rotation_rad": steps.base_rotation_rad},
    }


@lru_cache(maxsize=16)
def _shared_document(model: RobotModel) -> dict[str, Any]:
    return robot_document(model)


def contractor_roster(model: RobotModel) -> tuple[str, ...]:
    """The contractor names of a robot, in tie-breaking order: joint1..jointn, then base (unless the
    base is fixed)."""
    return (*(joint_agent_name(j) for j in range(model.n_joints)), *((BASE_AGENT,) if model.base.mobile else ()))


class KinematicsPool:
    """One IncrementalKinematics per robot, shared by the agents of a process (as in-process)."""

    def __init__(self):
        self._by_document: dict[str, tuple[RobotModel, IncrementalKinematics]] = {}

    def get(self, document: dict[str, Any]) -> tuple[RobotModel, IncrementalKinematics]:
        key = repr(document)
        found = self._by_document.get(key)
        if found is None:
            model = model_from_document(document)
            found = self._by_document[key] = (model, IncrementalKinematics(model))
        return found


def contractor_from_terms(name: str, terms: dict[str, Any], pool: KinematicsPool) -> ContractorAgent:
    """The contractor `name` (joint1..jointn or base) for a task with these terms."""
    model, kinematics = pool.get(terms["robot"])
    s = terms["steps"]
    steps = Footsteps(float(s["joint_rad"]), float(s["base_translation_mm"]), float(s["base_rotation_rad"]),
                      model.prismatic_joints)
    if name == BASE_AGENT:
        return BaseAgent(kinematics, steps)
    roster = contractor_roster(model)
    if name not in roster:
        raise ValueError(f"agent: {name!r} has no part on robot {model.name} (parts: {', '.join(roster)})")
    joint = roster.index(name)
    return JointAgent(joint, model.joints[joint], kinematics, steps)
