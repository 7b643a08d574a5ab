"""Accessibility, in real headless Chromium: axe-core (npm, package.json's devDependencies) run on
every page of the app (the tasks page with a running and an ended task, the sniffer's tooltip, the
sweep page, /docs with an operation opened, /redoc): no serious or critical violation; the API
docs pages load nothing from elsewhere (ReDoc's logo came from a CDN). The task cards are buttons of the
keyboard, the consoles of the cards not shown are no tab stops, every form field has a name. The
violations found are written to artifacts/web_a11y.json."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT
from test_web_e2e import ARTIFACTS, browser, start_and_select, wait_finished  # noqa: F401 (a fixture)
from web_helpers import expect, momas_serve

AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"
SERIOUS = ("serious", "critical")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with momas_serve(tmp_path_factory.mktemp("data")) as url:
        yield url


@pytest.fixture(scope="module")
def page(browser, server):  # noqa: F811 (the fixture)
    if not AXE.is_file():
        pytest.fail(f"{AXE} is missing: run `make vendor` (npm ci)")
    # bypass_csp: axe-core is put into the pages by the test (the app's CSP allows its own files only)
    context = browser.new_context(viewport={"width": 1440, "height": 900}, bypass_csp=True)
    page = context.new_page()
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=60_000)
    yield page
    context.close()


def violations(page) -> list[dict]:
    """axe-core's violations of the page as it is now (impact, rule, the elements' selectors)."""
    if not page.evaluate("typeof window.axe !== 'undefined'"):
        page.add_script_tag(content=AXE.read_text())
    found = page.evaluate("async () => (await axe.run(document)).violations.map((v) => "
                          "({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')) }))")
    return found


def test_every_page_has_no_serious_or_critical_accessibility_violation(page, server):
    page.select_option("select[name=pace]", "")
    start_and_select(page)  # an ended task
    wait_finished(page)
    page.check("input[name=paused]")
    start_and_select(page)  # a running one: held before round 1 until stopped
    found = {"tasks page": violations(page)}
    page.locator("#sniffer .msg").first.hover()  # the sniffer's tooltip
    expect(page.locator("#tooltip")).to_be_visible()
    found["sniffer tooltip"] = violations(page)
    page.click("#stop")
    page.click(".tab[data-page=sweep-page]")
    page.wait_for_selector("#sweep-form [data-choice]")
    found["sweep page"] = violations(page)
    for path in ("/docs", "/redoc"):
        docs = page.context.new_page()
        failed = []  # a resource the page could not load (ReDoc's logo came from a CDN the CSP refuses)
        docs.on("requestfailed", lambda r: failed.append(r.url))
        docs.goto(server + path)
        docs.wait_for_selector(".swagger-ui .opblock" if path == "/docs" else "#redoc .api-content", timeout=60_000)
        found[path] = violations(docs)
        if path == "/docs":  # an operation opened (its "Try it out" form: Swagger UI gives its textarea no label, docs-labels.js does)
            docs.click("#operations-tasks-create_task_api_tasks_post .opblock-summary-control")
            docs.wait_for_selector("#operations-tasks-create_task_api_tasks_post .try-out__btn")
            found["/docs, an operation opened"] = violations(docs)
            docs.click("#operations-tasks-create_task_api_tasks_post .try-out__btn")  # its body's textarea
            expect(docs.locator("#operations-tasks-create_task_api_tasks_post textarea.body-param__text")).to_have_attribute(
                "aria-label", "Request body (JSON)")
            found["/docs, Try it out"] = violations(docs)
        assert failed == [], failed
        docs.close()
    (ARTIFACTS / "web_a11y.json").write_text(json.dumps(found, indent=1))
    print("\naxe-core violations (impact: rules):")
    for where, items in found.items():
        print(f"  {where}: {[(v['impact'], v['id'], len(v['nodes'])) for v in items]}")
    serious = {where: [v for v in items if v["impact"] in SERIOUS] for where, items in found.items()}
    # The API docs pages too: Swagger UI's and ReDoc's markup with the app's options and stylesheet.
    assert not any(serious.values()), json.dumps(serious, indent=1)


def test_task_cards_are_keyboard_buttons_and_consoles_are_no_tab_stops(page):
    page.click(".tab[data-page=tasks-page]")
    cards = page.locator(".task-card")
    expect(cards).not_to_have_count(0)
    assert page.locator("h1").count() == 1
    last = cards.last
    assert last.get_attribute("role") == "button" and last.get_attribute("tabindex") == "0"
    last.focus()
    page.keyboard.press("Enter")
    expect(last).to_have_class("task-card selected")
    assert page.evaluate("[...document.querySelectorAll('.task-card:not(.selected) .console')].every((c) => c.tabIndex === -1)")
    unnamed = page.evaluate("""() => [...document.querySelectorAll('#task-form input, #task-form select, #task-form textarea')]
      .filter((i) => i.type !== 'hidden' && !i.labels?.length && !i.getAttribute('aria-label')).map((i) => i.name)""")
    assert unnamed == []
