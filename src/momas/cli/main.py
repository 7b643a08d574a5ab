"""The `momas` command line: parse, call the API, present.

Each command lives in its own module with a `register(subparsers)` function that adds its parser
and sets `handler`; add a command by adding its module to COMMANDS. Exit codes: 0 ok, 2 bad input
(one line on stderr naming the option), 3 unreachable target, 4 the agent platform failed,
5 a degraded run (agents lost; docs/failures.md).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from momas import __version__
from momas.cli import (agents_cmd, bench_cmd, compare_cmd, evaluate_cmd, export_cmd, report_cmd, robots_cmd, run_cmd,
                       schema_cmd, serve_cmd, sniff_cmd, sweep_cmd, validate_fk_cmd)
from momas.cli.args import Parser, join_negative_values, option_name
from momas.errors import MomasError

COMMANDS = (run_cmd, bench_cmd, sweep_cmd, report_cmd, compare_cmd, robots_cmd, validate_fk_cmd, export_cmd,
            sniff_cmd, agents_cmd, serve_cmd, evaluate_cmd, schema_cmd)


def build_parser() -> Parser:
    parser = Parser(prog="momas", description="Multi-agent Contract-Net controller for mobile manipulators.")
    parser.add_argument("--version", action="version", version=f"momas {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        command.register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    value_options = set().union(*(getattr(c, "VALUE_OPTIONS", set()) for c in COMMANDS))
    args = build_parser().parse_args(join_negative_values(sys.argv[1:] if argv is None else argv, value_options))
    try:
        return args.handler(args)
    except MomasError as exc:
        print(f"momas {args.command}: error: {option_name(str(exc))}", file=sys.stderr)
        return exc.exit_code
