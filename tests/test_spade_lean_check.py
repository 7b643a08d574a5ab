"""The lean message path's startup self-check: it passes on the pinned SPADE/slixmpp and fails, in
one line naming the versions, when one of the hooks it relies on is gone."""

import pytest

from momas.runtime.spade import lean_check
from momas.runtime.spade.deployment import Deployment
from momas.runtime.spade.lean_check import LeanPathUnavailable, missing_hooks, require_lean_path


@pytest.fixture(autouse=True)
def fresh_check():
    require_lean_path.cache_clear()
    yield
    require_lean_path.cache_clear()


def test_every_hook_is_live_on_the_installed_versions():
    assert missing_hooks() == []
    require_lean_path()


def _receive_without_queue(self, timeout=None):
    return None


def _message_received_without_dispatch(self, msg):
    return []


@pytest.mark.parametrize("target, replacement, hook", [  # SPADE's names as strings: imported when patched
    ("spade.behaviour.CyclicBehaviour.receive", _receive_without_queue, "spade Behaviour.queue"),
    ("spade.agent.Agent._message_received", _message_received_without_dispatch, "spade Agent.dispatch"),
    ("slixmpp.xmlstream.XMLStream.incoming_filter", None, "slixmpp XMLStream.incoming_filter"),
    ("slixmpp.xmlstream.XMLStream.send_raw", None, "slixmpp XMLStream.transport"),
    ("spade.message.Message.prepare", None, "spade Message.prepare/from_node (the wire format)"),
    ("spade.message.MessageBase.from_node", None, "spade Message.prepare/from_node (the wire format)"),
])
def test_a_missing_hook_is_one_error_line_naming_the_versions(monkeypatch, target, replacement, hook):
    if replacement is None:
        monkeypatch.delattr(target)
    else:
        monkeypatch.setattr(target, replacement)
    assert missing_hooks() == [hook]
    with pytest.raises(LeanPathUnavailable) as error:
        require_lean_path()
    message = str(error.value)
    assert "\n" not in message and hook in message
    assert "spade 4.1.4" in message and "slixmpp-multiplatform 1.12.0" in message


def test_an_agent_of_the_lean_path_is_not_built_without_its_hooks(monkeypatch):
    from momas.runtime.spade.lean_path import AclAgent

    monkeypatch.setattr("spade.agent.Agent._message_received", _message_received_without_dispatch)
    with pytest.raises(LeanPathUnavailable):
        AclAgent("joint1", Deployment(domain="localhost", host="127.0.0.1", port=5222))


def test_the_versions_tested_are_the_pinned_ones():
    import tomllib
    from pathlib import Path

    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]
    pins = project["optional-dependencies"]["spade"]
    for package, version in lean_check.TESTED_VERSIONS.items():
        assert f"{package}=={version}" in pins
