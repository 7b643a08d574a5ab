"""The startup self-check of the lean message path (`agents.AclAgent`, `wire`): are the SPADE and
slixmpp internals it relies on still there and still used by SPADE and slixmpp themselves?

The lean path puts received messages straight into `behaviour.queue`, marks `msg.sent`, overrides
`Agent.dispatch` (called by SPADE's `Agent._message_received` and `Container.send`), replaces
slixmpp's `XMLStream.incoming_filter` (called on every received element), reads
`client.transport`, and writes and reads SPADE's wire format (a copy of `Message.prepare` /
`Message.from_node`). A SPADE or slixmpp release that renames one of these would make the lean
path drop messages silently; `require_lean_path` makes that one error line instead. The check reads
the code objects of the functions concerned (the attribute names they use), once per process.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from importlib import metadata
from xml.etree import ElementTree

from momas.errors import MomasError

# The versions the lean path is tested with (pyproject.toml pins them in the spade extra).
TESTED_VERSIONS = {"spade": "4.1.4", "slixmpp-multiplatform": "1.12.0"}


class LeanPathUnavailable(MomasError):
    """The installed SPADE or slixmpp lacks a hook of the lean message path (exit code 2)."""

    exit_code = 2


def _uses(function, name: str) -> bool:
    """Whether `function`'s code reads, writes or calls the attribute or global `name`."""
    code = getattr(inspect.unwrap(function), "__code__", None)
    return code is not None and name in code.co_names


def _incoming_filter_called() -> bool:
    from slixmpp.xmlstream import XMLStream

    return callable(getattr(XMLStream, "incoming_filter", None)) and any(
        _uses(f, "incoming_filter") for f in vars(XMLStream).values() if inspect.isfunction(f))


def _wire_round_trip() -> bool:
    """What `wire.stanza_text` writes, SPADE's `Message.from_node` reads as the same message."""
    from slixmpp import ClientXMPP
    from slixmpp.plugins.xep_0004.stanza.form import Form
    from slixmpp.stanza import Message as SlixmppMessage
    from slixmpp.xmlstream import register_stanza_plugin
    from spade.message import Message

    from momas.runtime.spade.wire import stanza_text

    register_stanza_plugin(SlixmppMessage, Form)  # what SPADE's client does (plugin xep_0004)
    text = stanza_text("a@localhost", "b@localhost", "{}", "t-1", {"performative": "cfp"}, "check-")
    xml = ElementTree.fromstring(text.replace("<message ", '<message xmlns="jabber:client" ', 1))
    read = Message.from_node(SlixmppMessage(ClientXMPP("b@localhost", "unused"), xml))
    return (str(read.to), str(read.sender), read.body, read.thread, read.get_metadata("performative")) == (
        "a@localhost", "b@localhost", "{}", "t-1", "cfp")


def _hooks() -> dict[str, Callable[[], bool]]:
    from slixmpp.xmlstream import XMLStream
    from spade.agent import Agent
    from spade.behaviour import CyclicBehaviour
    from spade.container import Container
    from spade.message import Message

    return {
        "spade Behaviour.queue": lambda: _uses(CyclicBehaviour.set_agent, "queue")
        and _uses(CyclicBehaviour.receive, "queue"),
        "spade Message.sent": lambda: _uses(Message.__init__, "sent"),
        "spade Agent.dispatch": lambda: _uses(Agent._message_received, "dispatch")
        and _uses(Container.send, "dispatch"),
        "slixmpp XMLStream.incoming_filter": _incoming_filter_called,
        "slixmpp XMLStream.transport": lambda: _uses(XMLStream.__init__, "transport")
        and all(callable(getattr(XMLStream, name, None)) for name in ("add_filter", "send_raw", "is_connected")),
        "spade Message.prepare/from_node (the wire format)": lambda: callable(getattr(Message, "prepare", None))
        and _wire_round_trip(),
    }


def missing_hooks() -> list[str]:
    """The hooks of the lean path that this install of SPADE and slixmpp lacks (empty: all live)."""
    missing = []
    for name, live in _hooks().items():
        try:
            ok = live()
        except Exception:  # an attribute or module gone, or SPADE failing to read the stanza
            ok = False
        if not ok:
            missing.append(name)
    return missing


def installed_versions() -> dict[str, str]:
    """The installed versions of the packages in TESTED_VERSIONS ("missing" if not installed)."""
    versions = {}
    for package in TESTED_VERSIONS:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "missing"
    return versions


@functools.cache
def require_lean_path() -> None:
    """Raise `LeanPathUnavailable` (one line naming the versions) unless every hook is live."""
    missing = missing_hooks()
    if missing:
        installed = ", ".join(f"{p} {v}" for p, v in installed_versions().items())
        tested = ", ".join(f"{p} {v}" for p, v in TESTED_VERSIONS.items())
        raise LeanPathUnavailable("runtime", f"the spade runtime's message path needs {'; '.join(missing)}, "
                                  f"missing from {installed}; momas is tested with {tested} "
                                  f"(pip install 'momas[spade]')")
