"""The deployment file: where the XMPP server is, how to trust it, and the accounts of the agents.

Written by `scripts/xmpp-server start` (var/xmpp/deployment.json, every account) and `scripts/
xmpp-server credentials` (one file per host, only the accounts that host serves: `credentials`),
mode 0600; read by `momas run --xmpp`, `momas agents` and `momas bench --xmpp` (option
--deployment, or $MOMAS_XMPP_DEPLOYMENT). JSON:
    {"domain": XMPP domain, "host": the server's address, "port": c2s port,
     "ca_cert": PEM text of the CA that signed the server's certificate (optional: without it the
                system's trusted CAs), "accounts": {agent name: password}}
An agent's address is NAME@DOMAIN; it connects to HOST:PORT (the domain need not resolve) and
verifies the server's certificate for DOMAIN against `ca_cert`. Passwords are generated per
deployment; none is in the code.
"""

from __future__ import annotations

import json
import os
import ssl
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from momas.errors import InvalidInput
from momas.io_atomic import SECRET_MODE, write_text_atomic

DEFAULT_DEPLOYMENT = Path("var/xmpp/deployment.json")
ENV_DEPLOYMENT = "MOMAS_XMPP_DEPLOYMENT"
MAX_DEPLOYMENT_BYTES = 1 << 20
PEM_CERTIFICATE = "-----BEGIN CERTIFICATE-----"


@dataclass
class Deployment:
    domain: str
    host: str
    port: int
    accounts: dict[str, str] = field(default_factory=dict)
    register: bool = False  # True: agents create their accounts by in-band registration
    ca_cert: str | None = None  # PEM text of the CA the server's certificate must verify against
    source: str = "the deployment"  # where it was read from, for messages

    @property
    def address(self) -> str:
        """The server's "HOST:PORT", as the agents connect to it."""
        return f"[{self.host}]:{self.port}" if ":" in self.host else f"{self.host}:{self.port}"

    def jid(self, name: str) -> str:
        return f"{name}@{self.domain}"

    def password(self, name: str) -> str:
        try:
            return self.accounts[name]
        except KeyError:
            raise InvalidInput("deployment", f"{self.source} holds no account for agent {name!r} (a host's "
                               f"credentials file holds only the accounts it serves: scripts/xmpp-server "
                               f"credentials; a new agent: scripts/xmpp-server register {name})") from None

    @cached_property
    def tls_context(self) -> ssl.SSLContext:
        """What every agent of this deployment verifies the server's certificate with (one context,
        shared by the agents of a process)."""
        from momas.runtime.spade.certificates import tls_context

        return tls_context(self.ca_cert)

    def restricted(self, names) -> Deployment:
        """The same server with only the accounts `names` (a host's credentials)."""
        return Deployment(self.domain, self.host, self.port, {n: self.password(n) for n in names},
                          ca_cert=self.ca_cert)

    def save(self, path: Path) -> None:
        data = {"domain": self.domain, "host": self.host, "port": self.port,
                **({"ca_cert": self.ca_cert} if self.ca_cert else {}), "accounts": self.accounts}
        write_text_atomic(path, json.dumps(data, indent=2) + "\n", SECRET_MODE)  # 0600 from the first byte


def deployment_path(option: str | None) -> Path:
    return Path(option or os.environ.get(ENV_DEPLOYMENT) or DEFAULT_DEPLOYMENT)


def read_deployment(path: Path) -> Deployment:
    """The deployment (or credentials) file at `path`; InvalidInput naming what is wrong."""
    try:
        with open(path, "rb") as file:
            text = file.read(MAX_DEPLOYMENT_BYTES + 1)
        if len(text) > MAX_DEPLOYMENT_BYTES:
            raise InvalidInput("deployment", f"{path} is larger than {MAX_DEPLOYMENT_BYTES} bytes")
        data = json.loads(text)
        ca_cert = data.get("ca_cert")
        deployment = Deployment(str(data["domain"]), str(data["host"]), int(data["port"]),
                                {str(k): str(v) for k, v in data["accounts"].items()},
                                ca_cert=None if ca_cert is None else str(ca_cert), source=str(path))
    except FileNotFoundError:
        raise InvalidInput("deployment", f"no deployment file at {path} (start the server with "
                           f"scripts/xmpp-server start, or give --deployment PATH)") from None
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise InvalidInput("deployment", f"{path} is not a deployment file ({exc.__class__.__name__})") from None
    if not 1 <= deployment.port <= 65535:
        raise InvalidInput("deployment", f"{path}: port must be within 1..65535, got {deployment.port}")
    if deployment.ca_cert is not None:
        try:
            if PEM_CERTIFICATE not in deployment.ca_cert:
                raise ssl.SSLError("no PEM certificate")
            deployment.tls_context  # noqa: B018 (made once here: a bad certificate is said at once)
        except ssl.SSLError:
            raise InvalidInput("deployment", f"{path}: ca_cert must be the PEM text of a CA certificate "
                               f"({PEM_CERTIFICATE}...)") from None
    return deployment


def load_deployment(option: str | None, xmpp: str | None = None) -> Deployment:
    """The deployment file named by the option, the environment or the default; `xmpp`
    ("HOST:PORT") overrides where the server is (an address that reaches it from this host; the
    agents' addresses stay NAME@DOMAIN of the file)."""
    from momas.runtime.options import parse_host_port

    deployment = read_deployment(deployment_path(option))
    if xmpp is not None:
        host, deployment.port = parse_host_port(xmpp)
        deployment.host = host[1:-1] if host.startswith("[") and host.endswith("]") else host  # [IPv6]
    return deployment
