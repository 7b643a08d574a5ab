"""The trace as CSV (momas.trace_csv; docs/trace.md): the TSV's cells, comma-separated, read back by
the csv module and by pandas; from `momas run --trace-csv`, `momas.run` and `run_task(outputs=)`;
a path that cannot be written refused before the run, nothing left by a failed one."""

import csv

import pytest

import momas
from conftest import momas_in_process
from momas.api import TaskRequest, run_task
from momas.errors import InvalidInput
from momas.outputs import TraceSink
from momas.trace_csv import TraceCsvSink


def tsv_rows(path):
    return [line.split("\t") for line in path.read_text().splitlines()]


def test_the_csv_trace_has_the_tsv_traces_cells(tmp_path):
    csv_path, tsv_path = tmp_path / "t.csv", tmp_path / "t.tsv"
    momas_in_process("run", "--scenario", "1", "--compat", "thesis", "--trace-csv", str(csv_path),
                     "--trace", str(tsv_path), check=True)
    with open(csv_path, newline="") as file:
        rows = list(csv.reader(file))
    assert rows == tsv_rows(tsv_path) and rows[0][0] == "iteration" and len(rows) > 2


def test_pandas_reads_a_moving_targets_csv_trace(tmp_path):
    import pandas  # the test extra (requirements/all.txt)
    path = tmp_path / "t.csv"
    result = momas.run(scenario=2, trajectory="circle", max_rounds=30, outputs=[TraceCsvSink(path)])
    frame = pandas.read_csv(path)
    assert list(frame.columns[-3:]) == ["X_T", "Y_T", "Z_T"] and len(frame) == len(result.trace)
    assert frame["Error_mm"].iloc[-1] == pytest.approx(result.trace[-1].error_mm)


def test_an_unwritable_path_is_refused_before_the_run_and_a_failed_run_leaves_nothing(tmp_path):
    refused = momas_in_process("run", "--scenario", "1", "--trace-csv", str(tmp_path / "missing" / "t.csv"))
    assert refused.returncode == 2 and "--trace-csv: the folder" in refused.stderr
    # The CSV is opened, then the next sink is refused: the run does not start, the CSV is discarded.
    with pytest.raises(InvalidInput, match="^trace: "):
        run_task(TaskRequest(scenario=1), outputs=[TraceCsvSink(tmp_path / "t.csv"), TraceSink(tmp_path)])
    assert list(tmp_path.iterdir()) == []
