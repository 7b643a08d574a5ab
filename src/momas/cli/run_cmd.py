"""`momas run`: one task, a summary or one JSON object, optionally a trace."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from momas.api import result_json, run_task
from momas.cli.robot_options import add_robot_backend_option
from momas.cli.runtime_args import add_runtime_options, runtime_options, setup_logging
from momas.cli.task_options import add_field_option, add_task_options, request_from_args, value_options
from momas.errors import InvalidInput
from momas.robot.catalog import DEFAULT_ROBOT
from momas.robot.workspace import reach_radius_mm, vertical_reach_mm
from momas.sniffer import SniffLog
from momas.trace import write_trace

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
    lines.extend(_beyond_thesis_lines(data))
    return "\n".join(lines)


def _beyond_thesis_lines(data: dict) -> list[str]:
    """Summary lines of the features beyond the thesis, when they are on."""
    lines = []
    if "step_policy" in data:
        lines.append(f"  policy     {data['step_policy']} (min steps {', '.join(f'{v:g}' for v in data['min_steps'])})")
    if "escapes" in data:
        e = data["escapes"]
        lines.append(f"  escapes    {e['tried']} tried, {e['improved']} improved, {e['backtracked']} backtracked")
    if "fault_timing" in data:
        t = data["fault_timing"]
        detected = ", ".join(f"{d['part']} in round {d['round']}" for d in t["detected"]) or "none"
        lines.append(f"  fault at   round {t['at_round'] or 0}{' (silent)' if t['silent'] else ''}; detected: {detected}")
    if "orientation_error_deg" in data:
        lines.append(f"  orientation error {data['orientation_error_deg']:.4f} deg")
    if "tracking" in data:
        t = data["tracking"]
        lines.append(f"  tracking   {data['trajectory']}: RMS {t['rms_mm']:.3f} mm, max {t['max_mm']:.3f} mm over {t['rounds']} rounds")
    if "obstacles" in data:
        lines.append(f"  obstacles  {data['obstacles']['count']}, collisions {data['obstacles']['collisions']}")
    return lines
