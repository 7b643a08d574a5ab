"""`momas compare`: agents vs two classical IK methods on the 5 scenarios x 3 fault cases."""

from __future__ import annotations

import argparse
import json

from momas.api import DEFAULT_STEPS
from momas.cli.args import floats, integer
from momas.cli.robot_options import add_robot_option
from momas.cli.sweep_cmd import fault_list, scenario_list
from momas.experiments.fault_cases import FAULT_KEYS, fault_keys_help
from momas.scenarios import THESIS_SCENARIOS

VALUE_OPTIONS = {"--steps"}


def register(commands) -> None:
    compare = commands.add_parser("compare", help="agents vs classical inverse kinematics (5 scenarios x 3 faults)")
    compare.add_argument("--compat", choices=["thesis"], help="reproduce the original program (docs/spec.md section 8)")
    add_robot_option(compare)
    compare.add_argument("--scenarios", type=scenario_list, default=THESIS_SCENARIOS, metavar="LIST",
                         help="thesis scenarios, e.g. 1-5 or 1,3; default 1-5")
    compare.add_argument("--faults", type=fault_list, default=FAULT_KEYS, metavar="LIST",
                         help=f"fault cases among {fault_keys_help()}; default all three")
    compare.add_argument("--steps", type=floats(3), default=DEFAULT_STEPS, metavar="J,T,R",
                         help="the agents' footsteps; default 1,5,1 (the thesis's retained triple)")
    compare.add_argument("--repeats", type=integer, default=3, metavar="N",
                         help="solves per case; the median wall time is reported; default 3")
    compare.add_argument("--json", action="store_true", help="print one JSON object instead of the Markdown table")
    compare.set_defaults(handler=cmd_compare)


def cmd_compare(args: argparse.Namespace) -> int:
    from momas.experiments.compare import compare, markdown_table

    data = compare(args.compat, tuple(args.steps), args.repeats, args.scenarios, args.faults, args.robot)
    print(json.dumps(data) if args.json else markdown_table(data), end="\n" if args.json else "")
    return 0
