"""The sniffer (issue 22, point 12): a whole run saved as the file of `momas run --sniff` (not only a
window of 50 rounds), arrows to several receivers that stop at the agent filtered, a tooltip kept
inside the window near its bottom."""

from __future__ import annotations

from conftest import momas_in_process
from test_web_e2e import browser, page, server, start_and_select, wait_finished  # noqa: F401 (fixtures)
from test_web_look import normalised
from web_helpers import expect

ROUNDS = 120  # more than the sniffer's window of 50 rounds (thesis scenario 2 runs 810)


def start_thesis_scenario2(page, rounds: int = ROUNDS) -> str:
    page.select_option("select[name=pace]", "")
    page.select_option("select[name=compat]", "thesis")
    page.select_option("#f-scenario", "2")
    page.fill("input[name=max_rounds]", str(rounds))
    task_id = start_and_select(page)
    wait_finished(page)
    return task_id


def show_five_rounds(page) -> None:
    """A task of 5 rounds, its sniffer showing rounds 1-5."""
    start_thesis_scenario2(page, rounds=5)
    page.fill("#sn-first", "1")
    page.fill("#sn-last", "5")
    page.locator("#sn-last").dispatch_event("change")
    expect(page.locator("#sn-source")).to_contain_text("rounds 1–5")


def test_the_whole_run_is_saved_as_momas_run_sniff_writes_it(page, tmp_path, monkeypatch):  # noqa: F811 (the fixture)
    cli_file = tmp_path / "cli.jsonl"
    proc = momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--max-rounds", str(ROUNDS), "--sniff", str(cli_file))
    assert proc.returncode == 0, proc.stderr
    task_id = start_thesis_scenario2(page)
    expect(page.locator("#sn-save-run")).to_have_attribute("aria-disabled", "false")
    with page.expect_download() as saved:
        page.click("#sn-save-run")
    assert saved.value.suggested_filename == f"momas-{task_id}-sniff-rounds-1-{ROUNDS}.jsonl"
    whole = open(saved.value.path()).read()
    assert normalised(whole) == normalised(cli_file.read_text())
    saved_file = tmp_path / "saved.jsonl"
    saved_file.write_text(whole)
    monkeypatch.setenv("MOMAS_MAX_FILE_BYTES", str(64 << 20))  # a file of 120 rounds is over the default 256 KiB
    shown = momas_in_process("sniff", str(saved_file))  # the command line reads it
    assert shown.returncode == 0 and f"--- round {ROUNDS} " in shown.stdout


def test_with_an_agent_filter_a_broadcast_stops_at_that_agent(page):  # noqa: F811
    show_five_rounds(page)
    expect(page.locator("#sniffer g.msg[data-label=INFORM]")).to_have_count(5)  # one a round, to every agent
    page.select_option("#sn-agent", "joint3")
    expect(page.locator("#sniffer g.msg[data-label=INFORM]")).to_have_count(5)
    lifeline_x = page.evaluate("""() => Number([...document.querySelectorAll('#sniffer text')]
        .find((t) => t.textContent === 'joint3').getAttribute('x'))""")
    ends = page.locator("#sniffer g.msg[data-label=INFORM] line").evaluate_all("ls => ls.map((l) => Number(l.getAttribute('x2')))")
    assert ends == [lifeline_x] * 5
    assert page.locator("#sniffer g.msg[data-label=INFORM] circle").count() == 0  # no other receiver marked
    page.select_option("#sn-agent", "")  # all agents: the INFORM goes on to the last lifeline, the base
    base_x = page.evaluate("""() => Number([...document.querySelectorAll('#sniffer text')]
        .find((t) => t.textContent === 'base').getAttribute('x'))""")
    ends = page.locator("#sniffer g.msg[data-label=INFORM] line").evaluate_all("ls => ls.map((l) => Number(l.getAttribute('x2')))")
    assert ends == [base_x] * 5


def test_the_tooltip_near_the_windows_bottom_opens_above_the_pointer(page):  # noqa: F811
    show_five_rounds(page)
    expect(page.locator("#sniffer g.msg[data-label=INFORM]")).to_have_count(5)
    height = page.viewport_size["height"]
    # The pointer on a message 20 px above the window's bottom (wherever the panel is scrolled to).
    page.locator("#sniffer g.msg[data-label=INFORM]").last.dispatch_event(
        "mousemove", {"clientX": 300, "clientY": height - 20, "bubbles": True})
    tooltip = page.locator("#tooltip")
    expect(tooltip).to_be_visible()
    shown = tooltip.bounding_box()
    assert shown["height"] > 60  # the content, several lines
    assert shown["y"] >= 0 and shown["y"] + shown["height"] <= height - 20  # inside the window, above the pointer
    page.locator("#sniffer g.msg[data-label=INFORM]").first.dispatch_event(
        "mousemove", {"clientX": 300, "clientY": 100, "bubbles": True})
    assert tooltip.bounding_box()["y"] > 100  # room below: below the pointer
