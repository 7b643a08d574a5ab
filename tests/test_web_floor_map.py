"""3-D obstacles in the form (issue 22, point 11): the floor map draws the obstacles in space (the
table of table_reach: a box) by their outline, and the form has a field for clearance_mm, filled
from a scenario file, so that the run is `momas run --scenario-file`'s."""

from __future__ import annotations


from conftest import ROOT
from test_web_e2e import ARTIFACTS, browser, ended_result, page, pixel_share, server, start_and_select  # noqa: F401
from web_helpers import cli_json, expect

TABLE_REACH = ROOT / "src" / "momas" / "scenarios" / "examples" / "table_reach.yaml"
OUTLINE = (0xE2, 0xD1, 0xFF)  # the dashed outline of an obstacle in space (floormap.js)


def map_outline_share(page) -> float:
    return pixel_share(page.locator("#floor-map").screenshot(), OUTLINE, 40)



def test_the_floor_map_draws_a_table_and_the_clearance_is_the_files(page):  # noqa: F811 (the fixture)
    page.select_option("#f-example", "blocked_path")  # a pillar on the floor: no obstacle in space
    page.locator("#floor-map").scroll_into_view_if_needed()
    assert map_outline_share(page) == 0
    page.select_option("#f-example", "table_reach")
    assert page.locator("input[name=clearance_mm]").input_value() == "20"  # the file's clearance_mm
    page.locator("#floor-map").scroll_into_view_if_needed()
    assert map_outline_share(page) > 0.0005  # the table's outline, 500 x 1000 mm, dashed
    page.locator("#floor-map").screenshot(path=str(ARTIFACTS / "floor_map_table.png"))
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    assert ended_result(page, task_id) == cli_json("--scenario-file", str(TABLE_REACH))


def test_the_clearance_field_is_sent(page):  # noqa: F811
    page.select_option("#f-example", "table_reach")
    page.fill("input[name=clearance_mm]", "5")
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    result = ended_result(page, task_id)
    assert result["clearance_mm"] == 5
    assert result == cli_json("--scenario-file", str(TABLE_REACH), "--clearance-mm", "5")
    page.fill("input[name=clearance_mm]", "1001")  # the schema's range: 0..1000 mm
    page.click("#start")
    expect(page.locator("#form-error")).to_contain_text("clearance_mm")
