"""A task in internal units (mm, rad, 0-based joints) and what running it produced."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from momas.control.modes import Mode
from momas.control.obstacle_kinds import FloorObstacle, Obstacle, Solid, floor_obstacles, solids
from momas.control.moves import Footsteps
from momas.robot.model import RobotModel
from momas.robot.state import RobotState

# stopped: the operator's stop (the web); interrupted: SIGINT or SIGTERM (docs/interrupts.md).
STATUSES = ("reached", "stalled", "unreachable", "max_iterations", "stopped", "interrupted", "tracked")


@dataclass(frozen=True)
class Task:
    """Everything the supervisor needs, resolved and validated.

    model: the robot as the mode sees it; target_mm: the target in the world frame;
    steps_given: the footsteps (J, T, R) as typed on the surfaces (deg, mm, deg or thesis units).
    """

    model: RobotModel
    target_mm: tuple[float, float, float]
    initial: RobotState
    steps: Footsteps
    steps_given: tuple[float, float, float]
    broken_joints: frozenset[int]
    base_broken: bool
    tolerance_mm: float
    max_rounds: int
    mode: Mode
    scenario: int | None = None
    # Beyond the thesis (all off by default): see control/step_policy.py, control/escape.py,
    # control/trajectory.py and the README.
    step_policy: str = "fixed"
    min_steps: Footsteps | None = None
    escapes: int = 0
    seed: int = 0
    fault_round: int | None = None  # the faults above happen when this round opens (None: from the start)
    silent_fault: bool = False      # the broken parts are not reported; the supervisor must notice
    target_orientation_deg: tuple[float, float, float] | None = None  # world frame, Euler z-x-z
    target_rotation: tuple[tuple[float, ...], ...] | None = None
    orientation_weight_mm_per_deg: float = 0.0
    trajectory: Any = None          # a momas.control.trajectory.Trajectory, or None for a static target
    obstacles: tuple[Obstacle, ...] = ()  # every obstacle, in the request's order (control/obstacle_kinds)
    clearance_mm: float = 20.0            # the margin every body keeps to the 3-D obstacles

    @property
    def floor_obstacles(self) -> tuple[FloorObstacle, ...]:
        """The 2-D obstacles, which the base avoids (control/obstacles.py), world frame."""
        return floor_obstacles(self.obstacles)

    @property
    def solids(self) -> tuple[Solid, ...]:
        """The 3-D obstacles, to which every body keeps the clearance (control/collision.py), world frame."""
        return solids(self.obstacles)


@dataclass(frozen=True, slots=True)
class TraceRow:
    """One row of the trace: the state after the move accepted in round `round` (0: initial); the
    trace file's `iteration` column (the thesis's word, docs/cli.md Vocabulary)."""

    round: int
    state_key: tuple[float, ...]
    effector_mm: tuple[float, float, float]
    error_mm: float
    target_mm: tuple[float, float, float] | None = None  # the round's target, for a moving target

    @property
    def state(self) -> RobotState:
        """The row's state, typed (base pose in R_A, joint values)."""
        return RobotState.from_key(self.state_key)


@dataclass(frozen=True, slots=True)
class FaultEvent:
    """A part that broke during a task, whatever broke it.

    part: an agent name of the roster (joint1..jointn, base); round: the Contract-Net round from
    which the part is broken (0: from the start, before round 1); silent: the robot did not report
    it (the supervisor had to notice); source: "start" (broken from the start), "scheduled"
    (Task.fault_round) or "operator" (Supervisor.inject_fault during the run: the web panel, the API).
    """

    part: str
    round: int
    silent: bool
    source: str


@dataclass(slots=True)
class LostAgent:
    """A contractor that missed a round's reply-by deadline (spade runtime: its process or the
    network went away).

    name: its agent name (joint1..jointn, base); round_lost: the round whose deadline it missed;
    round_back: the round in which a message from it showed it was back (it takes part again
    from the next round), None if it never came back. An agent lost twice has two records."""

    name: str
    round_lost: int
    round_back: int | None = None


@dataclass
class TaskResult:
    """The outcome of a task: status, counts and the trace (row 0 is the initial state).

    `trace` holds every row, unless the run kept only its first and last rows (a long run:
    control/trace_log.py); `trace_rows` counts every row recorded (None: len(trace))."""

    task: Task
    status: str
    rounds: int
    trace: list[TraceRow]
    runtime: str = "direct"
    lost_agents: list[LostAgent] = field(default_factory=list)  # in order of loss
    robot_backend: str = "kinematic"
    simulator: dict | None = None  # what a simulator backend measured (see momas.sim)
    detected_faults: list[tuple[str, int]] = field(default_factory=list)  # (part, round) seen not moving
    fault_events: list[FaultEvent] = field(default_factory=list)  # every fault applied, in order
    tracking_errors_mm: list[float] = field(default_factory=list)  # per round, moving target only
    escapes: dict[str, int] | None = None
    orientation_error_deg: float | None = None
    trace_rows: int | None = None
    outputs: dict = field(default_factory=dict)  # the result JSON's keys of the run's output sinks (momas.outputs)

    @property
    def trace_complete(self) -> bool:
        """`trace` holds every row (not only the first and last of a long run)."""
        return self.trace_rows is None or self.trace_rows == len(self.trace)

    @property
    def degraded(self) -> bool:
        """The task ran without some of its agents for a while: its result is not the one the
        whole roster would have given."""
        return bool(self.lost_agents)

    @property
    def moves(self) -> int:
        return (len(self.trace) if self.trace_rows is None else self.trace_rows) - 1

    @property
    def iterations(self) -> int:
        return self.task.mode.iterations(self.rounds, self.moves)

    @property
    def final(self) -> TraceRow:
        return self.trace[-1]

    @property
    def initial_error_mm(self) -> float:
        return self.trace[0].error_mm
