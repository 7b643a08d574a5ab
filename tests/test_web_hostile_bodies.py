"""Bodies a hostile client sends (issue 25, 7): never a 500, always 422 naming the body or the field;
a too-deep message on the live connection is ignored and the connection goes on."""

from __future__ import annotations

import json

import pytest

from web_helpers import client, start_task, wait_done  # noqa: F401 (client: a fixture)

LIVE = "ws://127.0.0.1/api/live"


@pytest.mark.parametrize("field", ["max_rounds", "seed"])
def test_an_integer_of_more_than_4300_digits_is_422(client, field):
    body = b'{"scenario": 1, "%s": %s}' % (field.encode(), b"9" * 5000)
    response = client.post("/api/tasks", content=body)
    assert response.status_code == 422 and "digits" in response.text, response.text


@pytest.mark.parametrize("depth", [3_000, 100_000])
@pytest.mark.parametrize("content_type", ["Application/JSON", "APPLICATION/json; charset=utf-8", "application/json"])
def test_a_deep_body_is_422_whatever_the_case_of_its_content_type(client, depth, content_type):
    response = client.post("/api/tasks", content=b"[" * depth + b"]" * depth, headers={"Content-Type": content_type})
    assert response.status_code == 422 and "nested deeper" in response.text, response.text


def test_a_deep_message_on_the_live_connection_is_ignored_and_the_connection_goes_on(client):
    done = wait_done(client, start_task(client, scenario=1, compat="thesis"))["id"]
    with client.websocket_connect(LIVE) as ws:
        assert [t["id"] for t in json.loads(ws.receive_text())["tasks"]] == [done]
        ws.send_text("[" * 1000)  # 1,000 bytes, under the message limit
        ws.send_text(json.dumps({"watch": done, "next": 0}))
        assert json.loads(ws.receive_text())["watched"]["id"] == done
