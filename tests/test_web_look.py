"""End-to-end, in real headless Chromium: the page's layout at a phone's and a laptop's size, the bytes
of a page load, the API docs offline, the sniffer's filters, save and load, and the form's refusals.

Everything is measured from the browser (the DOM's boxes, the resource timing's transferSize).
Screenshots are saved under artifacts/ (gitignored) for a person to look at.
"""

from __future__ import annotations

import json
import re
import urllib.request
from urllib.parse import urlsplit

import pytest

from conftest import momas_in_process
from test_web_e2e import ARTIFACTS, browser, server, start_and_select, wait_finished  # noqa: F401 (fixtures)
from web_helpers import expect, momas_serve, wait_for

PHONE, LAPTOP = {"width": 390, "height": 844}, {"width": 1440, "height": 900}
PAGE_LOAD_LIMIT_BYTES = 800_000
PAST_TASKS, PAST_TASKS_PAGE_LOAD_LIMIT_BYTES = 50, 1_500_000  # issue 14: under 1.5 MB with 50 past tasks

# The page's controls that a person can see, each scrolled into view: a problem for each one outside
# the viewport, clipped by a box that hides or scrolls its overflow, covered by another element (the
# header), or whose text is cut; and each agents-table cell whose text is cut.
LAYOUT_PROBLEMS_JS = """() => {
  const problems = [], vw = innerWidth, vh = innerHeight, out = (r, b) =>
    r.left < b.left - 0.5 || r.right > b.right + 0.5 || r.top < b.top - 0.5 || r.bottom > b.bottom + 0.5;
  if (document.documentElement.scrollWidth > vw) problems.push(`the page is ${document.documentElement.scrollWidth} px wide`);
  const controls = [...document.querySelectorAll('button, input, select, textarea, a.button, a.tab, label.button')]
    .filter((el) => el.checkVisibility({ visibilityProperty: true }));  // not in a closed <details>, not display: none
  for (const el of controls) {
    el.scrollIntoView({ block: 'center', inline: 'nearest' });
    const r = el.getBoundingClientRect(), name = el.id || el.name || el.textContent.trim().slice(0, 24) || el.className;
    if (out(r, { left: 0, right: vw, top: 0, bottom: vh })) problems.push(`${name}: outside the viewport`);
    for (let a = el.parentElement; a; a = a.parentElement) {
      const style = getComputedStyle(a);
      if ((style.overflowX !== 'visible' || style.overflowY !== 'visible') && out(r, a.getBoundingClientRect())) {
        problems.push(`${name}: clipped by ${a.id || a.className || a.tagName}`);
      }
    }
    const hit = document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2);
    const through = getComputedStyle(el).pointerEvents === 'none';  // a disabled button: the hit is its container
    if (!hit || !(hit === el || el.contains(hit) || ((hit.tagName === 'LABEL' || through) && hit.contains(el)))) {
      problems.push(`${name}: covered by ${hit ? hit.id || hit.className || hit.tagName : 'nothing'}`);
    }
    if (el.tagName === 'BUTTON' && el.scrollWidth > el.clientWidth + 1) problems.push(`${name}: its text is cut`);
  }
  for (const cell of document.querySelectorAll('#agents-table th, #agents-table td')) {
    if (cell.checkVisibility() && cell.scrollWidth > cell.clientWidth + 1) problems.push(`agents: "${cell.textContent}" cut`);
  }
  window.scrollTo(0, 0);
  return problems;
}"""

BOX_JS = "sel => { const r = document.querySelector(sel).getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; }"


def open_page(browser, url: str, viewport: dict, path: str = "/"):  # noqa: F811 (the fixture)
    """A new page of its own context at `viewport`, loaded and ready; its errors listed in page.errors."""
    context = browser.new_context(viewport=viewport, accept_downloads=True)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    page.on("console", lambda m: page.errors.append(m.text) if "Content Security Policy" in m.text else None)
    page.goto(url + path)
    if path == "/":
        page.wait_for_selector("body[data-ready=true]", timeout=30_000)
    return page


def box(page, selector: str) -> list[float]:
    return page.evaluate(BOX_JS, selector)


