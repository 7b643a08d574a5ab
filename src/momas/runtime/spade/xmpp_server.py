"""An XMPP server run by the project (Prosody or ejabberd): certificate, accounts, start and stop.

Everything lives under one folder (`var/xmpp/` for scripts/xmpp-server, a temporary folder for the
server a process starts for itself): the server's configuration, the deployment's CA and the server
certificate it signs (`certificates`), the data, the log, the pid file and the deployment file with
the generated passwords and the CA certificate. Neither server runs as root: as root the server runs
as its Debian service user (which never owns the CA's key). It listens on loopback only unless told
otherwise (--interface), with TLS required (the agents verify the server's certificate against
the CA), no server-to-server links and no offline storage (a message
to an agent that is down is dropped, not replayed when it comes back). `prosody` (the default) and
`ejabberd` need their Debian packages (`make deps` installs both). The folder and its data folder
are 0700 (owned by the service user when run by root) and the secret files in it 0600 from their
first byte (docs/security.md).

This module is the part both kinds share (`XmppServer`; `prosody.py` and `ejabberd.py` subclass it);
`servers.py` picks a kind by name and is the command line of scripts/xmpp-server.
"""

from __future__ import annotations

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
from momas.runtime.spade.certificates import make_ca, make_server_certificate
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.watchdog import STOPPED_BY_PARENT

DEFAULT_FOLDER = Path("var/xmpp")
DEFAULT_PORT = 5222
DEFAULT_ACCOUNTS = (SUPERVISOR, *(joint_agent_name(j) for j in range(6)), BASE_AGENT, *SYSTEM_AGENTS)
START_TIMEOUT_S = 30.0
TCP_LISTEN = "0A"  # the state column of /proc/net/tcp for a listening socket
STOP_TIMEOUT_S = 10.0
WATCHDOG = Path(__file__).with_name("watchdog.py")
PRIVATE_FOLDER_MODE = 0o700
SERVER_UMASK = 0o077  # what the server and its tools write (data, logs) only their user reads


class XmppServerError(RuntimeError):
    pass


class PortInUse(XmppServerError):
    """Another program listens on the server's port: the server could not bind it."""


EPHEMERAL_RANGE_FILE = Path("/proc/sys/net/ipv4/ip_local_port_range")
PRIVATE_PORTS_FLOOR = 30000  # a server this process starts for itself listens at or above this port


def ephemeral_ports() -> range:
    """The ports the kernel gives outgoing connections (and bind to port 0): a port picked there
    and closed again can be taken by any connection before a server binds it."""
    try:
        low, high = (int(n) for n in EPHEMERAL_RANGE_FILE.read_text().split())
    except (OSError, ValueError):
        low, high = 32768, 60999  # Linux's default
    return range(low, high + 1)


def free_port(candidates: range | None = None) -> int:
    """A TCP port of 127.0.0.1 that nothing listens on now, picked at random from `candidates`
    (so that processes starting at once do not try the same ones in turn). Default: for a server
    of this process, from PRIVATE_PORTS_FLOOR up to the kernel's ephemeral range, so that no
    outgoing connection can take it before the server binds it (the test suite's own servers use
    lower ones); the kernel's pick (bind to port 0) when that range is empty."""
    if candidates is None:
        candidates = range(PRIVATE_PORTS_FLOOR, ephemeral_ports().start)
        if not candidates:  # the kernel's range starts lower: its pick
            with socket.socket() as sock:
                sock.bind(("127.0.0.1", 0))
                return sock.getsockname()[1]
    for port in secrets.SystemRandom().sample(candidates, min(200, len(candidates))):
        with socket.socket() as sock:
            try:
                sock.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise XmppServerError(f"no free port in {candidates.start}..{candidates.stop - 1}")


def port_open(host: str, port: int, timeout_s: float = 0.5) -> bool:
    """Something accepts TCP connections at host:port within `timeout_s` (a refused connection
    answers at once; the timeout only bounds a host that does not answer)."""
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return True
    except OSError:
        return False


def listens_on(pid: int, port: int) -> bool:
    """Process `pid` holds a listening TCP socket on `port` (any address): the sockets of its
    network namespace's tables (/proc/PID/net/tcp, tcp6) in state LISTEN, matched to its open files."""
    listening = set()
    for table in ("tcp", "tcp6"):
        try:
            rows = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            fields = row.split()  # sl local_address rem_address st ... inode
            if fields[3] == TCP_LISTEN and int(fields[1].rsplit(":", 1)[1], 16) == port:
                listening.add(f"socket:[{fields[9]}]")
    try:
        return any(os.readlink(f"/proc/{pid}/fd/{fd}") in listening for fd in os.listdir(f"/proc/{pid}/fd"))
    except OSError:  # it ended
        return False


