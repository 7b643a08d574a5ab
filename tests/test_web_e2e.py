"""End-to-end: `momas serve` in a subprocess, the page in real headless Chromium (Playwright).

Screenshots are saved under artifacts/ (gitignored) for a person to look at.
"""

from __future__ import annotations

import io
import json
import math
import re
import time
from importlib import resources
from urllib.parse import urljoin

import pytest

from conftest import ROOT
from web_helpers import EXPECT_TIMEOUT_MS, cli_json, cli_summary, expect, momas_serve

ARTIFACTS = ROOT / "artifacts"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update"]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with momas_serve(tmp_path_factory.mktemp("data")) as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    ARTIFACTS.mkdir(exist_ok=True)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


@pytest.fixture()
def page(browser, server):
    context = browser.new_context(viewport={"width": 1600, "height": 1200})
    page = context.new_page()
    errors, refused = [], []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: refused.append(m.text) if "Content Security Policy" in m.text else None)
    page.add_init_script("document.addEventListener('securitypolicyviolation', e => "
                         "console.error(`Content Security Policy: ${e.violatedDirective} ${e.blockedURI}`))")
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=30_000)
    yield page
    context.close()
    assert errors == [] and refused == []  # nothing the page does is refused by its CSP


def start_from_form(page, scenario: int, compat: str = "thesis", pace: str = "200") -> None:
    page.select_option("#f-scenario", str(scenario))
    page.select_option("select[name=compat]", compat)
    page.select_option("select[name=pace]", pace)
    start_and_select(page)


def start_and_select(page) -> str:
    """Click Start and wait until the page shows the new task (its card selected): the views that
    follow are that task's, never those of a task the page listed before. Returns its id."""
    with page.expect_response(lambda r: r.request.method == "POST" and r.url.endswith("/api/tasks")) as created:
        page.click("#start")
    task_id = created.value.json()["id"]
    expect(page.locator(f".task-card.selected[data-task='{task_id}']")).to_have_count(1)
    return task_id


def wait_finished(page, timeout_ms: int = 120_000) -> None:
    expect(page.locator("#sel-state")).not_to_have_text("running", timeout=timeout_ms)
    # The summary's count: moves in normal mode, the thesis's iterations in thesis mode (docs/cli.md).
    expect(page.locator("#summary")).to_contain_text(re.compile(r" after \d+ (moves|iterations)"), timeout=timeout_ms)


def ended_result(page, task_id: str) -> dict:
    """The shown task's result once it has ended: GET /api/tasks/{id}/result.json (`momas run --json`)."""
    wait_finished(page)
    return page.request.get(urljoin(page.url, f"/api/tasks/{task_id}/result.json")).json()


def shown_iterations(page) -> int:
    return page.evaluate("Number(document.querySelector('#slider').max)")


def wait_iterations(page, count: int, timeout_ms: int = 60_000) -> None:
    """Wait until the page has received the states of `count` iterations (the slider's range)."""
    page.wait_for_function("n => Number(document.querySelector('#slider').max) >= n", arg=count, timeout=timeout_ms)


def held_marker(page, after_round: int = -1) -> tuple[int, list[float]]:
    """Wait until the shown task is held (paused) at a round beyond `after_round` and the 3-D view
    shows the last state before it, the target marker where that state's row puts it; the round
    and the marker (mm)."""
    shown = """() => [document.querySelector('#sel-metrics').textContent, document.querySelector('#slider').value,
        document.querySelector('#slider').max, window.momasView.rows && window.momasView.rows.round.slice(-3),
        window.momasView.targetMm()]"""
    try:
        return held_state(page, after_round)
    except Exception as error:
        raise AssertionError(f"not held beyond round {after_round} with its state shown: {page.evaluate(shown)}") from error


def held_state(page, after_round):
    return tuple(page.wait_for_function("""after => {
        const m = /^round (\\d+).*· paused$/.exec(document.querySelector('#sel-metrics').textContent);
        const round = m ? Number(m[1]) : -1, slider = document.querySelector('#slider'), rows = window.momasView.rows;
        // Held at the round it opened: the page has the states of the rounds before it and shows the last.
        if (round <= after || Number(slider.max) !== round || Number(slider.value) !== round) return false;
        if (!rows || rows.round.length !== round) return false;
        const marker = window.momasView.targetMm(), row = rows.target_mm[round - 1];
        return marker.every((v, k) => Math.abs(v - row[k]) < 0.01) && [round, marker]; }""",
                                         arg=after_round, timeout=60_000).json_value())


