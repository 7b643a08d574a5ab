"""POST /api/sweeps with `vary`: refused as `momas sweep --vary` refuses it (the same line after the
field), the web's cap on rounds kept, and run as the same --vary options."""

from __future__ import annotations

import pytest

from conftest import momas_in_process
from momas.experiments.sweep_options import sweep_argv
from momas.limits import MAX_WEB_ROUNDS
from web_helpers import web_app, web_client


@pytest.mark.parametrize(("vary", "cli"), [
    ({"tolerance_mm": [1.0, -1.0]}, "tolerance_mm=1,-1"),
    ({"scenario": [9]}, "scenario=9"),
    ({"broken_joints": [[7]]}, "broken_joints=7"),
    ({"step_policy": ["sideways"]}, "step_policy=sideways"),
    ({"bogus": [1]}, "bogus=1"),
    ({"seed": list(range(100)), "escapes": [0, 1, 2]}, f"seed={','.join(map(str, range(100)))}"),
])
def test_the_page_refuses_what_the_command_line_refuses(vary, cli, tmp_path):
    argv = ["--vary", cli] + (["--vary", "escapes=0,1,2"] if "escapes" in vary else [])
    line = momas_in_process("sweep", "--out", str(tmp_path / "x"), *argv).stderr.strip()
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={"vary": vary})
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    field = error["loc"][1:]
    assert field[0] == "vary"
    cli_field = "--vary" + "".join(f" {part}" for part in field[1:])
    assert line == f"momas sweep: error: {cli_field}: " + error["msg"].split(": ", 1)[1]


@pytest.mark.parametrize("vary", [{"seed": [{"a": 1}]}, {"steps": [[{"a": 1}, 1, 1]]}, {"seed": []}, {"seed": 3}])
def test_a_malformed_vary_is_a_422(vary, tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={"vary": vary})
    assert response.status_code == 422 and response.json()["detail"][0]["loc"][:2] == ["body", "vary"]


def test_the_page_keeps_its_cap_on_rounds(tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={"vary": {"max_rounds": [100, MAX_WEB_ROUNDS + 1]}})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "vary", "max_rounds"]
    assert f"0..{MAX_WEB_ROUNDS}" in response.json()["detail"][0]["msg"]


def test_the_page_and_the_axis_option_together_are_refused(tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={"scenarios": [1], "vary": {"scenario": [2]}})
    assert response.status_code == 422 and "give either --scenarios or --vary scenario" in response.text


def test_vary_runs_as_the_command_lines_options():
    assert sweep_argv({"vary": {"broken_joints": [[], [3, 4]], "tolerance_mm": [1, 0.5]}, "scenarios": [1]}) == [
        "--vary", "broken_joints=none,3:4", "--vary", "tolerance_mm=1,0.5", "--scenarios", "1"]