def test_the_layout_fits_a_phone_and_a_laptop(browser, server):  # noqa: F811
    phone = open_page(browser, server, PHONE)
    phone.select_option("select[name=pace]", "")
    phone.select_option("select[name=compat]", "thesis")
    phone.select_option("#f-scenario", "1")
    start_and_select(phone)  # a finished task: every view has something to show
    wait_finished(phone)
    phone.locator("#beyond").evaluate("d => { d.open = true; }")
    phone.screenshot(path=str(ARTIFACTS / "look_phone_390.png"), full_page=True)
    assert phone.evaluate(LAYOUT_PROBLEMS_JS) == []
    # On a phone everything stacks, each at the page's full width (less its padding).
    width = phone.evaluate("document.documentElement.clientWidth")
    for selector in ("#task-form", ".toolbar", ".view3d", ".agents", "#plot-error", "#plot-joints", "#plot-base", ".sniffer"):
        left, _, right, _ = box(phone, selector)
        assert right - left > width - 50 and left < 25, (selector, left, right)
    assert box(phone, "#scene canvas")[3] - box(phone, "#scene canvas")[1] > 250
    assert box(phone, "#plot-error canvas")[2] - box(phone, "#plot-error canvas")[0] > width - 60
    assert box(phone, "#start")[1] > box(phone, ".topbar")[3]  # the header covers nothing
    # Start answers where the phone shows it; with more tasks the list stays compact: one line per
    # task but the open one, the list in at most half the screen, the open task's toolbar right after.
    expect(phone.locator("#form-note")).to_contain_text(re.compile(r"started #\d+ scenario 1"))  # the server's own count
    for _ in range(6):
        start_and_select(phone)
    expect(phone.locator("#form-note")).to_contain_text("started #7")
    phone.screenshot(path=str(ARTIFACTS / "look_phone_390_seven_tasks.png"), full_page=True)
    heights = phone.locator(".task-card:not(.selected)").evaluate_all("cs => cs.map((c) => c.getBoundingClientRect().height)")
    assert len(heights) == 6 and max(heights) < 60, heights
    list_top, list_bottom = box(phone, "#task-list")[1], box(phone, "#task-list")[3]
    assert list_bottom - list_top <= PHONE["height"] / 2 + 1
    assert 0 <= box(phone, ".toolbar")[1] - list_bottom < 30
    assert phone.errors == []
    phone.context.close()

    for viewport in (LAPTOP, {"width": 360, "height": 740}, {"width": 2560, "height": 1440}):
        page = open_page(browser, server, viewport)
        page.wait_for_selector(".task-card")
        name = f"look_{viewport['width']}x{viewport['height']}.png"
        page.screenshot(path=str(ARTIFACTS / name))
        # At load (nothing scrolled): the agents panel and the task cards are in view, whole.
        if viewport is LAPTOP:
            for selector in (".agents", ".task-card .head", "#start", ".view3d"):
                left, top, right, bottom = box(page, selector)
                assert left >= 0 and top >= 0 and right <= viewport["width"] and bottom <= viewport["height"], selector
        page.locator("#beyond").evaluate("d => { d.open = true; }")  # the whole form
        assert page.evaluate(LAYOUT_PROBLEMS_JS) == [], viewport
        assert page.errors == []
        page.context.close()


def test_a_page_load_on_an_empty_server_is_light_and_cached(browser, tmp_path):  # noqa: F811
    with momas_serve(tmp_path / "data") as url:
        page = open_page(browser, url, LAPTOP)
        page.wait_for_load_state("networkidle")
        sizes = page.evaluate("""() => performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))
            .map((e) => [e.name, e.transferSize, e.decodedBodySize])""")
        total = sum(transfer for _, transfer, _ in sizes)
        print(f"page load: {total} bytes transferred ({sum(d for *_, d in sizes)} decoded) in {len(sizes)} requests")
        assert 0 < total < PAGE_LOAD_LIMIT_BYTES, sizes
        three = next(s for s in sizes if s[0].endswith("/three.core.js"))
        assert three[1] < three[2] / 3  # gzipped on the way (minified: about 400 kB decoded)
        page.reload()
        page.wait_for_selector("body[data-ready=true]")
        page.wait_for_load_state("networkidle")
        again = page.evaluate("""() => performance.getEntriesByType('resource')
            .filter((e) => e.name.includes('/static/')).map((e) => [e.name, e.transferSize])""")
        assert again and all(transfer < 1500 for _, transfer in again), again  # 304s or the cache: no body again
        assert page.errors == []
        page.context.close()


def page_load_bytes(page) -> int:
    """The bytes a loaded page transferred (the navigation and every resource, from the resource timing)."""
    page.wait_for_load_state("networkidle")
    return page.evaluate("""() => performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))
        .reduce((total, e) => total + e.transferSize, 0)""")