def pixel_share(png: bytes, rgb: tuple[int, int, int], within: int) -> float:
    """The share of pixels within `within` (sum of channel differences) of the colour `rgb`."""
    from PIL import Image

    data = Image.open(io.BytesIO(png)).convert("RGB").tobytes()
    pixels = [data[i:i + 3] for i in range(0, len(data), 3)]
    return sum(1 for r, g, b in pixels if abs(r - rgb[0]) + abs(g - rgb[1]) + abs(b - rgb[2]) <= within) / len(pixels)


def test_scenario2_runs_to_the_end_like_the_command_line(page):
    start_from_form(page, 2)
    wait_iterations(page, 50)  # the live view, some way into the run
    page.screenshot(path=str(ARTIFACTS / "e2e_scenario2_live.png"), full_page=True)
    wait_finished(page)
    assert page.locator("#summary").inner_text().strip() == cli_summary("--scenario", "2", "--compat", "thesis")
    expect(page.locator("#sel-state")).to_have_text("stalled")
    scene = page.locator("#scene canvas").screenshot()
    (ARTIFACTS / "e2e_scenario2_scene.png").write_bytes(scene)
    assert pixel_share(scene, (0x0b, 0x0f, 0x18), 60) < 0.95  # not blank: the floor, the robot, the paths
    assert pixel_share(scene, (0xd9, 0xdd, 0xe6), 90) > 0.001  # the base box (light grey)
    assert pixel_share(scene, (0xf3, 0x9c, 0x3d), 120) > 0.0001  # the arm's links (orange)
    expect(page.locator("#sn-source")).to_contain_text("rounds 809–810")  # ended while shown: its last rounds
    # The first rounds hold every kind of message (the last ones no REJECT): both bounds at once, as
    # one change (typed one by one, the first bound's change would clamp the window to 50 rounds).
    page.evaluate("() => { document.querySelector('#sn-first').value = 1; const last = document.querySelector('#sn-last');"
                  " last.value = 2; last.dispatchEvent(new Event('change')); }")
    expect(page.locator("#sn-source")).to_contain_text("rounds 1–2")
    for label in ("CFP", "PROPOSE", "ACCEPT", "INFORM", "REJECT"):
        expect(page.locator(f"#sniffer g.msg[data-label={label}]")).not_to_have_count(0)
    page.locator("#sniffer g.msg[data-label=PROPOSE]").first.hover()
    expect(page.locator("#tooltip")).to_contain_text("f_obj_mm")
    expect(page.locator("#slider")).to_have_attribute("max", "810")  # rounds 0..810, the header's count
    page.locator("#slider").fill("100")
    expect(page.locator("#slider-label")).to_have_text("round 100 / 810")
    page.locator("#plot-error .u-over").click(position={"x": 60, "y": 50})  # a plot picks the iteration shown
    expect(page.locator("#slider-label")).not_to_have_text("round 100 / 810")
    trace = page.request.get(urljoin(page.url, page.locator("#dl-trace").get_attribute("href")))
    assert trace.ok and trace.text().splitlines()[0].startswith("iteration\tQ1") and len(trace.text().splitlines()) == 811
    figure = page.request.get(urljoin(page.url, page.locator("[data-fig=path3d]").get_attribute("href")))
    assert figure.ok and figure.body()[:4] == b"\x89PNG"
    page.screenshot(path=str(ARTIFACTS / "e2e_scenario2_done.png"), full_page=True)


def test_the_forms_default_run_is_the_command_lines(page):
    # Nothing chosen but the speed (pacing never changes the result): the form's defaults come from the
    # task schema, so the page runs scenario 2 as `momas run --scenario 2` does (normal mode).
    schema = page.request.get(urljoin(page.url, "/api/schema/task")).json()["properties"]
    form = page.locator("#task-form")
    assert form.locator("select[name=compat]").input_value() == ""
    assert form.locator("input[name=tolerance_mm]").input_value() == f"{schema['tolerance_mm']['default']:g}"
    assert [form.locator(f"input[name={n}]").input_value() for n in ("sj", "st", "sr")] == \
        [f"{v:g}" for v in schema["steps"]["default"]]
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.screenshot(path=str(ARTIFACTS / "e2e_form_defaults.png"), full_page=True)
    page.select_option("select[name=pace]", "")
    start_and_select(page)
    wait_finished(page)
    assert page.locator("#summary").inner_text().strip() == cli_summary("--scenario", "2")
    expect(page.locator("#sel-state")).to_have_text(cli_json("--scenario", "2")["status"])  # composed: reached


