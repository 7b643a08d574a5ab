"""`momas bench`: the speed benchmarks (never run by the tests as timings)."""

from __future__ import annotations

import argparse
import json

from momas.cli.runtime_args import add_xmpp_options, setup_logging
from momas.errors import InvalidInput


def register(commands) -> None:
    bench = commands.add_parser("bench", help="measure Contract-Net rounds per second (direct or spade runtime)")
    bench.add_argument("--repeats", type=int, default=None, metavar="N",
                       help="timed repeats; the best counts (default 20 direct, 3 spade)")
    bench.add_argument("--runtime", choices=["direct", "spade"], default="direct", help="the runtime to measure")
    add_xmpp_options(bench)
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(handler=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from momas.bench import bench_direct

    repeats = args.repeats if args.repeats is not None else (20 if args.runtime == "direct" else 3)
    if repeats < 1:
        raise InvalidInput(f"repeats: must be an integer >= 1, got {repeats}")
    if args.runtime == "direct":
        if args.xmpp:
            raise InvalidInput("xmpp: an XMPP server is only used with --runtime spade")
        data = bench_direct(repeats)
    else:
        from momas.bench import bench_spade

        setup_logging()
        data = bench_spade(args.xmpp, args.deployment, repeats)
    if args.json:
        print(json.dumps(data))
        return 0
    print(f"{data['benchmark']}: {data['rounds']} rounds, best of {data['repeats']}: "
          f"{data['best_s'] * 1000:.2f} ms")
    if args.runtime == "direct":
        print(f"  {data['rounds_per_s']:,.0f} rounds/s ({data['us_per_round']:.1f} us per round), "
              f"{data['deliveries_per_s']:,.0f} message deliveries/s, {data['agents']} agents")
    else:
        print(f"  {data['us_per_round']:.0f} us per round, {data['messages_per_s']:,.0f} messages/s, "
              f"{data['agents']} agents")
        print(f"  SPADE's own floor (21 messages a round, no work, {data['floor_rounds']} rounds): "
              f"{data['floor_us_per_round']:.0f} us per round")
    return 0
