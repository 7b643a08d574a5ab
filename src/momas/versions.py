"""The versions of the software a measurement or a report was made with (`momas bench --json`,
the report): momas, Python, numpy, SPADE and slixmpp, and the XMPP server when one is used."""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata

from momas import __version__
from momas.errors import InvalidInput


def _package(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:  # an extra that is not installed
        return None


def xmpp_server_version(kind: str) -> str | None:
    """The version of the Debian package of the XMPP server `kind` (prosody, ejabberd), or None."""
    try:
        found = subprocess.run(["dpkg-query", "--show", "--showformat=${Version}", kind], capture_output=True,
                               text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return found.stdout.strip() if found.returncode == 0 and found.stdout.strip() else None


def software_versions(xmpp_server: str | None = None) -> dict[str, str | None]:
    """{"momas", "python", "numpy", "spade", "slixmpp"[, "xmpp_server"]}: versions (None: not
    installed); `xmpp_server`: the kind of server used (its version read from the system)."""
    versions = {"momas": __version__, "python": platform.python_version(), "numpy": _package("numpy"),
                "spade": _package("spade"), "slixmpp": _package("slixmpp-multiplatform") or _package("slixmpp")}
    if xmpp_server is not None:
        versions["xmpp_server"] = f"{xmpp_server} {xmpp_server_version(xmpp_server) or 'unknown'}"
    return versions



def momas_version() -> str:
    """This process's momas version (what a sweep asks each Dask worker, `client.run`)."""
    return __version__


def version_mismatch(found: dict[str, object]) -> InvalidInput | None:
    """The error (InvalidInput "scheduler: ...", one line) naming the first worker of `found` ({worker
    address: its momas version, or the error that kept it from answering}) whose momas is not this
    process's version; None if all match."""
    for address, version in sorted(found.items()):
        if version != __version__:
            runs = f"runs momas {version}" if isinstance(version, str) else f"has no usable momas ({version!r})"
            return InvalidInput("scheduler", f"worker {address} {runs}, this sweep momas {__version__}; "
                                f"install momas {__version__} on every worker (or stop that one)")
    return None