def test_breaking_joint3_mid_run_shows_it_failed_and_freezes_its_angle(page):
    start_from_form(page, 2, pace="10")
    row = page.locator("#agents-table tr[data-agent=joint3]")
    expect(page.locator("#sel-metrics")).to_contain_text("round 1")
    wait_iterations(page, 8)
    row.locator("button.break").click()
    expect(row.locator(".st")).to_have_text("failed")
    frozen = row.locator(".pos").inner_text()
    wait_iterations(page, shown_iterations(page) + 15)  # 15 more rounds
    assert row.locator(".pos").inner_text() == frozen
    assert 0 < float(frozen.rstrip("°")) < 61  # without the fault joint 3 goes on to 61 deg
    page.screenshot(path=str(ARTIFACTS / "e2e_joint3_broken.png"), full_page=True)
    page.click("#stop")
    expect(page.locator("#sel-state")).to_have_text("stopped")
    assert row.locator(".pos").inner_text() == frozen
    expect(row.locator(".st")).to_have_text("failed")


def test_four_tasks_at_once_complete_and_stay_independent(page):
    scenarios = (1, 3, 4, 5)
    for scenario in scenarios:
        start_from_form(page, scenario, pace="1000")
    cards = page.locator(".task-card")
    for k in range(len(scenarios)):
        expect(cards.nth(k).locator(".badge")).not_to_have_text("running", timeout=120_000)
    page.screenshot(path=str(ARTIFACTS / "e2e_four_tasks.png"), full_page=True)
    for scenario in scenarios:
        card = page.locator(".task-card", has_text=f"scenario {scenario}").first
        card.click()
        expect(page.locator("#sel-title")).to_contain_text(f"scenario {scenario}")
        expected = cli_summary("--scenario", str(scenario), "--compat", "thesis")
        expect(page.locator("#summary")).to_have_text(expected)
        status = cli_json("--scenario", str(scenario), "--compat", "thesis")["status"]
        expect(card.locator(".badge")).to_have_text(status)


def test_planar3_with_halving_from_the_form_is_drawn_and_equals_the_command_line(page):
    page.select_option("#f-robot", "planar3")
    expect(page.locator("#joint-inputs input")).to_have_count(3)
    expect(page.locator("#broken-joints input")).to_have_count(3)
    page.locator("#beyond summary").click()
    page.select_option("select[name=step_policy]", "halving")
    start_from_form(page, 1, compat="", pace="")
    wait_finished(page)
    assert page.locator("#summary").inner_text().strip() == cli_summary("--scenario", "1", "--robot", "planar3",
                                                                        "--step-policy", "halving")
    expect(page.locator("#agents-table tbody tr")).to_have_count(4)  # 3 joints and the base
    scene = page.locator("#scene canvas").screenshot()
    (ARTIFACTS / "e2e_planar3_scene.png").write_bytes(scene)
    assert pixel_share(scene, (0xf3, 0x9c, 0x3d), 120) > 0.0001  # the planar arm's links (orange)
    page.select_option("#f-robot", "robuter_ulm")  # back to the 6-joint robot: the view follows the selected task
    page.select_option("select[name=step_policy]", "fixed")
    start_from_form(page, 1, pace="")
    wait_finished(page)
    expect(page.locator("#agents-table tbody tr")).to_have_count(7)
    page.locator(".task-card", has_text="planar3").click()
    expect(page.locator("#agents-table tbody tr")).to_have_count(4)


def violet_share(png: bytes, box: tuple[int, int, int, int]) -> float:
    """The share of violet pixels (the obstacles' colour, lit: blue and red well above green) in a box."""
    from PIL import Image

    data = Image.open(io.BytesIO(png)).convert("RGB").crop(box).tobytes()
    pixels = [data[i:i + 3] for i in range(0, len(data), 3)]
    return sum(1 for r, g, b in pixels if b > g + 60 and r > g + 30) / len(pixels)