def test_a_page_load_with_50_past_tasks_fetches_summaries_not_trajectories(browser, tmp_path):  # noqa: F811
    with momas_serve(tmp_path / "data") as url:
        ids = []
        for _ in range(PAST_TASKS):  # one at a time: the server's running-task limit never refuses one
            request = urllib.request.Request(url + "/api/tasks", data=json.dumps({"scenario": 2}).encode(),
                                             headers={"Content-Type": "application/json"}, method="POST")
            ids.append(json.load(urllib.request.urlopen(request, timeout=60))["id"])
            wait_for(lambda: json.load(urllib.request.urlopen(f"{url}/api/tasks/{ids[-1]}", timeout=60))["state"]
                     != "running", f"task {ids[-1]} to end", 120)
        page = open_page(browser, url, LAPTOP)  # a new context: an empty cache
        expect(page.locator(".task-card")).to_have_count(PAST_TASKS)
        total = page_load_bytes(page)
        print(f"page load with {PAST_TASKS} past tasks: {total} bytes transferred")
        assert 0 < total < PAST_TASKS_PAGE_LOAD_LIMIT_BYTES
        assert page.errors == []
        page.context.close()


def test_the_api_docs_render_offline(browser, server):  # noqa: F811
    context = browser.new_context(viewport=LAPTOP)
    outside = []

    def local_only(route):
        if urlsplit(route.request.url).hostname == "127.0.0.1":
            return route.continue_()
        outside.append(route.request.url)
        return route.abort()

    context.route("**/*", local_only)
    page = context.new_page()
    page.goto(server + "/docs")
    expect(page.locator(".swagger-ui .info .title")).to_contain_text("momas", timeout=30_000)
    expect(page.locator(".swagger-ui .opblock-summary-path", has_text="/api/tasks/{task_id}/sniff.jsonl")).to_have_count(1)
    page.screenshot(path=str(ARTIFACTS / "look_docs_offline.png"))
    page.goto(server + "/redoc")
    expect(page.locator("h1", has_text="momas")).to_be_visible(timeout=30_000)
    page.screenshot(path=str(ARTIFACTS / "look_redoc_offline.png"))
    assert outside == []
    context.close()


def normalised(text: str) -> list[str]:
    """Sniff lines without what differs between two runs of a task: the clock and the conversation id."""
    text = re.sub(r'"t_s":[0-9.e+-]+', '"t_s":0', text)
    return re.sub(r'"conversation_id":"task-[0-9a-f]+"', '"conversation_id":"c"', text).splitlines()


def test_the_sniffer_filters_saves_as_momas_run_sniff_and_loads_a_file(browser, server, tmp_path):  # noqa: F811
    rounds = 30
    cli_file = tmp_path / "cli.jsonl"
    proc = momas_in_process("run", "--scenario", "1", "--compat", "thesis", "--max-rounds", str(rounds), "--sniff", str(cli_file))
    assert proc.returncode == 0, proc.stderr
    cli = cli_file.read_text()
    records = [json.loads(line) for line in cli.splitlines()]
    page = open_page(browser, server, LAPTOP)
    page.select_option("select[name=pace]", "")
    page.select_option("select[name=compat]", "thesis")
    page.select_option("#f-scenario", "1")
    page.fill("input[name=max_rounds]", str(rounds))
    start_and_select(page)
    wait_finished(page)
    page.fill("#sn-first", "1")
    page.fill("#sn-last", str(rounds))
    page.locator("#sn-last").dispatch_event("change")
    expect(page.locator("#sn-source")).to_have_text(f"{len(records)} of {len(records)} messages · rounds 1–{rounds}")
    with page.expect_download() as saved:
        page.click("#sn-save")
    assert saved.value.suggested_filename.endswith(f"-sniff-rounds-1-{rounds}.jsonl")
    everything = open(saved.value.path()).read()
    assert normalised(everything) == normalised(cli)  # the same lines as momas run --sniff
    # By agent and performative, and a text in the content: the lines of the CLI's file that pass.
    page.select_option("#sn-agent", "joint3")
    for performative in ("inform", "cfp", "refuse", "accept-proposal", "reject-proposal", "cancel"):
        page.locator(f"#sn-performatives input[value={performative}]").uncheck()
    page.fill("#sn-search", "movedown")  # any case
    wanted = [line for line, r in zip(cli.splitlines(), records) if r["performative"] == "propose"
              and "joint3" in (r["sender"], *r["receivers"]) and "MoveDown" in json.dumps(r["content"])]
    assert wanted
    expect(page.locator("#sniffer g.msg")).to_have_count(len(wanted))
    assert set(page.locator("#sniffer g.msg").evaluate_all("gs => gs.map((g) => g.dataset.label)")) == {"PROPOSE"}
    with page.expect_download() as saved:
        page.click("#sn-save")
    assert normalised(open(saved.value.path()).read()) == normalised("\n".join(wanted))
    page.screenshot(path=str(ARTIFACTS / "look_sniffer_filtered.png"), full_page=True)
    # A file loaded from disk: shown with the same filters; cleared, all of it; then back to the task.
    page.set_input_files("#sn-load", str(cli_file))
    expect(page.locator("#sn-source")).to_have_text(f"{len(wanted)} of {len(records)} messages · file cli.jsonl")
    page.select_option("#sn-agent", "")
    page.fill("#sn-search", "")
    page.locator("#sn-performatives input").evaluate_all("cs => cs.forEach((c) => { c.checked = true; })")
    page.locator("#sn-search").dispatch_event("input")
    expect(page.locator("#sn-source")).to_have_text(f"{len(records)} of {len(records)} messages · file cli.jsonl")
    assert page.locator("#sniffer g.msg").count() == len(records)
    page.click("#sn-unload")
    expect(page.locator("#sn-source")).to_contain_text("rounds 1–")
    bad = tmp_path / "bad.jsonl"
    bad.write_text(cli.splitlines()[0] + "\nnot json\n")
    page.set_input_files("#sn-load", str(bad))
    expect(page.locator("#sn-source")).to_have_text("sniff: bad.jsonl line 2 is not a sniffer record")
    assert page.errors == []
    page.context.close()


