"""Command-line options that choose the robot and its backend (reusable by every command)."""

from __future__ import annotations

import argparse

from momas.cli.task_options import add_field_option
from momas.robot.catalog import DEFAULT_ROBOT
from momas.sim import DEFAULT_ROBOT_BACKEND, ROBOT_BACKENDS


def add_robot_option(parser: argparse.ArgumentParser, default: str | None = DEFAULT_ROBOT) -> None:
    """--robot NAME|PATH: a built-in robot, synthetic:N, or a robot file (.yaml or .urdf); `default`
    None: not given (the task's default, or its scenario file's robot)."""
    add_field_option(parser, "robot", default)


def add_robot_backend_option(parser: argparse.ArgumentParser) -> None:
    """--robot-backend kinematic|mujoco|pybullet: who executes the accepted moves."""
    parser.add_argument("--robot-backend", choices=ROBOT_BACKENDS, default=DEFAULT_ROBOT_BACKEND,
                        help="who executes the accepted moves: the exact kinematic virtual robot (default) "
                             "or a physics simulator, stepped headless until the robot settles")
