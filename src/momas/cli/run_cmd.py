"""`momas run`: one task, a summary or one JSON object, optionally a trace.

SIGINT or SIGTERM ends the run between rounds: the trace, the sniff and the summary or JSON of the
rounds done are written (status "interrupted"), one line on stderr says so, exit 130 or 143."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path

from momas.api import resolve, run_task
from momas.cli.interrupts import StopOnSignals, exit_code
from momas.cli.robot_options import add_robot_backend_option
from momas.cli.log_level import runtime_reports
from momas.cli.motion_outputs import (add_motion_output_options, check_motion_outputs, motion_outputs_text,
                                      recorder_for, wants_motion_outputs, write_motion_outputs)
from momas.cli.runtime_args import add_runtime_options, runtime_options
from momas.cli.task_options import add_field_option, add_task_options, request_from_args, value_options
from momas.control.trace_log import TraceLog
from momas.io_atomic import check_output_path, output_error, sweep_stale_temp_files
from momas.present.summary import result_summary
from momas.result import result_json
from momas.sniffer import SniffLog
from momas.trace import TraceFile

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
    add_motion_output_options(run)
    run.set_defaults(handler=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    request = request_from_args(args)
    if args.trace is not None:
        check_output_path("trace", args.trace)
        sweep_stale_temp_files(Path(args.trace).resolve().parent, Path(args.trace).name)
    runtime_reports(args.log_level)
    task = resolve(request)
    check_motion_outputs(args, task)
    trace_file = _trace_file(args.trace, task) if args.trace is not None else None
    # Only the first and last rows are kept (memory flat in a long run); the trace file gets every
    # row as it comes. A task with obstacles keeps every row: its result counts the collisions; so
    # does one with a timed trajectory or a bag: they go through every state.
    recorder = recorder_for(args)
    listeners = [listener for listener in (trace_file, recorder and recorder.row) if listener]
    trace = TraceLog(keep_all=bool(task.obstacles) or wants_motion_outputs(args), listeners=listeners)
    sniff = SniffLog(args.sniff) if args.sniff is not None else None
    observers = [observer for observer in (sniff, recorder and recorder.message) if observer]
    try:
        with StopOnSignals() as stop:
            result = run_task(task, args.runtime, _fan_out(observers), runtime_options(args), args.robot_backend,
                              on_supervisor=stop.attach, trace=trace)
        motion = write_motion_outputs(args, task, trace.rows, recorder, args.robot_backend)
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
            raise output_error("trace", args.trace, exc) from None
    data = {**result_json(result), **motion}
    print(json.dumps(data) if args.json else "\n".join(filter(None, (result_summary(result, data),
                                                                       motion_outputs_text(motion)))))
    if result.status == "interrupted":
        written = [what for what, path in (("the trace", args.trace), ("the sniff", args.sniff)) if path is not None]
        print(f"momas run: interrupted by {signal.Signals(stop.signum).name} after {result.rounds} rounds"
              f"{'; wrote ' + ' and '.join(written) + ' of the rounds done' if written else ''}", file=sys.stderr)
        return exit_code(stop.signum)
    if result.status == "unreachable":
        return EXIT_UNREACHABLE
    return EXIT_DEGRADED if result.degraded and not args.accept_degraded else 0


def _fan_out(observers):
    """One observer calling each of `observers` in turn (None for none, the one for one)."""
    if len(observers) < 2:
        return observers[0] if observers else None
    return lambda message: [observer(message) for observer in observers]


def _trace_file(path: str, task) -> TraceFile:
    try:
        return TraceFile(path, task)
    except OSError as exc:
        raise output_error("trace", path, exc) from None
