"""A Prosody XMPP server run by the project: configuration, certificate, accounts, start and stop.

Everything lives under one folder (`var/xmpp/` for scripts/xmpp-server, a temporary folder for the
server a process starts for itself): prosody.cfg.lua, a self-signed certificate made locally with
openssl, the data, the log, the pid file and the deployment file with the generated passwords.
Prosody refuses to run as root: as root it runs as the `prosody` user (Debian's package creates
it). It listens on loopback only unless told otherwise (--interface), with TLS required (the agents do not verify the self-signed
certificate), no server-to-server links, no offline storage (a message to an agent that is down is
dropped, not replayed when it comes back). Needs the Debian package `prosody` (the Makefile
installs it).

Command line (used by scripts/xmpp-server):
    python -m momas.runtime.spade.prosody start|stop|status|register NAME [--folder var/xmpp] [--port N]
                                          [--interface ADDR] [--domain NAME]
"""

from __future__ import annotations

import argparse
import os
import pwd
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from momas.control.moves import BASE_AGENT, SUPERVISOR, joint_agent_name
from momas.control.system_agents import SYSTEM_AGENTS
from momas.runtime.spade.deployment import Deployment

DEFAULT_FOLDER = Path("var/xmpp")
DEFAULT_PORT = 5222
DEFAULT_ACCOUNTS = (SUPERVISOR, *(joint_agent_name(j) for j in range(6)), BASE_AGENT, *SYSTEM_AGENTS)
SERVICE_USER = "prosody"
START_TIMEOUT_S = 15.0


class ProsodyError(RuntimeError):
    pass


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def port_open(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.5):
            return True
    except OSError:
        return False


class ProsodyServer:
    """One Prosody instance whose files are all under `folder`."""

    def __init__(self, folder: Path, port: int = DEFAULT_PORT, domain: str = "localhost",
                 allow_registration: bool = False, interface: str = "127.0.0.1"):
        self.folder = Path(folder).resolve()
        self.port = port
        self.domain = domain
        self.interface = interface
        self.allow_registration = allow_registration
        self.config = self.folder / "prosody.cfg.lua"
        self.pidfile = self.folder / "prosody.pid"
        self.deployment_file = self.folder / "deployment.json"
        self._process: subprocess.Popen | None = None

    # --- files -------------------------------------------------------------------------------
    def _write_files(self) -> None:
        if shutil.which("prosody") is None:
            raise ProsodyError("prosody is not installed (make installs the Debian package prosody)")
        (self.folder / "data").mkdir(parents=True, exist_ok=True)
        key, cert = self.folder / f"{self.domain}.key", self.folder / f"{self.domain}.crt"
        if not cert.exists():
            subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
                            "-nodes", "-days", "3650", "-subj", f"/CN={self.domain}",
                            "-addext", f"subjectAltName=DNS:{self.domain}",
                            "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
        f = self.folder
        self.config.write_text(f"""-- Written by momas (momas.runtime.spade.prosody); rewritten at every start.
pidfile = "{self.pidfile}"
data_path = "{f / 'data'}"
certificates = "{f}"
log = {{ info = "{f / 'prosody.log'}" }}
interfaces = {{ "{self.interface}" }}
c2s_ports = {{ {self.port} }}
c2s_direct_tls_ports = {{ }}
legacy_ssl_ports = {{ }}
s2s_ports = {{ }}
http_ports = {{ }}
-- Small stanzas go out at once: no Nagle (meeting delayed ACKs it costs ~40 ms a round), and a
-- stanza is written when it is routed, not on the next turn of the event loop.
network_settings = {{ nagle = false; opportunistic_writes = true }}
https_ports = {{ }}
modules_enabled = {{ "roster"; "saslauth"; "tls"; "disco"; "ping"; "posix"{'; "register"' if self.allow_registration else ''} }}
modules_disabled = {{ "offline"; "s2s" }}
authentication = "internal_hashed"
allow_registration = {'true' if self.allow_registration else 'false'}
c2s_require_encryption = true
VirtualHost "{self.domain}"
    ssl = {{ certificate = "{cert}"; key = "{key}" }}
""")
        if os.geteuid() == 0:
            service = pwd.getpwnam(SERVICE_USER)
            for path in [f, *f.rglob("*")]:
                os.chown(path, service.pw_uid, service.pw_gid)
            if subprocess.run(self._as_service_user(["test", "-r", str(self.config)])).returncode != 0:
                raise ProsodyError(f"the {SERVICE_USER} user cannot reach {f}: use a folder outside private ones")

    def _as_service_user(self, command: list[str]) -> list[str]:
        """Prosody refuses root: as root, run it as the prosody user."""
        return ["runuser", "-u", SERVICE_USER, "--", *command] if os.geteuid() == 0 else command

    # --- life cycle ----------------------------------------------------------------------------
    def pid(self) -> int | None:
        """The pid of the running server of this folder, or None."""
        try:
            pid = int(self.pidfile.read_text().strip())
            os.kill(pid, 0)
            return pid
        except (OSError, ValueError):
            return None

    def start(self) -> None:
        """Start Prosody in the background and wait until it accepts connections."""
        if self.pid() is not None:
            raise ProsodyError(f"a server is already running from {self.folder} (pid {self.pid()})")
        self._write_files()
        log = open(self.folder / "prosody.out", "ab")
        self._process = subprocess.Popen(self._as_service_user(["prosody", "-F", "--config", str(self.config)]),
                                         stdin=subprocess.DEVNULL, stdout=log, stderr=log, start_new_session=True)
        log.close()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not port_open(self.interface, self.port):
            if self._process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise ProsodyError(f"prosody did not start on port {self.port} (see {self.folder / 'prosody.log'})")
            time.sleep(0.05)

    def stop(self) -> None:
        """Stop the server of this folder (SIGTERM, then SIGKILL after 5 s)."""
        pid = self.pid() or (self._process.pid if self._process and self._process.poll() is None else None)
        if pid is not None:
            os.kill(pid, signal.SIGTERM)
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline and _alive(pid):
                time.sleep(0.05)
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        if self._process is not None:
            try:
                self._process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._process.kill()
            self._process = None
        self.pidfile.unlink(missing_ok=True)

    def register(self, name: str, deployment: Deployment | None = None) -> str:
        """Create the account NAME@domain with a new random password; returns the password."""
        password = secrets.token_urlsafe(24)
        subprocess.run(self._as_service_user(["prosodyctl", "--config", str(self.config), "register",
                                              name, self.domain, password]),
                       check=True, capture_output=True, stdin=subprocess.DEVNULL)
        if deployment is not None:
            deployment.accounts[name] = password
        return password

    def deployment(self) -> Deployment:
        return Deployment(self.domain, self.interface, self.port)


