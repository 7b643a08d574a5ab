"""`momas run`: one task, a summary or one JSON object, optionally a trace."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from momas.api import resolve, run_task
from momas.cli.robot_options import add_robot_backend_option
from momas.cli.runtime_args import add_runtime_options, runtime_options, setup_logging
from momas.cli.task_options import add_field_option, add_task_options, request_from_args, value_options
from momas.control.trace_log import TraceLog
from momas.errors import InvalidInput
from momas.present.summary import result_summary
from momas.result import result_json
from momas.sniffer import SniffLog
from momas.trace import TraceFile

EXIT_UNREACHABLE = 3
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
    run.add_argument("--sniff", metavar="PATH", help="record every ACL message here (JSON lines; see momas sniff)")
    run.set_defaults(handler=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    request = request_from_args(args)
    if args.trace:
        folder = Path(args.trace).resolve().parent
        if not folder.is_dir():
            raise InvalidInput(f"trace: the folder {folder} does not exist")
    setup_logging()
    task = resolve(request)
    trace_file = _trace_file(args.trace, task) if args.trace else None
    # Only the first and last rows are kept (memory flat in a long run); the trace file gets every
    # row as it comes. A task with obstacles keeps every row: its result counts the collisions.
    trace = TraceLog(keep_all=bool(task.obstacles), listeners=[trace_file] if trace_file else ())
    sniff = SniffLog(args.sniff) if args.sniff else None
    try:
        result = run_task(task, args.runtime, sniff, runtime_options(args), args.robot_backend, trace)
    except BaseException:
        for output in (sniff, trace_file):
            if output is not None:
                output.discard()
        raise
    if sniff is not None:
        sniff.close()
    if trace_file is not None:
        try:
            trace_file.commit()
        except OSError as exc:
            raise InvalidInput(f"trace: cannot write {args.trace}: {exc.strerror or exc}") from None
    data = result_json(result)
    print(json.dumps(data) if args.json else result_summary(result, data))
    return EXIT_UNREACHABLE if result.status == "unreachable" else 0


def _trace_file(path: str, task) -> TraceFile:
    try:
        return TraceFile(path, task)
    except OSError as exc:
        raise InvalidInput(f"trace: cannot write {path}: {exc.strerror or exc}") from None
