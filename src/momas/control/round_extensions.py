"""The round extensions of a task's supervisor, chosen once when the supervisor is built.

The supervisor (control/supervisor.py) is a Contract-Net core; each feature beyond it is one of
these objects, with its own small interface (see its module):
  target      control/target_source.py       StaticTarget | MovingTarget
  objective   control/objective.py           PositionObjective | PoseObjective (shared with the agents)
  policy      control/step_policy.py         StepPolicy (fixed | halving | fuzzy | adaptive)
  escapes     control/escape.py              Escapes, or None
  obstacles   control/obstacle_awareness.py  ObstacleAwareness, or None
  composition control/composition.py         Composition (rounds that accept several proposals), or None
The thesis's task is a static target, the position objective, the fixed policy, and no others.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from momas.control.collision import task_checker
from momas.control.composition import Composition
from momas.control.escape import Escapes, escapes_for
from momas.control.objective import Objective, objective_for
from momas.control.obstacle_awareness import ObstacleAwareness, obstacle_awareness
from momas.control.robot_backend import RobotBackend
from momas.control.step_policy import StepPolicy, step_policy
from momas.control.target_source import TargetSource, target_source
from momas.control.task import Task
from momas.robot.incremental import IncrementalKinematics


@dataclass(frozen=True, slots=True)
class RoundExtensions:
    target: TargetSource
    objective: Objective
    policy: StepPolicy
    escapes: Escapes | None = None
    obstacles: ObstacleAwareness | None = None
    composition: Composition | None = None


def round_extensions(task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics,
                     robot: RobotBackend, system_terms: dict[str, dict[str, Any]]) -> RoundExtensions:
    """The extensions `task` asks for (`system_terms`: control/system_agents.system_terms(task))."""
    return RoundExtensions(
        target_source(task, system_terms),
        objective_for(task, kinematics),
        step_policy(task.step_policy, task.steps, task.min_steps or task.steps, roster),
        escapes_for(task, robot),
        obstacle_awareness(task, system_terms),
        composition_for(task, roster, kinematics))


def composition_for(task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics) -> Composition | None:
    """The composed rounds of the `composed` policy (never in thesis mode; position objective, no floor
    obstacles: see control/composition.py), else None."""
    if task.step_policy != "composed" or task.mode.thesis or task.target_rotation is not None or task.floor_obstacles:
        return None
    return Composition(kinematics, roster, task_checker(task))
