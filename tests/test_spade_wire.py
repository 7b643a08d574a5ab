"""momas's direct SPADE wire format against SPADE's own code (spade.message.Message.prepare/from_node)."""

from xml.etree import ElementTree

import pytest

METADATA = {"performative": "propose", "in_reply_to": "round-7", "reply_by_s": "0.05"}
BODY = '{"round":7,"move":"MoveUp","f_obj_mm":3416.28,"note":"<&> \\"quoted\\""}'


@pytest.fixture(scope="module")
def client():
    """A slixmpp client, its Message stanzas with forms as SPADE's client has them (plugin
    xep_0004). SPADE and slixmpp are imported here and in the tests, not at collection."""
    from slixmpp import ClientXMPP
    from slixmpp.plugins.xep_0004.stanza.form import Form
    from slixmpp.stanza import Message as SlixmppMessage
    from slixmpp.xmlstream import register_stanza_plugin

    register_stanza_plugin(SlixmppMessage, Form)
    return ClientXMPP("supervisor@localhost", "unused")


def test_what_momas_writes_spade_reads_as_the_same_message(client):
    from slixmpp.stanza import Message as SlixmppMessage
    from spade.message import Message

    from momas.runtime.spade.wire import stanza_text

    text = stanza_text("supervisor@localhost/r1", "joint2@localhost", BODY, "task-1", METADATA, "joint2-")
    xml = ElementTree.fromstring(text.replace("<message ", '<message xmlns="jabber:client" ', 1))
    read = Message.from_node(SlixmppMessage(client, xml))
    assert str(read.to) == "supervisor@localhost/r1" and str(read.sender) == "joint2@localhost"
    assert read.body == BODY and read.thread == "task-1"
    assert {k: read.get_metadata(k) for k in METADATA} == METADATA


def test_what_spade_writes_momas_reads_as_the_same_message(client):
    from spade.message import Message

    from momas.runtime.spade.wire import read_stanza

    sent = Message(to="joint2@localhost", sender="supervisor@localhost", body=BODY, thread="task-1",
                   metadata=dict(METADATA))
    xml = ElementTree.fromstring(ElementTree.tostring(sent.prepare(client).xml))  # namespaced, as from a stream
    read = read_stanza(xml, Message())
    assert str(read.to) == "joint2@localhost" and str(read.sender) == "supervisor@localhost"
    assert read.body == BODY and read.thread == "task-1"
    assert {k: read.get_metadata(k) for k in METADATA} == METADATA


def test_stanza_ids_differ_and_a_message_without_metadata_has_no_form():
    from momas.runtime.spade.wire import stanza_text

    first = stanza_text("a@localhost", "b@localhost", "{}", None, {}, "b-")
    second = stanza_text("a@localhost", "b@localhost", "{}", None, {}, "b-")
    assert ElementTree.fromstring(first).get("id") != ElementTree.fromstring(second).get("id")
    assert "jabber:x:data" not in first
