"""A web task's motion outputs (issue 22 point 11; momas.web.task_outputs): a task body asks for a
timed trajectory, a ROS 2 bag and the robot backend; once ended, they download as the files `momas
run --timed-trajectory/--rosbag` writes for the same task (the bag read back with rosbags); bad values
are refused (422 naming the field); the page offers the links once the task has ended."""

from __future__ import annotations

import io
import json
import zipfile
from urllib.parse import urljoin

import pytest

from conftest import momas_in_process
from test_output_sinks import CLI_TASK, bag_contents
from test_web_e2e import browser, page, server, start_and_select, wait_finished  # noqa: F401 (fixtures)
from web_helpers import client, expect, wait_done  # noqa: F401 (client: a fixture)

BODY = {"scenario": 2, "max_rounds": 60, "steps": [3, 20, 3]}


def test_a_web_tasks_timed_trajectory_and_bag_are_the_command_lines(client, tmp_path):
    done = momas_in_process("run", *CLI_TASK, "--json", "--timed-trajectory", str(tmp_path / "t.json"),
                            "--sample-hz", "50", "--rosbag", str(tmp_path / "bag"))
    assert done.returncode == 0, done.stderr
    task_id = client.post("/api/tasks", json={**BODY, "timed_trajectory": True, "sample_hz": 50, "rosbag": True}).json()["id"]
    result = wait_done(client, task_id)["result"]
    timed = client.get(f"/api/tasks/{task_id}/outputs/timed-trajectory.json")
    assert timed.status_code == 200 and timed.headers["content-type"] == "application/json"
    assert timed.headers["content-disposition"] == \
        f'attachment; filename="momas-scenario2-normal-reached-timed-trajectory-{task_id}.json"'
    assert timed.content == (tmp_path / "t.json").read_bytes()
    bag = client.get(f"/api/tasks/{task_id}/outputs/rosbag.zip")
    assert bag.status_code == 200 and bag.headers["content-type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(bag.content)) as archive:
        archive.extractall(tmp_path / "web")
    (folder,) = (tmp_path / "web").iterdir()
    assert bag_contents(folder) == bag_contents(tmp_path / "bag")
    cli = json.loads(done.stdout)
    assert result["timed_trajectory"]["path"] == f"/api/tasks/{task_id}/outputs/timed-trajectory.json"
    assert result["rosbag"]["path"] == f"/api/tasks/{task_id}/outputs/rosbag.zip"
    for data in (result, cli):
        for key in ("timed_trajectory", "rosbag"):
            data[key].pop("path")
    assert result == cli  # the result JSON has them, as `momas run --json` does


def test_the_outputs_are_deleted_with_the_task(client):
    task_id = client.post("/api/tasks", json={**BODY, "timed_trajectory": True, "rosbag": True}).json()["id"]
    wait_done(client, task_id)
    assert client.get(f"/api/tasks/{task_id}/outputs/rosbag.zip").status_code == 200
    assert client.delete(f"/api/tasks/{task_id}").status_code in (200, 204)
    assert client.get(f"/api/tasks/{task_id}/outputs/rosbag.zip").status_code == 410


@pytest.mark.parametrize("fields, field, message", [
    ({"sample_hz": 50}, "sample_hz", "sample_hz: only with"),
    ({"timed_trajectory": True, "sample_hz": 0}, "sample_hz", "sample_hz: must be a finite number in 1.0..1000.0"),
    ({"timed_trajectory": True, "sample_hz": 1e6}, "sample_hz", "sample_hz: must be a finite number in 1.0..1000.0"),
    ({"timed_trajectory": True, "sample_hz": "50"}, "sample_hz", "sample_hz: must be a finite number"),
    ({"timed_trajectory": 1}, "timed_trajectory", "timed_trajectory: must be true or false"),
    ({"rosbag": "yes"}, "rosbag", "rosbag: must be true or false"),
    ({"robot_backend": "gazebo"}, "robot_backend", "robot_backend: must be one of kinematic, mujoco, pybullet"),
])
def test_bad_output_fields_are_refused_naming_the_field(client, fields, field, message):
    response = client.post("/api/tasks", json={**BODY, **fields})
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["loc"][:2] == ["body", field] and error["msg"].startswith(message)
    assert client.get("/api/tasks").json() == []  # nothing started


def test_an_output_not_asked_for_or_unknown_is_404(client):
    task_id = client.post("/api/tasks", json=BODY).json()["id"]
    assert "timed_trajectory" not in wait_done(client, task_id)["result"]
    assert client.get(f"/api/tasks/{task_id}/outputs/timed-trajectory.json").status_code == 404
    assert client.get(f"/api/tasks/{task_id}/outputs/trace.tsv").status_code == 404
    running = client.post("/api/tasks", json={**BODY, "rosbag": True, "pace_rounds_per_s": 10}).json()["id"]
    assert client.get(f"/api/tasks/{running}/outputs/rosbag.zip").status_code == 409  # not ended
    client.post(f"/api/tasks/{running}/stop")
    wait_done(client, running)


def test_the_mujoco_backend_executes_the_timed_trajectory(client):
    pytest.importorskip("mujoco")
    task_id = client.post("/api/tasks", json={**BODY, "robot_backend": "mujoco", "timed_trajectory": True}).json()["id"]
    status = wait_done(client, task_id)
    assert status["state"] == "done", status["error"]
    result = status["result"]
    assert result["robot_backend"] == "mujoco" and result["simulator"] is not None
    error = result["timed_trajectory"]["execution"]["tracking_error_mm"]
    assert 0 <= error["rms"] <= error["max"]


def test_the_page_offers_the_outputs_once_the_task_has_ended(page):  # noqa: F811 (the fixture)
    page.select_option("#f-scenario", "2")
    page.check("input[name=paused]")  # held before round 1: running until resumed, whatever the machine's speed
    page.locator("#beyond summary").click()
    page.check("input[name=timed_trajectory]")
    page.check("input[name=rosbag]")
    page.fill("input[name=sample_hz]", "20")
    task_id = start_and_select(page)
    expect(page.locator("#sel-metrics")).to_contain_text("paused")
    for selector in ("#dl-timed", "#dl-bag"):  # shown while it runs, not yet a link
        expect(page.locator(selector)).to_be_visible()
        expect(page.locator(selector)).to_have_attribute("aria-disabled", "true")
    expect(page.locator("#pause")).to_have_text("▶ Resume")
    page.click("#pause")
    wait_finished(page)
    for selector, name in (("#dl-timed", "timed-trajectory.json"), ("#dl-bag", "rosbag.zip")):
        link = page.locator(selector)
        expect(link).to_have_attribute("href", f"/api/tasks/{task_id}/outputs/{name}")
        expect(link).to_have_attribute("aria-disabled", "false")
        response = page.request.get(urljoin(page.url, link.get_attribute("href")))
        assert response.ok and len(response.body()) > 0
    timed = page.request.get(urljoin(page.url, f"/api/tasks/{task_id}/outputs/timed-trajectory.json")).json()
    assert timed["t_s"][1] - timed["t_s"][0] == pytest.approx(1 / 20)  # the rate asked for
    page.select_option("#f-scenario", "1")
    page.uncheck("input[name=paused]")
    page.uncheck("input[name=timed_trajectory]")
    page.uncheck("input[name=rosbag]")
    page.fill("input[name=sample_hz]", "")
    start_and_select(page)
    wait_finished(page)
    expect(page.locator("#dl-timed")).to_be_hidden()  # a task that did not ask for them offers none
    expect(page.locator("#dl-bag")).to_be_hidden()
