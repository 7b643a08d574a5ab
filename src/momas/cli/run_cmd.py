"""`momas run`: one task, a summary or one JSON object, optionally a trace."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from momas.api import run_task
from momas.cli.robot_options import add_robot_backend_option
from momas.cli.runtime_args import add_runtime_options, runtime_options, setup_logging
from momas.cli.task_options import add_field_option, add_task_options, request_from_args, value_options
from momas.errors import InvalidInput
from momas.present.summary import result_summary
from momas.result import result_json
from momas.sniffer import SniffLog
from momas.trace import write_trace

EXIT_UNREACHABLE = 3
EXIT_DEGRADED = 5  # some agents were lost during the run (docs/failures.md); 0 with --accept-degraded
# Options whose value may start with a minus sign ("--target -330,-630,1080").
VALUE_OPTIONS = value_options()


def register(commands) -> None:
    run = commands.add_parser("run", help="run one task (a thesis scenario or a target) and print a summary")
    where = run.add_mutually_exclusive_group(required=True)
    add_field_option(where, "scenario")
    add_field_option(where, "target_mm")
    where.add_argument("--scenario-file", metavar="PATH.yaml",
                       help="a scenario file (target, pose, steps, policy, faults, trajectory...); options given override it")
    add_task_options(run)
    run.add_argument("--trace", metavar="PATH", help="write the trace (TSV) here")
    run.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    add_robot_backend_option(run)
    add_runtime_options(run)
    run.add_argument("--accept-degraded", action="store_true",
                     help=f"exit 0 (not {EXIT_DEGRADED}) when agents were lost during the run (\"degraded\": true)")
    run.add_argument("--sniff", metavar="PATH", help="record every ACL message here (JSON lines; see momas sniff)")
    run.set_defaults(handler=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    request = request_from_args(args)
    if args.trace:
        folder = Path(args.trace).resolve().parent
        if not folder.is_dir():
            raise InvalidInput(f"trace: the folder {folder} does not exist")
    setup_logging()
    sniff = SniffLog(args.sniff) if args.sniff else None
    try:
        result = run_task(request, args.runtime, sniff, runtime_options(args), args.robot_backend)
    except BaseException:
        if sniff is not None:
            sniff.discard()
        raise
    if sniff is not None:
        sniff.close()
    if args.trace:
        try:
            write_trace(result, args.trace)
        except OSError as exc:
            raise InvalidInput(f"trace: cannot write {args.trace}: {exc.strerror or exc}") from None
    data = result_json(result)
    print(json.dumps(data) if args.json else result_summary(result, data))
    if result.status == "unreachable":
        return EXIT_UNREACHABLE
    return EXIT_DEGRADED if result.degraded and not args.accept_degraded else 0
