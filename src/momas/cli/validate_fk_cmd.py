"""`momas validate-fk`: our forward kinematics against Robotics Toolbox, PyBullet or MuJoCo."""

from __future__ import annotations

import argparse
import json

from momas.cli.robot_options import add_robot_option
from momas.fk_check import AGAINST, validate_fk
from momas.robot.catalog import load_robot

TOLERANCE_MM = 0.001
EXIT_MISMATCH = 1


def register(commands) -> None:
    check = commands.add_parser("validate-fk", help="compare our forward kinematics with an independent library")
    check.add_argument("--against", choices=AGAINST, required=True, help="the library to compare with")
    add_robot_option(check)
    check.add_argument("--samples", type=int, default=1000, metavar="N", help="random configurations; default 1000")
    check.add_argument("--seed", type=int, default=0, help="random seed; default 0")
    check.add_argument("--json", action="store_true", help="print one JSON object")
    check.set_defaults(handler=cmd_validate_fk)


def cmd_validate_fk(args: argparse.Namespace) -> int:
    data = validate_fk(load_robot(args.robot), args.against, args.samples, args.seed)
    data["tolerance_mm"] = TOLERANCE_MM
    data["passed"] = data["max_error_mm"] < TOLERANCE_MM
    if args.json:
        print(json.dumps(data))
    else:
        print(f"{data['robot']} vs {data['against']} {data['library_version']}: {data['samples']} configurations, "
              f"max position difference {data['max_error_mm']:.3g} mm (mean {data['mean_error_mm']:.3g} mm): "
              f"{'ok' if data['passed'] else 'MISMATCH'} (tolerance {TOLERANCE_MM:g} mm)")
    return 0 if data["passed"] else EXIT_MISMATCH
