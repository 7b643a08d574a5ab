"""Keyboard use (issue 22, point 8): every control of the tasks page is reached by Tab (the sniffer's
file input behind its label too), and the page's controls answer the keyboard: the toolbar, the
tabs, the replay slider, the 3-D view (arrow keys pan, Shift+arrows orbit, + and - zoom), a card,
the sniffer's messages (one tab stop, the arrow keys between them, each with its tooltip)."""

from __future__ import annotations

import pytest

from test_web_e2e import browser, server, start_and_select, wait_finished  # noqa: F401 (fixtures)
from web_helpers import expect

# The controls a keyboard must reach: what is focusable and shown (not disabled, not in a hidden page
# or a closed section), by a stable name.
CONTROLS = """() => {
  const name = (e) => e.id ? `#${e.id}` : e.name ? `${e.tagName.toLowerCase()}[name=${e.name}]`
    : e.dataset.task ? `card ${e.dataset.task}` : e.dataset.fig ? `fig ${e.dataset.fig}` : e.dataset.page ? `tab ${e.dataset.page}`
    : `${e.tagName.toLowerCase()}.${[...e.classList].join('.')}:${(e.value || e.textContent || '').trim().slice(0, 20)}`;
  const shown = (e) => e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden';
  const all = [...document.querySelectorAll('button, a[href], input, select, textarea, summary, [tabindex]')]
    .filter((e) => !e.disabled && e.tabIndex >= 0 && e.type !== 'hidden' && shown(e) && !e.closest('.page.hidden'));
  return all.map(name);
}"""
ACTIVE = """() => { const e = document.activeElement;
  return e.id ? `#${e.id}` : e.name ? `${e.tagName.toLowerCase()}[name=${e.name}]`
    : e.dataset.task ? `card ${e.dataset.task}` : e.dataset.fig ? `fig ${e.dataset.fig}` : e.dataset.page ? `tab ${e.dataset.page}`
    : `${e.tagName.toLowerCase()}.${[...e.classList].join('.')}:${(e.value || e.textContent || '').trim().slice(0, 20)}`; }"""


@pytest.fixture()
def page(browser, server):  # noqa: F811 (the fixture)
    context = browser.new_context(viewport={"width": 1440, "height": 900})
    page = context.new_page()
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=30_000)
    yield page
    context.close()


def tab_through(page, limit: int = 400) -> list[str]:
    """The controls Tab stops at, from the top of the page until it comes back to the first."""
    page.evaluate("document.activeElement && document.activeElement.blur()")
    page.evaluate("window.scrollTo(0, 0)")
    stops = []
    for _ in range(limit):
        page.keyboard.press("Tab")
        here = page.evaluate(ACTIVE)
        if stops and here == stops[0]:
            break
        stops.append(here)
    return stops


def test_tab_reaches_every_control_of_the_tasks_page(page):
    page.select_option("select[name=pace]", "")
    start_and_select(page)
    wait_finished(page)  # an ended task: its downloads are links
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.check("input[name=paused]")
    start_and_select(page)  # a running one, held before round 1: its controls are enabled
    expect(page.locator("#pause")).to_be_enabled()
    stops = tab_through(page)
    missing = [c for c in page.evaluate(CONTROLS) if c not in stops]
    assert missing == [], missing
    assert "#sn-load" in stops  # the sniffer's file input, behind its label


def test_the_pages_own_controls_answer_the_keyboard(page):
    page.select_option("select[name=pace]", "10")
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.select_option("select[name=step_policy]", "fixed")
    task_id = start_and_select(page)
    expect(page.locator("#pause")).to_be_enabled()
    page.focus("#pause")
    page.keyboard.press("Enter")
    expect(page.locator("#sel-metrics")).to_contain_text("paused")
    held = page.locator("#sel-metrics").inner_text()
    page.focus("#step")
    page.keyboard.press("Space")  # one more round, held again
    expect(page.locator("#sel-metrics")).not_to_have_text(held)
    expect(page.locator("#sel-metrics")).to_contain_text("paused")
    page.focus(".tab[data-page=sweep-page]")
    page.keyboard.press("Enter")
    expect(page.locator("#sweep-page")).to_be_visible()
    page.focus(".tab[data-page=tasks-page]")
    page.keyboard.press("Space")
    expect(page.locator("#tasks-page")).to_be_visible()
    # The replay: the slider by its arrow keys, ▶ by Enter.
    page.focus("#slider")
    before = page.locator("#slider-label").inner_text()
    page.keyboard.press("Home")
    expect(page.locator("#slider-label")).not_to_have_text(before)
    expect(page.locator("#slider-label")).to_contain_text("round 0 /")
    # The 3-D view orbits by the keyboard once it has the focus (its canvas is a tab stop).
    page.focus("#scene canvas")
    camera = page.evaluate("momasView.camera.position.toArray()")
    page.keyboard.press("ArrowLeft")
    expect(page.locator("#scene canvas")).to_be_focused()
    moved = "(before) => momasView.camera.position.toArray().some((v, k) => Math.abs(v - before[k]) > 1e-6)"
    page.wait_for_function(moved, arg=camera)
    distance = page.evaluate("momasView.controls.getDistance()")
    page.keyboard.press("+")
    page.wait_for_function("(d) => momasView.controls.getDistance() < d - 1e-6", arg=distance)
    page.focus(f".task-card[data-task='{task_id}']")
    page.keyboard.press("Enter")
    page.focus("#stop")
    page.keyboard.press("Enter")
    wait_finished(page)
    # The sniffer's messages: one tab stop, the arrow keys move between them, each shows its tooltip.
    first = page.locator("#sniffer g.msg").first
    first.focus()
    expect(page.locator("#tooltip")).to_be_visible()
    shown = page.locator("#tooltip").inner_text()
    assert shown == first.locator("title").text_content()  # what a hover shows
    assert page.evaluate("[...document.querySelectorAll('#sniffer g.msg')].filter((g) => g.tabIndex === 0).length") == 1
    page.keyboard.press("ArrowDown")
    expect(page.locator("#sniffer g.msg").nth(1)).to_be_focused()
    expect(page.locator("#tooltip")).to_have_text(page.locator("#sniffer g.msg").nth(1).locator("title").text_content())
    page.keyboard.press("End")
    expect(page.locator("#sniffer g.msg").last).to_be_focused()
    page.keyboard.press("Tab")  # out of the messages: the tooltip goes
    expect(page.locator("#tooltip")).to_be_hidden()