def test_the_form_refuses_clearly(browser, server):  # noqa: F811
    page = open_page(browser, server, LAPTOP)
    # An unreachable target: the reach band as `momas run` prints it, the target marked on the view's edge.
    page.select_option("select[name=pace]", "")
    page.select_option("#f-scenario", "custom")
    for name, value in (("tx", "800"), ("ty", "0"), ("tz", "5000")):
        page.fill(f"input[name={name}]", value)
    start_and_select(page)
    expect(page.locator("#sel-state")).to_have_text("unreachable", timeout=30_000)
    proc = momas_in_process("run", "--target", "800,0,5000")
    assert proc.returncode == 3
    (reach,) = [line.strip().removeprefix("reach").strip() for line in proc.stdout.splitlines() if line.strip().startswith("reach")]
    expect(page.locator("#sel-message")).to_have_text(f"target (800, 0, 5000) mm is out of reach: {reach}")
    marker = page.locator("#off-view")
    expect(marker).to_be_visible()
    expect(marker).to_contain_text("target (800, 0, 5000) mm")
    left, top, right, bottom = box(page, "#off-view")
    s_left, s_top, s_right, s_bottom = box(page, "#scene")
    assert s_left <= left and right <= s_right and s_top <= top and bottom <= s_bottom  # inside the view
    assert min(left - s_left, top - s_top, s_right - right, s_bottom - bottom) < 10  # on its edge
    target = page.evaluate("window.momasView.screenPoint([800, 0, 5000])")  # off the canvas
    assert not (0 <= target[0] <= s_right - s_left and 0 <= target[1] <= s_bottom - s_top)
    page.locator("#scene").screenshot(path=str(ARTIFACTS / "look_unreachable_marker.png"))
    page.click("#reframe")  # framing again keeps the robot in view: the marker stays
    expect(marker).to_be_visible()
    # An obstacle on the robot's start: refused (422) naming it, no task started.
    page.locator("#beyond summary").click()
    page.fill("#f-obstacles", '[{"circle": {"centre_mm": [3000, 0], "radius_mm": 200}}, '
                              '{"circle": {"centre_mm": [100, 100], "radius_mm": 200}}]')
    cards = page.locator(".task-card").count()
    with page.expect_response(lambda r: r.request.method == "POST" and r.url.endswith("/api/tasks")) as refused:
        page.click("#start")
    assert refused.value.status == 422
    expect(page.locator("#form-error")).to_contain_text("obstacles[1]: covers the robot's start")
    assert page.locator(".task-card").count() == cards
    page.screenshot(path=str(ARTIFACTS / "look_obstacle_refused.png"))
    page.fill("#f-obstacles", "")
    # A refused value in the folded section: the section opens, the field has the focus, the message names it.
    page.locator("#beyond").evaluate("d => { d.open = false; }")
    page.locator("input[name=escapes]").evaluate("i => { i.value = '1.5'; }")
    page.click("#start")
    expect(page.locator("#beyond")).to_have_attribute("open", "")
    expect(page.locator("input[name=escapes]")).to_be_focused()
    expect(page.locator("#form-error")).to_contain_text("escapes: ")
    assert page.locator(".task-card").count() == cards
    page.fill("input[name=escapes]", "0")
    # Another robot keeps the joint values it allows; the others go home (0).
    for k, value in enumerate(("10", "120", "20", "30", "0", "0")):
        page.locator("#joint-inputs input").nth(k).fill(value)
    page.select_option("#f-robot", "planar3")  # q1 [-90, 180], q2 and q3 [-150, 150]
    assert page.locator("#joint-inputs input").evaluate_all("is => is.map((i) => i.value)") == ["10", "120", "20"]
    page.select_option("#f-robot", "robuter_ulm")  # q2 [-24, 88]: 120 is outside; q4..q6 were not there
    assert page.locator("#joint-inputs input").evaluate_all("is => is.map((i) => i.value)") == \
        ["10", "0", "20", "0", "0", "0"]
    page.fill("input[name=tz]", "900")
    start_and_select(page)  # accepted
    expect(page.locator("#sel-message")).to_have_text("")  # the refusal was the other task's
    assert page.errors == []
    page.context.close()


