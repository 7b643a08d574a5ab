"""`momas export-urdf` / `momas export-mjcf`: the robot model as a file for other tools."""

from __future__ import annotations

import argparse
from pathlib import Path

from momas.cli.robot_options import add_robot_option
from momas.io_atomic import check_output_path, output_error, sweep_stale_temp_files, write_text_atomic
from momas.robot.catalog import load_robot
from momas.robot.export import to_mjcf, to_urdf

FORMATS = {"export-urdf": ("URDF", to_urdf), "export-mjcf": ("MJCF (MuJoCo)", to_mjcf)}


def register(commands) -> None:
    for command, (label, _) in FORMATS.items():
        parser = commands.add_parser(command, help=f"write the robot as {label}: the base as a planar x/y/yaw chain, SI units")
        add_robot_option(parser)
        parser.add_argument("-o", "--output", metavar="PATH", help="write here (atomically); default: standard output")
        parser.set_defaults(handler=cmd_export, export=command)


def cmd_export(args: argparse.Namespace) -> int:
    text = FORMATS[args.export][1](load_robot(args.robot))
    if args.output is None:
        print(text, end="")
        return 0
    check_output_path("output", args.output)
    output = Path(args.output)
    sweep_stale_temp_files(output.resolve().parent, output.name)
    try:
        write_text_atomic(output, text)
    except OSError as exc:
        raise output_error("output", output, exc) from None
    return 0
