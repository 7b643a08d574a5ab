"""One word for one thing (issue 22, point 10): what the page calls a round and a move is what the
JSON of `momas run --json` calls them (docs/cli.md: `rounds`, `moves`; `iterations` is the moves in
normal mode, the rounds in thesis mode), on the header, the card, the slider and the console."""

from __future__ import annotations

import re

from conftest import ROOT
from test_web_e2e import browser, ended_result, page, server, start_and_select  # noqa: F401 (fixtures)
from web_helpers import cli_json, expect

BLOCKED_PATH = ROOT / "src" / "momas" / "scenarios" / "examples" / "blocked_path.yaml"



def counts_shown(page, task_id: str) -> tuple[str, str, int]:
    """The header's metrics, the card's line, the slider's last round."""
    return (page.locator("#sel-metrics").inner_text(), page.locator(f".task-card[data-task='{task_id}'] .line").inner_text(),
            page.evaluate("Number(document.querySelector('#slider').max)"))


def test_a_normal_run_says_its_rounds_and_its_moves_as_the_json_does(page):  # noqa: F811 (the fixture)
    page.select_option("#f-example", "blocked_path")
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    result = ended_result(page, task_id)
    assert result == cli_json("--scenario-file", str(BLOCKED_PATH))
    assert result["rounds"] > result["moves"] == result["iterations"]  # normal mode: iterations are the moves
    words = f"round {result['rounds']} · {result['moves']} moves"
    expect(page.locator("#sel-metrics")).to_contain_text(words)
    header, card, last_round = counts_shown(page, task_id)
    assert header.startswith(words) and card.startswith(words) and last_round == result["rounds"]
    assert f"after {result['moves']} moves" in page.locator("#summary").inner_text()


def test_a_thesis_run_says_its_rounds_and_its_moves_as_the_json_does(page):  # noqa: F811
    page.select_option("#f-scenario", "2")
    page.select_option("select[name=compat]", "thesis")
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    result = ended_result(page, task_id)
    assert result == cli_json("--scenario", "2", "--compat", "thesis")
    assert result["iterations"] == result["rounds"] == result["moves"] + 1  # thesis mode: iterations are the rounds
    words = f"round {result['rounds']} · {result['moves']} moves"
    expect(page.locator("#sel-metrics")).to_contain_text(words)
    header, card, last_round = counts_shown(page, task_id)
    assert header.startswith(words) and card.startswith(words) and last_round == result["rounds"]


def test_the_console_names_the_round_a_paused_task_is_held_at(page):  # noqa: F811
    page.select_option("#f-scenario", "2")
    page.select_option("select[name=compat]", "")
    page.select_option("select[name=pace]", "10")
    page.locator("#beyond").evaluate("d => { d.open = true; }")
    page.select_option("select[name=step_policy]", "fixed")  # a long run: composed ends it in a few rounds
    task_id = start_and_select(page)
    expect(page.locator("#sel-metrics")).to_contain_text("round 3")
    page.click("#pause")
    expect(page.locator("#sel-metrics")).to_contain_text("paused")
    held = int(re.match(r"round (\d+)", page.locator("#sel-metrics").inner_text()).group(1))
    card = page.locator(f".task-card[data-task='{task_id}'] .console")
    expect(card).to_contain_text(f"round {held}: paused")
    page.click("#step")
    expect(page.locator("#sel-metrics")).to_contain_text(f"round {held + 1} ")
    expect(card).to_contain_text(f"round {held + 1}: paused")
    lines = card.inner_text().splitlines()
    assert [line for line in lines if line.endswith("(held when the next round opens)")][-1].startswith(f"round {held - 1}:")
    page.click("#stop")
    result = ended_result(page, task_id)
    assert result["status"] == "stopped" and result["rounds"] == held + 1