def test_frame_puts_the_target_inside_a_narrow_canvas_and_an_ended_task_opens_on_its_end(browser, server):  # noqa: F811
    """At 1440 px the 3-D canvas is taller than wide: "frame" fits the task in its narrower field of
    view (blocked_path's target, 4 m ahead, inside the canvas). After a reload no task is open (the
    bar says so) and the ended task opens with the sniffer on its last two rounds, its result downloadable;
    so does the sniffer of a task that ended while shown (it opened on rounds 1-2)."""
    page = open_page(browser, server, LAPTOP)
    page.select_option("#f-example", "blocked_path")
    page.select_option("select[name=pace]", "")
    start_and_select(page)
    wait_finished(page)
    page.click("#reframe")
    width, height = page.evaluate("[...['clientWidth', 'clientHeight'].map((k) => document.querySelector('#scene canvas')[k])]")
    assert width < height * 1.3  # a narrow canvas: the case that failed
    for point in ([4000, 0, 900], [0, 0, 0]):  # the target, the robot's start
        x, y = page.evaluate("p => window.momasView.screenPoint(p)", point)
        assert 0 <= x <= width and 0 <= y <= height, (point, x, y, width, height)
    expect(page.locator("#off-view")).to_be_hidden()
    page.locator("#scene").screenshot(path=str(ARTIFACTS / "look_blocked_path_framed_1440.png"))
    task_id = page.locator(".task-card.selected").get_attribute("data-task")
    rounds = int(page.locator("#sel-metrics").inner_text().split(" · ")[0].removeprefix("round "))
    expect(page.locator("#sn-last")).to_have_value(str(rounds))  # started and ended in this tab: its last rounds too
    expect(page.locator("#sn-first")).to_have_value(str(rounds - 1))
    expect(page.locator("#sn-source")).to_contain_text(f"rounds {rounds - 1}–{rounds}")
    page.reload()  # a reload opens no task, and says so; the ended task opens on its last rounds
    page.wait_for_selector("body[data-ready=true]")
    expect(page.locator("#sel-title")).to_have_text("No task selected — open one in the list")
    page.click(f".task-card[data-task='{task_id}']")
    expect(page.locator("#sn-last")).to_have_value(str(rounds))
    expect(page.locator("#sn-first")).to_have_value(str(rounds - 1))
    expect(page.locator("#dl-result")).to_have_attribute("href", f"/api/tasks/{task_id}/result.json")
    # Zoom: a drag across the error plot shows those iterations only; a double-click the whole run.
    page.wait_for_function("n => window.momasPlots.error.scales.x.max >= n", arg=rounds)
    over = page.locator("#plot-error .u-over")
    left, top, right, _ = box(page, "#plot-error .u-over")
    page.mouse.move(left + 20, top + 30)
    page.mouse.down()
    page.mouse.move(left + (right - left) / 3, top + 30, steps=5)
    page.mouse.up()
    page.wait_for_function("n => window.momasPlots.error.scales.x.max < n / 2", arg=rounds)
    over.dblclick()
    page.wait_for_function("n => window.momasPlots.error.scales.x.max >= n", arg=rounds)
    assert page.errors == []
    page.context.close()
