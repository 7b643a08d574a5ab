"""`momas run --scenario-file`: the thesis files, a file with everything, bad files."""

import json
from importlib import resources

from dataclasses import replace

import pytest

from conftest import momas_in_process
from momas.api import TaskRequest, result_json, run_task
from momas.scenario_files import load_scenario_file

EVERYTHING = """
target_mm: [-330, -630, 1080]
base: {x_mm: 0, y_mm: 0, theta: 0}
joints_q: [0, 0, 0, 0, 0, 0]
steps: [8, 100, 8]
step_policy: halving
min_steps: [0.001, 0.01, 0.001]
tolerance_mm: 0.01
max_rounds: 400
escapes: 1
seed: 2
faults: {joints: [2], round: 5, silent: true}
"""


def run_json(*args):
    proc = momas_in_process("run", *args, "--json")
    return proc.returncode, (json.loads(proc.stdout) if proc.returncode == 0 else proc.stderr)


def test_the_thesis_files_are_scenario_files():
    for number in (1, 2, 3, 4, 5):
        path = resources.files("momas.scenarios").joinpath(f"scenario{number}.yaml")
        by_file = replace(load_scenario_file(path), compat="thesis", max_rounds=50)
        by_number = TaskRequest(scenario=number, compat="thesis", max_rounds=50)
        assert result_json(run_task(by_file)) == result_json(run_task(by_number))
    _, data = run_json("--scenario-file", str(resources.files("momas.scenarios").joinpath("scenario1.yaml")),
                       "--compat", "thesis")
    assert data["scenario"] == 1 and data["iterations"] == 75


@pytest.mark.slow
def test_a_file_with_everything(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(EVERYTHING)
    code, data = run_json("--scenario-file", str(path))
    assert code == 0, data
    assert data["step_policy"] == "halving" and data["min_steps"] == [0.001, 0.01, 0.001]
    assert data["fault_timing"]["round"] == 5 and data["fault_timing"]["silent"] is True
    assert data["faults"]["joints"] == [2] and data["faults"]["base"] is False
    assert data["faults"]["events"] == [{"part": "joint2", "round": 5, "silent": True, "source": "scheduled"}]
    assert data["faults"]["detected"] == data["fault_timing"]["detected"]
    assert "orientation_error_deg" not in data and data["escapes"]["tried"] <= 1
    assert data["rounds"] <= 400
    # Options given on the command line override the file.
    code, data = run_json("--scenario-file", str(path), "--step-policy", "fuzzy", "--max-rounds", "7")
    assert data["step_policy"] == "fuzzy" and data["rounds"] == 7
    path.write_text(EVERYTHING.replace("step_policy: halving", "step_policy: adaptive"))
    code, data = run_json("--scenario-file", str(path), "--max-rounds", "7")
    assert code == 0 and data["step_policy"] == "adaptive" and data["rounds"] == 7


def test_a_trajectory_file(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("target_mm: [700, 0, 900]\nsteps: [1, 5, 1]\n"
                    "trajectory: {type: line, direction: [0, 1, 0], speed: 1, rounds: 20}\n")
    code, data = run_json("--scenario-file", str(path))
    assert code == 0 and data["status"] == "tracked" and data["tracking"]["rounds"] == 20


@pytest.mark.parametrize("text, key", [
    ("target_mm: [1, 2, 3]\nspeed: 3\n", "speed: unknown key"),
    ("target_mm: [1, 2]\n", "target_mm"),
    ("base: {x_mm: 0}\n", "target_mm: missing"),
    ("target_mm: [-330, -630, 1080]\nfaults: {joints: [3], round: 0}\n", "faults.round"),
    ("target_mm: [-330, -630, 1080]\nfaults: {joint: [3]}\n", "faults.joint"),
    ("target_mm: [-330, -630, 1080]\nstep_policy: bisect\n", "step_policy"),
    ("target_mm: [-330, -630, 1080]\ntrajectory: {type: spiral}\n", "trajectory"),
    ("target_mm: [-330, -630, 1080]\nobstacles: [{circle: {radius_mm: 3}}]\n", "obstacles[0].circle"),
    ("target_mm: [1, 2, 3\n", "not valid YAML"),
    ("scenario: 9\n", "scenario"),
    ("scenario: 2\ntarget_mm: [1, 2, 3]\n", "target_mm: differs from thesis scenario 2's"),
    ("target_mm: [-330, -630, 1080]\nfaults: [3]\n", "faults: must be a mapping with keys"),
    ("target_mm: [-330, -630, 1080]\ntrajectory: {radius: 3}\n", "trajectory: must be a mapping with a type"),
])
def test_bad_files_name_the_key(tmp_path, text, key):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    proc = momas_in_process("run", "--scenario-file", str(path))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and key in proc.stderr and str(path) in proc.stderr


@pytest.mark.slow
def test_options_given_override_the_file_even_at_their_default_values(tmp_path):
    path = tmp_path / "everything.yaml"
    path.write_text(EVERYTHING)
    rc, data = run_json("--scenario-file", str(path), "--steps", "1,5,1", "--step-policy", "fixed",
                        "--tolerance", "1", "--escapes", "0", "--seed", "0", "--max-rounds", "50")
    assert rc == 0, data
    assert data["steps"] == [1.0, 5.0, 1.0] and "step_policy" not in data and "escapes" not in data
    assert data["tolerance_mm"] == 1.0 and data["rounds"] <= 50
    rc, untouched = run_json("--scenario-file", str(path))
    assert rc == 0 and untouched["steps"] == [8.0, 100.0, 8.0] and untouched["step_policy"] == "halving"
