"""What the simulator backends share: moves to servo targets, settling, reading the state back.

The simulator's joint values are SI (m, rad); the state key is internal units (mm, rad). A move
changes the commanded setpoints as it changes the kinematic state (a joint's setpoint by one
footstep; the base's along its heading or by a turn), as a position-controlled robot is driven:
the servo residuals do not accumulate from move to move, so the state read back stays within the
settle tolerance of the commanded one. The state read back is what the supervisor sees. Broken
parts keep their setpoints, so they hold still.
"""

from __future__ import annotations

import math

import numpy as np

from momas.control.moves import Footsteps, apply_move
from momas.control.task import Task
from momas.robot.state_key import joints_of, make_key

MM_TO_M = 1e-3
SETTLE_SPEED_TOL = 1e-5      # rad/s, m/s
SETTLE_TIMEOUT_S = 5.0       # simulated seconds per move
CHECK_EVERY_S = 0.02         # simulated seconds between two settle checks


class SimulatedRobot:
    """The robot of a task in a simulator; `key` is the state read back (x_mm, y_mm, theta_rad, q...)."""

    backend = "simulator"
    can_jump = False  # a simulated robot is driven by its servos, never set to a configuration
    settle_position_tol = 1e-6  # rad for revolute joints and the heading, m for lengths

    def __init__(self, task: Task):
        self.task = task
        self.model = task.model
        self.steps = task.steps
        self.broken: set[str] = set()
        self.moves = 0
        self.timeouts = 0
        self.sim_time_s = 0.0
        self.max_residual = 0.0
        # Scale of each simulator coordinate from internal units (base only when mobile).
        scales = [MM_TO_M, MM_TO_M, 1.0] if self.model.base.mobile else []
        scales += [MM_TO_M if spec.prismatic else 1.0 for spec in self.model.joints]
        self._scales = np.array(scales)
        self._base_pose = task.initial.base_pose  # a fixed base stays where it was put
        self.commanded_key = task.initial.key()
        initial = self._to_sim(self.commanded_key)
        self._start(initial)
        self.key = self._read_key()

    # Engine interface -------------------------------------------------------------------------
    def _start(self, values_si: np.ndarray) -> None:
        """Load the model, put the robot at `values_si` at rest, servo targets there."""
        raise NotImplementedError

    def _set_targets(self, values_si: np.ndarray) -> None:
        raise NotImplementedError

    def _advance(self, duration_s: float) -> float:
        """Step the simulation about `duration_s`; return the simulated time elapsed."""
        raise NotImplementedError

    def _read(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) of the simulator's coordinates (SI)."""
        raise NotImplementedError

    def effector_mm(self) -> tuple[float, float, float]:
        """The effector position as the simulator computes it (world frame, mm)."""
        raise NotImplementedError

    # Robot interface (what the supervisor sees) ----------------------------------------------
    def break_part(self, part: str) -> None:
        self.broken.add(part)

    def execute(self, agent: str, move: str, steps: Footsteps | None = None) -> tuple[float, ...]:
        """Command `agent`'s `move` (with `steps`, default the robot's), run the simulator until it
        settles, return the state read back."""
        if agent not in self.broken:
            self.commanded_key = apply_move(self.commanded_key, agent, move, self.steps if steps is None else steps)
            self._set_targets(self._to_sim(self.commanded_key))
        self._settle()
        self.key = self._read_key()
        return self.key

    def report(self) -> dict:
        """What the simulator measured, for the result JSON."""
        effector = self.effector_mm()
        return {
            "backend": self.backend,
            "effector_mm": list(effector),
            "error_mm": math.dist(effector, self.task.target_mm),
            "moves_executed": self.moves,
            "settle_timeouts": self.timeouts,
            "simulated_time_s": self.sim_time_s,
            "settle_tolerance": {"position": self.settle_position_tol, "speed": SETTLE_SPEED_TOL,
                                 "units": "rad, rad/s for angles; m, m/s for lengths"},
            "max_final_residual": self.max_residual,
        }

    def close(self) -> None:
        """Release the simulator (nothing to do unless the engine holds a connection)."""

    # -----------------------------------------------------------------------------------------
    def _settle(self) -> None:
        self.moves += 1
        elapsed = 0.0
        while True:
            positions, velocities = self._read()
            residual = float(np.max(np.abs(positions - self._to_sim(self.commanded_key))))
            if residual < self.settle_position_tol and float(np.max(np.abs(velocities))) < SETTLE_SPEED_TOL:
                break
            if elapsed >= SETTLE_TIMEOUT_S:
                self.timeouts += 1
                break
            elapsed += self._advance(CHECK_EVERY_S)
        self.sim_time_s += elapsed
        self.max_residual = max(self.max_residual, residual)

    def _to_sim(self, key: tuple[float, ...]) -> np.ndarray:
        values = np.array(key if self.model.base.mobile else joints_of(key), dtype=float)
        return values * self._scales

    def _read_key(self) -> tuple[float, ...]:
        values = (self._read()[0] / self._scales).tolist()
        return tuple(values) if self.model.base.mobile else make_key(self._base_pose, values)
