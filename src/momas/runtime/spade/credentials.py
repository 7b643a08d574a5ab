"""Per-host credentials files: one deployment file per host holding only the accounts that host
serves (`scripts/xmpp-server credentials`), so that no host holds another host's passwords.

A credentials file has the deployment file's format (`deployment`: server address, port, domain,
the CA certificate) with a subset of its accounts; it is written 0600 from its first byte, as
`OUT/HOST.credentials.json` in a folder made 0700. `momas agents --deployment FILE` and `momas run
--xmpp ... --deployment FILE` read it like any deployment file; an account it lacks is one line.
The supervisor's account may be given to several hosts (supervisors may share it); any other
account to one host only (two hosts serving a name would both get its messages).
"""

from __future__ import annotations

import re
from pathlib import Path

from momas.control.moves import SUPERVISOR
from momas.errors import InvalidInput
from momas.runtime.spade.deployment import Deployment, read_deployment
from momas.runtime.spade.xmpp_server import private_folder

SUFFIX = ".credentials.json"
MAX_HOSTS = 256
_HOST_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,62}$")


def parse_host_accounts(specs: list[str]) -> dict[str, tuple[str, ...]]:
    """["agents-a=joint1,joint2", ...] -> {"agents-a": ("joint1", "joint2"), ...}; InvalidInput
    naming the bad --host value."""
    hosts: dict[str, tuple[str, ...]] = {}
    if not 1 <= len(specs) <= MAX_HOSTS:
        raise InvalidInput("--host", f"give 1..{MAX_HOSTS} hosts, got {len(specs)}")
    for spec in specs:
        host, sep, names = spec.partition("=")
        accounts = tuple(n.strip() for n in names.split(",") if n.strip())
        if not sep or not _HOST_NAME.match(host) or not accounts:
            raise InvalidInput("--host", "expected HOST=NAME[,NAME...] with HOST of letters, digits, '.', '_', '-' "
                               f"(at most 63), got {spec!r}")
        if host in hosts:
            raise InvalidInput("--host", f"{host} is given twice")
        hosts[host] = accounts
    owner: dict[str, str] = {}
    for host, accounts in hosts.items():
        for name in accounts:
            if name != SUPERVISOR and owner.setdefault(name, host) != host:
                raise InvalidInput("--host", f"{name} is given to both {owner[name]} and {host} "
                                   f"(only the supervisor's account may be on several hosts)")
    return hosts


def write_credentials(deployment: Deployment, hosts: dict[str, tuple[str, ...]], out: Path) -> dict[str, Path]:
    """Write OUT/HOST.credentials.json for each host (only its accounts; 0600); every account must
    be in `deployment` (checked before anything is written). Each file is written 0600 from its first
byte (`Deployment.save`). Returns the file of each host."""
    restricted = {host: deployment.restricted(accounts) for host, accounts in hosts.items()}
    private_folder(out)
    files = {}
    for host, credentials in restricted.items():
        files[host] = out / f"{host}{SUFFIX}"
        credentials.save(files[host])
    return files


def accounts_by_host(folder: Path) -> dict[str, list[str]]:
    """For each credentials file in `folder` (HOST.credentials.json), the names of the accounts
    whose passwords it holds, sorted: what each host can log in as (for a deployment report)."""
    return {path.name[:-len(SUFFIX)]: sorted(read_deployment(path).accounts)
            for path in sorted(Path(folder).glob(f"*{SUFFIX}"))}
