"""`momas bench`: the speed benchmarks (never run by the tests as timings)."""

from __future__ import annotations

import argparse
import json

from momas.cli.args import integer, ints
from momas.cli.renamed import add_renamed_option
from momas.cli.robot_options import add_robot_option
from momas.cli.log_level import runtime_reports
from momas.cli.runtime_args import add_xmpp_options
from momas.control.step_policies import STEP_POLICIES
from momas.errors import InvalidInput, must_be


def register(commands) -> None:
    bench = commands.add_parser("bench", help="measure Contract-Net rounds per second (direct or spade runtime)")
    bench.add_argument("--repeats", type=integer, default=None, metavar="N",
                       help="timed repeats; the best counts (default 20 direct, 3 spade, 5 per n with --dof)")
    bench.add_argument("--runtime", choices=["direct", "spade"], default="direct", help="the runtime to measure")
    add_xmpp_options(bench)
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--sweep", action="store_true",
                       help="time the full default sweep (405 runs, --compat thesis) instead")
    bench.add_argument("--jobs", type=integer, metavar="N", help="with --sweep: worker processes; default one per core")
    add_robot_option(bench)
    bench.add_argument("--dof", type=ints, metavar="N[,N...]",
                       help="scaling: time tasks on synthetic:N snakes for each N (e.g. 6,12,24,48) "
                            "and fit the exponent of the round cost against N")
    bench.add_argument("--long-run", type=int, metavar="ROUNDS",
                       help="memory: peak resident memory of `momas run` for ROUNDS rounds, without and with --trace "
                            "(e.g. 2000000)")
    bench.add_argument("--solve", type=integer, metavar="N",
                       help="the warm controller (momas.Controller, the default step policy) on N seeded random "
                            "reachable targets (base within 5 m), tolerance 0.01 mm: success, CPU time per target")
    bench.add_argument("--policy", choices=STEP_POLICIES, default=None,
                       help="with --solve: the step policy (default: the default)")
    add_renamed_option(bench, "--broken-joints", ("--fail-joints",), type=ints, default=(), metavar="I[,J...]",
                       help="with --solve: these joints broken silently; the targets are reachable with them locked")
    bench.add_argument("--web-memory", action="store_true",
                       help="memory: peak resident memory of `momas serve` with 500 ended tasks and 20 tasks of "
                            "20,000 rounds at once (docs/limits.md; minutes)")
    add_load_options(bench)
    bench.set_defaults(handler=cmd_bench)


def add_load_options(bench) -> None:
    """The load benchmark's options (momas.bench_load, docs/performance.md "Load")."""
    from momas.bench_load import DEFAULT_LOAD_ROUNDS, DEFAULT_P99_LIMIT_MS, DEFAULT_SEARCH_BUDGET_S

    bench.add_argument("--concurrent-tasks", type=integer, metavar="N",
                       help="load: N spade tasks at once over one XMPP server (--xmpp, or the embedded one); "
                            "rounds/s, p50/p99 round time, every result checked against direct")
    bench.add_argument("--find-max-concurrent", action="store_true",
                       help="load: the most tasks at once whose p99 round time stays under --p99-limit-ms "
                            "(doubling, then bisection)")
    bench.add_argument("--rounds", type=integer, default=DEFAULT_LOAD_ROUNDS, metavar="N",
                       help=f"load: at most N rounds per task (default {DEFAULT_LOAD_ROUNDS})")
    bench.add_argument("--p99-limit-ms", type=float, default=DEFAULT_P99_LIMIT_MS, metavar="MS",
                       help=f"--find-max-concurrent: the bar (default {DEFAULT_P99_LIMIT_MS:g} ms)")
    bench.add_argument("--search-budget-s", type=float, default=DEFAULT_SEARCH_BUDGET_S, metavar="S",
                       help=f"--find-max-concurrent: no new run after S seconds (default {DEFAULT_SEARCH_BUDGET_S:g})")


def cmd_bench(args: argparse.Namespace) -> int:
    if args.concurrent_tasks is not None or args.find_max_concurrent:
        data, lines = _bench_load(args)
        print(json.dumps(data) if args.json else "\n".join(lines))
        return 0 if data["identical"] else 5
    if args.sweep:
        data, lines = _bench_sweep(args)
    elif args.dof is not None:
        data, lines = _bench_dof(args)
    elif args.long_run is not None:
        data, lines = _bench_long_run(args)
    elif args.web_memory:
        data, lines = _bench_web_memory()
    elif args.solve is not None:
        data, lines = _bench_solve(args)
    else:
        data, lines = _bench_rounds(args)
    print(json.dumps(data) if args.json else "\n".join(lines))
    return 0


def _repeats(args: argparse.Namespace, default: int) -> int:
    """--repeats, or this benchmark's default; at least 1."""
    repeats = args.repeats if args.repeats is not None else default
    if repeats < 1:
        raise must_be("repeats", "an integer >= 1", f"{repeats}")
    return repeats


