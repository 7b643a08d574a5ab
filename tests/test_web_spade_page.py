"""The page's simulator controls on a spade task, in headless Chromium (`momas serve` in a
subprocess, its embedded Prosody): Pause, Step, a joint's Break button and Stop are offered and
work as on the direct runtime (test_web_e2e.py)."""

from __future__ import annotations

import pytest

from test_web_e2e import browser, held_marker, page, server, start_and_select  # noqa: F401 (fixtures)
from web_helpers import expect

pytestmark = [pytest.mark.web, pytest.mark.spade]


def test_pause_step_break_and_stop_a_spade_task_from_the_page(page):
    page.select_option("#f-scenario", "2")
    page.select_option("select[name=compat]", "thesis")
    page.select_option("select[name=runtime]", "spade")
    page.check("input[name=paused]")  # held before round 1: driven by +1 round, not by the pace
    start_and_select(page)
    expect(page.locator("#pause")).to_be_enabled()  # disabled for spade tasks before
    expect(page.locator("#pause")).to_have_text("▶ Resume")
    paused, _ = held_marker(page)
    row = page.locator("#agents-table tr[data-agent=joint3]")
    expect(row.locator("button.break")).to_be_enabled()
    row.locator("button.break").click()
    expect(page.locator("#step")).to_be_enabled()
    page.click("#step")  # the fault applies when the next round opens
    assert held_marker(page, after_round=paused)[0] == paused + 1
    expect(row.locator(".st")).to_have_text("failed")
    page.click("#stop")
    expect(page.locator("#sel-state")).to_have_text("stopped", timeout=30_000)
    expect(page.locator("#sel-metrics")).to_contain_text(f"round {paused + 1}")
