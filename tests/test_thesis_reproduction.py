"""`momas run --compat thesis` reproduces the published Annex B trace row by row."""

import json

import pytest

from conftest import momas_in_process, read_published_trace


def test_annex_b_trace_is_reproduced(tmp_path, annex_b):
    trace = tmp_path / "t.tsv"
    run = momas_in_process("run", "--scenario", "1", "--compat", "thesis", "--trace", str(trace), "--json", check=True)
    result = json.loads(run.stdout)
    assert result["status"] == "reached"
    assert result["iterations"] == 75
    assert result["error_mm"] == pytest.approx(0.7374, abs=1e-4)

    header, published = annex_b
    mine_header, mine = read_published_trace(trace)
    assert mine_header == header
    assert len(mine) == 76 and mine[-1][0] == "75"
    by_iteration = {row[0]: row for row in mine}
    for row in published:
        ours = by_iteration[row[0]]
        # Textually identical (the thesis's 4-decimal printing) ...
        assert ours == row, f"iteration {row[0]}"
        # ... and numerically within 1e-3 of the published values.
        assert all(abs(float(a) - float(b)) <= 1e-3 for a, b in zip(ours, row))


def test_published_iteration_counts_of_the_thesis_runs():
    # Scenario 2 with the retained steps runs 810 Contract-Net rounds in the original program,
    # the last one finding no improving move (docs/spec.md section 8; the benchmark figure).
    result = json.loads(momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--json", check=True).stdout)
    assert result["status"] == "stalled"
    assert result["iterations"] == 810
    assert result["rounds"] == result["moves"] + 1


def test_normal_mode_differs_from_the_original_heading_unit():
    thesis = json.loads(momas_in_process("run", "--scenario", "1", "--compat", "thesis", "--json", check=True).stdout)
    normal = json.loads(momas_in_process("run", "--scenario", "1", "--json", check=True).stdout)
    assert thesis["base"]["theta_unit"] == "thesis" and normal["base"]["theta_unit"] == "deg"
    assert normal["iterations"] != thesis["iterations"]
