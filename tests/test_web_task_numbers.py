"""A task's number ("#3") is the server's (issue 22, point 10: the numbers differed per tab): given in
the order the server started its tasks, kept across a restart, the same in every tab."""

from __future__ import annotations

import json
from urllib.parse import urljoin

from test_web_e2e import browser, page, server, start_from_form  # noqa: F401 (fixtures)
from web_helpers import expect, wait_done, web_app, web_client

QUICK = {"target_mm": [700, 200, 900], "max_rounds": 5}


def test_numbers_follow_the_order_started_and_survive_a_restart(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        created = [client.post("/api/tasks", json=QUICK).json() for _ in range(3)]
        assert [c["number"] for c in created] == [1, 2, 3]
        for c in created:
            wait_done(client, c["id"])
        listed = {t["id"]: t["number"] for t in client.get("/api/tasks").json()}
        assert listed == {c["id"]: c["number"] for c in created}
    with web_client(web_app(data)) as client:  # the same data folder: a restarted server
        assert {t["id"]: t["number"] for t in client.get("/api/tasks").json()} == listed
        assert client.post("/api/tasks", json=QUICK).json()["number"] == 4


def test_a_record_of_an_older_version_is_numbered_in_the_order_started(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        ids = [client.post("/api/tasks", json=QUICK).json()["id"] for _ in range(2)]
        for task_id in ids:
            wait_done(client, task_id)
    for task_id in ids:  # the records of a version before the numbers
        record_file = data / "tasks" / f"{task_id}.json"
        record = json.loads(record_file.read_text())
        del record["number"]
        record_file.write_text(json.dumps(record))
    with web_client(web_app(data)) as client:
        assert {t["id"]: t["number"] for t in client.get("/api/tasks").json()} == {ids[0]: 1, ids[1]: 2}
        assert client.post("/api/tasks", json=QUICK).json()["number"] == 3


def test_every_tab_shows_the_servers_numbers(page, browser):  # noqa: F811 (the fixtures)
    """A tab opened after a task was deleted numbered the tasks it found from 1 again: "#1" there was
    "#2" in the tab that started it."""
    ids = []
    for scenario in (1, 3):
        start_from_form(page, scenario, pace="")
        ids.append(page.locator(".task-card.selected").get_attribute("data-task"))
    first, second = (page.locator(f".task-card[data-task='{task_id}'] .name") for task_id in ids)
    number = int(second.inner_text().split()[0].lstrip("#"))
    assert first.inner_text().startswith(f"#{number - 1} ")  # the server's order
    expect(page.locator(f".task-card[data-task='{ids[0]}'] .badge")).not_to_have_text("running", timeout=120_000)
    deleted = page.request.delete(urljoin(page.url, f"/api/tasks/{ids[0]}"), headers={"Content-Type": "application/json"})
    assert deleted.ok, deleted.text()
    other = browser.new_page()
    try:
        other.goto(page.url)
        expect(other.locator(f".task-card[data-task='{ids[1]}'] .name")).to_have_text(second.inner_text())
        expect(other.locator(".task-card")).to_have_count(1)
    finally:
        other.close()