SOLVE_TOLERANCE_MM = 0.01
SOLVE_MAX_ROUNDS = 5000


def _bench_solve(args: argparse.Namespace) -> tuple[dict, list[str]]:
    """The warm controller on --solve N random reachable targets (seed 0), CPU time per target."""
    import statistics
    import time

    from momas.experiments.random_targets import random_reachable_targets
    from momas.facade import Controller
    from momas.robot.catalog import load_robot

    if args.solve < 1:
        raise must_be("solve", "an integer >= 1", f"{args.solve}")
    model = load_robot(args.robot)
    fields = {"step_policy": args.policy} if args.policy else {}
    if args.broken_joints:
        fields.update(broken_joints=tuple(args.broken_joints), silent_fault=True)
    controller = Controller(args.robot, tolerance_mm=SOLVE_TOLERANCE_MM, max_rounds=SOLVE_MAX_ROUNDS, **fields)
    # With broken joints: reachable with them locked at their start (0).
    targets, _, _ = random_reachable_targets(model, args.solve, 0, locked={j - 1: 0.0 for j in args.broken_joints})
    controller.solve(tuple(float(v) for v in targets[0]))  # warms the caches (vertical reach)
    times_ms, rounds, reached = [], [], 0
    for target in targets:
        start = time.process_time()
        result = controller.solve(tuple(float(v) for v in target))
        times_ms.append((time.process_time() - start) * 1000.0)
        rounds.append(result.rounds)
        reached += result.final.error_mm < SOLVE_TOLERANCE_MM
    ordered = sorted(times_ms)
    data = {"benchmark": f"warm controller, {model.name}, {args.solve} random reachable targets, "
                         f"{SOLVE_TOLERANCE_MM:g} mm", "policy": controller.task.step_policy,
            "broken_joints": list(args.broken_joints), "fail_joints": list(args.broken_joints),  # deprecated name
            "targets": args.solve, "reached": reached,
            "reached_fraction": reached / args.solve, "median_cpu_ms": statistics.median(times_ms),
            "p90_cpu_ms": ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))],
            "median_rounds": statistics.median(rounds), "max_rounds": max(rounds),
            "us_per_round": sum(times_ms) * 1000.0 / max(sum(rounds), 1)}
    return data, [
        f"{data['benchmark']}, policy {data['policy']}"
        + (f", joints {','.join(map(str, args.broken_joints))} broken silently" if args.broken_joints else "") + ":",
        f"  reached {reached}/{args.solve} ({100 * data['reached_fraction']:.1f} %), median {data['median_cpu_ms']:.3f} ms"
        f" CPU per target (p90 {data['p90_cpu_ms']:.3f} ms), median {data['median_rounds']:g} rounds"
        f" (max {data['max_rounds']}), {data['us_per_round']:.1f} us per round",
    ]


def _bench_rounds(args: argparse.Namespace) -> tuple[dict, list[str]]:
    from momas.bench import bench_direct

    repeats = _repeats(args, 20 if args.runtime == "direct" else 3)
    if args.runtime == "spade":
        return _bench_spade(args, repeats)
    if args.xmpp:
        raise InvalidInput("xmpp", "an XMPP server is only used with --runtime spade")
    data = bench_direct(repeats, args.robot)
    return data, [
        f"{data['benchmark']}: {data['rounds']} rounds, best of {data['repeats']}: {data['best_s'] * 1000:.2f} ms",
        f"  {data['rounds_per_s']:,.0f} rounds/s ({data['us_per_round']:.1f} us per round), "
        f"{data['deliveries_per_s']:,.0f} message deliveries/s, {data['agents']} agents",
    ]


def _bench_spade(args: argparse.Namespace, repeats: int) -> tuple[dict, list[str]]:
    from momas.bench import bench_spade

    runtime_reports(args.log_level)
    data = bench_spade(args.xmpp, args.deployment, repeats)
    return data, [
        f"{data['benchmark']}: {data['rounds']} rounds, best of {data['repeats']}: {data['best_s'] * 1000:.2f} ms",
        f"  {data['us_per_round']:.0f} us per round, {data['messages_per_s']:,.0f} messages/s, {data['agents']} agents",
        *([f"  CPU per round: " + ", ".join(f"{name} {us:,.0f} us" for name, us in data["cpu_us_per_round"].items())]
          if args.xmpp else []),
        f"  SPADE's own floor (21 messages a round, no work, {data['floor_rounds']} rounds): "
        f"{data['floor_us_per_round']:.0f} us per round",
    ]


def _load_line(run: dict) -> str:
    ms = run["round_ms"]
    return (f"  {run['tasks']:>4} tasks: {run['rounds']:,} rounds in {run['wall_s']:.1f} s, {run['rounds_per_s']:,.0f} rounds/s; "
            f"round p50 {ms['p50']:.1f} ms, p99 {ms['p99']:.1f} ms; identical to direct {run['identical_to_direct']}/{run['tasks']}"
            + (f", degraded {run['degraded']}" if run["degraded"] else ""))


