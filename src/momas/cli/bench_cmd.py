"""`momas bench`: the speed benchmarks (never run by the tests as timings)."""

from __future__ import annotations

import argparse
import json

from momas.errors import InvalidInput


def register(commands) -> None:
    bench = commands.add_parser("bench", help="measure Contract-Net rounds per second (direct runtime)")
    bench.add_argument("--repeats", type=int, default=20, metavar="N", help="timed repeats; the best counts")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--sweep", action="store_true",
                       help="time the full default sweep (405 runs, --compat thesis) instead")
    bench.add_argument("--jobs", type=int, metavar="N", help="with --sweep: worker processes; default one per core")
    bench.set_defaults(handler=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from momas.bench import bench_direct

    if args.sweep:
        return _bench_sweep(args)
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


def _bench_sweep(args: argparse.Namespace) -> int:
    from momas.bench import bench_sweep

    if args.jobs is not None and args.jobs < 1:
        raise InvalidInput(f"jobs: must be an integer >= 1, got {args.jobs}")
    data = bench_sweep(args.jobs)
    if args.json:
        print(json.dumps(data))
    else:
        print(f"{data['benchmark']}: {data['runs']} runs, {data['rounds']:,} Contract-Net rounds, "
              f"{data['jobs']} workers on {data['cpus']} CPUs: {data['wall_s']:.2f} s wall "
              f"({data['rounds_per_s']:,.0f} rounds/s)")
    return 0
