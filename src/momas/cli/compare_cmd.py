"""`momas compare`: agents vs two classical IK methods on the 5 scenarios x 3 fault cases."""

from __future__ import annotations

import argparse
import json

from momas.api import DEFAULT_STEPS
from momas.cli.args import floats

VALUE_OPTIONS = {"--steps"}


def register(commands) -> None:
    compare = commands.add_parser("compare", help="agents vs classical inverse kinematics (5 scenarios x 3 faults)")
    compare.add_argument("--compat", choices=["thesis"], help="reproduce the original program (SYSTEM.md section 8)")
    compare.add_argument("--steps", type=floats(3), default=DEFAULT_STEPS, metavar="J,T,R",
                         help="the agents' footsteps; default 1,5,1 (the thesis's retained triple)")
    compare.add_argument("--repeats", type=int, default=3, metavar="N",
                         help="solves per case; the median wall time is reported; default 3")
    compare.add_argument("--json", action="store_true", help="print one JSON object instead of the Markdown table")
    compare.set_defaults(handler=cmd_compare)


def cmd_compare(args: argparse.Namespace) -> int:
    from momas.experiments.compare import compare, markdown_table

    data = compare(args.compat, tuple(args.steps), args.repeats)
    print(json.dumps(data) if args.json else markdown_table(data), end="\n" if args.json else "")
    return 0
