"""Resource limits (docs/limits.md): files read, joints per robot, obstacles per task, web bodies.

The limits are the documented numbers of docs/limits.md: 500 obstacles, 512 joints, request bodies
of 1 MiB (changed here through their option or environment variable), JSON 32 levels deep.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest
import yaml

from conftest import momas_in_process
from web_helpers import client, web_app, web_client  # noqa: F401 (client: a fixture)

# Subprocesses of momas, each a second or two: in `make test`, not in `make test-fast`.
pytestmark = pytest.mark.slow

ROBOTS = Path(__file__).parent / "robots"
DOCUMENTED_MAX_OBSTACLES = 500
DOCUMENTED_MAX_JOINTS = 512
DOCUMENTED_MAX_JSON_DEPTH = 32


def one_line_error(proc, *words: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def padded(text: str, size: int) -> str:
    """`text` (YAML or XML) padded with a trailing comment to `size` characters."""
    comment = "# " if not text.lstrip().startswith("<") else "<!-- "
    end = "" if comment == "# " else " -->"
    return text + comment + "x" * (size - len(text) - len(comment) - len(end)) + end


def test_scenario_file_from_a_device_is_read_up_to_the_limit_only(monkeypatch):
    monkeypatch.setenv("MOMAS_MAX_FILE_BYTES", "4096")
    one_line_error(momas_in_process("run", "--scenario-file", "/dev/zero"), "--scenario-file", "4096", "MOMAS_MAX_FILE_BYTES")


def test_a_scenario_file_over_the_limit_exits_2(monkeypatch, tmp_path):
    path = tmp_path / "long.yaml"
    path.write_text(padded("scenario: 1\nmax_rounds: 0\n", 5000))
    assert momas_in_process("run", "--scenario-file", str(path)).returncode == 0  # under the default limit
    monkeypatch.setenv("MOMAS_MAX_FILE_BYTES", "4096")
    one_line_error(momas_in_process("run", "--scenario-file", str(path)), "--scenario-file", "4096")


@pytest.mark.parametrize("name", ["user_dh_prismatic.yaml", "user_arm.urdf"])
def test_robot_files_over_the_limit_exit_2(monkeypatch, tmp_path, name):
    path = tmp_path / name
    text = (ROBOTS / name).read_text()
    path.write_text(padded(text, len(text) + 5000))
    assert momas_in_process("run", "--robot", str(path), "--target", "100,0,100", "--max-rounds", "0").returncode in (0, 3)
    monkeypatch.setenv("MOMAS_MAX_FILE_BYTES", str(len(text) + 100))
    one_line_error(momas_in_process("run", "--robot", str(path), "--target", "100,0,100"), "--robot", str(len(text) + 100))


def test_a_bad_file_limit_is_named(monkeypatch):
    monkeypatch.setenv("MOMAS_MAX_FILE_BYTES", "lots")
    one_line_error(momas_in_process("run", "--scenario-file", "/dev/zero"), "MOMAS_MAX_FILE_BYTES")


def test_a_robot_with_more_joints_than_the_limit_exits_2(tmp_path):
    rows = [{"name": f"j{k}", "alpha": 0, "a": 1, "d": 0, "theta": "q", "limits": [-90, 90]}
            for k in range(DOCUMENTED_MAX_JOINTS + 1)]
    path = tmp_path / "long_arm.yaml"
    path.write_text(yaml.safe_dump({"name": "long_arm", "base": {"type": "fixed"},
                                    "units": {"length": "mm", "angle": "deg"}, "chain": rows}))
    one_line_error(momas_in_process("run", "--robot", str(path), "--target", "100,0,0"), f"at most {DOCUMENTED_MAX_JOINTS}")
    one_line_error(momas_in_process("run", "--robot", f"synthetic:{DOCUMENTED_MAX_JOINTS + 1}", "--target", "100,0,0"),
                   "--robot", str(DOCUMENTED_MAX_JOINTS))


def test_the_schema_states_the_task_bounds():
    properties = json.loads(momas_in_process("schema", "--json", check=True).stdout)["properties"]
    assert properties["obstacles"]["maxItems"] == DOCUMENTED_MAX_OBSTACLES
    joints = next(s for s in properties["joints_q"]["anyOf"] if s.get("type") == "array")
    assert joints["maxItems"] == DOCUMENTED_MAX_JOINTS
    table = momas_in_process("schema", check=True).stdout
    assert f"at most {DOCUMENTED_MAX_OBSTACLES} items" in table


def test_a_body_over_the_limit_gets_413_naming_the_limit(tmp_path):
    body = json.dumps({"scenario": 1, "max_rounds": 0, "seed": 0, "escapes": 0})
    small, as_json = len(body) - 1, {"content-type": "application/json"}
    with web_client(web_app(tmp_path, max_body_bytes=small)) as limited:
        response = limited.post("/api/tasks", content=body, headers=as_json)
        assert response.status_code == 413 and str(small) in response.json()["detail"]
        chunks = iter([b'{"scenario": 1, ', b'"max_rounds": 0, "seed": 0, "escapes": 0}'])  # no Content-Length
        response = limited.post("/api/tasks", content=chunks, headers=as_json)
        assert response.status_code == 413
        assert limited.get("/api/tasks").json() == []
    with web_client(web_app(tmp_path, max_body_bytes=small + 1)) as enough:
        assert enough.post("/api/tasks", content=body, headers=as_json).status_code == 201


def test_more_obstacles_than_the_limit_get_422_naming_obstacles(client):
    far = {"circle": {"centre_mm": [50_000, 50_000], "radius_mm": 10}}
    response = client.post("/api/tasks", json={"scenario": 1, "obstacles": [far] * (DOCUMENTED_MAX_OBSTACLES + 1)})
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"][:2] == ["body", "obstacles"] and str(DOCUMENTED_MAX_OBSTACLES) in detail["msg"]
    assert client.get("/api/tasks").json() == []


@pytest.mark.parametrize("depth", [DOCUMENTED_MAX_JSON_DEPTH + 1, 10_000])
def test_json_nested_too_deep_gets_422_naming_the_body(client, depth):
    body = '{"scenario": 1, "trajectory_params": ' + "[" * depth + "]" * depth + "}"
    response = client.post("/api/tasks", content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"] == ["body"] and detail["msg"].startswith("body: ")
    assert str(DOCUMENTED_MAX_JSON_DEPTH) in detail["msg"]


def test_json_strings_with_brackets_are_not_nesting(client):
    body = {"scenario": 1, "max_rounds": 0, "robot": "[" * 100}
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 422 and response.json()["detail"][0]["loc"][:2] == ["body", "robot"]


def test_health_answers_while_a_heavy_body_is_validated(client, monkeypatch):
    """The task's validation (here held until /api/health has answered) runs off the event loop."""
    import momas.web.tasks as web_tasks

    health_answered, validating = threading.Event(), threading.Event()
    resolve = web_tasks.resolve

    def held_resolve(request):
        validating.set()
        held_resolve.waited = health_answered.wait(timeout=60)  # False: health could not answer meanwhile
        return resolve(request)

    monkeypatch.setattr(web_tasks, "resolve", held_resolve)
    far = {"circle": {"centre_mm": [50_000, 50_000], "radius_mm": 10}}
    body = {"scenario": 1, "max_rounds": 0, "obstacles": [far] * DOCUMENTED_MAX_OBSTACLES}
    responses = []
    poster = threading.Thread(target=lambda: responses.append(client.post("/api/tasks", json=body)))
    poster.start()
    assert validating.wait(timeout=60)
    assert client.get("/api/health").json() == {"status": "ok"}
    health_answered.set()
    poster.join()
    assert held_resolve.waited, "/api/health did not answer while the body was validated"
    assert responses[0].status_code == 201, responses[0].text


