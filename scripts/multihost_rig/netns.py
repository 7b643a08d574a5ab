"""The rig's hosts: Linux network namespaces joined by the rig's switch, each with its own address.

Every name the rig makes starts with PREFIX (namespaces `momas-mh-xmpp`, ...; TAP devices made as
`momas-mhN` in the root namespace, then moved into their host and renamed `eth0`), so `clean` finds
all of them and nothing else. Addresses are in SUBNET (10.77.0.0/24, routed nowhere): the hosts talk
to each other only, through `switch.Switch`. Needs root (CAP_NET_ADMIN), /dev/net/tun and iproute2.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass

PREFIX = "momas-mh"
SUBNET = "10.77.0"
PREFIX_LEN = 24
HOST_NAMES = ("xmpp", "agents-a", "agents-b", "supervisor", "dask-scheduler", "dask-worker-1", "dask-worker-2")
KILL_WAIT_S = 5.0


@dataclass(frozen=True)
class Host:
    """One "host": a network namespace with one interface (eth0) on the rig's bridge."""

    name: str  # e.g. "agents-a"
    index: int  # 0.. in HOST_NAMES

    @property
    def netns(self) -> str:
        return f"{PREFIX}-{self.name}"

    @property
    def address(self) -> str:
        return f"{SUBNET}.{self.index + 2}"

    @property
    def device(self) -> str:  # its TAP device's name before it moves in (IFNAMSIZ: at most 15 characters)
        return f"{PREFIX}{self.index}"

    def command(self, *argv: str) -> list[str]:
        """`argv` run inside this host's network namespace, with the host's name as its hostname
        (a UTS namespace of its own: `momas agents --list` shows where each agent runs)."""
        return ["ip", "netns", "exec", self.netns, "unshare", "--uts", "--", "sh", "-c", 'hostname "$0" && exec "$@"',
                self.name, *argv]


HOSTS = {name: Host(name, i) for i, name in enumerate(HOST_NAMES)}


class RigError(RuntimeError):
    """The rig cannot go on (one line for the user)."""


def ip(*argv: str) -> None:
    proc = subprocess.run(["ip", *argv], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RigError(f"ip {' '.join(argv)}: {proc.stderr.strip()}")


def existing_namespaces() -> set[str]:
    out = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True, check=True).stdout
    return {line.split()[0] for line in out.splitlines() if line.strip()}


def link_exists(name: str) -> bool:
    return subprocess.run(["ip", "link", "show", name], capture_output=True).returncode == 0


def check_root() -> None:
    if os.geteuid() != 0:
        raise RigError("multihost: must run as root (it creates network namespaces)")


def check_can_create() -> None:
    """Refuse (one line) when not root or when a name of the rig is already taken."""
    check_root()
    taken = sorted((existing_namespaces() & {h.netns for h in HOSTS.values()})
                   | {n for n in (h.device for h in HOSTS.values()) if link_exists(n)})
    if taken:
        raise RigError(f"multihost: {', '.join(taken)} already exist (another rig running? "
                       f"`scripts/multihost clean` removes them)")


def create_hosts() -> dict[str, int]:
    """One namespace per host, lo up, eth0 (a TAP device) up with the host's address; returns the
    TAP devices' file descriptors by host name (for the switch)."""
    from multihost_rig.switch import open_tap

    fds = {}
    for host in HOSTS.values():
        ip("netns", "add", host.netns)
        fds[host.name] = open_tap(host.device)
        ip("link", "set", host.device, "netns", host.netns)
        ip("-n", host.netns, "link", "set", host.device, "name", "eth0")
        ip("-n", host.netns, "link", "set", "lo", "up")
        ip("-n", host.netns, "addr", "add", f"{host.address}/{PREFIX_LEN}", "dev", "eth0")
        ip("-n", host.netns, "link", "set", "eth0", "up")
    return fds


def namespace_pids(netns: str) -> list[int]:
    out = subprocess.run(["ip", "netns", "pids", netns], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def clean() -> list[str]:
    """Kill every process inside the rig's namespaces (SIGTERM, SIGKILL after KILL_WAIT_S), delete
    the namespaces and any TAP device of the rig left in the root namespace. Returns what was removed."""
    ours = sorted(n for n in existing_namespaces() if n.startswith(f"{PREFIX}-"))
    removed = []
    pids = {pid for netns in ours for pid in namespace_pids(netns)}
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in pids:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + KILL_WAIT_S
        while (pids := {p for n in ours for p in namespace_pids(n)}) and time.monotonic() < deadline:
            time.sleep(0.05)
        if not pids:
            break
    for netns in ours:
        subprocess.run(["ip", "netns", "del", netns], capture_output=True)
        removed.append(f"namespace {netns}")
    for name in (h.device for h in HOSTS.values()):
        if link_exists(name):
            subprocess.run(["ip", "link", "del", name], capture_output=True)
            removed.append(f"link {name}")
    return removed
