"""End-to-end, in real headless Chromium: the page's one live connection with 20 tasks running, the
simulator controls (pause, step, resume, pace), follow live after a replay, every task listed,
delete, trajectories fetched only when a task is opened. Screenshots under artifacts/.

A click is "answered" when the DOM shows its outcome: measured in the browser, from the click
event's timestamp (when the input reached the page, so a busy page counts against it) to the DOM
mutation that shows the outcome (a MutationObserver), never with a fixed sleep.
"""

from __future__ import annotations

import json
from pathlib import Path
from urllib.parse import urljoin

import pytest

from test_web_e2e import ARTIFACTS, browser, page, start_and_select, start_from_form, wait_finished  # noqa: F401 (fixtures)
from web_helpers import cli_summary, expect, momas_serve

MAX_TASKS = 20
CLICK_ANSWER_MS = 200  # issue 14: with 20 tasks running, every click answered within 200 ms

# Arms a MutationObserver, resolved with the milliseconds from the next click to the moment the
# element `until` contains `text` (the click's own event timestamp: the time the input arrived).
ARM = """([until, text]) => {
  let clickedAt = null;
  document.addEventListener('click', (e) => { clickedAt = e.timeStamp; }, { capture: true, once: true });
  window.__answered = new Promise((resolve) => {
    const check = () => {
      const el = document.querySelector(until);
      if (clickedAt !== null && el && el.textContent.includes(text)) { observer.disconnect(); resolve(performance.now() - clickedAt); }
    };
    const observer = new MutationObserver(check);
    observer.observe(document.body, { subtree: true, childList: true, characterData: true, attributes: true });
  });
}"""


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("data")


@pytest.fixture(scope="module")
def server(data_dir):
    with momas_serve(data_dir, "--max-tasks", str(MAX_TASKS)) as url:
        yield url


def answered_ms(page, click: str, until: str, text: str) -> float:
    """Click `click` (a real mouse click) and measure until `until` contains `text` (ms)."""
    assert text not in (page.locator(until).text_content() or ""), f"{until} shows {text!r} before the click"
    page.evaluate(ARM, [until, text])
    page.click(click)
    return page.evaluate("window.__answered")


def api(page, method: str, path: str, body=None):
    response = page.request.fetch(urljoin(page.url, path), method=method,
                                  headers={"Content-Type": "application/json"}, data=json.dumps(body) if body else None)
    assert response.ok, response.text()
    return response.json()


def stop_all(page) -> None:
    for task in api(page, "GET", "/api/tasks"):
        if task["state"] == "running":
            page.request.post(urljoin(page.url, f"/api/tasks/{task['id']}/stop"), headers={"Content-Type": "application/json"})
    page.wait_for_function("() => ![...document.querySelectorAll('.task-card .badge')].some((b) => b.textContent === 'running')")


def shown_round(page) -> int:
    return int(page.locator("#sel-metrics").inner_text().split(" · ")[0].removeprefix("round "))


@pytest.mark.timing  # a response time: `make test-timing` runs it alone (make test leaves it out)
def test_twenty_running_tasks_leave_every_click_answered_within_200_ms(page):
    page.select_option("#f-scenario", "custom")  # a target 20 m away: minutes at 10 rounds/s
    for name, value in (("tx", "20000"), ("ty", "0"), ("tz", "665")):
        page.locator(f"input[name={name}]").fill(value)
    page.select_option("select[name=pace]", "10")
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.select_option("select[name=step_policy]", "fixed")  # the thesis's footsteps: composed ends it in a few rounds
    try:
        for _ in range(MAX_TASKS):
            start_and_select(page)
        cards = page.locator(".task-card")
        expect(cards).to_have_count(MAX_TASKS)
        page.wait_for_function("n => [...document.querySelectorAll('.task-card .line')].filter((l) => !l.textContent.startsWith('round 0')).length >= n",
                               arg=MAX_TASKS, timeout=60_000)  # every card live: its round moves
        page.screenshot(path=str(ARTIFACTS / "e2e_twenty_tasks.png"), full_page=True)
        times = {}
        for k in (3, 9, 15, 19):  # open other tasks' cards (the list is newest first)
            number = MAX_TASKS - k
            times[f"open task #{number}"] = answered_ms(page, f".task-card:nth-child({k + 1})", "#sel-title", f"#{number} ")
        times["pause"] = answered_ms(page, "#pause", "#pause", "Resume")
        expect(page.locator("#sel-metrics")).to_contain_text("paused")  # held at its round
        paused = shown_round(page)
        times["step"] = answered_ms(page, "#step", "#sel-metrics", f"round {paused + 1} ")
        times["resume"] = answered_ms(page, "#pause", "#pause", "Pause")
        times["start over the limit"] = answered_ms(page, "#start", "#form-error", f"the limit is {MAX_TASKS}")
        assert "20 tasks are running" in page.locator("#form-error").inner_text()  # the server's own message
        times["stop"] = answered_ms(page, "#stop", "#stop", "Stopping")
        expect(page.locator(".task-card.selected .badge")).to_have_text("stopped")
        times["start"] = answered_ms(page, "#start", "#sel-title", f"#{MAX_TASKS + 1} ")
        (ARTIFACTS / "e2e_twenty_tasks_clicks.json").write_text(json.dumps(times, indent=1))
        page.screenshot(path=str(ARTIFACTS / "e2e_twenty_tasks_clicked.png"), full_page=True)
        slow = {what: round(ms) for what, ms in times.items() if ms > CLICK_ANSWER_MS}
        assert not slow, f"clicks answered after more than {CLICK_ANSWER_MS} ms: {slow} (all: {times})"
    finally:  # the other tests need the slots
        stop_all(page)


