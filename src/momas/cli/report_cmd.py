"""`momas report DIR`: figures, tables and one self-contained HTML page from a sweep folder."""

from __future__ import annotations

import argparse
from pathlib import Path

from momas.cli.args import integer
from momas.errors import InvalidInput, must_be


def register(commands) -> None:
    report = commands.add_parser("report", help="build DIR/report.html, DIR/figures/*.png and *.svg, DIR/tables/* from a sweep")
    report.add_argument("dir", metavar="DIR", help="a folder written by momas sweep")
    report.add_argument("--repeats", type=integer, default=3, metavar="N",
                        help="solves per case in the classical comparison (median wall time); default 3")
    report.set_defaults(handler=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    from momas.experiments.report import build_report

    if not Path(args.dir).is_dir():
        raise InvalidInput("dir", f"no folder {args.dir}")
    if args.repeats < 1:
        raise must_be("repeats", "an integer >= 1", f"{args.repeats}")
    path = build_report(args.dir, args.repeats)
    print(f"report: {path} (figures in {path.parent / 'figures'}, tables in {path.parent / 'tables'})")
    return 0
