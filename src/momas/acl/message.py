"""FIPA-ACL messages: performatives and the envelope both runtimes deliver.

The content is a JSON-serialisable mapping (dicts, lists, numbers, strings, booleans, None).
The End of a task is a FIPA CANCEL of the task's conversation (see `is_end`).
"""

from __future__ import annotations

from enum import Enum
from typing import Any


class Performative(str, Enum):
    """The FIPA performatives of the Contract-Net exchange (values are FIPA's names)."""

    INFORM = "inform"
    CFP = "cfp"
    PROPOSE = "propose"
    REFUSE = "refuse"
    ACCEPT_PROPOSAL = "accept-proposal"
    REJECT_PROPOSAL = "reject-proposal"
    CANCEL = "cancel"  # the End message: the supervisor ends the task
    NOT_UNDERSTOOD = "not-understood"  # a contractor got a round of a task it does not know
    QUERY_REF = "query-ref"  # asks an agent what it is doing (`momas agents --list`)
    REQUEST = "request"  # the supervisor asks a system agent (target localisation) for its reading


END = Performative.CANCEL
PROTOCOL = "fipa-contract-net"


class ACLMessage:
    """One FIPA-ACL message.

    sender / receivers: agent names; conversation_id: one per task; reply_with / in_reply_to: the
    round's call id; reply_by: the deadline for answers, seconds on the sender's monotonic clock
    relative to the message (None: no deadline); content: JSON-serialisable mapping.
    """

    __slots__ = ("performative", "sender", "receivers", "conversation_id", "content",
                 "reply_with", "in_reply_to", "reply_by_s", "protocol")

    def __init__(
        self,
        performative: Performative,
        sender: str,
        receivers: tuple[str, ...],
        conversation_id: str,
        content: dict[str, Any],
        reply_with: str | None = None,
        in_reply_to: str | None = None,
        reply_by_s: float | None = None,
        protocol: str = PROTOCOL,
    ):
        self.performative = performative
        self.sender = sender
        self.receivers = receivers
        self.conversation_id = conversation_id
        self.content = content
        self.reply_with = reply_with
        self.in_reply_to = in_reply_to
        self.reply_by_s = reply_by_s
        self.protocol = protocol

    def to_dict(self) -> dict[str, Any]:
        """The envelope and content as a JSON-serialisable dict."""
        return {
            "performative": self.performative.value,
            "sender": self.sender,
            "receivers": list(self.receivers),
            "conversation_id": self.conversation_id,
            "reply_with": self.reply_with,
            "in_reply_to": self.in_reply_to,
            "reply_by_s": self.reply_by_s,
            "protocol": self.protocol,
            "content": self.content,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "ACLMessage":
        return cls(
            performative=Performative(data["performative"]),
            sender=data["sender"],
            receivers=tuple(data["receivers"]),
            conversation_id=data["conversation_id"],
            content=data["content"],
            reply_with=data.get("reply_with"),
            in_reply_to=data.get("in_reply_to"),
            reply_by_s=data.get("reply_by_s"),
            protocol=data.get("protocol", PROTOCOL),
        )

    def __repr__(self) -> str:
        return (f"ACLMessage({self.performative.name}, {self.sender} -> {','.join(self.receivers)}, "
                f"{self.content!r})")


def is_end(message: ACLMessage) -> bool:
    """True for the End message of a task."""
    return message.performative is END
