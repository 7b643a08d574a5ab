"""`momas run --timed-trajectory PATH.json [--sample-hz HZ]` and `--rosbag DIR`: the options of the
run's motion outputs and their lines in the summary. The outputs themselves are sinks
(momas.outputs.motion_sinks: the timed trajectory within the robot's limits, executed in MuJoCo
with `--robot-backend mujoco`, and the ROS 2 bag), checked before the run and made after it.
"""

from __future__ import annotations

from momas.cli.args import finite
from momas.robot.timed_trajectory import DEFAULT_SAMPLE_HZ, MAX_SAMPLE_HZ, MIN_SAMPLE_HZ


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
