"""`momas evaluate`: the studies beyond the thesis (step policies, random targets, tracking)."""

from __future__ import annotations

import argparse
import json
import sys

from momas.cli.args import floats, integer
from momas.control.step_policy import STEP_POLICIES
from momas.errors import InvalidInput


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
        raise InvalidInput(f"n: must be an integer >= 1, got {args.n}")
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
        raise InvalidInput(f"out: the folder {Path(args.out).resolve().parent} does not exist")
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
