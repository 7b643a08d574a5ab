"""The form's round limit is a web task's (issue 22): GET /api/schema/task-body says what POST
/api/tasks accepts (max_rounds at most 20,000 rounds, its default: docs/limits.md), the page
takes its default and range from it, and a Start with the form's defaults is accepted."""

from __future__ import annotations

from urllib.parse import urljoin

from test_web_e2e import browser, ended_result, page, server, start_and_select  # noqa: F401 (fixtures)
from web_helpers import cli_json, expect

WEB_ROUNDS = 20_000  # docs/limits.md: a web task's round limit, also its default


def test_the_web_task_schema_says_what_a_web_task_accepts(page):  # noqa: F811 (the fixture)
    web = page.request.get(urljoin(page.url, "/api/schema/task-body")).json()
    cli = page.request.get(urljoin(page.url, "/api/schema/task")).json()
    rounds = web["properties"]["max_rounds"]
    assert (rounds["default"], rounds["minimum"], rounds["maximum"]) == (WEB_ROUNDS, 0, WEB_ROUNDS)
    assert cli["properties"]["max_rounds"]["default"] == 100_000  # the command line's (docs/cli.md)
    assert web["$schema"] == cli["$schema"] and set(cli["properties"]) <= set(web["properties"])
    assert set(web["properties"]["robot"]["enum"]) == {"robuter_ulm", "planar3", "kuka_iiwa14"}


def test_the_forms_round_limit_is_the_web_tasks_and_its_default_is_accepted(page):  # noqa: F811
    field = page.locator("input[name=max_rounds]")
    assert field.input_value() == str(WEB_ROUNDS) and field.get_attribute("max") == str(WEB_ROUNDS)
    posts = []
    page.on("request", lambda r: posts.append(r.url) if r.method == "POST" else None)
    field.fill(str(WEB_ROUNDS + 1))
    page.click("#start")
    expect(page.locator("#form-error")).to_contain_text("max_rounds")
    assert posts == []  # refused by the page, as the server would (422)
    field.fill(str(WEB_ROUNDS))
    page.select_option("#f-scenario", "1")
    page.select_option("select[name=pace]", "")
    with page.expect_response(lambda r: r.request.method == "POST" and r.url.endswith("/api/tasks")) as created:
        page.click("#start")
    assert created.value.status == 201
    task_id = created.value.json()["id"]
    expect(page.locator(f".task-card.selected[data-task='{task_id}']")).to_have_count(1)
    result = ended_result(page, task_id)
    assert result == cli_json("--scenario", "1", "--max-rounds", str(WEB_ROUNDS))
