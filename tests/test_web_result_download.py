"""The result of a finished task as a download: the JSON of `momas run --json`, named for the task."""

from __future__ import annotations

import pytest

from web_helpers import cli_json, client, wait_done  # noqa: F401 (client: a fixture)


@pytest.mark.slow  # the command line's run, in a subprocess
def test_the_result_download_is_the_command_lines_json(client):
    task_id = client.post("/api/tasks", json={"scenario": 1, "compat": "thesis"}).json()["id"]
    wait_done(client, task_id)
    response = client.get(f"/api/tasks/{task_id}/result.json")
    assert response.status_code == 200 and response.headers["content-type"] == "application/json"
    assert response.headers["content-disposition"] == \
        f'attachment; filename="momas-scenario1-thesis-reached-result-{task_id}.json"'
    assert response.json() == cli_json("--scenario", "1", "--compat", "thesis")


def test_a_running_task_has_no_result_to_download(client):
    task_id = client.post("/api/tasks", json={"scenario": 2, "pace_rounds_per_s": 10}).json()["id"]
    assert client.get(f"/api/tasks/{task_id}/result.json").status_code == 409
    client.post(f"/api/tasks/{task_id}/stop")
    wait_done(client, task_id)
