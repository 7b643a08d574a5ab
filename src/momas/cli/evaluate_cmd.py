"""`momas evaluate`: the studies beyond the thesis (step policies, random targets, tracking, IK solvers)."""

from __future__ import annotations

import argparse
import json
import sys

from momas.cli.args import floats, integer
from momas.control.step_policies import STEP_POLICIES
from momas.errors import InvalidInput, must_be


def register(commands) -> None:
    evaluate = commands.add_parser("evaluate", help="studies beyond the thesis: step policies, random targets, tracking")
    studies = evaluate.add_subparsers(dest="study", required=True, parser_class=type(evaluate))
    policies = studies.add_parser("policies",
                                  help="5 scenarios x 3 fault cases x fixed/halving/fuzzy/adaptive (Markdown table)")
    policies.add_argument("--json", action="store_true", help="print the rows as JSON instead of the table")
    policies.set_defaults(handler=cmd_policies)
    random = studies.add_parser("random", help="a step policy on random reachable targets (base within 5 m)")
    random.add_argument("--n", type=integer, default=1000, help="number of targets; default 1000")
    random.add_argument("--seed", type=integer, default=0, help="seed of the targets; default 0")
    random.add_argument("--policy", choices=STEP_POLICIES, default="halving")
    random.add_argument("--json", action="store_true", help="print one JSON object")
    random.set_defaults(handler=cmd_random)
    orientation = studies.add_parser("orientation", help="full 6-D poses on the five targets (Markdown table)")
    orientation.add_argument("--orientation", type=floats(3), default=(90.0, 90.0, 90.0), metavar="PSI,THETA,PHI",
                             help="the orientation asked at every target (deg; world frame, Euler z-x-z); "
                                  "default 90,90,90 (the gripper horizontal along +x)")
    orientation.add_argument("--json", action="store_true", help="print the rows as JSON instead of the table")
    orientation.set_defaults(handler=cmd_orientation)
    tracking = studies.add_parser("tracking", help="moving targets: RMS table and tracking_<kind>.png figures")
    tracking.add_argument("--out", metavar="DIR", required=True, help="folder for the figures")
    tracking.add_argument("--json", action="store_true", help="print the RMS figures as JSON")
    tracking.set_defaults(handler=cmd_tracking)
    solvers = studies.add_parser("solvers", help="momas's step policies beside ik_LM, pink, mink, scipy and ikpy "
                                                 "on random reachable targets (Markdown + JSON + figure)")
    solvers.add_argument("--n", type=integer, default=300, help="random reachable targets per robot and fault "
                                                                "(1..10000); default 300")
    solvers.add_argument("--seed", type=integer, default=0, help="seed of the targets; default 0")
    solvers.add_argument("--robots", default="robuter,robuter-fixed,kuka_iiwa14-fixed,synthetic:12",
                         help="comma-separated, 1 to 8: robuter (the RobuTER/ULM), a built-in robot or synthetic:N, "
                              "each optionally NAME-fixed (its base fixed); default "
                              "robuter,robuter-fixed,kuka_iiwa14-fixed,synthetic:12")
    solvers.add_argument("--faults", default="none,3+4",
                         help="comma-separated, 1 to 4: none, or broken joints joined by + (told, open loop and "
                              "closed loop); default none,3+4")
    solvers.add_argument("--solvers", default=None, metavar="NAME,...",
                         help="a subset of the solvers ('momas POLICY' for each step policy, ik_LM, pink, mink, "
                              "scipy, ikpy); default all")
    solvers.add_argument("--out", metavar="DIR", default=None,
                         help="folder for solvers.md, solvers.json and solvers.png (created; its parent must exist)")
    solvers.add_argument("--json", action="store_true", help="print the JSON instead of the Markdown table")
    solvers.set_defaults(handler=cmd_solvers)


def cmd_policies(args: argparse.Namespace) -> int:
    from momas.experiments.policy_study import policy_study, policy_table_markdown

    rows = policy_study()
    print(json.dumps(rows) if args.json else policy_table_markdown(rows))
    return 0


def cmd_orientation(args: argparse.Namespace) -> int:
    from momas.experiments.policy_study import orientation_study, orientation_table_markdown

    rows = orientation_study(orientation_deg=args.orientation)
    print(json.dumps(rows) if args.json else orientation_table_markdown(rows))
    return 0


