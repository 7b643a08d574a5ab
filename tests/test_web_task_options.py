"""The web API's task options beyond the thesis and the robot: same names and results as `momas run`."""

from __future__ import annotations

import pytest
from web_helpers import cli_json, client, wait_done  # noqa: F401 (client: a fixture)


def run(client, **body) -> dict:
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 201, response.text
    status = wait_done(client, response.json()["id"])
    assert status["state"] == "done", status
    return status


@pytest.mark.slow
@pytest.mark.parametrize("policy", ["halving", "adaptive"])
def test_adaptive_footsteps_equal_the_command_line(client, policy):
    status = run(client, scenario=1, step_policy=policy)
    assert status["result"]["step_policy"] == policy
    assert status["result"] == cli_json("--scenario", "1", "--step-policy", policy)


@pytest.mark.slow
def test_policy_escapes_timed_silent_fault_and_orientation_equal_the_command_line(client):
    status = run(client, scenario=1, step_policy="halving", min_steps=[0.01, 0.1, 0.01], escapes=2, seed=3,
                 broken_joints=[3], fault_round=20, silent_fault=True, target_orientation_deg=[0, 90, 0],
                 orientation_weight_mm_per_deg=2)
    result = status["result"]
    assert result["fault_timing"]["silent"] and result["fault_timing"]["round"] == 20
    assert result["target_orientation_deg"] == [0, 90, 0] and result["escapes"]["tried"] == 2
    assert result == cli_json("--scenario", "1", "--step-policy", "halving", "--min-steps", "0.01,0.1,0.01",
                              "--escapes", "2", "--seed", "3", "--broken-joints", "3", "--fault-round", "20",
                              "--silent-fault", "--target-orientation", "0,90,0", "--orientation-weight", "2")


@pytest.mark.slow
def test_moving_target_equals_the_command_line(client):
    status = run(client, target=[-330, -630, 1080], trajectory="circle",
                 trajectory_params={"radius": 100, "rounds": 60, "centre": [-330, -630, 980]})
    assert status["result"]["tracking"]["rounds"] == 60
    assert status["result"] == cli_json("--target", "-330,-630,1080", "--trajectory", "circle",
                                        "--trajectory-params", "radius=100", "rounds=60", "centre=-330,-630,980")


@pytest.mark.slow
def test_planar3_result_and_3d_states_are_those_of_the_planar_robot(client):
    status = run(client, scenario=1, robot="planar3", step_policy="halving")
    assert status["result"]["robot"] == "planar3" and len(status["result"]["joints_q"]) == 3
    assert status["result"] == cli_json("--scenario", "1", "--robot", "planar3", "--step-policy", "halving")
    geometry = client.get("/api/robot", params={"name": "planar3"}).json()
    assert [j["name"] for j in geometry["joints"]] == ["shoulder", "elbow", "wrist"]
    assert geometry["joints"][0] == {"name": "shoulder", "unit": "deg", "min": -90, "max": 180}
    rows = client.get(f"/api/tasks/{status['id']}/trajectory").json()
    # Each state: R_M, then one point per chain frame of planar3 (the last is the effector).
    assert {len(points) for points in rows["points_mm"]} == {len(geometry["frames"]) + 1}
    assert rows["effector_mm"][-1] == pytest.approx(status["result"]["effector_mm"], abs=1e-3)
    assert rows["points_mm"][-1][-1] == pytest.approx(status["result"]["effector_mm"], abs=0.1)


def test_robot_list_names_the_built_ins(client):
    names = [r["name"] for r in client.get("/api/robots").json()]
    assert names == ["robuter_ulm", "planar3", "kuka_iiwa14"]
    assert client.get("/api/robot", params={"name": "../robots/planar3.yaml"}).status_code == 404


@pytest.mark.parametrize(("body", "field"), [
    ({"scenario": 1, "step_policy": "bisect"}, "step_policy"),
    ({"scenario": 1, "step_policy": "halving", "min_steps": [2, 0.1, 0.1]}, "min_steps"),
    ({"scenario": 1, "escapes": -1}, "escapes"),
    ({"scenario": 1, "fault_round": 10}, "fault_round"),
    ({"scenario": 1, "broken_joints": [2], "fault_round": 0}, "fault_round"),
    ({"scenario": 1, "target_orientation_deg": [0, 90]}, "target_orientation_deg"),
    ({"scenario": 1, "target_orientation_deg": [0, 90, 0], "orientation_weight_mm_per_deg": 0},
     "orientation_weight_mm_per_deg"),
    ({"scenario": 1, "trajectory": "spiral"}, "trajectory"),
    ({"scenario": 1, "trajectory_params": {"radius": 100}}, "trajectory_params"),
    ({"scenario": 1, "trajectory": "circle", "trajectory_params": {"radius": -1}}, "trajectory_params"),
    ({"scenario": 1, "robot": "/etc/passwd"}, "robot"),
    ({"scenario": 3, "robot": "planar3"}, "joints_q"),
    ({"scenario": 1, "robot": "planar3", "broken_joints": [4]}, "broken_joints"),
])
def test_bad_options_are_422_naming_the_field(client, body, field):
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 422, response.text
    detail = response.json()["detail"][0]
    assert detail["loc"] == ["body", field] and detail["msg"].startswith(f"{field}: ")
    assert client.get("/api/tasks").json() == []  # nothing started