class XmppServer:
    """One server instance whose files are all under `folder`. Subclasses say how to configure,
    run and add accounts to their server."""

    kind = ""  # prosody | ejabberd; the pid file is KIND.pid in the folder
    program = ""  # the executable that must be installed
    executables: tuple[str, ...] = ()  # the names /proc/PID/exe of a running server starts with
    service_user = ""  # the Debian service user it runs as when started by root

    def __init__(self, folder: Path, port: int = DEFAULT_PORT, domain: str = "localhost",
                 allow_registration: bool = False, interface: str = "127.0.0.1", address: str | None = None):
        self.folder = Path(folder).resolve()
        self.port = port
        self.domain = domain
        self.interface = interface
        self.address = address or interface  # where the agents connect to (in the certificate, the deployment)
        self.allow_registration = allow_registration
        self.pidfile = self.folder / f"{self.kind}.pid"
        self.deployment_file = self.folder / "deployment.json"
        self.key = self.folder / f"{self.domain}.key"
        self.cert = self.folder / f"{self.domain}.crt"
        self.ca_cert, self.ca_key = self.folder / "ca.crt", self.folder / "ca.key"
        self._process: subprocess.Popen | None = None
        self._watchdog: subprocess.Popen | None = None

    # --- to be provided by the server's class ---------------------------------------------------
    def _write_config(self) -> None:
        raise NotImplementedError

    def _command(self) -> list[str]:
        """The command that runs the server in the foreground (as the service user when started by root)."""
        raise NotImplementedError

    def _create_account(self, name: str, password: str) -> None:
        """Create the account NAME@domain (or set its password when it exists) with no secret on
        any command line or in any environment: the password goes through stdin or a 0600 file.
        Raises subprocess.CalledProcessError when the server's tool fails."""
        raise NotImplementedError

    def _run_tool(self, command: list[str], stdin_text: str | None = None) -> None:
        """Run one of the server's tools in its folder (check=True, output captured)."""
        subprocess.run(command, check=True, capture_output=True, text=True, cwd=self.folder, umask=SERVER_UMASK,
                       **({"input": stdin_text} if stdin_text is not None else {"stdin": subprocess.DEVNULL}))

    # --- files -------------------------------------------------------------------------------
    def _write_files(self) -> None:
        if shutil.which(self.program) is None:
            raise XmppServerError(f"{self.kind} is not installed (the Debian package {self.kind}; see `make deps`)")
        private_folder(self.folder)
        private_folder(self.folder / "data")
        make_ca(self.ca_cert, self.ca_key)
        make_server_certificate(self.cert, self.key, self.ca_cert, self.ca_key, self.domain, self.address)
        self._write_config()
        if os.geteuid() == 0:
            service = pwd.getpwnam(self.service_user)
            for path in [self.folder, *self.folder.rglob("*")]:
                if path != self.ca_key:  # the server never needs the CA's key
                    os.chown(path, service.pw_uid, service.pw_gid)
            if subprocess.run(self._as_service_user(["test", "-r", str(self.pidfile.parent)])).returncode != 0:
                raise XmppServerError(f"the {self.service_user} user cannot reach {self.folder}: "
                                      f"use a folder outside private ones")

    def _as_service_user(self, command: list[str]) -> list[str]:
        """Neither server runs as root: as root, run it as its service user."""
        return ["runuser", "-u", self.service_user, "--", *command] if os.geteuid() == 0 else command

    # --- life cycle ----------------------------------------------------------------------------
    def _own_path(self) -> Path:
        """A path of this folder on the running server's command line (Prosody's configuration,
        ejabberd's Mnesia spool)."""
        raise NotImplementedError

    def pid(self) -> int | None:
        """The pid of the running server of this folder, or None: the pid file must name a live
        process that is this server (its command line names this folder's files); a stale
        pid file naming a reused pid (after a SIGKILL, a reboot) is not the server."""
        pid = _running_pid(self.pidfile)
        return pid if pid is not None and self._is_this_server(pid) else None

    def _is_this_server(self, pid: int) -> bool:
        """Process `pid` runs this folder's server: its executable is one of the server's (a
        script's interpreter for Prosody, Erlang's VM for ejabberd) and its command line names this
        folder's `_own_path`."""
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().decode("utf-8", "replace").split("\0")
            executable = os.path.basename(os.readlink(f"/proc/{pid}/exe"))
        except OSError:
            return False
        own = str(self._own_path())
        return executable.startswith(self.executables) and any(own in arg for arg in argv)

    def start(self, watchdog: bool = False) -> None:
        """Start the server in the background and wait until it accepts connections. watchdog:
        the server dies with this process and its folder is removed then (`watchdog.py`), for a
        server of this process only (scripts/xmpp-server's outlives the script)."""
        if self._process is not None:  # started here before and not stopped
            if self.pid() is not None:
                raise XmppServerError(f"a {self.kind} server is already running from {self.folder} (pid {self.pid()})")
            # It ended by itself (killed): reap it (as root its `runuser` reaps the server only then;
            # till then the pid file names a zombie) and dismiss its watchdog, which would remove
            # the folder of the server started now.
            self.stop()
        for pidfile in sorted(self.folder.glob("*.pid")):  # a server of any kind: KIND.pid
            if (pid := _running_pid(pidfile)) is not None:
                raise XmppServerError(f"a {pidfile.stem} server is already running from {self.folder} (pid {pid})")
        if port_open(self.interface, self.port):
            raise PortInUse(self._port_in_use())
        self._write_files()
        log = open(os.open(self.folder / f"{self.kind}.out", os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600), "ab")
        self._process = subprocess.Popen(self._command(), stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                         start_new_session=True, cwd=self.folder, umask=SERVER_UMASK)
        log.close()
        if watchdog:
            self._watchdog = subprocess.Popen([sys.executable, "-I", str(WATCHDOG), str(self._process.pid), str(self.folder)],
                                              stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + START_TIMEOUT_S
        # Ready when this server itself listens on the port: a program that took the port after the
        # check above would answer a connection too (and Prosody runs on without its port).
        while (pid := self.pid()) is None or not listens_on(pid, self.port):
            if self._process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                if port_open(self.interface, self.port):
                    raise PortInUse(self._port_in_use())
                raise XmppServerError(f"{self.kind} did not start on port {self.port} (see {self.folder}/{self.kind}.*)")
            time.sleep(0.05)

    def _port_in_use(self) -> str:
        return (f"port {self.port} on {self.interface} is in use by another program: stop it, or choose "
                f"another port (--port, 1-65535)")

    def stop(self) -> None:
        """Stop the server of this folder (SIGTERM, then SIGKILL after STOP_TIMEOUT_S)."""
        pid = self.pid() or (self._process.pid if self._process and self._process.poll() is None else None)
        if pid is None and _running_pid(self.pidfile) is not None:  # a stale pid file: never signal its pid
            self.pidfile.unlink(missing_ok=True)
        if pid is not None:
            os.kill(pid, signal.SIGTERM)
            deadline = time.monotonic() + STOP_TIMEOUT_S
            while time.monotonic() < deadline and _alive(pid):
                time.sleep(0.05)
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        if self._process is not None:
            try:
                self._process.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                os.killpg(self._process.pid, signal.SIGKILL)
                self._process.wait()
            self._process = None
        self.pidfile.unlink(missing_ok=True)
        if self._watchdog is not None:  # stopped here: the watchdog has nothing to do
            self._watchdog.communicate(STOPPED_BY_PARENT)
            self._watchdog = None

    def register(self, name: str, deployment: Deployment | None = None, password: str | None = None) -> str:
        """Create the account NAME@domain with `password` (default: a new random one); returns the
        password. No password is ever on a command line or in an environment (`_create_account`)."""
        password = password or secrets.token_urlsafe(24)
        self._create_account(name, password)
        if deployment is not None:
            deployment.accounts[name] = password
        return password

    def deployment(self) -> Deployment:
        """The deployment of this server, without accounts: its address, domain and CA certificate."""
        return Deployment(self.domain, self.address, self.port, ca_cert=self.ca_cert.read_text())


def private_folder(path: Path) -> None:
    """Make `path` (and its missing parents) a folder only its owner can enter: mode 0700, also when
    it existed (the server's folder holds the passwords, the private key and the server's data)."""
    path.mkdir(mode=PRIVATE_FOLDER_MODE, parents=True, exist_ok=True)
    path.chmod(PRIVATE_FOLDER_MODE)


def _running_pid(pidfile: Path) -> int | None:
    """The pid in `pidfile` if that process runs, else None."""
    try:
        pid = int(pidfile.read_text().strip())
        os.kill(pid, 0)
        return pid
    except (OSError, ValueError):
        return None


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
