"""The project's XMPP servers by kind (`prosody`, `ejabberd`), the one running from a folder, and the
command line of scripts/xmpp-server:
    python -m momas.runtime.spade.servers start|stop|status|register NAME [--server prosody|ejabberd]
        [--folder var/xmpp] [--port N] [--interface ADDR] [--domain NAME]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from momas.runtime.spade.deployment import load_deployment
from momas.runtime.spade.ejabberd import EjabberdServer
from momas.runtime.spade.prosody import ProsodyServer
from momas.runtime.spade.xmpp_server import DEFAULT_ACCOUNTS, DEFAULT_FOLDER, DEFAULT_PORT, XmppServer, XmppServerError

SERVER_CLASSES: dict[str, type[XmppServer]] = {"prosody": ProsodyServer, "ejabberd": EjabberdServer}


def running_server(folder: Path) -> XmppServer | None:
    """The server (of any kind) running from `folder`, or None."""
    for server_class in SERVER_CLASSES.values():
        server = server_class(folder)
        if server.pid() is not None:
            return server
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/xmpp-server", description="The project's XMPP server.")
    parser.add_argument("action", choices=["start", "stop", "status", "register"])
    parser.add_argument("name", nargs="?", help="register: the agent name of the new account")
    parser.add_argument("--server", choices=sorted(SERVER_CLASSES), default="prosody",
                        help="start: which server (default prosody; ejabberd routes stanzas with less CPU)")
    parser.add_argument("--folder", type=Path, default=DEFAULT_FOLDER, help="where its files live (default var/xmpp)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="c2s port (default 5222)")
    parser.add_argument("--interface", default="127.0.0.1",
                        help="address to listen on (default loopback only; another host's agents need a reachable one)")
    parser.add_argument("--domain", default="localhost",
                        help="XMPP domain: the HOST of --xmpp HOST:PORT, a name the agents' hosts resolve to the server")
    args = parser.parse_args(argv)
    if not 1 <= args.port <= 65535:
        parser.error("--port: must be within 1..65535")
    try:
        if args.action == "start":
            server = SERVER_CLASSES[args.server](args.folder, args.port, args.domain, interface=args.interface)
            server.start()
            deployment = server.deployment()
            try:
                for name in DEFAULT_ACCOUNTS:
                    server.register(name, deployment)
            except subprocess.CalledProcessError:
                server.stop()  # not left running with accounts nobody knows
                raise
            deployment.save(server.deployment_file)
            print(f"{server.kind} running on {args.interface}:{args.port} (pid {server.pid()}); accounts "
                  f"{', '.join(DEFAULT_ACCOUNTS)} @{server.domain}; deployment file {server.deployment_file}")
            return 0
        server = running_server(args.folder)
        if args.action == "stop":
            if server is not None:
                server.stop()
            print(f"{server.kind} stopped" if server else "no server was running")
        elif args.action == "status":
            print(f"{server.kind} running (pid {server.pid()}), deployment file {server.deployment_file}" if server
                  else "no server running")
            return 0 if server else 1
        elif args.action == "register":
            if not args.name:
                parser.error("register needs the agent name")
            if server is None:
                raise XmppServerError(f"no server is running from {args.folder}")
            deployment = load_deployment(str(server.deployment_file))
            server.port, server.domain = deployment.port, deployment.domain
            server.register(args.name, deployment)
            deployment.save(server.deployment_file)
            print(f"account {args.name}@{server.domain} created")
    except (XmppServerError, subprocess.CalledProcessError) as exc:
        print(f"xmpp-server: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
