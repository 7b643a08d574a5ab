"""`momas bench --dof`: the scaling report's shape (timings are never asserted)."""

import json

import pytest

from conftest import momas_in_process


@pytest.mark.slow
def test_bench_dof_json():
    proc = momas_in_process("bench", "--dof", "3,6", "--repeats", "1", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert [row["joints"] for row in data["dof"]] == [3, 6]
    for row in data["dof"]:
        assert row["agents"] == row["joints"] + 2 and row["rounds"] > 0
        assert row["rounds_per_s"] > 0 and row["time_to_target_s"] > 0
        assert row["status"] in ("reached", "stalled", "max_iterations")
    assert isinstance(data["round_cost_exponent"], float)
    assert momas_in_process("bench", "--dof", "0").returncode == 2
