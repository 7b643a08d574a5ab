"""JSON codec for ACL messages (what crosses a process boundary or lands in a sniffer log)."""

from __future__ import annotations

import json

from momas.acl.message import ACLMessage


def encode(message: ACLMessage) -> str:
    """The message as one line of JSON."""
    return json.dumps(message.to_dict(), separators=(",", ":"), allow_nan=False)


def decode(text: str) -> ACLMessage:
    """The message from its JSON form (inverse of `encode`)."""
    return ACLMessage.from_dict(json.loads(text))
