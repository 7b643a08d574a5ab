"""The `momas` command line: parse, call the API, present. Exit codes: 0 ok, 2 bad input,
3 unreachable target."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from momas import __version__
from momas.api import DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE_MM, TaskRequest, result_json, run_task
from momas.errors import InvalidInput, MomasError
from momas.trace import write_trace

EXIT_UNREACHABLE = 3
# Options whose value may start with a minus sign ("--target -330,-630,1080").
_VALUE_OPTIONS = {"--target", "--base", "--joints", "--steps"}
_FIELD = re.compile(r"^([a-z_]+): ")


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _floats(count: int | None):
    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
        if any(not math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"values must be finite numbers, got {text!r}")
        if count is not None and len(values) != count:
            raise argparse.ArgumentTypeError(f"expected {count} comma-separated numbers, got {text!r}")
        return values
    return parse


def _ints(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="momas", description="Multi-agent Contract-Net controller for mobile manipulators.")
    parser.add_argument("--version", action="version", version=f"momas {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = commands.add_parser("run", help="run one task (a thesis scenario or a target) and print a summary")
    where = run.add_mutually_exclusive_group(required=True)
    where.add_argument("--scenario", type=int, metavar="N", help="thesis scenario 1..5")
    where.add_argument("--target", type=_floats(3), metavar="X,Y,Z", help="target in the world frame (mm)")
    run.add_argument("--base", type=_floats(3), metavar="X,Y,THETA",
                     help="initial base: x, y (mm), heading (deg; thesis units with --compat thesis); default 0,0,0")
    run.add_argument("--joints", type=_floats(None), metavar="Q1,...,Q6", help="initial joints (deg); default all 0")
    run.add_argument("--steps", type=_floats(3), default=(1.0, 5.0, 1.0), metavar="J,T,R",
                     help="footsteps: joint (deg), base translation (mm), base rotation (deg); default 1,5,1")
    run.add_argument("--fail-joints", type=_ints, default=(), metavar="I[,J...]",
                     help="joints (numbered from 1) broken from the start: stuck at their angle")
    run.add_argument("--fail-base", action="store_true", help="the mobile base is broken: it stays where it is")
    run.add_argument("--compat", choices=["thesis"], help="reproduce the original program (SYSTEM.md section 8)")
    run.add_argument("--tolerance", type=_finite, default=DEFAULT_TOLERANCE_MM, metavar="MM",
                     help=f"stop when the error is below this (mm); default {DEFAULT_TOLERANCE_MM:g}")
    run.add_argument("--max-iterations", type=int, default=DEFAULT_MAX_ITERATIONS, metavar="N",
                     help=f"round limit; default {DEFAULT_MAX_ITERATIONS}")
    run.add_argument("--trace", metavar="PATH", help="write the trace (TSV) here")
    run.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    run.set_defaults(handler=cmd_run)

    bench = commands.add_parser("bench", help="measure Contract-Net rounds per second (direct runtime)")
    bench.add_argument("--repeats", type=int, default=20, metavar="N", help="timed repeats; the best counts")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(handler=cmd_bench)
    return parser


def cmd_run(args: argparse.Namespace) -> int:
    request = TaskRequest(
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
    )
    if args.trace:
        folder = Path(args.trace).resolve().parent
        if not folder.is_dir():
            raise InvalidInput(f"trace: the folder {folder} does not exist")
    result = run_task(request)
    if args.trace:
        try:
            write_trace(result, args.trace)
        except OSError as exc:
            raise InvalidInput(f"trace: cannot write {args.trace}: {exc.strerror or exc}") from None
    data = result_json(result)
    print(json.dumps(data) if args.json else summary_text(data))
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
        f"  joints     ({', '.join(f'{v:.4g}' for v in data['joints_deg'])}) deg",
        f"  base       x {data['base']['x_mm']:.2f} mm, y {data['base']['y_mm']:.2f} mm, theta {data['base']['theta']:.4g} {unit}",
        f"  steps      joint {j:g} deg, translation {t:g} mm, rotation {r:g} {unit}",
        f"  faults     {', '.join(faults) if faults else 'none'}",
    ]
    return "\n".join(lines)


def cmd_bench(args: argparse.Namespace) -> int:
    from momas.bench import bench_direct

    if args.repeats < 1:
        raise InvalidInput(f"repeats: must be an integer >= 1, got {args.repeats}")
    data = bench_direct(args.repeats)
    if args.json:
        print(json.dumps(data))
    else:
        print(f"{data['benchmark']}: {data['rounds']} rounds, best of {data['repeats']}: "
              f"{data['best_s'] * 1000:.2f} ms")
        print(f"  {data['rounds_per_s']:,.0f} rounds/s ({data['us_per_round']:.1f} us per round), "
              f"{data['deliveries_per_s']:,.0f} message deliveries/s, {data['agents']} agents")
    return 0


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """Turn "--target -330,-630,1080" into "--target=-330,-630,1080" so argparse takes the value."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token in _VALUE_OPTIONS and i + 1 < len(argv) and re.match(r"^-[\d.]", argv[i + 1]):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            out.append(token)
            i += 1
    return out


def _option_name(message: str) -> str:
    """Name fields as the CLI options they come from ("fail_joints: ..." -> "--fail-joints: ...")."""
    return _FIELD.sub(lambda m: "--" + m.group(1).replace("_", "-") + ": ", message, count=1)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    try:
        return args.handler(args)
    except MomasError as exc:
        print(f"momas {args.command}: error: {_option_name(str(exc))}", file=sys.stderr)
        return exc.exit_code
