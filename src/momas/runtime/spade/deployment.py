"""The deployment file: where the XMPP server is and the accounts of the agents.

Written by `scripts/xmpp-server start` (var/xmpp/deployment.json, mode 0600), read by `momas run
--xmpp`, `momas agents` and `momas bench --xmpp` (option --deployment, or $MOMAS_XMPP_DEPLOYMENT).
JSON: {"domain": XMPP domain, "host": address, "port": c2s port, "accounts": {agent name: password}}.
An agent's address is NAME@DOMAIN. Passwords are generated per deployment; none is in the code.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from momas.errors import InvalidInput
from momas.io_atomic import SECRET_MODE, write_text_atomic

DEFAULT_DEPLOYMENT = Path("var/xmpp/deployment.json")
ENV_DEPLOYMENT = "MOMAS_XMPP_DEPLOYMENT"


@dataclass
class Deployment:
    domain: str
    host: str
    port: int
    accounts: dict[str, str] = field(default_factory=dict)
    register: bool = False  # True: agents create their accounts by in-band registration

    def jid(self, name: str) -> str:
        return f"{name}@{self.domain}"

    def password(self, name: str) -> str:
        try:
            return self.accounts[name]
        except KeyError:
            raise InvalidInput(f"deployment: no account for agent {name!r} "
                               f"(add one with scripts/xmpp-server register {name})") from None

    def save(self, path: Path) -> None:
        data = {"domain": self.domain, "host": self.host, "port": self.port, "accounts": self.accounts}
        write_text_atomic(path, json.dumps(data, indent=2) + "\n", SECRET_MODE)  # 0600 from the first byte


def deployment_path(option: str | None) -> Path:
    return Path(option or os.environ.get(ENV_DEPLOYMENT) or DEFAULT_DEPLOYMENT)


def load_deployment(option: str | None, xmpp: str | None = None) -> Deployment:
    """The deployment file named by the option, the environment or the default; `xmpp`
    ("HOST:PORT") overrides where the server is, and HOST must be its XMPP domain."""
    from momas.runtime.options import parse_host_port

    path = deployment_path(option)
    try:
        data = json.loads(path.read_text())
        deployment = Deployment(str(data["domain"]), str(data["host"]), int(data["port"]),
                                {str(k): str(v) for k, v in data["accounts"].items()})
    except FileNotFoundError:
        raise InvalidInput(f"deployment: no deployment file at {path} (start the server with "
                           f"scripts/xmpp-server start, or give --deployment PATH)") from None
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise InvalidInput(f"deployment: {path} is not a deployment file ({exc.__class__.__name__})") from None
    if xmpp is not None:
        host, port = parse_host_port(xmpp)
        if host not in (deployment.domain, deployment.host):
            raise InvalidInput(f"xmpp: {host} is not the server of {path} "
                               f"(domain {deployment.domain}, host {deployment.host})")
        deployment.port = port
    return deployment
