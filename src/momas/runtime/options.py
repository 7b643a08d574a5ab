"""Options of the runtimes that deliver messages over a network (`--runtime spade`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

DEFAULT_DEADLINE_MS = 250.0
DEFAULT_SERVER_TIMEOUT_S = 300.0  # `momas agents --server-timeout-s`: how long agents wait for a gone server


@dataclass(frozen=True)
class RuntimeOptions:
    """deadline_ms: the reply-by deadline of a Contract-Net round (ms);
    xmpp: "HOST:PORT" of an XMPP server started with scripts/xmpp-server (None: the process starts
    its own on loopback); remote_agents: contractor and system agent names served by other processes (`momas agents`);
    deployment: the deployment file with the accounts (None: $MOMAS_XMPP_DEPLOYMENT or
    var/xmpp/deployment.json).
    """

    deadline_ms: float = DEFAULT_DEADLINE_MS
    xmpp: str | None = None
    remote_agents: tuple[str, ...] = ()
    deployment: str | None = None

    @property
    def deadline_s(self) -> float:
        return self.deadline_ms / 1000.0


def check_deadline_ms(value: float) -> float:
    from momas.errors import must_be

    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not 0 < value <= 600_000:
        raise must_be("deadline_ms", "a number in (0, 600000] ms", f"{value!r}")
    return float(value)


def parse_host_port(text: str) -> tuple[str, int]:
    """"HOST:PORT" -> (host, port); raises InvalidInput("xmpp", "...")."""
    from momas.errors import InvalidInput

    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise InvalidInput("xmpp", f"expected HOST:PORT with a port in 1..65535, got {text!r}")
    return host, int(port)


def check_options(options: RuntimeOptions) -> None:
    """Validate the options before anything starts (InvalidInput naming the field)."""
    check_deadline_ms(options.deadline_ms)
    if options.xmpp is not None:
        parse_host_port(options.xmpp)
