"""The agent objects of one task in one process: the supervisor and the contractors (and the system
agents the task needs), sharing one kinematics; what the direct runtime runs (momas.api.build_agents)."""

from __future__ import annotations

import uuid

from momas.control.agents import BaseAgent, JointAgent
from momas.control.contract_terms import contractor_roster
from momas.control.robot_backend import RobotBackend
from momas.control.supervisor import Supervisor
from momas.control.system_agents import system_agents
from momas.control.task import Task
from momas.control.trace_log import TraceLog
from momas.robot.incremental import IncrementalKinematics


def build_agents(task: Task, robot: RobotBackend | None = None, trace: TraceLog | None = None,
                 control=None) -> tuple[Supervisor, list]:
    """The supervisor and the contractors (joint1..jointn, and base unless the base is fixed) of
    `task`, sharing one kinematics, then the system agents. `robot`: the robot that executes the
    accepted moves (default: the kinematic virtual robot; see momas.sim for simulator backends);
    `trace`: where the trace rows go (default: every row kept; control/trace_log.py); `control`:
    the operator's controls of the task (runtime/run_control.py; None: none)."""
    kinematics = IncrementalKinematics(task.model)
    contractors: list = [JointAgent(j, spec, kinematics, task.steps) for j, spec in enumerate(task.model.joints)]
    if task.model.base.mobile:
        contractors.append(BaseAgent(kinematics, task.steps))
    roster = contractor_roster(task.model)  # the names of `contractors`, in their order
    supervisor = Supervisor(task, roster, kinematics, conversation_id=f"task-{uuid.uuid4().hex[:12]}", robot=robot,
                            trace=trace, control=control)
    contractors.extend(system_agents(task))  # not contractors: outside the roster
    return supervisor, contractors
