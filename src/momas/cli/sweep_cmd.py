"""`momas sweep`: the footstep study (targets x step triples x fault cases), parallel and resumable."""

from __future__ import annotations

import argparse

from momas.api import DEFAULT_MAX_ROUNDS, DEFAULT_TOLERANCE_MM
from momas.cli.renamed import add_renamed_option
from momas.cli.args import finite, floats
from momas.cli.robot_options import add_robot_option
from momas.cli.runtime_args import add_runtime_options, runtime_options
from momas.cli.vary_option import vary_text
from momas.errors import InvalidInput
from momas.experiments.fault_cases import FAULT_KEYS
from momas.experiments.sweep import DEFAULT_BASE_RADIUS_MM
from momas.experiments.sweep_options import CHOICES
from momas.experiments.vary import check_axis_options, check_vary
from momas.scenarios import THESIS_SCENARIOS


def register(commands) -> None:
    sweep = commands.add_parser("sweep", help="run the footstep study (27 step triples x 5 scenarios x 3 faults)")
    sweep.add_argument("--out", required=True, metavar="DIR", help="output folder (results.csv, traces/); re-use it to resume")
    # The options a user chooses: their names, help, defaults and values from momas.experiments.sweep_options.
    compat, steps, scenarios, faults, policy = (CHOICES[name] for name in (
        "compat", "steps_set", "scenarios", "faults", "step_policy"))
    sweep.add_argument(compat.option, choices=[c for c in compat.choices if c is not None], help=compat.help)
    add_robot_option(sweep)
    sweep.add_argument("--jobs", type=int, metavar="N", help="worker processes; default: one per CPU core")
    sweep.add_argument(steps.option, type=floats(None), default=steps.default, metavar="A,B,...", help=steps.help)
    sweep.add_argument(scenarios.option, type=scenario_list, metavar="LIST", help=scenarios.help)
    sweep.add_argument(faults.option, type=fault_list, default=faults.default, metavar="LIST", help=faults.help)
    sweep.add_argument(policy.option, choices=policy.choices, default=policy.default, help=policy.help)
    sweep.add_argument("--random-targets", type=int, metavar="N",
                       help="instead of the scenarios: N random reachable targets (arm and base start at zero)")
    sweep.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the random targets; default 0")
    sweep.add_argument("--base-radius", type=finite, default=DEFAULT_BASE_RADIUS_MM, metavar="MM",
                       help="random targets: base positions drawn within this radius (mm); default 5000")
    sweep.add_argument("--no-baselines", action="store_true",
                       help="random targets: do not run the classical IK baselines on them")
    sweep.add_argument("--tolerance", type=finite, default=DEFAULT_TOLERANCE_MM, metavar="MM",
                       help=f"stop when the error is below this (mm); default {DEFAULT_TOLERANCE_MM:g}")
    add_renamed_option(sweep, "--max-rounds", ("--max-iterations",), type=int, default=DEFAULT_MAX_ROUNDS,
                       metavar="N", help=f"round limit per run; default {DEFAULT_MAX_ROUNDS}")
    sweep.add_argument("--vary", action="append", default=[], metavar="FIELD=V1,V2,...",
                       help="also run every value of task field FIELD (any `momas run` option's field: "
                            "step_policy, tolerance_mm, broken_joints, seed...; a list's items joined by ':', "
                            "none: not given); repeat it for a product; docs/thesis.md, Sweeping any task field")
    sweep.add_argument("--executor", choices=["process", "dask"], default="process",
                       help="local processes (default) or a Dask distributed cluster")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="with --executor dask: the scheduler, e.g. tcp://host:8786")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_runtime_options(sweep)
    sweep.set_defaults(handler=cmd_sweep)


def scenario_list(text: str) -> tuple[int, ...]:
    """An argparse type: "1-5", "1,3", "2-3,5"."""
    out: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            out.extend(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected scenario numbers like 1-5 or 1,3, got {text!r}") from None
    if not out:
        raise argparse.ArgumentTypeError(f"expected at least one scenario, got {text!r}")
    return tuple(out)


def fault_list(text: str) -> tuple[str, ...]:
    """An argparse type: fault case keys (momas.experiments.fault_cases), e.g. "none,base"."""
    faults = tuple(f.strip() for f in text.split(",") if f.strip())
    if not faults or any(f not in FAULT_KEYS for f in faults):
        raise argparse.ArgumentTypeError(f"expected fault cases among {', '.join(FAULT_KEYS)}, got {text!r}")
    return faults


def cmd_sweep(args: argparse.Namespace) -> int:
    try:
        return _sweep(args)
    except InvalidInput as exc:  # a varied field's error: "vary.FIELD" is the option "--vary FIELD"
        root, _, name = (exc.field or "").partition(".")
        if root != "vary" or not name:
            raise
        raise exc.replaced(field=f"--vary {name}") from None


def _sweep(args: argparse.Namespace) -> int:
    from momas.experiments.sweep import SweepSettings, plan_sweep, run_sweep

    if args.random_targets is not None and args.scenarios is not None:
        raise InvalidInput("random_targets", "give either --scenarios or --random-targets, not both")
    vary = check_vary(vary_text(text) for text in args.vary)
    given = {"scenarios": args.scenarios is not None,
             "steps_set": args.steps_set is not CHOICES["steps_set"].default}  # argparse's default: the object itself
    check_axis_options(vary, (option for option, yes in given.items() if yes))
    settings = SweepSettings(
        compat=args.compat, tolerance_mm=args.tolerance, max_rounds=args.max_rounds,
        random_targets=args.random_targets,
        seed=args.seed if args.random_targets is not None else None,
        base_radius_mm=args.base_radius, robot=args.robot, step_policy=args.step_policy,
        runtime=args.runtime, runtime_options=runtime_options(args), vary=vary,
    )
    plan = plan_sweep(settings, args.steps_set, args.scenarios or THESIS_SCENARIOS,
                      args.faults, baselines=not args.no_baselines)
    outcome = run_sweep(plan, args.out, args.jobs, args.executor, args.scheduler, progress=not args.no_progress)
    print(f"sweep {outcome.out_dir}: {outcome.total} runs ({outcome.skipped} already done, {outcome.ran} run now, "
          f"{outcome.rounds:,} Contract-Net rounds) in {outcome.wall_s:.2f} s")
    print(f"  {outcome.out_dir / 'results.csv'}, traces in {outcome.out_dir / 'traces'}")
    return 0
