"""`momas run`: one task, a summary or one JSON object, optionally a trace.

SIGINT or SIGTERM ends the run between rounds: the trace, the sniff and the summary or JSON of the
rounds done are written (status "interrupted"), one line on stderr says so, exit 130 or 143."""

from __future__ import annotations

import argparse
import signal
import sys

from momas.api import resolve, run_task
from momas.cli.interrupts import StopOnSignals, exit_code
from momas.cli.robot_options import add_robot_backend_option
from momas.cli.log_level import runtime_reports
from momas.cli.motion_outputs import add_motion_output_options, motion_outputs_text
from momas.cli.runtime_args import add_runtime_options, runtime_options
from momas.cli.task_options import add_field_option, add_task_options, request_from_args, value_options
from momas.control.trace_log import TraceLog
from momas.io_atomic import check_output_path
from momas.output_formats import PATH_OUTPUTS
from momas.outputs import ResultJsonSink, motion_sinks
from momas.present.summary import result_summary
from momas.result import result_json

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
    for output in PATH_OUTPUTS:
        run.add_argument(output.option, metavar=output.metavar, help=output.help)
    run.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    add_robot_backend_option(run)
    add_runtime_options(run)
    run.add_argument("--accept-degraded", action="store_true",
                     help=f"exit 0 (not {EXIT_DEGRADED}) when agents were lost during the run (\"degraded\": true)")
    add_motion_output_options(run)
    run.set_defaults(handler=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    request = request_from_args(args)
    paths = [(output, getattr(args, output.field)) for output in PATH_OUTPUTS if getattr(args, output.field) is not None]
    for output, path in paths:
        check_output_path(output.field, path)  # before the robot is loaded; the sink opens it
    runtime_reports(args.log_level)
    task = resolve(request)
    outputs = [*motion_sinks(args.timed_trajectory, args.sample_hz, args.rosbag, args.robot_backend),
               *(output.sink(path) for output, path in paths),
               *([ResultJsonSink(sys.stdout)] if args.json else [])]
    # Only the first and last rows are kept (memory flat in a long run); the trace file gets every
    # row as it comes. A task with obstacles keeps every row: its result counts the collisions; so
    # does one with a timed trajectory or a bag (their sinks ask for every row).
    trace = TraceLog(keep_all=bool(task.obstacles))
    with StopOnSignals() as stop:
        result = run_task(task, args.runtime, None, runtime_options(args), args.robot_backend,
                          on_supervisor=stop.attach, trace=trace, outputs=outputs)
    if not args.json:
        print("\n".join(filter(None, (result_summary(result, result_json(result)),
                                      motion_outputs_text(result.outputs)))))
    if result.status == "interrupted":
        written = [output.noun for output, _ in paths]
        print(f"momas run: interrupted by {signal.Signals(stop.signum).name} after {result.rounds} rounds"
              f"{'; wrote ' + ' and '.join(written) + ' of the rounds done' if written else ''}", file=sys.stderr)
        return exit_code(stop.signum)
    if result.status == "unreachable":
        return EXIT_UNREACHABLE
    return EXIT_DEGRADED if result.degraded and not args.accept_degraded else 0
