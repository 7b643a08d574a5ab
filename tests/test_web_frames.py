"""The page's rendering cost in headless Chromium with software rendering (no GPU): frames per
second and long tasks (PerformanceObserver 'longtask') while the page shows a running task at 200
rounds/s, with 20 tasks running, and after 10,000 rounds (half a web task's round cap) as after
300; and how long a click on Pause takes to show. Written to artifacts/web_frames.json and printed.
A measurement (a minute of a browser at work), so the whole file is the `timing` tier (make
test-timing, on an idle machine), never make test; the states the page shows as a run grows are
tested cheaply in test_web_live.py (the slider counts every round).

Driven by the app's events (the round the page shows, the states it holds), never by sleeps: a
measurement is a window of frames counted in the page."""

from __future__ import annotations

import json
from urllib.parse import urljoin

import pytest

from test_web_e2e import ARTIFACTS, browser  # noqa: F401 (a fixture)
from test_web_live import answered_ms
from momas.limits import MAX_WEB_ROUNDS
from web_helpers import momas_serve

WINDOW_MS = 3000  # each measurement: the frames of 3 s
TASKS = 20
LONG_ROUNDS = MAX_WEB_ROUNDS // 2  # the long task still runs then (a web task ends at MAX_WEB_ROUNDS)
pytestmark = pytest.mark.timing
# A target that moves for the whole run (the circle of circle_tracking.yaml): a task that runs as long as asked.
MOVING = {"scenario": 2, "trajectory": "circle", "trajectory_params": {"rounds": 100_000}}

# Counts animation frames and long tasks for `ms` in the page.
MEASURE = """async (ms) => {
  const long = [];
  const observer = new PerformanceObserver((list) => { for (const e of list.getEntries()) long.push(e.duration); });
  observer.observe({ type: 'longtask', buffered: false });
  let frames = 0;
  const start = performance.now();
  await new Promise((resolve) => {
    const tick = (now) => { frames += 1; if (now - start >= ms) resolve(); else requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
  });
  observer.disconnect();
  const elapsed = performance.now() - start;
  return { frames_per_s: Math.round(10 * frames * 1000 / elapsed) / 10, long_tasks: long.length,
           longest_ms: Math.round(Math.max(0, ...long)), long_tasks_ms: Math.round(long.reduce((a, b) => a + b, 0)),
           states_held: Number(document.querySelector('#slider').max) };
}"""


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with momas_serve(tmp_path_factory.mktemp("data"), "--max-tasks", str(TASKS + 1)) as url:
        yield url


def post(page, path: str, body: dict | None = None) -> dict:
    response = page.request.post(urljoin(page.url, path), headers={"Content-Type": "application/json"},
                                 data=json.dumps(body or {}))
    assert response.ok, response.text()
    return response.json()


def get(page, path: str) -> dict:
    return page.request.get(urljoin(page.url, path)).json()


def open_task(page, task_id: str) -> None:
    page.locator(f".task-card[data-task='{task_id}']").click()
    page.wait_for_selector(f".task-card.selected[data-task='{task_id}']")


def wait_shown_states(page, count: int) -> None:
    page.wait_for_function("n => Number(document.querySelector('#slider').max) >= n", arg=count, timeout=180_000)


def pause_answer_ms(page) -> float:
    """A click on Pause until it reads Resume, then Resume back (ms of the first)."""
    ms = answered_ms(page, "#pause", "#pause", "Resume")
    page.click("#pause")
    page.wait_for_selector("#pause:not(.active)")
    return round(ms)


@pytest.fixture(scope="module")
def measured(browser, server):  # noqa: F811 (the fixture)
    context = browser.new_context(viewport={"width": 1440, "height": 900})
    page = context.new_page()
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=60_000)
    figures: dict[str, dict] = {}
    started = []
    try:
        first = post(page, "/api/tasks", {**MOVING, "pace_rounds_per_s": 200})["id"]
        started.append(first)
        page.wait_for_selector(f".task-card[data-task='{first}']")
        open_task(page, first)
        wait_shown_states(page, 300)
        figures["one task at 200 rounds/s, 300 rounds"] = {**page.evaluate(MEASURE, WINDOW_MS),
                                                           "pause_shown_ms": pause_answer_ms(page)}
        for _ in range(TASKS - 1):
            started.append(post(page, "/api/tasks", {**MOVING, "pace_rounds_per_s": 200})["id"])
        page.wait_for_function("n => document.querySelectorAll('.task-card .badge.running').length >= n", arg=TASKS)
        figures[f"{TASKS} tasks at 200 rounds/s"] = {**page.evaluate(MEASURE, WINDOW_MS),
                                                   "pause_shown_ms": pause_answer_ms(page)}
        for task_id in started[1:]:
            post(page, f"/api/tasks/{task_id}/stop")
        page.wait_for_function("n => document.querySelectorAll('.task-card .badge.running').length <= n", arg=1)
        long = post(page, "/api/tasks", {**MOVING, "pace_rounds_per_s": None})["id"]  # full speed to LONG_ROUNDS
        started.append(long)
        page.wait_for_selector(f".task-card[data-task='{long}']")
        page.wait_for_function(f"() => (document.querySelector(\".task-card[data-task='{long}'] .line\")"
                               f"?.textContent || '').match(/^round (\\d+)/)?.[1] >= {LONG_ROUNDS}", timeout=300_000)
        post(page, f"/api/tasks/{long}/pace", {"rounds_per_s": 200})
        open_task(page, long)
        wait_shown_states(page, LONG_ROUNDS)
        figures[f"one task at 200 rounds/s, {LONG_ROUNDS} rounds"] = {**page.evaluate(MEASURE, WINDOW_MS),
                                                                      "pause_shown_ms": pause_answer_ms(page)}
        page.screenshot(path=str(ARTIFACTS / "web_frames_long_run.png"))
    finally:
        for task_id in started:
            if get(page, f"/api/tasks/{task_id}")["state"] == "running":
                post(page, f"/api/tasks/{task_id}/stop")
        context.close()
    (ARTIFACTS / "web_frames.json").write_text(json.dumps(figures, indent=1))
    print("\nweb page rendering (headless Chromium, software rendering):")
    for what, figure in figures.items():
        print(f"  {what}: {json.dumps(figure)}")
    return figures


def test_the_rendering_cost_is_measured_and_written(measured):
    assert len(measured) == 3
    for what, figure in measured.items():
        assert figure["frames_per_s"] > 0, what
    # the page held the long run's states (the plots thin them, the 3-D view keeps them all)
    assert measured[f"one task at 200 rounds/s, {LONG_ROUNDS} rounds"]["states_held"] >= LONG_ROUNDS


def test_the_page_keeps_50_frames_per_s_with_one_task_30_with_twenty_and_flat_in_long_runs(measured):
    one, many = measured["one task at 200 rounds/s, 300 rounds"], measured[f"{TASKS} tasks at 200 rounds/s"]
    long = measured[f"one task at 200 rounds/s, {LONG_ROUNDS} rounds"]
    assert one["frames_per_s"] >= 50 and long["frames_per_s"] >= 50, measured
    assert many["frames_per_s"] >= 30, measured
    assert all(figure["pause_shown_ms"] < 200 for figure in measured.values()), measured