def cmd_random(args: argparse.Namespace) -> int:
    from momas.experiments.policy_study import random_target_study
    from momas.robot.catalog import load_robot

    if args.n < 1:
        raise must_be("n", "an integer >= 1", f"{args.n}")
    done = [0]

    def progress() -> None:
        done[0] += 1
        if sys.stderr.isatty() and (done[0] % 10 == 0 or done[0] == args.n):
            print(f"\r{done[0]}/{args.n} targets", end="" if done[0] < args.n else "\n", file=sys.stderr)

    study = random_target_study(load_robot(), args.n, args.seed, args.policy, progress=progress)
    if args.json:
        print(json.dumps(study))
    else:
        print(f"{study['policy']} from (8, 100, 8) on {study['targets']} random reachable targets (seed {study['seed']}): "
              f"{study['solved']} solved to < {study['goal_mm']:g} mm ({100 * study['solved_fraction']:.1f} %), "
              f"median {study['median_rounds']:g} rounds, max {study['max_rounds']}")
    return 0


def cmd_tracking(args: argparse.Namespace) -> int:
    from pathlib import Path

    from momas.experiments.tracking import run_tracking_study, tracking_stats, write_tracking_figures

    if not Path(args.out).resolve().parent.is_dir():
        raise InvalidInput("out", f"the folder {Path(args.out).resolve().parent} does not exist")
    studies = run_tracking_study()
    paths = write_tracking_figures(args.out, studies)
    table = {kind: {policy: tracking_stats(result) for policy, result in results.items()}
             for kind, results in studies.items()}
    if args.json:
        print(json.dumps(table))
    else:
        policies = list(next(iter(table.values())))
        print("| trajectory | " + " | ".join(f"{p} RMS / max (mm)" for p in policies) + " |")
        print("|---|" + "---|" * len(policies))
        for kind, stats in table.items():
            print(f"| {kind} | " + " | ".join(f"{s['rms_mm']:.2f} / {s['max_mm']:.2f}" for s in stats.values()) + " |")
        print("figures: " + ", ".join(str(p) for p in paths), file=sys.stderr)
    return 0


def cmd_solvers(args: argparse.Namespace) -> int:
    import shlex
    from pathlib import Path

    from momas.experiments import solver_comparison as study

    if not 1 <= args.n <= study.MAX_TARGETS:
        raise must_be("n", f"an integer in 1..{study.MAX_TARGETS}", f"{args.n}")
    if not 0 <= args.seed < 2**32:
        raise must_be("seed", f"an integer in 0..{2**32 - 1}", f"{args.seed}")
    out = Path(args.out) if args.out is not None else None
    if out is not None and not out.resolve().parent.is_dir():
        raise InvalidInput("out", f"the folder {out.resolve().parent} does not exist")
    robots = study.parse_robots(args.robots.split(","))
    faults = study.parse_faults(args.faults.split(","), robots)
    from momas.facade import Controller

    solvers, skipped = study.all_solvers(args.solvers.split(",") if args.solvers is not None else None, Controller)
    for name, reason in skipped.items():
        print(f"momas evaluate solvers: {name} left out: {reason}", file=sys.stderr)
    total, done = len(robots) * len(faults) * args.n, [0]

    def progress() -> None:
        done[0] += 1
        if sys.stderr.isatty():
            print(f"\r{done[0]}/{total} targets", end="" if done[0] < total else "\n", file=sys.stderr)

    report = study.run_report(robots, faults, solvers, skipped, args.n, args.seed, progress=progress)
    report["command"] = shlex.join(["momas", *sys.argv[1:]])
    table = study.table_markdown(report["rows"])
    if out is not None:
        from momas.experiments.solver_figure import solvers_figure
        from momas.io_atomic import write_text_atomic

        out.mkdir(exist_ok=True)
        write_text_atomic(out / "solvers.md", table + "\n")
        write_text_atomic(out / "solvers.json", json.dumps(report, indent=1) + "\n")
        figure = solvers_figure(report["rows"], out / "solvers.png", report["goal_mm"])
        print(f"wrote {out / 'solvers.md'}, {out / 'solvers.json'}, {figure}", file=sys.stderr)
    print(json.dumps(report) if args.json else table)
    return 5 if report["degraded"] else 0  # a solver left out: the comparison is not complete