def test_reach_of_a_200_joint_robot_is_computed_and_bounds_sampled_configurations():
    """The bound (computed in seconds; about 100 s before) holds every configuration sampled with the
    reference kinematics (the 4x4 chain, one configuration at a time), and the straight-up pose."""
    import math

    import numpy as np

    from momas.robot.catalog import load_robot
    from momas.robot.workspace import reach_radius_mm, vertical_reach_mm

    model = load_robot("synthetic:200")
    low, high = vertical_reach_mm(model)
    radius = reach_radius_mm(model)
    lows, highs = model.lower_limits, model.upper_limits
    rng = np.random.default_rng(7)
    straight_up = [0.0, math.pi / 2] + [0.0] * (model.n_joints - 2)  # q2 pitches the snake up
    configurations = [straight_up, *rng.uniform(lows, highs, (300, model.n_joints))]
    mount = np.array(model.mount_mm)
    points = np.array([mount + model.fkine(list(q))[:3, 3] for q in configurations])
    assert low <= points[:, 2].min() and points[:, 2].max() <= high
    assert np.linalg.norm(points, axis=1).max() <= radius
    assert high - points[0, 2] < 0.05 * (high - low)  # the bound is close to the true highest point


def test_a_long_run_keeps_two_rows_and_streams_the_same_trace(tmp_path):
    """Without the rows kept (TraceLog keep_all=False) the result's JSON is the same and a TraceFile
    written as the rows come is the same file as write_trace of the whole trace."""
    from momas.api import TaskRequest, resolve, run_task
    from momas.control.trace_log import TraceLog
    from momas.result import result_json
    from momas.trace import TraceFile, write_trace

    rounds = 3000
    # A target 90 m away (inside the input ranges) in tiny fixed footsteps: every round moves.
    request = TaskRequest(target_mm=(9.0e4, 0.0, 1000.0), step_policy="fixed", steps=(1e-4, 0.05, 1e-4),
                          max_rounds=rounds)
    whole = run_task(request)
    task = resolve(request)
    streamed = TraceFile(tmp_path / "streamed.tsv", task)
    bounded = run_task(task, trace=TraceLog(keep_all=False, listeners=[streamed]))
    streamed.commit()
    assert len(whole.trace) == rounds + 1 and len(bounded.trace) == 2  # rows retained: bounded
    assert bounded.moves == whole.moves == rounds
    assert result_json(bounded) == result_json(whole)
    write_trace(whole, tmp_path / "whole.tsv")
    assert (tmp_path / "streamed.tsv").read_bytes() == (tmp_path / "whole.tsv").read_bytes()


def test_the_command_line_trace_is_written_as_the_rows_come(tmp_path):
    path = tmp_path / "t.tsv"
    result = json.loads(momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--trace", str(path), "--json",
                              check=True).stdout)
    lines = path.read_text().splitlines()
    assert len(lines) == result["moves"] + 2 and lines[0].startswith("iteration\t")
