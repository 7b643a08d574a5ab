"""`momas bench`: the speed benchmarks (never run by the tests as timings)."""

from __future__ import annotations

import argparse
import json

from momas.cli.args import ints
from momas.cli.robot_options import add_robot_option
from momas.errors import InvalidInput


def register(commands) -> None:
    bench = commands.add_parser("bench", help="measure Contract-Net rounds per second (direct runtime)")
    bench.add_argument("--repeats", type=int, default=20, metavar="N", help="timed repeats; the best counts")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    add_robot_option(bench)
    bench.add_argument("--dof", type=ints, metavar="N[,N...]",
                       help="scaling: time tasks on synthetic:N snakes for each N (e.g. 6,12,24,48) "
                            "and fit the exponent of the round cost against N")
    bench.set_defaults(handler=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from momas.bench import bench_direct, bench_dof

    if args.repeats < 1:
        raise InvalidInput(f"repeats: must be an integer >= 1, got {args.repeats}")
    if args.dof is not None:
        if not args.dof or any(n < 1 or n > 512 for n in args.dof):
            raise InvalidInput(f"dof: joint counts must be integers in 1..512, got {','.join(map(str, args.dof))}")
        return _print_dof(bench_dof(tuple(args.dof), args.repeats), args.json)
    data = bench_direct(args.repeats, args.robot)
    if args.json:
        print(json.dumps(data))
    else:
        print(f"{data['benchmark']}: {data['rounds']} rounds, best of {data['repeats']}: "
              f"{data['best_s'] * 1000:.2f} ms")
        print(f"  {data['rounds_per_s']:,.0f} rounds/s ({data['us_per_round']:.1f} us per round), "
              f"{data['deliveries_per_s']:,.0f} message deliveries/s, {data['agents']} agents")
    return 0


def _print_dof(data: dict, as_json: bool) -> int:
    if as_json:
        print(json.dumps(data))
        return 0
    print(f"{data['benchmark']}, best of {data['repeats']}:")
    print(f"  {'joints':>6} {'agents':>6} {'rounds':>7} {'status':>10} {'error mm':>9} {'to target s':>11} "
          f"{'rounds/s':>9} {'us/round':>9}")
    for r in data["dof"]:
        print(f"  {r['joints']:>6} {r['agents']:>6} {r['rounds']:>7} {r['status']:>10} {r['error_mm']:>9.3f} "
              f"{r['time_to_target_s']:>11.4f} {r['rounds_per_s']:>9,.0f} {r['us_per_round']:>9.1f}")
    if data["round_cost_exponent"] is not None:
        print(f"  round cost ~ n^{data['round_cost_exponent']:.2f} (goal: <= 1)")
    return 0
