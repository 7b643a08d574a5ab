"""The registry of the supervisor's parts: which ones a task gets, chosen once when its supervisor is built.

The supervisor (control/supervisor.py) is a Contract-Net core that names no feature; each part
implements the hooks of control/round_extension.py. Every task has one of each of these three:
  target      control/target_source.py       StaticTarget | MovingTarget
  objective   control/objective.py           PositionObjective | PoseObjective (shared with the agents)
  policy      control/step_policies.py       fixed | halving | fuzzy | adaptive | exact | composed (control/step_policy.py)
and the features, each when the task asks for it, in this order (the order their hooks are called):
  control/obstacle_awareness.py  ObstacleAwareness   floor obstacles (the perception agent, the detour)
  control/solid_obstacles.py     SolidObstacles      3-D obstacles (the scene in the contract terms)
  control/composition.py         Composition         rounds that accept several proposals (composed)
  control/escape.py              Escapes             restarts from local minima
The thesis's task is a static target, the position objective, the fixed policy, and no feature.
Adding a feature: its module (a RoundExtension), its line in `_FEATURES`, its test and its doc page.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from momas.control.collision import task_checker
from momas.control.composition import Composition
from momas.control.escape import escapes_for
from momas.control.objective import Objective, objective_for
from momas.control.obstacle_awareness import obstacle_awareness
from momas.control.robot_backend import RobotBackend
from momas.control.round_extension import RoundExtension
from momas.control.solid_obstacles import solid_obstacles
from momas.control.step_policies import step_policy
from momas.control.step_policy import StepPolicy
from momas.control.target_source import TargetSource, target_source
from momas.control.task import Task
from momas.robot.incremental import IncrementalKinematics


@dataclass(frozen=True, slots=True)
class TaskContext:
    """What a feature's factory may build from: the task, its roster, the supervisor's kinematics
    and robot backend, and the system agents' terms (control/system_agents.system_terms)."""

    task: Task
    roster: tuple[str, ...]
    kinematics: IncrementalKinematics
    robot: RobotBackend
    system_terms: dict[str, dict[str, Any]]


@dataclass(frozen=True, slots=True)
class RoundExtensions:
    target: TargetSource
    objective: Objective
    policy: StepPolicy
    features: tuple[RoundExtension, ...] = ()

    @property
    def parts(self) -> tuple[RoundExtension, ...]:
        """Every part, in the order their hooks are called."""
        return (self.target, self.objective, self.policy, *self.features)


def _composition(context: TaskContext) -> Composition | None:
    """The composed rounds of the `composed` policy (never in thesis mode; position objective, no floor
    obstacles: see control/composition.py), else None."""
    task = context.task
    if task.step_policy != "composed" or task.mode.thesis or task.target_rotation is not None or task.floor_obstacles:
        return None
    return Composition(context.kinematics, context.roster, task_checker(task))


# Each feature's factory: its part for the task, or None when the task does not ask for it.
_FEATURES: tuple[Callable[[TaskContext], RoundExtension | None], ...] = (
    lambda c: obstacle_awareness(c.task, c.system_terms),
    lambda c: solid_obstacles(c.task),
    _composition,
    lambda c: escapes_for(c.task, c.robot),
)


def round_extensions(task: Task, roster: tuple[str, ...], kinematics: IncrementalKinematics,
                     robot: RobotBackend, system_terms: dict[str, dict[str, Any]]) -> RoundExtensions:
    """The parts `task` asks for (`system_terms`: control/system_agents.system_terms(task))."""
    context = TaskContext(task, roster, kinematics, robot, system_terms)
    features = tuple(part for make in _FEATURES if (part := make(context)) is not None)
    return RoundExtensions(target_source(task, system_terms), objective_for(task, kinematics),
                           step_policy(task.step_policy, task.steps, task.min_steps or task.steps, roster),
                           features)
