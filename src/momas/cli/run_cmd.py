"""`momas run`: one task, a summary or one JSON object, optionally a trace."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from momas.api import DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE_MM, TaskRequest, run_task
from momas.api import DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG
from momas.control.step_policy import STEP_POLICIES
from momas.control.trajectory import TRAJECTORY_KINDS, parse_params_text
from momas.scenarios.files import load_scenario_file
from momas.cli.args import finite, floats, ints
from momas.cli.robot_options import add_robot_backend_option, add_robot_option
from momas.cli.runtime_args import add_runtime_options, runtime_options, setup_logging
from momas.errors import InvalidInput
from momas.present.summary import result_summary
from momas.result import result_json
from momas.sniffer import SniffLog
from momas.trace import write_trace

EXIT_UNREACHABLE = 3
# Options whose value may start with a minus sign ("--target -330,-630,1080").
VALUE_OPTIONS = {"--target", "--base", "--joints", "--steps", "--target-orientation"}


def register(commands) -> None:
    run = commands.add_parser("run", help="run one task (a thesis scenario or a target) and print a summary")
    where = run.add_mutually_exclusive_group(required=True)
    where.add_argument("--scenario", type=int, metavar="N", help="thesis scenario 1..5")
    where.add_argument("--target", type=floats(3), metavar="X,Y,Z", help="target in the world frame (mm)")
    where.add_argument("--scenario-file", metavar="PATH.yaml",
                       help="a scenario file (target, pose, steps, policy, faults, trajectory...); options given override it")
    add_task_options(run)
    run.add_argument("--trace", metavar="PATH", help="write the trace (TSV) here")
    run.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    add_robot_backend_option(run)
    add_runtime_options(run)
    run.add_argument("--sniff", metavar="PATH", help="record every ACL message here (JSON lines; see momas sniff)")
    run.set_defaults(handler=cmd_run)


def add_task_options(parser: argparse.ArgumentParser) -> None:
    """The options that describe a task (shared by the commands that run tasks)."""
    parser.add_argument("--base", type=floats(3), metavar="X,Y,THETA",
                        help="initial base: x, y (mm), heading (deg; thesis units with --compat thesis); default 0,0,0")
    parser.add_argument("--joints", type=floats(None), metavar="Q1,...,Qn",
                        help="initial joints (deg; mm for prismatic joints); default all 0")
    parser.add_argument("--steps", type=floats(3), metavar="J,T,R",
                        help="footsteps: joint (deg), base translation (mm), base rotation (deg); default 1,5,1")
    parser.add_argument("--fail-joints", type=ints, metavar="I[,J...]",
                        help="joints (numbered from 1) broken from the start: stuck at their angle")
    parser.add_argument("--fail-base", action="store_true", default=None, help="the mobile base is broken: it stays where it is")
    parser.add_argument("--compat", choices=["thesis"], help="reproduce the original program (SYSTEM.md section 8)")
    parser.add_argument("--tolerance", type=finite, dest="tolerance_mm", metavar="MM",
                        help=f"stop when the error is below this (mm); default {DEFAULT_TOLERANCE_MM:g}")
    parser.add_argument("--max-iterations", type=int, metavar="N",
                        help=f"round limit; default {DEFAULT_MAX_ITERATIONS}")
    add_robot_option(parser, default=None)
    add_beyond_thesis_options(parser)


def add_beyond_thesis_options(parser: argparse.ArgumentParser) -> None:
    """Options of the features beyond the thesis (all off by default)."""
    parser.add_argument("--step-policy", choices=STEP_POLICIES,
                        help="footsteps: fixed (the thesis), halving when no agent improves, fuzzy per agent, "
                             "or adaptive (Rprop-like per agent: grow on repeated wins, halve on reversals); default fixed")
    parser.add_argument("--min-steps", type=floats(3), metavar="J,T,R",
                        help="smallest footsteps of halving/fuzzy/adaptive (deg, mm, deg); default 0.0001,0.001,0.0001")
    parser.add_argument("--escapes", type=int, metavar="N",
                        help="restarts from local minima (perturbation, then back to the best minimum); default 0")
    parser.add_argument("--seed", type=int, metavar="N", help="seed of the escapes' perturbations; default 0")
    parser.add_argument("--fault-at", type=int, dest="fault_at_round", metavar="ROUND",
                        help="the parts of --fail-joints/--fail-base break when this round opens")
    parser.add_argument("--silent-fault", action="store_true", default=None,
                        help="the broken parts are not reported; the supervisor detects them from the state feedback")
    parser.add_argument("--target-orientation", type=floats(3), dest="target_orientation_deg", metavar="PSI,THETA,PHI",
                        help="effector orientation target (deg; world frame, Euler z-x-z of SYSTEM.md section 1)")
    parser.add_argument("--orientation-weight", type=finite, dest="orientation_weight_mm_per_deg",
                        metavar="MM_PER_DEG", help="f_obj = norm of (position error, this x orientation error); "
                        f"default {DEFAULT_ORIENTATION_WEIGHT_MM_PER_DEG:g}")
    parser.add_argument("--trajectory", choices=TRAJECTORY_KINDS, help="a moving target, starting from --target")
    parser.add_argument("--trajectory-params", nargs="+", metavar="KEY=VALUE",
                        help="centre=X,Y,Z radius= amplitude= period= speed= (mm per round) direction=X,Y,Z rounds=")


# The options that set a TaskRequest field of the same name (the others: --target, --joints,
# --trajectory-params); an option not given is None and leaves the field to the request's default or
# the scenario file.
_TASK_FIELDS = ("scenario", "base", "steps", "fail_joints", "fail_base", "compat", "tolerance_mm",
                "max_iterations", "robot", "step_policy", "min_steps", "escapes", "seed", "fault_at_round",
                "silent_fault", "target_orientation_deg", "orientation_weight_mm_per_deg", "trajectory")


def request_from_args(args: argparse.Namespace) -> TaskRequest:
    """The task of the options; with --scenario-file, the file's task with the options given on top."""
    given = {name: getattr(args, name) for name in _TASK_FIELDS}
    given.update(target_mm=args.target, joints_deg=args.joints,
                 trajectory_params=parse_params_text(args.trajectory_params) if args.trajectory_params else None)
    given = {name: value for name, value in given.items() if value is not None}
    if getattr(args, "scenario_file", None) is None:
        return TaskRequest(**given)
    return replace(load_scenario_file(args.scenario_file), **given)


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
    return EXIT_UNREACHABLE if result.status == "unreachable" else 0
