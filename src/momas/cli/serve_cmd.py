"""`momas serve`: the web app (scenarios, live 3-D robot, plots, agents, sniffer, faults, sweeps)."""

from __future__ import annotations

import argparse
import ipaddress
import os
import sys
from pathlib import Path

from momas.errors import InvalidInput, must_be
from momas.limits import DEFAULT_MAX_BODY_BYTES, DEFAULT_MAX_RUNNING_TASKS
from momas.web.assets import BUILD_HINT, missing_vendor_files

STATIC_DIR = Path(__file__).resolve().parents[1] / "web" / "static"  # the page and its vendor/ folder


def exposure_warning(host: str) -> str | None:
    """The warning to print when `host` is reachable from other machines (None for loopback)."""
    try:
        loopback = host == "localhost" or ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name
        loopback = False
    if loopback:
        return None
    return (f"momas serve: warning: listening on {host}: anyone who can reach this address can run tasks "
            "(there is no authentication)")


def default_data_dir() -> Path:
    """$XDG_DATA_HOME/momas (default ~/.local/share/momas): the only folder the app writes to."""
    return Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share") / "momas"


def register(commands) -> None:
    serve = commands.add_parser("serve", help="serve the web app (open http://127.0.0.1:8000)")
    serve.add_argument("--host", default="127.0.0.1",
                       help="address to bind; default 127.0.0.1 (this machine only). Another host is reachable "
                            "by anyone on the network: there is no authentication")
    serve.add_argument("--port", type=int, default=8000, help="port; default 8000")
    serve.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                       help="one more name the browser may use in the address (the Host header); besides the "
                            "--host address, localhost, 127.0.0.1 and [::1], every other one gets HTTP 421 "
                            "(DNS rebinding). Repeat for several")
    serve.add_argument("--data", type=Path, default=None, metavar="DIR",
                       help=f"the app's data folder (ended tasks in DIR/tasks, sweeps in DIR/sweeps); "
                            f"default {default_data_dir()}")
    serve.add_argument("--keep-tasks", type=int, default=None, metavar="N",
                       help="keep the N most recent ended tasks on disk, delete older ones (they answer HTTP 410); "
                            "default: keep every task")
    serve.add_argument("--max-tasks", type=int, default=None, metavar="N",
                       help=f"tasks running at once; more get HTTP 429 (default {DEFAULT_MAX_RUNNING_TASKS})")
    serve.add_argument("--max-body-bytes", type=int, default=DEFAULT_MAX_BODY_BYTES, metavar="BYTES",
                       help=f"largest request body; larger ones get HTTP 413 (default {DEFAULT_MAX_BODY_BYTES})")
    serve.set_defaults(handler=cmd_serve)


def cmd_serve(args: argparse.Namespace) -> int:
    if missing := missing_vendor_files(STATIC_DIR):
        raise InvalidInput("serve", f"the web page's browser libraries are missing from {STATIC_DIR / 'vendor'} "
                           f"({', '.join(missing)}): {BUILD_HINT}")
    import uvicorn

    from momas.web.app import create_app

    if not 0 < args.port < 65536:
        raise must_be("port", "in 1..65535", f"{args.port}")
    max_tasks = DEFAULT_MAX_RUNNING_TASKS if args.max_tasks is None else args.max_tasks
    if max_tasks < 1:
        raise must_be("max_tasks", "an integer >= 1", f"{max_tasks}")
    if args.keep_tasks is not None and args.keep_tasks < 1:
        raise must_be("keep_tasks", "an integer >= 1", f"{args.keep_tasks}")
    if args.max_body_bytes < 1:
        raise must_be("max_body_bytes", "an integer >= 1 (bytes)", f"{args.max_body_bytes}")
    warning = exposure_warning(args.host)
    if warning:
        print(warning, file=sys.stderr)
    data_dir = args.data or default_data_dir()
    try:
        app = create_app(data_dir, max_tasks, host=args.host, allowed_hosts=tuple(args.allowed_host),
                         keep_tasks=args.keep_tasks, max_body_bytes=args.max_body_bytes)
    except OSError as exc:
        raise InvalidInput("data", f"cannot use {data_dir}: {exc.strerror or exc}") from None
    print(f"momas serve: http://{'[' + args.host + ']' if ':' in args.host else args.host}:{args.port}/ "
          f"(API docs at /docs, data in {data_dir})", file=sys.stderr)
    # Open event streams must not hold a shutdown (Ctrl-C) until their tasks end.
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning", timeout_graceful_shutdown=2)
    return 0
