"""`momas sweep --vary FIELD=V1,V2,...`: the product of the varied fields' values, each row that of
`momas run --json` with the same field values, bad fields and values refused as `momas run` refuses
them (naming `--vary FIELD`), the bound on the number of runs, resume."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from conftest import momas_in_process
from momas.experiments.sweep import SweepSettings, plan_sweep
from momas.experiments.vary import check_vary
from momas.limits import MAX_SWEEP_RUNS
from sweep_helpers import read_csv

POLICIES = ("fixed", "halving")
TOLERANCES_MM = ("1", "0.5")
VARY = ("--scenarios", "2", "--faults", "none,joints34", "--steps-set", "5", "--max-rounds", "300",
        "--vary", f"step_policy={','.join(POLICIES)}", "--vary", f"tolerance_mm={','.join(TOLERANCES_MM)}",
        "--no-progress")
VARY_RUNS = 2 * 2 * 2  # fault cases x step policies x tolerances (one target, one step triple)


@pytest.fixture(scope="module")
def vary_sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("vary") / "sweep"
    proc = momas_in_process("sweep", "--out", str(out), *VARY, "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    return out


def test_the_runs_are_the_product_of_the_varied_values(vary_sweep):
    rows = read_csv(vary_sweep / "results.csv")
    assert len(rows) == VARY_RUNS
    combos = [(r["fault"], r["step_policy"], r["tolerance_mm"]) for r in rows]
    assert sorted(combos) == sorted(itertools.product(("none", "joints34"), POLICIES, ("1.0", "0.5")))
    assert len({r["run_id"] for r in rows}) == VARY_RUNS
    assert json.loads((vary_sweep / "sweep.json").read_text())["varied"] == ["step_policy", "tolerance_mm"]


@pytest.mark.parametrize("policy", POLICIES)
@pytest.mark.parametrize("tolerance", TOLERANCES_MM)
def test_a_varied_row_equals_momas_run_with_the_same_fields(vary_sweep, policy, tolerance, tmp_path):
    row = next(r for r in read_csv(vary_sweep / "results.csv") if r["fault"] == "joints34"
               and r["step_policy"] == policy and float(r["tolerance_mm"]) == float(tolerance))
    trace = tmp_path / "run.tsv"
    proc = momas_in_process("run", "--scenario", "2", "--steps", "5,5,5", "--broken-joints", "3,4", "--max-rounds", "300",
                 "--step-policy", policy, "--tolerance", tolerance, "--json", "--trace", str(trace))
    data = json.loads(proc.stdout)
    assert (row["status"], int(row["iterations"]), float(row["error_mm"])) == (
        data["status"], data["iterations"], data["error_mm"])
    assert [float(row[f"q{k}"]) for k in range(1, len(data["joints_q"]) + 1)] == data["joints_q"]
    assert (vary_sweep / "traces" / f"{row['run_id']}.tsv").read_text() == trace.read_text()


def test_resume_into_the_same_folder_runs_nothing_again(vary_sweep):
    before = (vary_sweep / "results.csv").read_text()
    proc = momas_in_process("sweep", "--out", str(vary_sweep), *VARY, "--jobs", "1")
    assert proc.returncode == 0 and f"{VARY_RUNS} already done, 0 run now" in proc.stdout, proc.stdout
    assert (vary_sweep / "results.csv").read_text() == before


def test_vary_scenario_and_steps_are_the_sweeps_own_axes(tmp_path):
    """`--vary scenario=1,4 --vary steps=...` plans the runs of `--scenarios 1,4 --steps-set 1,5`."""
    triples = ",".join(":".join(t) for t in itertools.product("15", repeat=3))
    proc = momas_in_process("sweep", "--out", str(tmp_path / "x"), "--vary", "scenario=1,4", "--vary",
                            f"steps={triples}", "--vary", "scenario=2")
    assert proc.returncode == 2 and "--vary scenario: given twice" in proc.stderr
    varied = check_vary([("scenario", (1, 4)), ("steps", tuple(tuple(float(c) for c in t)
                                                               for t in itertools.product("15", repeat=3)))])
    by_vary = plan_sweep(SweepSettings(compat="thesis", vary=varied))
    by_options = plan_sweep(SweepSettings(compat="thesis"), (1, 5), (1, 4))
    assert by_vary.runs == by_options.runs and by_vary.columns == by_options.columns


@pytest.mark.parametrize(("vary", "run_option"), [
    ("tolerance_mm=1,-1", ("--tolerance", "-1")),
    ("scenario=2,9", ("--scenario", "9")),
    ("fault_round=0", ("--fault-round", "0")),
])
def test_a_bad_value_is_refused_as_momas_run_refuses_it(vary, run_option, tmp_path):
    """The same line as `momas run` gives for the value, --vary FIELD in place of the run's option."""
    field, option = vary.partition("=")[0], run_option[0]
    proc = momas_in_process("sweep", "--out", str(tmp_path / "x"), "--vary", vary)
    where = () if option == "--scenario" else ("--scenario", "1")
    run = momas_in_process("run", *where, *run_option)
    assert proc.returncode == run.returncode == 2
    assert proc.stderr.removeprefix(f"momas sweep: error: --vary {field}: ") == (
        run.stderr.removeprefix(f"momas run: error: {option}: "))
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(("vary", "names"), [
    ("bogus=1", "--vary: unknown field 'bogus'"),
    ("robot=planar3", "--vary: unknown field 'robot'"),
    ("tolerance_mm", "--vary: expected FIELD=V1,V2,..."),
    ("max_rounds=abc", "--vary max_rounds: expected an integer, got 'abc'"),
    ("broken_joints=7", "--vary broken_joints: joint numbers must be integers in 1..6, got 7"),
    ("broken_base=yes", "--vary broken_base: expected true or false, got 'yes'"),
    ("step_policy=fixed,sideways", "--vary step_policy: must be one of fixed, halving, fuzzy, adaptive, success-rule, "
                                   "exact, composed, got 'sideways'"),  # the schema's line (momas run: argparse's)
])
def test_a_bad_field_or_value_is_refused_naming_it(vary, names, tmp_path):
    proc = momas_in_process("sweep", "--out", str(tmp_path / "x"), "--vary", vary)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert proc.stderr.startswith(f"momas sweep: error: {names}"), proc.stderr


