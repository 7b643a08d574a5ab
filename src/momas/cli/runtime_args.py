"""The options that choose and configure the runtime (shared by the commands that run tasks)."""

from __future__ import annotations

import argparse

from momas.runtime import RUNTIMES
from momas.runtime.options import DEFAULT_DEADLINE_MS, RuntimeOptions


def names(text: str) -> tuple[str, ...]:
    """An argparse type: comma-separated agent names."""
    values = tuple(v.strip() for v in text.split(",") if v.strip())
    if not values:
        raise argparse.ArgumentTypeError(f"expected comma-separated agent names, got {text!r}")
    return values


def add_xmpp_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--xmpp", metavar="HOST:PORT",
                        help="the XMPP server's address from this host (scripts/xmpp-server; agents: default the "
                             "deployment file's; run, bench: without it the process starts its own server)")
    parser.add_argument("--deployment", metavar="PATH",
                        help="deployment file with the accounts (default $MOMAS_XMPP_DEPLOYMENT or var/xmpp/deployment.json)")


def add_runtime_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runtime", choices=RUNTIMES, default="direct",
                        help="direct: in-process, deterministic (default); spade: SPADE agents over XMPP")
    parser.add_argument("--deadline-ms", type=float, default=DEFAULT_DEADLINE_MS, metavar="MS",
                        help=f"spade: the reply-by deadline of a round (ms); default {DEFAULT_DEADLINE_MS:g}")
    add_xmpp_options(parser)
    parser.add_argument("--remote-agents", type=names, default=(), metavar="NAME[,NAME...]",
                        help="spade with --xmpp: contractors and system agents served by other processes (momas agents)")


def runtime_options(args: argparse.Namespace) -> RuntimeOptions:
    return RuntimeOptions(deadline_ms=args.deadline_ms, xmpp=args.xmpp, remote_agents=args.remote_agents,
                          deployment=args.deployment)
