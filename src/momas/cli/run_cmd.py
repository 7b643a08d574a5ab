"""`momas run`: one task, a summary or one JSON object, optionally a trace."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from momas.api import DEFAULT_MAX_ITERATIONS, DEFAULT_STEPS, DEFAULT_TOLERANCE_MM, TaskRequest, result_json, run_task
from momas.cli.args import finite, floats, ints
from momas.cli.robot_options import add_robot_backend_option, add_robot_option
from momas.cli.runtime_args import add_runtime_options, runtime_options, setup_logging
from momas.errors import InvalidInput
from momas.robot.catalog import DEFAULT_ROBOT
from momas.robot.workspace import reach_radius_mm, vertical_reach_mm
from momas.sniffer import SniffLog
from momas.trace import write_trace

EXIT_UNREACHABLE = 3
# Options whose value may start with a minus sign ("--target -330,-630,1080").
VALUE_OPTIONS = {"--target", "--base", "--joints", "--steps"}


def register(commands) -> None:
    run = commands.add_parser("run", help="run one task (a thesis scenario or a target) and print a summary")
    where = run.add_mutually_exclusive_group(required=True)
    where.add_argument("--scenario", type=int, metavar="N", help="thesis scenario 1..5")
    where.add_argument("--target", type=floats(3), metavar="X,Y,Z", help="target in the world frame (mm)")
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
    parser.add_argument("--steps", type=floats(3), default=DEFAULT_STEPS, metavar="J,T,R",
                        help="footsteps: joint (deg), base translation (mm), base rotation (deg); default 1,5,1")
    parser.add_argument("--fail-joints", type=ints, default=(), metavar="I[,J...]",
                        help="joints (numbered from 1) broken from the start: stuck at their angle")
    parser.add_argument("--fail-base", action="store_true", help="the mobile base is broken: it stays where it is")
    parser.add_argument("--compat", choices=["thesis"], help="reproduce the original program (SYSTEM.md section 8)")
    parser.add_argument("--tolerance", type=finite, default=DEFAULT_TOLERANCE_MM, metavar="MM",
                        help=f"stop when the error is below this (mm); default {DEFAULT_TOLERANCE_MM:g}")
    parser.add_argument("--max-iterations", type=int, default=DEFAULT_MAX_ITERATIONS, metavar="N",
                        help=f"round limit; default {DEFAULT_MAX_ITERATIONS}")
    add_robot_option(parser)


def request_from_args(args: argparse.Namespace) -> TaskRequest:
    return TaskRequest(
        scenario=args.scenario,
        target_mm=args.target,
        base=args.base,
        joints_deg=args.joints,
        steps=args.steps,
        fail_joints=args.fail_joints,
        fail_base=args.fail_base,
        compat=args.compat,
        tolerance_mm=args.tolerance,
        max_iterations=args.max_iterations,
        robot=args.robot,
    )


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
    if args.json:
        print(json.dumps(data))
    else:
        print(summary_text(data))
        if result.status == "unreachable":
            low, high = vertical_reach_mm(result.task.model)
            print(f"  reach      the effector's height spans [{max(low, 0.0):.2f}, {high:.2f}] mm; "
                  f"the target is at {data['target_mm'][2]:g} mm")
            if not result.task.model.base.mobile:
                print(f"  reach      the fixed base reaches {reach_radius_mm(result.task.model):.2f} mm from its origin")
    return EXIT_UNREACHABLE if result.status == "unreachable" else 0


def summary_text(data: dict) -> str:
    """A short readable summary of a `momas run` result."""
    title = f"scenario {data['scenario']}" if data["scenario"] is not None else "target"
    mode = " (thesis-compatible)" if data["compat"] else ""
    unit = "deg" if data["base"]["theta_unit"] == "deg" else "(thesis units)"
    faults = []
    if data["faults"]["joints"]:
        faults.append("joints " + ", ".join(map(str, data["faults"]["joints"])))
    if data["faults"]["base"]:
        faults.append("base")
    j, t, r = data["steps"]
    lines = [
        f"{title}{mode}: {data['status']} after {data['iterations']} iterations",
        f"  error      {data['error_mm']:.4f} mm (initial {data['initial_error_mm']:.4f} mm, tolerance {data['tolerance_mm']:g} mm)",
        f"  target     ({', '.join(f'{v:g}' for v in data['target_mm'])}) mm",
        f"  effector   ({', '.join(f'{v:.4f}' for v in data['effector_mm'])}) mm",
        f"  joints     ({', '.join(f'{v:.4g}' for v in data['joints_deg'])}) "
        f"{'deg' if set(data.get('joint_units', ['deg'])) == {'deg'} else '(' + ', '.join(data['joint_units']) + ')'}",
        f"  base       x {data['base']['x_mm']:.2f} mm, y {data['base']['y_mm']:.2f} mm, theta {data['base']['theta']:.4g} {unit}",
        f"  steps      joint {j:g} deg, translation {t:g} mm, rotation {r:g} {unit}",
        f"  faults     {', '.join(faults) if faults else 'none'}",
    ]
    if data.get("robot") not in (None, DEFAULT_ROBOT):
        lines.insert(1, f"  robot      {data['robot']}")
    sim = data.get("simulator")
    if sim:
        lines.append(f"  simulator  {sim['backend']}: error {sim['error_mm']:.4f} mm measured in the simulator, "
                     f"{sim['moves_executed']} moves, {sim['settle_timeouts']} settle timeouts")
    return "\n".join(lines)
