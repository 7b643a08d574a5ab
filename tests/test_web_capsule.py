"""A capsule obstacle in the web page: typed in the form's obstacles field, the floor map draws its
outline, the 3-D view draws it (no page error: the `page` fixture checks), and the run is
`momas run --scenario-file`'s with the same capsule."""

from __future__ import annotations

import json

import yaml

from conftest import ROOT
from test_web_e2e import ARTIFACTS, browser, ended_result, page, pixel_share, server, start_and_select  # noqa: F401
from test_web_floor_map import map_outline_share

TABLE_REACH = ROOT / "src" / "momas" / "scenarios" / "examples" / "table_reach.yaml"
BAR = {"capsule": {"a_mm": [1050, -1000, 300], "b_mm": [1050, 1000, 300], "radius_mm": 100}}
OBSTACLE = (0xB0, 0x7C, 0xF7)  # the obstacles' colour in the 3-D view (scene3d.js OBSTACLE_COLOR), lit


def test_a_capsule_is_drawn_on_the_floor_map_and_in_the_scene(page, tmp_path):  # noqa: F811 (the fixture)
    from web_helpers import cli_json

    page.select_option("#f-example", "table_reach")
    page.fill("#f-obstacles", "[]")
    page.locator("#floor-map").scroll_into_view_if_needed()
    assert map_outline_share(page) == 0
    page.fill("#f-obstacles", json.dumps([BAR]))
    assert map_outline_share(page) > 0.0001  # the bar's outline, 2000 x 200 mm, dashed
    page.select_option("select[name=pace]", "")
    task_id = start_and_select(page)
    result = ended_result(page, task_id)
    scenario = tmp_path / "bar.yaml"
    scenario.write_text(yaml.safe_dump({**yaml.safe_load(TABLE_REACH.read_text()), "obstacles": [BAR]}))
    assert result == cli_json("--scenario-file", str(scenario))
    scene = page.locator("#scene canvas").screenshot()
    (ARTIFACTS / "capsule_scene.png").write_bytes(scene)
    assert pixel_share(scene, OBSTACLE, 120) > 0.001
