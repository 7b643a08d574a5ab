"""The `momas` command line: parse, call the API, present.

Each command lives in its own module with a `register(subparsers)` function that adds its parser
and sets `handler`; add a command by adding its module to COMMANDS. Exit codes: 0 ok, 2 bad input
(one line on stderr naming the option, or the extra a command needs), 3 unreachable target, 4 the
agent platform failed, 5 a degraded run (agents lost; docs/failures.md), 141 stdout closed by its
reader (128 + SIGPIPE, as a shell reports a tool SIGPIPE ended), 130 SIGINT, 143 SIGTERM (one line
on stderr; `momas run` writes what the rounds done produced first): docs/interrupts.md.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence

from momas import __version__
from momas.cli import (agents_cmd, bench_cmd, compare_cmd, evaluate_cmd, export_cmd, report_cmd, robots_cmd, run_cmd,
                       schema_cmd, serve_cmd, sniff_cmd, sweep_cmd, validate_fk_cmd)
from momas.cli import end_of_start_up
from momas.cli.args import Parser, join_negative_values, option_name
from momas.cli.interrupts import Interrupted, exit_code, raise_swallowed, terminate_like_ctrl_c
from momas.cli.log_level import add_log_level_option, configure_logging
from momas.errors import MomasError
from momas.optional import missing_extra

EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE
COMMANDS = (run_cmd, bench_cmd, sweep_cmd, report_cmd, compare_cmd, robots_cmd, validate_fk_cmd, export_cmd,
            sniff_cmd, agents_cmd, serve_cmd, evaluate_cmd, schema_cmd)


def build_parser() -> Parser:
    parser = Parser(prog="momas", description="Multi-agent Contract-Net controller for mobile manipulators.")
    parser.add_argument("--version", action="version", version=f"momas {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    add_log_level_option(parser)
    for command in COMMANDS:
        command.register(commands)
    for command_parser in commands.choices.values():  # also after the command: momas run --log-level debug
        add_log_level_option(command_parser, default=argparse.SUPPRESS)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    end_of_start_up()
    value_options = set().union(*(getattr(c, "VALUE_OPTIONS", set()) for c in COMMANDS))
    args = build_parser().parse_args(join_negative_values(sys.argv[1:] if argv is None else argv, value_options))
    configure_logging(args.log_level)
    terminate_like_ctrl_c()
    try:
        code = args.handler(args)
        sys.stdout.flush()  # here, where a closed pipe is caught, not at the interpreter's exit
        raise_swallowed()
        return code
    except ImportError as exc:  # a package of an extra that is not installed: one line, exit 2
        missing = missing_extra(args.command, exc)
        if missing is None:
            raise
        print(missing, file=sys.stderr)
        return missing.exit_code
    except MomasError as exc:
        print(f"momas {args.command}: error: {option_name(exc)}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (Interrupted)
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
        print(f"momas {args.command}: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return exit_code(signum)


def _quiet_broken_pipe() -> int:
    """The reader of stdout went away (`momas run ... | head -2`): stop without a word, as Unix
    tools do, with the shell's status of a process SIGPIPE ended. stdout goes to /dev/null so that
    the interpreter's last flush at exit does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return EXIT_BROKEN_PIPE