def _alive(pid: int) -> bool:
    try:
        waited, _ = os.waitpid(pid, os.WNOHANG)
        if waited == pid:
            return False
    except ChildProcessError:
        pass
    try:
        os.kill(pid, 0)
        return True
    except OSError:
        return False


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/xmpp-server", description="The project's Prosody XMPP server.")
    parser.add_argument("action", choices=["start", "stop", "status", "register"])
    parser.add_argument("name", nargs="?", help="register: the agent name of the new account")
    parser.add_argument("--folder", type=Path, default=DEFAULT_FOLDER, help="where its files live (default var/xmpp)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="c2s port (default 5222)")
    parser.add_argument("--interface", default="127.0.0.1",
                        help="address to listen on (default loopback only; another host's agents need a reachable one)")
    parser.add_argument("--domain", default="localhost",
                        help="XMPP domain: the HOST of --xmpp HOST:PORT, a name the agents' hosts resolve to the server")
    args = parser.parse_args(argv)
    server = ProsodyServer(args.folder, args.port, args.domain, interface=args.interface)
    try:
        if args.action == "start":
            server.start()
            deployment = server.deployment()
            for name in DEFAULT_ACCOUNTS:
                server.register(name, deployment)
            deployment.save(server.deployment_file)
            print(f"prosody running on {args.interface}:{args.port} (pid {server.pid()}); accounts "
                  f"{', '.join(DEFAULT_ACCOUNTS)} @{server.domain}; deployment file {server.deployment_file}")
        elif args.action == "stop":
            was = server.pid()
            server.stop()
            print("prosody stopped" if was else "prosody was not running")
        elif args.action == "status":
            pid = server.pid()
            print(f"prosody running (pid {pid}), deployment file {server.deployment_file}" if pid
                  else "prosody not running")
            return 0 if pid else 1
        elif args.action == "register":
            if not args.name:
                parser.error("register needs the agent name")
            from momas.runtime.spade.deployment import load_deployment

            deployment = load_deployment(str(server.deployment_file))
            server.port, server.domain = deployment.port, deployment.domain
            server.register(args.name, deployment)
            deployment.save(server.deployment_file)
            print(f"account {args.name}@{server.domain} created")
    except (ProsodyError, subprocess.CalledProcessError) as exc:
        print(f"xmpp-server: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
