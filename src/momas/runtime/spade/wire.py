"""SPADE's XMPP wire format for one message, written and read without slixmpp's stanza objects.

SPADE (`spade.message.Message.prepare` / `from_node`) puts a message on the wire as

    <message to=".." from=".." type="chat" id=".."><body>JSON</body>
      <x xmlns="jabber:x:data" type="form"><field var="KEY"><value>V</value></field>
      ... <field var="_thread_node" ...><value>THREAD</value></field><title>spade:x:metadata</title></x>
    </message>

(metadata as XEP-0004 form fields, of the default type text-single; the thread as the field
`_thread_node`). Building that through
slixmpp's stanza plugins costs about 0.2 ms of CPU per message on this machine class, reading it
back through SPADE's `from_node` about as much again; across processes that, not the network, is
most of a Contract-Net round. `stanza_text` writes the same XML as a string, `read_stanza` reads
the parsed element slixmpp hands over: stock SPADE agents read what momas agents write and the
other way round (tests/test_spade_wire.py checks both directions against SPADE's own code).
"""

from __future__ import annotations

import itertools
from xml.etree.ElementTree import Element
from xml.sax.saxutils import escape, quoteattr

from spade.message import SPADE_X_METADATA, Message

THREAD_FIELD = "_thread_node"
_CLIENT_NS = "{jabber:client}"
_FORM = "{jabber:x:data}x"
_FORM_TITLE = "{jabber:x:data}title"
_FORM_FIELD = "{jabber:x:data}field"
_FORM_VALUE = "{jabber:x:data}value"
_ids = itertools.count(1)


def _field(name: str, value: str) -> str:
    return f'<field var={quoteattr(name)}><value>{escape(value)}</value></field>'  # type: text-single by default


def stanza_text(to: str, sender: str, body: str, thread: str | None, metadata: dict[str, str],
                id_prefix: str) -> str:
    """The XML of one SPADE message (what `Message.prepare` would send), as a string.

    `to`/`sender`: XMPP addresses; `id_prefix`: unique per sender (the stanza id is that and a
    counter)."""
    fields = "".join(_field(k, v) for k, v in metadata.items())
    if thread:
        fields += _field(THREAD_FIELD, thread)
    form = f'<x xmlns="jabber:x:data" type="form">{fields}<title>{SPADE_X_METADATA}</title></x>' if fields else ""
    return (f'<message to={quoteattr(to)} from={quoteattr(sender)} type="chat" id="{id_prefix}{next(_ids)}">'
            f'<body>{escape(body)}</body>{form}</message>')


def read_stanza(xml: Element, message: Message) -> Message:
    """Fill `message` (an empty SPADE message) from a received <message> element, like
    `Message.from_node`: to, from, body, and the metadata form (thread from `_thread_node`)."""
    message.to = xml.get("to")
    message.sender = xml.get("from")
    body = xml.find(f"{_CLIENT_NS}body")
    message.body = (body.text or "") if body is not None else ""
    for form in xml.iterfind(_FORM):
        title = form.find(_FORM_TITLE)
        if title is None or title.text != SPADE_X_METADATA:
            continue
        for field in form.iterfind(_FORM_FIELD):
            value = field.find(_FORM_VALUE)
            text = value.text if value is not None else None
            if text is None:
                continue
            if field.get("var") == THREAD_FIELD:
                message.thread = text
            else:
                message.set_metadata(field.get("var"), text)
    return message