def test_scenario_files_from_the_form_draw_the_obstacles_and_a_target_that_moves(page):
    examples = resources.files("momas.scenarios").joinpath("examples")
    # Obstacles drawn on the form's floor map land in its JSON list.
    page.locator("#beyond summary").click()
    page.locator("#floor-map").click(position={"x": 40, "y": 40})
    page.select_option("#map-tool", "polygon")
    for x, y in ((60, 100), (120, 100), (90, 140)):
        page.locator("#floor-map").click(position={"x": x, "y": y})
    page.click("#close-polygon")
    drawn_obstacles = json.loads(page.locator("#f-obstacles").input_value())
    assert [next(iter(o)) for o in drawn_obstacles] == ["circle", "polygon"]
    assert drawn_obstacles[0]["circle"]["radius_mm"] == 300 and len(drawn_obstacles[1]["polygon"]["points_mm"]) == 3
    # The blocked path: the pillar is drawn on the floor where the file puts it, the base goes round it.
    page.select_option("#f-example", "blocked_path")
    expect(page.locator("#f-obstacles")).to_have_value('[{"circle":{"centre_mm":[2000,0],"radius_mm":300}}]')
    page.select_option("select[name=pace]", "")
    start_and_select(page)
    expect(page.locator("#sel-title")).to_contain_text("target (4000, 0, 900)")
    wait_finished(page)
    summary = page.locator("#summary").inner_text().strip()
    assert summary == cli_summary("--scenario-file", str(examples / "blocked_path.yaml"))
    page.wait_for_function("() => window.momasView.obstacles.children.length > 0")
    canvas = page.locator("#scene canvas")
    x, y = page.evaluate("window.momasView.screenPoint([2000, 0, 300])")  # the pillar's axis, half way up
    box = (int(x) - 6, int(y) - 6, int(x) + 6, int(y) + 6)
    drawn = canvas.screenshot()
    (ARTIFACTS / "e2e_blocked_path_scene.png").write_bytes(drawn)
    page.evaluate("window.momasView.obstacles.visible = false; window.momasView.render()")
    hidden = canvas.screenshot()
    page.evaluate("window.momasView.obstacles.visible = true; window.momasView.render()")
    assert violet_share(drawn, box) > 0.5 and violet_share(hidden, box) < 0.1
    assert pixel_share(drawn, (0x22, 0xd3, 0xee), 120) > 0.0001  # the base footprint on the floor (cyan)
    # The circling target: the marker follows the round's target live and in the replay.
    centre, radius = (900, -108, 800), 150  # circle_tracking.yaml

    def on_circle(p):
        return abs(math.hypot(p[0] - centre[0], p[1] - centre[1]) - radius) < 0.1 and p[2] == centre[2]

    # Driven by the page's own controls, not by the pace: started paused, then 10 single rounds (+1 round).
    page.select_option("#f-example", "circle_tracking")
    page.check("input[name=paused]")  # after the example, which sets the whole form
    start_and_select(page)
    expect(page.locator("#sel-title")).to_contain_text("target (900, -108, 800)")
    expect(page.locator("#pause")).to_have_text("▶ Resume")
    first_round, first = held_marker(page)
    for _ in range(10):
        page.click("#step")
        second_round, second = held_marker(page, after_round=first_round + _)
    assert second_round == first_round + 10
    assert on_circle(first) and on_circle(second) and math.dist(first, second) > 20  # speed 3 mm a round
    page.screenshot(path=str(ARTIFACTS / "e2e_circle_tracking_live.png"), full_page=True)
    # The ended task's states (GET .../trajectory) are held back until the user has moved the slider:
    # when they come, the round shown must stay the user's (a fresh-clone run saw the view jump to
    # the end, the states arriving after the slider moved).
    held_states = []
    page.route("**/api/tasks/*/trajectory", held_states.append)
    page.select_option("#pace", "")  # the rest at full speed
    page.click("#pause")  # resume
    deadline = time.monotonic() + 120
    while not held_states and time.monotonic() < deadline:  # the page asks for them once the task has ended
        page.wait_for_timeout(50)
    assert held_states, "the page did not ask for the ended task's states"
    start = [centre[0] + radius, centre[1], centre[2]]  # round 0: the circle's angle 0
    page.locator("#slider").fill("0")
    # The view follows the slider on its next frame: wait for the marker (a bound on a broken page).
    marker_at_start = "p => window.momasView.targetMm().every((c, i) => Math.abs(c - p[i]) < 0.01)"
    page.wait_for_function(marker_at_start, arg=start, timeout=EXPECT_TIMEOUT_MS)
    page.evaluate("window.momasView.rows.live = true")  # the rows the view has now
    for route in held_states:
        route.continue_()
    page.unroute("**/api/tasks/*/trajectory")
    wait_finished(page)  # the summary comes with the ended task's states
    assert not page.evaluate("window.momasView.rows.live")  # the view has the loaded ones
    page.evaluate("() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done)))")
    assert page.evaluate("window.momasView.targetMm()") == pytest.approx(start, abs=0.01)
    summary = page.locator("#summary").inner_text().strip()
    assert summary == cli_summary("--scenario-file", str(examples / "circle_tracking.yaml"))
    assert page.evaluate("window.momasView.targetPath.geometry.attributes.position.count") == 401  # rounds 0..400
    page.locator("#slider").fill("200")
    page.wait_for_function("p => Math.hypot(...window.momasView.targetMm().map((c, i) => c - p[i])) > 20", arg=start,
                           timeout=EXPECT_TIMEOUT_MS)
    halfway = page.evaluate("window.momasView.targetMm()")
    assert on_circle(halfway) and math.dist(halfway, start) > 20
