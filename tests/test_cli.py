"""The command-line contract: JSON schema, exit codes, bad input, traces."""

import json
import math

import pytest

from conftest import momas_in_process

from momas.acl.message import Performative
from momas.api import run_task
from momas.bench import BENCH_REQUEST

JSON_KEYS = {"scenario", "status", "iterations", "error_mm", "joints_q", "base", "effector_mm",
             "initial_error_mm", "steps", "faults", "runtime", "compat"}


def run_json(*args):
    proc = momas_in_process("run", *args, "--json")
    assert proc.stdout.count("\n") == 1, proc.stdout  # exactly one JSON object
    return proc.returncode, json.loads(proc.stdout)


def test_json_schema():
    code, data = run_json("--scenario", "1", "--broken-joints", "3,4")
    assert code == 0
    assert JSON_KEYS <= set(data)
    assert data["scenario"] == 1 and data["status"] in ("reached", "stalled", "max_iterations")
    assert isinstance(data["iterations"], int)
    assert len(data["joints_q"]) == 6 and all(isinstance(v, float) for v in data["joints_q"])
    assert set(data["base"]) == {"x_mm", "y_mm", "theta", "theta_unit"} and data["base"]["theta_unit"] == "deg"
    assert len(data["effector_mm"]) == 3
    assert data["steps"] == [1, 5, 1]
    assert data["faults"] == {"joints": [3, 4], "base": False, "detected": [],
                              "events": [{"part": f"joint{j}", "round": 0, "silent": False, "source": "start"}
                                         for j in (3, 4)]}
    assert data["lost_agents"] == []
    assert data["runtime"] == "direct" and data["compat"] is None
    assert data["joints_q"][2] == 0.0 and data["joints_q"][3] == 0.0


@pytest.mark.slow
def test_target_form_and_defaults_equal_the_scenario_form():
    _, by_scenario = run_json("--scenario", "1")
    _, by_target = run_json("--target", "-330,-630,1080", "--base", "0,0,0", "--joints", "0,0,0,0,0,0")
    by_scenario.pop("scenario")
    assert by_target.pop("scenario") is None
    assert by_target == by_scenario


def test_max_rounds_zero_reports_the_initial_state(table1):
    code, data = run_json("--scenario", "3", "--max-rounds", "0")
    assert code == 0 and data["status"] == "max_iterations" and data["iterations"] == 0
    assert data["error_mm"] == data["initial_error_mm"] == pytest.approx(table1["scenarios"][2]["initial_distance_mm"], abs=1e-4)
    assert data["joints_q"] == pytest.approx([0, 60, 0, 0, 32, 0])


def test_round_limit():
    code, data = run_json("--scenario", "2", "--step-policy", "fixed", "--max-rounds", "17")
    assert code == 0 and data["status"] == "max_iterations" and data["iterations"] == 17


def test_tolerance_stops_earlier():
    _, loose = run_json("--scenario", "1", "--compat", "thesis", "--tolerance", "50")
    assert loose["status"] == "reached" and loose["error_mm"] < 50 and loose["iterations"] < 75


@pytest.mark.slow
def test_unreachable_exits_3():
    code, data = run_json("--target", "0,0,5000")
    assert code == 3 and data["status"] == "unreachable" and data["iterations"] == 0
    # Below the floor, too.
    assert run_json("--target", "0,0,-10")[0] == 3
    # With a failed base the supervisor does not know: it tries (minimum service).
    code, data = run_json("--target", "3000,0,900", "--broken-base")
    assert code == 0 and data["status"] == "stalled" and data["error_mm"] > 1000


@pytest.mark.parametrize("args, field", [
    (["--scenario", "6"], "--scenario"),
    (["--scenario", "0"], "--scenario"),
    (["--scenario", "x"], "--scenario"),
    (["--target", "1,2"], "--target"),
    (["--target", "nan,0,0"], "--target"),
    (["--target", "a,b,c"], "--target"),
    (["--scenario", "1", "--steps", "1,0,1"], "--steps"),
    (["--scenario", "1", "--steps", "-1,5,1"], "--steps"),
    (["--scenario", "1", "--steps", "1,inf,1"], "--steps"),
    (["--scenario", "1", "--joints", "0,89,0,0,0,0"], "--joints"),
    (["--scenario", "1", "--joints", "0,0,0"], "--joints"),
    (["--scenario", "1", "--broken-joints", "7"], "--broken-joints"),
    (["--scenario", "1", "--broken-joints", "two"], "--broken-joints"),
    (["--scenario", "1", "--tolerance", "0"], "--tolerance"),
    (["--scenario", "1", "--tolerance", "nan"], "--tolerance"),
    (["--scenario", "1", "--max-rounds", "-1"], "--max-rounds"),
    (["--scenario", "1", "--compat", "jade"], "--compat"),
    (["--scenario", "1", "--no-such-option"], "--no-such-option"),
    (["--scenario", "1", "--target", "1,2,3"], "--target"),
    ([], "--scenario"),
])
def test_bad_input_exits_2_with_one_line_naming_the_field(args, field, tmp_path):
    trace = tmp_path / "t.tsv"
    proc = momas_in_process("run", *args, "--trace", str(trace))  # the real command line: the tests below
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], proc.stderr
    assert not trace.exists()


