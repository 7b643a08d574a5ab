"""What a researcher expects (issue 22, point 13): figures as SVG as well as PNG (a task's figures
here, a sweep's in test_web_sweep.py), and two runs compared on one plot (the error and the joints
against the rounds)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from urllib.parse import urljoin

import pytest

from test_web_e2e import ARTIFACTS, browser, page, server, start_and_select, wait_finished  # noqa: F401 (fixtures)
from web_helpers import cli_json, expect

SVG = "{http://www.w3.org/2000/svg}svg"


def start(page, scenario: str, compat: str) -> str:
    page.select_option("#f-scenario", scenario)
    page.select_option("select[name=compat]", compat)
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    wait_finished(page)
    return task_id


def test_a_tasks_figures_download_as_svg_too(page):  # noqa: F811 (the fixture)
    start(page, "1", "thesis")
    page.select_option("#fig-format", "svg")
    for name in ("error", "joints", "base", "path3d"):
        link = page.locator(f"[data-fig={name}]")
        expect(link).to_have_attribute("href", f"/api/tasks/{page.locator('.task-card.selected').get_attribute('data-task')}"
                                       f"/figures/{name}.svg")
        response = page.request.get(urljoin(page.url, link.get_attribute("href")))
        assert response.ok and response.headers["content-type"] == "image/svg+xml"
        assert ET.fromstring(response.body()).tag == SVG
        assert response.headers["content-disposition"].endswith(f'-{name}-figure-{link.get_attribute("href").split("/")[3]}.svg"')
    page.select_option("#fig-format", "png")
    png = page.request.get(urljoin(page.url, page.locator("[data-fig=error]").get_attribute("href")))
    assert png.body()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_comparison_chosen_while_the_shown_run_goes_on_stays_once_it_ends(page):  # noqa: F811
    """The states of the run shown are fetched again when it ends: the comparison chosen meanwhile
    was dropped with the old ones (seen once in a fresh-clone run, the end racing the test)."""
    first = start(page, "1", "thesis")
    page.select_option("#f-scenario", "2")
    page.select_option("select[name=pace]", "200")  # 810 rounds: about 4 s, ended only after the choice
    start_and_select(page)
    page.select_option("#compare", first)
    joints_compared = "() => momasPlots.joints.series.length === 1 + 6 + 6"
    page.wait_for_function(joints_compared)
    wait_finished(page)
    page.wait_for_function("() => document.querySelector('#slider').max === '810'")  # the ended run's states
    assert page.locator("#compare").input_value() == first
    assert page.evaluate("[momasPlots.error.series.length, momasPlots.joints.series.length]") == [1 + 1 + 1, 1 + 6 + 6]


def test_another_ended_run_is_drawn_on_the_error_and_joint_plots(page):  # noqa: F811
    first = start(page, "1", "thesis")
    shown_id = start(page, "2", "thesis")
    options = page.locator("#compare option").evaluate_all("os => os.map((o) => o.value)")
    assert options[:2] == ["", first] and shown_id not in options  # the ended tasks, newest first, but the one shown
    page.select_option("#compare", first)
    number = page.locator(f".task-card[data-task='{first}'] .name").inner_text().split()[0]  # "#2"
    expect(page.locator("#plot-error .u-legend")).to_contain_text(f"error (mm) {number}")
    counts = page.evaluate("[momasPlots.error.series.length, momasPlots.joints.series.length]")
    assert counts == [1 + 1 + 1, 1 + 6 + 6]  # rounds, the run shown, the run compared
    other = cli_json("--scenario", "1", "--compat", "thesis")
    shown = cli_json("--scenario", "2", "--compat", "thesis")
    compared = page.evaluate("momasPlots.error.data[2].filter((v) => v != null)")
    # The error only falls in a Contract-Net run: its extremes are the initial and the final error
    # (the states sent to the page are rounded to 1e-4).
    assert max(compared) == pytest.approx(other["initial_error_mm"], abs=1e-4)
    assert min(compared) == pytest.approx(other["error_mm"], abs=1e-4)
    rounds = page.evaluate("momasPlots.error.data[0]")
    assert rounds[-1] == max(other["moves"], shown["moves"])  # the states' rounds of both runs, joined
    final_joints = page.evaluate("momasPlots.joints.data.slice(7).map((s) => s.filter((v) => v != null).at(-1))")
    assert final_joints == pytest.approx(other["joints_deg"], abs=1e-3)
    page.screenshot(path=str(ARTIFACTS / "web_compare.png"))
    page.select_option("#compare", "")
    assert page.evaluate("[momasPlots.error.series.length, momasPlots.joints.series.length]") == [2, 7]

