"""Robot backends: who executes the moves the supervisor accepts.

`kinematic` (default): the virtual robot of momas.control.virtual_robot, which applies a move
exactly. `mujoco` / `pybullet`: a physics simulator, stepped headless; an accepted move becomes
position targets for the servos of the joints and of the base (a planar x/y/yaw chain: the
commanded base motion of a differential drive moving along its heading or turning in place), the
simulator runs until the robot settles or a timeout, and the state read back from the simulator is
what the supervisor's next INFORM carries.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from momas.control.robot_backend import RobotBackend
from momas.errors import must_be
from momas.optional import require

ROBOT_BACKENDS = ("kinematic", "mujoco", "pybullet")
DEFAULT_ROBOT_BACKEND = "kinematic"


@runtime_checkable
class SimulatorBackend(RobotBackend, Protocol):
    """A simulator backend: a `RobotBackend` (it cannot jump) that also reports what it measured
    (`report()`: the result's "simulator" object) and holds resources (`close()`)."""

    def report(self) -> dict: ...

    def close(self) -> None: ...


def make_robot(backend: str, task) -> SimulatorBackend | None:
    """The robot that executes `task`'s moves: None for the kinematic virtual robot."""
    if backend == "kinematic":
        return None
    if backend in ROBOT_BACKENDS:
        require(backend, "robot_backend")
    if backend == "mujoco":
        from momas.sim.mujoco_robot import MujocoRobot

        return MujocoRobot(task)
    if backend == "pybullet":
        from momas.sim.pybullet_robot import PyBulletRobot

        return PyBulletRobot(task)
    raise must_be("robot_backend", f"one of {', '.join(ROBOT_BACKENDS)}", f"{backend!r}")