def test_pause_step_resume_and_the_slider_counts_the_headers_rounds(page):
    start_from_form(page, 2, pace="50")
    page.wait_for_function("() => Number(document.querySelector('#slider').max) >= 5")
    page.click("#pause")
    expect(page.locator("#sel-metrics")).to_contain_text("paused")
    paused = shown_round(page)
    task_id = page.locator(".task-card.selected").get_attribute("data-task")
    status = api(page, "GET", f"/api/tasks/{task_id}")
    assert status["held"] and status["round"] == paused
    expect(page.locator("#slider")).to_have_attribute("max", str(paused))  # the slider counts the header's rounds
    expect(page.locator("#slider-label")).to_have_text(f"round {paused} / {paused}")
    page.screenshot(path=str(ARTIFACTS / "e2e_paused.png"), full_page=True)
    for k in (1, 2):
        page.click("#step")
        expect(page.locator("#sel-metrics")).to_contain_text(f"round {paused + k} ")
        expect(page.locator("#sel-metrics")).to_contain_text("paused")
        status = api(page, "GET", f"/api/tasks/{task_id}")
        assert status["held"] and status["round"] == paused + k  # exactly one round a step
        expect(page.locator("#slider")).to_have_attribute("max", str(paused + k))
    page.select_option("#pace", "")  # full speed from the next round on
    page.click("#pause")  # resume
    wait_finished(page)
    assert page.locator("#summary").inner_text().strip() == cli_summary("--scenario", "2", "--compat", "thesis")
    expect(page.locator("#sel-metrics")).to_contain_text("round 810 ")
    expect(page.locator("#slider")).to_have_attribute("max", "810")
    expect(page.locator("#slider-label")).to_have_text("round 810 / 810")
    expect(page.locator("#overlay")).to_contain_text("θ -3.00 rad, thesis units")
    expect(page.locator("#plot-base .u-legend")).to_contain_text("heading θ (rad, thesis units)")
    trace = page.request.get(urljoin(page.url, page.locator("#dl-trace").get_attribute("href")))
    assert f'filename="momas-scenario2-thesis-stalled-trace-{task_id}.tsv"' in trace.headers["content-disposition"]
    page.screenshot(path=str(ARTIFACTS / "e2e_pause_step_resume_done.png"), full_page=True)


def test_a_new_task_follows_live_after_a_replay(page):
    replayed = api(page, "POST", "/api/tasks", {"scenario": 2, "compat": "thesis"})["id"]  # 810 rounds
    card = page.locator(f".task-card[data-task='{replayed}']")
    expect(card.locator(".badge")).to_have_text("stalled", timeout=120_000)  # as published (Table 1)
    card.click()
    page.wait_for_function("() => Number(document.querySelector('#slider').max) > 100")
    page.locator("#slider").fill("100")  # a replay: no longer live
    expect(page.locator("#follow")).not_to_be_checked()
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.select_option("select[name=step_policy]", "fixed")  # the thesis's footsteps: a run of many rounds
    start_from_form(page, 2, compat="", pace="50")
    expect(page.locator("#follow")).to_be_checked()
    for at_least in (10, 30):  # the view stays at the newest round as the rounds go by
        page.wait_for_function("n => { const s = document.querySelector('#slider'); return Number(s.max) >= n && s.value === s.max; }",
                               arg=at_least)
    expect(page.locator("#overlay")).to_contain_text("°\njoints")  # normal mode: the heading in degrees
    page.click("#stop")
    expect(page.locator("#sel-state")).to_have_text("stopped")


def test_every_task_is_listed_deleted_with_its_files_and_opened_lazily(page, data_dir):
    other = api(page, "POST", "/api/tasks", {"scenario": 1, "compat": "thesis"})["id"]  # another client's task
    card = page.locator(f".task-card[data-task='{other}']")
    expect(card.locator(".badge")).to_have_text("reached")  # listed and followed without a reload
    assert sorted(p.name for p in (data_dir / "tasks").glob(f"{other}*")) == \
        [f"{other}.json", f"{other}.trace.tsv", f"{other}.trajectory.json"]
    requested = []
    page.on("request", lambda r: requested.append(r.url))
    page.reload()
    page.wait_for_selector("body[data-ready=true]")
    expect(page.locator(".task-card")).to_have_count(len(api(page, "GET", "/api/tasks")))
    assert not [u for u in requested if u.endswith("/trajectory")]  # summaries first: no task's states
    card.click()
    expect(page.locator("#summary")).to_contain_text("reached after 75 iterations")
    assert [u for u in requested if u.endswith("/trajectory")] == [urljoin(page.url, f"/api/tasks/{other}/trajectory")]
    page.screenshot(path=str(ARTIFACTS / "e2e_before_delete.png"), full_page=True)
    page.click("#delete")
    expect(card).to_have_count(0)
    assert page.request.get(urljoin(page.url, f"/api/tasks/{other}")).status == 410
    assert list((data_dir / "tasks").glob(f"{other}*")) == []
