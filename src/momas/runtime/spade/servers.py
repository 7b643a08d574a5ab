"""The project's XMPP servers by kind (`prosody`, `ejabberd`), the one running from a folder, and the
command line of scripts/xmpp-server:
    python -m momas.runtime.spade.servers start|stop|status|register NAME [--server prosody|ejabberd]
        [--folder var/xmpp] [--port N] [--interface ADDR] [--address ADDR] [--domain NAME]
    python -m momas.runtime.spade.servers credentials --host HOST=NAME[,NAME...] [--host ...] --out DIR
        [--folder var/xmpp]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from momas.errors import InvalidInput
from momas.runtime.spade.credentials import parse_host_accounts, write_credentials
from momas.runtime.spade.deployment import load_deployment, read_deployment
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


def kept_passwords(server: XmppServer) -> dict[str, str]:
    """The passwords of the deployment file an earlier start of this folder wrote (same domain),
    which a restart keeps: the agents still running log in again with them. {} when there is none."""
    if not server.deployment_file.exists():
        return {}
    try:
        earlier = read_deployment(server.deployment_file)
    except InvalidInput:
        return {}  # unreadable: new accounts, as on a first start
    return dict(earlier.accounts) if earlier.domain == server.domain else {}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/xmpp-server", description="The project's XMPP server.")
    parser.add_argument("action", choices=["start", "stop", "status", "register", "credentials"])
    parser.add_argument("name", nargs="?", help="register: the agent name of the new account")
    parser.add_argument("--server", choices=sorted(SERVER_CLASSES), default="prosody",
                        help="start: which server (default prosody; ejabberd routes stanzas with less CPU)")
    parser.add_argument("--folder", type=Path, default=DEFAULT_FOLDER, help="where its files live (default var/xmpp)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="c2s port (default 5222)")
    parser.add_argument("--interface", default="127.0.0.1",
                        help="address to listen on (default loopback only; another host's agents need a reachable one)")
    parser.add_argument("--address", help="start: the address the agents connect to (in the deployment file and "
                                          "the server's certificate; default the --interface)")
    parser.add_argument("--domain", default="localhost",
                        help="XMPP domain: agents are NAME@DOMAIN (need not resolve: they connect to the address)")
    parser.add_argument("--host", action="append", default=[], metavar="HOST=NAME[,NAME...]",
                        help="credentials: a host and the accounts it serves (repeat for each host)")
    parser.add_argument("--out", type=Path, help="credentials: the folder of the files HOST.credentials.json")
    args = parser.parse_args(argv)
    if not 1 <= args.port <= 65535:
        parser.error("--port: must be within 1..65535")
    try:
        if args.action == "start":
            server = SERVER_CLASSES[args.server](args.folder, args.port, args.domain, interface=args.interface,
                                                 address=args.address)
            kept = kept_passwords(server)
            server.start()
            deployment = server.deployment()
            try:
                for name in dict.fromkeys([*DEFAULT_ACCOUNTS, *kept]):
                    server.register(name, deployment, kept.get(name))
            except subprocess.CalledProcessError:
                server.stop()  # not left running with accounts nobody knows
                raise
            deployment.save(server.deployment_file)
            print(f"{server.kind} running on {args.interface}:{args.port} (pid {server.pid()}), agents connect to "
                  f"{deployment.address}; accounts "
                  f"{', '.join(DEFAULT_ACCOUNTS)} @{server.domain}; deployment file {server.deployment_file}")
            return 0
        if args.action == "credentials":
            if args.out is None:
                parser.error("credentials needs --out DIR")
            hosts = parse_host_accounts(args.host)
            files = write_credentials(load_deployment(str(args.folder / "deployment.json")), hosts, args.out)
            for host, path in files.items():
                print(f"{host}: {', '.join(hosts[host])} -> {path}")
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
    except InvalidInput as exc:
        print(f"xmpp-server: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except (XmppServerError, subprocess.CalledProcessError) as exc:
        print(f"xmpp-server: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
