"""`momas agents`: serve contractor and system agents over XMPP, or list the agents that are up (JADE's RMA)."""

from __future__ import annotations

import argparse
import json
import os
import socket

from momas.cli.log_level import runtime_reports
from momas.cli.runtime_args import add_xmpp_options, names
from momas.errors import InvalidInput, must_be
from momas.runtime.options import DEFAULT_SERVER_TIMEOUT_S


def register(commands) -> None:
    agents = commands.add_parser("agents", help="serve contractor and system agents over XMPP, or --list the agents that are up")
    what = agents.add_mutually_exclusive_group(required=True)
    what.add_argument("--agents", type=names, metavar="NAME[,NAME...]",
                      help="contractors and system agents to serve from this process (joint1..joint6, base, "
                           "target-localisation, perception)")
    what.add_argument("--list", action="store_true", help="show the agents that are up, where, and what they do")
    add_xmpp_options(agents)
    agents.add_argument("--json", action="store_true", help="--list: print one JSON object")
    agents.add_argument("--server-timeout-s", type=float, default=DEFAULT_SERVER_TIMEOUT_S, metavar="S",
                        help="--agents: end (exit 4, one line) after S seconds without the XMPP server; "
                             f"default {DEFAULT_SERVER_TIMEOUT_S:g}")
    agents.set_defaults(handler=cmd_agents)


def cmd_agents(args: argparse.Namespace) -> int:
    from momas.runtime.spade.deployment import load_deployment
    from momas.runtime.spade.serve import agent_status, serve

    if not args.server_timeout_s > 0:  # NaN too
        raise must_be("server_timeout_s", "> 0 (s)", f"{args.server_timeout_s:g}")
    runtime_reports(args.log_level)
    deployment = load_deployment(args.deployment, args.xmpp)
    where = deployment.address
    if args.list:
        rows = agent_status(deployment)
        if args.json:
            print(json.dumps({"server": where, "agents": rows}))
        else:
            print(f"agents of the deployment on {where}")
            print(f"  {'agent':<19} {'state':<6} {'host':<20} {'pid':>8}  doing")
            for row in rows:
                print(f"  {row['agent']:<19} {'up' if row['up'] else 'down':<6} {row['host'] or '-':<20} "
                      f"{row['pid'] or '-':>8}  {row['doing'] or '-'}")
        return 0
    if not args.agents:
        raise InvalidInput("agents", "give the agents to serve, e.g. joint1,joint2 or target-localisation")

    def ready() -> None:
        print(f"momas agents: serving {', '.join(args.agents)} on {where} "
              f"(host {socket.gethostname()}, pid {os.getpid()})", flush=True)

    serve(deployment, args.agents, ready, args.server_timeout_s)
    return 0