def _bench_load(args: argparse.Namespace) -> tuple[dict, list[str]]:
    """--concurrent-tasks N or --find-max-concurrent (always the spade runtime); data["identical"]:
    every result equal to direct's."""
    from momas.bench_load import bench_load, find_max_concurrent

    if args.concurrent_tasks is not None and args.find_max_concurrent:
        raise InvalidInput("concurrent_tasks", "give --concurrent-tasks N or --find-max-concurrent, not both")
    if not 0 < args.p99_limit_ms <= 60_000:
        raise must_be("p99_limit_ms", "a number in (0, 60000] ms", f"{args.p99_limit_ms:g}")
    runtime_reports(args.log_level)
    if args.find_max_concurrent:
        data = find_max_concurrent(args.rounds, args.xmpp, args.deployment, args.p99_limit_ms, args.search_budget_s)
        runs = data["runs"]
        data["identical"] = all(not run["mismatched_tasks"] for run in runs)
        cut = "" if data["search_complete"] else f" (search cut short after {data['search_s']:.0f} s)"
        return data, [f"{data['benchmark']}:", *(_load_line(run) for run in runs),
                      f"  most tasks at once with p99 < {data['p99_limit_ms']:g} ms: {data['max_concurrent_tasks']}{cut}"]
    data = bench_load(args.concurrent_tasks, args.rounds, args.xmpp, args.deployment)
    data["identical"] = not data["mismatched_tasks"]
    return data, [f"{data['benchmark']}, agents: {data['agents']['where']}:", _load_line(data)]


def _bench_sweep(args: argparse.Namespace) -> tuple[dict, list[str]]:
    from momas.bench import bench_sweep

    if args.jobs is not None and args.jobs < 1:
        raise must_be("jobs", "an integer >= 1", f"{args.jobs}")
    data = bench_sweep(args.jobs)
    return data, [
        f"{data['benchmark']}: {data['runs']} runs, {data['rounds']:,} Contract-Net rounds, "
        f"{data['jobs']} workers on {data['cpus']} CPUs: {data['wall_s']:.2f} s wall ({data['rounds_per_s']:,.0f} rounds/s)",
    ]


def _bench_web_memory() -> tuple[dict, list[str]]:
    from momas.bench_web_memory import bench_web_memory

    data = bench_web_memory()
    return data, [f"{data['benchmark']}:",
                  f"  peak RSS {data['peak_rss_mib']:,.0f} MiB (bound {data['bound_mib']:,} MiB: "
                  f"{'within' if data['within_bound'] else 'OVER'}), {data['ended_tasks_listed']} ended tasks listed, "
                  f"rounds done {data['rounds_done']}, {data['wall_s']:.0f} s"]


def _bench_long_run(args: argparse.Namespace) -> tuple[dict, list[str]]:
    from momas.bench import bench_long_run

    if args.long_run < 1:
        raise must_be("long_run", "an integer >= 1 (rounds)", f"{args.long_run}")
    data = bench_long_run(args.long_run)
    lines = [f"{data['benchmark']}:"]
    for name in ("without_trace", "with_trace"):
        run = data[name]
        trace = f", trace {run['trace_mib']:.1f} MiB" if "trace_mib" in run else ""
        lines.append(f"  {name.replace('_', ' '):>13}: peak {run['peak_rss_mib']:.1f} MiB, {run['rounds']:,} rounds "
                     f"({run['status']}), {run['wall_s']:.1f} s{trace}")
    return data, lines


def _bench_dof(args: argparse.Namespace) -> tuple[dict, list[str]]:
    from momas.bench import bench_dof

    repeats = _repeats(args, 5)
    if not args.dof or any(n < 1 or n > 512 for n in args.dof):
        raise InvalidInput("dof", f"joint counts must be integers in 1..512, got {','.join(map(str, args.dof))}")
    data = bench_dof(tuple(args.dof), repeats)
    lines = [f"{data['benchmark']}, best of {data['repeats']}:",
             f"  {'joints':>6} {'agents':>6} {'rounds':>7} {'status':>10} {'error mm':>9} {'to target s':>11} "
             f"{'rounds/s':>9} {'us/round':>9}"]
    for r in data["dof"]:
        lines.append(f"  {r['joints']:>6} {r['agents']:>6} {r['rounds']:>7} {r['status']:>10} {r['error_mm']:>9.3f} "
                     f"{r['time_to_target_s']:>11.4f} {r['rounds_per_s']:>9,.0f} {r['us_per_round']:>9.1f}")
    if data["round_cost_exponent"] is not None:
        lines.append(f"  round cost ~ n^{data['round_cost_exponent']:.2f} (goal: <= 1)")
    return data, lines
