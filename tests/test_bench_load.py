"""`momas bench --concurrent-tasks N` and `--find-max-concurrent` (momas.bench_load): a tiny run
of the command for its correctness (never its timings: benchmarks are not tests), and its refusals."""

import json

import pytest

from conftest import momas_in_process
from momas.bench_load import find_max_concurrent


@pytest.mark.spade
@pytest.mark.slow
def test_three_tasks_at_once_are_each_the_direct_result_and_their_round_times_are_reported():
    proc = momas_in_process("bench", "--concurrent-tasks", "3", "--rounds", "12", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["tasks"] == 3 and data["identical_to_direct"] == 3 and data["identical"] is True
    assert data["mismatched_tasks"] == [] and data["degraded"] == 0
    assert data["rounds"] == 3 * 12  # scenarios 2, 3, 4 capped at 12 rounds each
    ms = data["round_ms"]
    assert 0 < ms["p50"] <= ms["p90"] <= ms["p99"] <= ms["max"]
    assert data["rounds_per_s"] > 0 and data["agents"]["where"] == "this process (embedded server)"


@pytest.mark.spade
def test_the_search_for_the_most_concurrent_tasks_stops_at_its_budget():
    data = find_max_concurrent(rounds=4, budget_s=0.001)  # in this process, with its embedded server
    run, = data["runs"]  # the first run starts within the budget; no other after it
    assert run["tasks"] == 1 and data["search_complete"] is False and run["identical_to_direct"] == 1
    assert data["max_concurrent_tasks"] == (1 if run["holds"] else 0)
    assert run["holds"] == (run["round_ms"]["p99"] < data["p99_limit_ms"])


@pytest.mark.parametrize("args, field", [
    (("--concurrent-tasks", "1025"), "--concurrent-tasks: must be an integer in 1..1024, got 1025"),
    (("--concurrent-tasks", "2", "--rounds", "0"), "--rounds: must be an integer in 1..10000, got 0"),
    (("--concurrent-tasks", "2", "--find-max-concurrent"), "--concurrent-tasks: give --concurrent-tasks N or"),
    (("--find-max-concurrent", "--search-budget-s", "nan"), "--search-budget-s: must be a number in (0, 86400] s"),
])
def test_bad_load_options_are_one_line_and_exit_2(args, field):
    proc = momas_in_process("bench", *args)
    assert proc.returncode == 2 and proc.stdout == "", proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert line.startswith(f"momas bench: error: {field}"), line