@pytest.mark.slow
def test_joint_limits_depend_on_the_mode():
    # Joint 2 may start at 88 deg in normal mode but not in thesis-compatible mode (max 87).
    assert momas_in_process("run", "--scenario", "1", "--joints", "0,88,0,0,0,0", "--max-rounds", "0").returncode == 0
    proc = momas_in_process("run", "--scenario", "1", "--joints", "0,88,0,0,0,0", "--compat", "thesis")
    assert proc.returncode == 2 and "[-24, 87]" in proc.stderr


def test_trace_file(tmp_path, table1):
    trace = tmp_path / "run.tsv"
    _, data = run_json("--scenario", "2", "--step-policy", "fixed", "--trace", str(trace))  # one agent a move
    lines = trace.read_text().splitlines()
    assert lines[0].split("\t") == ["iteration", "Q1", "Q2", "Q3", "Q4", "Q5", "Q6", "X_Base", "Y_Base",
                                    "Theta_Base", "X_E", "Y_E", "Z_E", "Error_mm"]
    rows = [[float(v) for v in line.split("\t")] for line in lines[1:]]
    assert [int(r[0]) for r in rows] == list(range(len(rows)))
    assert len(rows) == data["moves"] + 1
    assert rows[0][-1] == pytest.approx(table1["scenarios"][1]["initial_distance_mm"], abs=1e-4)
    assert rows[-1][-1] == data["error_mm"]
    assert rows[-1][1:7] == data["joints_q"]
    # Each row differs from the previous in exactly one agent's coordinates.
    for before, after in zip(rows, rows[1:]):
        changed = [i for i in range(1, 10) if before[i] != after[i]]
        assert changed and (len(changed) == 1 or set(changed) <= {7, 8, 9})
        assert after[-1] < before[-1]


def test_trace_is_not_left_half_written(tmp_path):
    target = tmp_path / "missing" / "t.tsv"
    proc = momas_in_process("run", "--scenario", "1", "--trace", str(target))
    assert proc.returncode == 2 and "--trace" in proc.stderr
    assert not target.parent.exists()
    assert list(tmp_path.iterdir()) == []


def test_human_summary():
    proc = momas_in_process("run", "--scenario", "1", "--compat", "thesis")
    assert proc.returncode == 0
    assert "reached after 75 iterations" in proc.stdout and "0.7374 mm" in proc.stdout


def test_bench_json():
    proc = momas_in_process("bench", "--json", "--repeats", "2")
    assert proc.returncode == 0
    data = json.loads(proc.stdout)
    assert data["rounds"] == 810 and data["rounds_per_s"] > 0
    assert math.isclose(data["rounds_per_s"], data["rounds"] / data["best_s"])
    # FIPA Contract-Net, from the contractors' answers of the benchmark task: per round an INFORM to
    # the 7 contractors and their 7 answers; per accepted round (every round but the last, which
    # stalls) an ACCEPT to the winner and one REJECT delivery per other proposer; the round-1 CFP and
    # the End to the 7.
    proposers: dict[int, int] = {}

    def count(message):
        if message.performative is Performative.PROPOSE:
            proposers[message.content["round"]] = proposers.get(message.content["round"], 0) + 1

    result = run_task(BENCH_REQUEST, observer=count)
    assert result.status == "stalled" and result.moves == result.rounds - 1 == 809
    rejected = sum(proposers[r] - 1 for r in range(1, result.rounds))
    assert rejected < 6 * 809  # some contractors refuse: fewer than the n-1 others of every round
    assert data["deliveries"] == 810 * (7 + 7) + 809 * 1 + rejected + 7 + 7
    assert data["messages"] == 810 * (1 + 7) + 809 + sum(proposers[r] > 1 for r in range(1, 810)) + 1 + 1


def test_unreachable_summary_names_the_reachable_band():
    proc = momas_in_process("run", "--target", "0,0,5000")
    assert proc.returncode == 3
    assert "the target is at 5000 mm" in proc.stdout and "spans [" in proc.stdout
