"""The sweep page in real Chromium: its form made from the options of `momas sweep`, a refusal shown
in the form, a sweep started with chosen options, its progress, Cancel, and the sweep listed again
by a server restarted on the same data folder. Screenshots under artifacts/."""

from __future__ import annotations

import json
import re
import urllib.request

import pytest

from test_web_e2e import ARTIFACTS, browser  # noqa: F401 (the fixture: Chromium through Playwright)
from web_helpers import expect, momas_serve

pytestmark = pytest.mark.slow


def open_sweep_tab(browser, url):  # noqa: F811 (the fixture)
    context = browser.new_context(viewport={"width": 1440, "height": 900})
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url + "/")
    page.wait_for_selector("body[data-ready=true]", timeout=60_000)
    page.click(".tab[data-page=sweep-page]")
    return context, page, errors


def test_the_sweep_page_starts_shows_cancels_and_lists_again_after_a_restart(browser, tmp_path):  # noqa: F811
    data = tmp_path / "data"
    with momas_serve(data) as url:
        context, page, errors = open_sweep_tab(browser, url)
        options = json.loads(urllib.request.urlopen(url + "/api/sweeps/options").read())
        # The form has every option of `momas sweep` the page offers, with the CLI's defaults.
        for option in options:
            expect(page.locator(f"[data-choice={option['name']}]")).to_have_count(1)
        expect(page.locator("[data-choice=scenarios] input:checked")).to_have_count(5)
        expect(page.locator("[data-choice=faults] input:checked")).to_have_count(3)
        expect(page.locator("[data-choice=steps_set]")).to_have_value("1,5,10")
        expect(page.locator("#sweep-runs")).to_have_text("5 scenarios × 3 fault cases × 27 step triples = 405 runs")
        # A refusal, shown under the form; nothing starts.
        page.fill("[data-choice=steps_set]", "1,2,3,4,5,6")
        page.click("#sweep-start")
        expect(page.locator("#sweep-error")).to_contain_text("steps_set")
        expect(page.locator(".sweep-card")).to_have_count(0)
        # Chosen options: thesis mode, scenarios 1 and 2, two fault cases, steps 1,2,5, halving.
        page.fill("[data-choice=steps_set]", "1,2,5")
        page.select_option("[data-choice=compat]", "thesis")
        page.select_option("[data-choice=step_policy]", "halving")
        for k in (3, 4, 5):
            page.uncheck(f"[data-choice=scenarios] input[value='{k}']")
        page.uncheck("[data-choice=faults] input[value=base]")
        expect(page.locator("#sweep-runs")).to_have_text("2 scenarios × 2 fault cases × 27 step triples = 108 runs")
        page.click("#sweep-start")
        card = page.locator(".sweep-card")
        expect(card).to_have_count(1)
        expect(card.locator(".options")).to_have_text(
            "thesis mode · scenarios 1,2 · faults none,joints34 · steps 1,2,5 · policy halving")
        expect(page.locator("#sweep-start")).to_be_disabled()
        expect(card.locator(".counts")).to_have_text(re.compile(r"^[1-9][0-9]* / 108 runs"), timeout=120_000)
        page.screenshot(path=str(ARTIFACTS / "sweep_page_running.png"), full_page=True)
        card.locator(".cancel").click()
        expect(card.locator(".state")).to_have_text("cancelled", timeout=60_000)
        expect(card.locator(".cancel")).to_be_hidden()
        expect(page.locator("#sweep-start")).to_be_enabled()
        done_text = card.locator(".counts").inner_text()
        context.close()
        assert errors == []
    sweep_id = next((data / "sweeps").glob("*/web-sweep.json")).parent.name
    with momas_serve(data) as url:
        context, page, errors = open_sweep_tab(browser, url)
        card = page.locator(f".sweep-card[data-sweep='{sweep_id}']")
        expect(card.locator(".state")).to_have_text("cancelled")
        expect(card.locator(".options")).to_contain_text("policy halving")
        expect(card.locator(".counts")).to_have_text(done_text)
        expect(card).to_have_class("sweep-card selected")
        page.screenshot(path=str(ARTIFACTS / "sweep_page_after_restart.png"), full_page=True)
        context.close()
        assert errors == []
