"""momas ACL messages <-> SPADE messages.

A SPADE (XMPP) message has one receiver: an ACL message to n receivers becomes n SPADE messages.
The mapping: performative, protocol (unless fipa-contract-net), reply-with, in-reply-to and reply-by
(seconds) in the metadata (XEP-0004 form fields), the conversation id in the XMPP thread, the
content as the JSON body (momas.acl codec conventions). The sender of a received message is named from its authenticated
XMPP address by the caller, never from the body.
"""

from __future__ import annotations

import json

from spade.message import Message

from momas.acl.message import PROTOCOL, ACLMessage, Performative

_PERFORMATIVES = {p.value: p for p in Performative}


class AclSpadeMessage(Message):
    """A SPADE message that keeps its ACL message: inside one process SPADE's container hands the
    object over as is, so the receiver needs no JSON decoding; over XMPP only body and metadata
    travel."""

    __slots__ = ("acl",)


def to_spade(message: ACLMessage, to_jid: str, body: str) -> AclSpadeMessage:
    """One SPADE message of `message` for the receiver at `to_jid`; `body` is the JSON content."""
    metadata = {"performative": message.performative.value}
    if message.protocol != PROTOCOL:  # a message without one is fipa-contract-net
        metadata["protocol"] = message.protocol
    if message.reply_with is not None:
        metadata["reply_with"] = message.reply_with
    if message.in_reply_to is not None:
        metadata["in_reply_to"] = message.in_reply_to
    if message.reply_by_s is not None:
        metadata["reply_by_s"] = repr(message.reply_by_s)
    spade_message = AclSpadeMessage(to=to_jid, body=body, thread=message.conversation_id, metadata=metadata)
    spade_message.acl = message
    spade_message.fields = metadata
    return spade_message


def encode_content(message: ACLMessage) -> str:
    return json.dumps(message.content, separators=(",", ":"), allow_nan=False)


def from_spade(message: Message, sender: str, receiver: str) -> ACLMessage | None:
    """The ACL message carried by a SPADE message, named `sender` (from its authenticated address);
    None when it is not an ACL message (an XMPP error, a chat line)."""
    acl = getattr(message, "acl", None)
    if acl is not None:
        if acl.sender == sender:
            return acl
        return ACLMessage(acl.performative, sender, acl.receivers, acl.conversation_id, acl.content,
                          acl.reply_with, acl.in_reply_to, acl.reply_by_s, acl.protocol)
    performative = _PERFORMATIVES.get(message.get_metadata("performative"))
    if performative is None or not message.thread:
        return None
    try:
        content = json.loads(message.body)
    except ValueError:
        return None
    if not isinstance(content, dict):
        return None
    reply_by = message.get_metadata("reply_by_s")
    return ACLMessage(performative, sender, (receiver,), message.thread, content,
                      reply_with=message.get_metadata("reply_with"),
                      in_reply_to=message.get_metadata("in_reply_to"),
                      reply_by_s=float(reply_by) if reply_by is not None else None,
                      protocol=message.get_metadata("protocol") or PROTOCOL)
