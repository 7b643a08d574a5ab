"""`momas run --timed-trajectory PATH.json [--sample-hz HZ]` and `--rosbag DIR`: the run's accepted
moves as a timed trajectory within the robot's limits (momas.robot.timed_trajectory), executed in
MuJoCo with `--robot-backend mujoco` (the tracking error), and as a ROS 2 bag (momas.ros_bag).

Every output path and the robot's limits are checked before the run; the outputs are made after
it, before the trace and the sniff are committed, so that a failure leaves nothing half-written.
"""

from __future__ import annotations

import json

import numpy as np

from momas.cli.args import finite
from momas.errors import InvalidInput
from momas.io_atomic import check_output_path, output_error, write_text_atomic
from momas.robot.timed_trajectory import (BASE, DEFAULT_SAMPLE_HZ, MAX_SAMPLE_HZ, MIN_SAMPLE_HZ, check_sample_hz,
                                          coordinate_limits, timed_trajectory, trajectory_json)


def add_motion_output_options(parser) -> None:
    parser.add_argument("--timed-trajectory", metavar="PATH.json",
                        help="write a time-parameterized trajectory through the accepted states, within the robot's "
                             "velocity, acceleration and jerk limits, starting and ending at rest (JSON; "
                             "docs/features/timed-trajectories.md); with --robot-backend mujoco, also execute it and report "
                             "the tracking error")
    parser.add_argument("--sample-hz", type=finite, metavar="HZ",
                        help=f"the timed trajectory's sampling rate, {MIN_SAMPLE_HZ:g}..{MAX_SAMPLE_HZ:g} Hz; "
                             f"default {DEFAULT_SAMPLE_HZ:g}")
    parser.add_argument("--rosbag", metavar="DIR",
                        help="write a ROS 2 bag (MCAP) here: /joint_states, /tf, /momas/target, /momas/acl "
                             "(docs/features/ros2.md)")


def wants_motion_outputs(args) -> bool:
    return args.timed_trajectory is not None or args.rosbag is not None


def check_motion_outputs(args, task) -> None:
    """Refuse, before the run, an output that cannot be written or a robot without the limits."""
    if args.sample_hz is not None and args.timed_trajectory is None:
        raise InvalidInput("sample_hz", "only with --timed-trajectory (the rate of its samples)")
    if args.sample_hz is None:
        args.sample_hz = DEFAULT_SAMPLE_HZ
    if args.timed_trajectory is not None:
        check_output_path("timed_trajectory", args.timed_trajectory)
        check_sample_hz(args.sample_hz)
        movable = np.ones(BASE + task.model.n_joints, dtype=bool)
        movable[:BASE] = task.model.base.mobile
        coordinate_limits(task.model, movable)
    if args.rosbag is not None:
        from momas.ros_bag import check_bag_path

        check_bag_path(args.rosbag)


def recorder_for(args):
    """The recorder of the rows' and messages' times for the bag (None without --rosbag)."""
    if args.rosbag is None:
        return None
    from momas.ros_bag import RunRecorder

    return RunRecorder()


def write_motion_outputs(args, task, rows, recorder, robot_backend: str) -> dict:
    """Make and write the timed trajectory and the bag of a finished run (every trace row in
    `rows`); returns what the result JSON says of them."""
    out = {}
    trajectory = None
    if args.timed_trajectory is not None:
        trajectory = timed_trajectory(task.model, [row.state_key for row in rows], args.sample_hz)
        text = json.dumps(trajectory_json(trajectory), separators=(",", ":"))
        summary = {"path": args.timed_trajectory, "duration_s": trajectory.duration_s, "samples": len(trajectory.t_s),
                   "sample_hz": trajectory.sample_hz, "states": len(rows)}
        if robot_backend == "mujoco":
            from momas.sim.mujoco_robot import track_trajectory

            summary["execution"] = track_trajectory(trajectory)
        out["timed_trajectory"] = summary
    if args.rosbag is not None:
        from momas.ros_bag import write_bag

        out["rosbag"] = write_bag(args.rosbag, task, rows, recorder, trajectory)
    if trajectory is not None:
        try:
            write_text_atomic(args.timed_trajectory, text)
        except OSError as exc:
            raise output_error("timed_trajectory", args.timed_trajectory, exc) from None
    return out


def motion_outputs_text(outputs: dict) -> str:
    """The summary's lines for the outputs (empty without any)."""
    lines = []
    if "timed_trajectory" in outputs:
        t = outputs["timed_trajectory"]
        lines.append(f"timed trajectory: {t['duration_s']:.2f} s, {t['samples']} samples at {t['sample_hz']:g} Hz "
                     f"-> {t['path']}")
        if "execution" in t:
            e = t["execution"]["tracking_error_mm"]
            lines.append(f"  executed in MuJoCo: tracking error max {e['max']:.2f} mm, RMS {e['rms']:.2f} mm")
    if "rosbag" in outputs:
        b = outputs["rosbag"]
        lines.append(f"ROS 2 bag: {sum(b['messages'].values())} messages -> {b['path']}")
    return "\n".join(lines)