def test_a_sweep_over_the_bound_is_refused_before_it_starts(tmp_path):
    seeds = ",".join(map(str, range(100)))
    escapes = ",".join(map(str, range(3)))  # 405 x 100 x 3 runs
    assert 405 * 100 * 3 > MAX_SWEEP_RUNS
    proc = momas_in_process("sweep", "--out", str(tmp_path / "x"), "--vary", f"seed={seeds}",
                            "--vary", f"escapes={escapes}")
    assert proc.returncode == 2 and f"121,500 runs, more than the limit of {MAX_SWEEP_RUNS:,}" in proc.stderr
    assert not (tmp_path / "x").exists()


def test_vary_and_the_option_of_the_same_axis_are_refused_together(tmp_path):
    proc = momas_in_process("sweep", "--out", str(tmp_path / "x"), "--steps-set", "1", "--vary", "steps=1:5:1")
    assert proc.returncode == 2 and "--vary steps: give either --steps-set or --vary steps" in proc.stderr


def test_a_list_field_reads_none_and_colon_separated_items(tmp_path):
    plan = plan_sweep(SweepSettings(vary=check_vary([("broken_joints", ((), (3,), (3, 4)))])), (5,), (1,), ("none",))
    assert [r.run_id for r in plan.runs] == ["s1_j5_t5_r5_none_broken_joints-none", "s1_j5_t5_r5_none_broken_joints-3",
                                             "s1_j5_t5_r5_none_broken_joints-3:4"]
    assert [r.request().broken_joints for r in plan.runs] == [(), (3,), (3, 4)]
    assert plan.columns[-1] == "broken_joints"
