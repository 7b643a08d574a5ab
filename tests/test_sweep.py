"""`momas sweep`: the rows it writes, resume, interruption, Dask, random targets, bad input."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import momas, momas_in_process
from momas.experiments.sweep import SweepSettings, expected_cost, longest_first, plan_sweep
from sweep_helpers import FAULT_OPTIONS, SMALL_SWEEP, SMALL_SWEEP_RUNS, read_csv, without_runtime

REQUIRED_COLUMNS = ("scenario,joint_step,base_translation_step,base_rotation_step,fault,status,iterations,error_mm,"
                    "q1,q2,q3,q4,q5,q6,base_x_mm,base_y_mm,base_theta").split(",")


def _sweep(tmp_path_factory, name: str, options: tuple[str, ...]) -> Path:
    out = tmp_path_factory.mktemp("sweep") / name
    proc = momas_in_process("sweep", "--out", str(out), *options, "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory) -> Path:
    return _sweep(tmp_path_factory, "small", SMALL_SWEEP)


def test_small_sweep_has_one_row_per_combination(small_sweep):
    rows = read_csv(small_sweep / "results.csv")
    assert len(rows) == SMALL_SWEEP_RUNS
    assert set(REQUIRED_COLUMNS) <= set(rows[0])
    combos = {(r["scenario"], r["joint_step"], r["base_translation_step"], r["base_rotation_step"], r["fault"])
              for r in rows}
    assert len(combos) == SMALL_SWEEP_RUNS
    assert {r["scenario"] for r in rows} == {"1", "4"}
    assert {r["fault"] for r in rows} == {"none", "joints34", "base"}
    assert {float(r["joint_step"]) for r in rows} == {1.0, 5.0}
    for r in rows:
        assert r["status"] in ("reached", "stalled", "max_iterations")
        assert math.isfinite(float(r["error_mm"])) and int(r["iterations"]) > 0
        assert (small_sweep / "traces" / f"{r['run_id']}.tsv").is_file()
        if r["fault"] == "joints34":
            assert float(r["q3"]) == 0.0 and float(r["q4"]) == 0.0
        if r["fault"] == "base":
            assert float(r["base_x_mm"]) == float(r["base_y_mm"]) == float(r["base_theta"]) == 0.0
    assert json.loads((small_sweep / "progress.json").read_text()) == {
        "done": SMALL_SWEEP_RUNS, "total": SMALL_SWEEP_RUNS, "state": "done"}


@pytest.mark.parametrize("scenario", ["1", "4"])
@pytest.mark.parametrize("fault", ["none", "joints34", "base"])
def test_thesis_rows_for_151_equal_momas_run(small_sweep, scenario, fault, tmp_path):
    _assert_row_equals_momas_run(small_sweep, scenario, fault, ("1", "5", "1"), ("--compat", "thesis"), tmp_path)


def _assert_row_equals_momas_run(sweep: Path, scenario: str, fault: str, steps: tuple[str, str, str],
                                 options: tuple[str, ...], tmp_path: Path) -> None:
    """The sweep's row and trace for (scenario, fault, steps) are those of `momas run` with `options`."""
    cells = tuple(str(float(v)) for v in steps)
    row = next(r for r in read_csv(sweep / "results.csv")
               if r["scenario"] == scenario and r["fault"] == fault
               and (r["joint_step"], r["base_translation_step"], r["base_rotation_step"]) == cells)
    trace = tmp_path / "run.tsv"
    proc = momas_in_process("run", "--scenario", scenario, *options, "--steps", ",".join(steps), *FAULT_OPTIONS[fault],
                 "--json", "--trace", str(trace))
    data = json.loads(proc.stdout)
    assert row["status"] == data["status"] and row["robot"] == data["robot"]
    assert int(row["iterations"]) == data["iterations"] and int(row["rounds"]) == data["rounds"]
    assert float(row["error_mm"]) == data["error_mm"]
    assert [float(row[f"q{k}"]) for k in range(1, len(data["joints_q"]) + 1)] == data["joints_q"]
    assert (float(row["base_x_mm"]), float(row["base_y_mm"]), float(row["base_theta"])) == (
        data["base"]["x_mm"], data["base"]["y_mm"], data["base"]["theta"])
    assert (sweep / "traces" / f"{row['run_id']}.tsv").read_text() == trace.read_text()


@pytest.mark.slow
def test_resume_skips_completed_runs_and_redoes_missing_ones(small_sweep, tmp_path):
    out = tmp_path / "resume"
    subprocess.run(["cp", "-r", str(small_sweep), str(out)], check=True)
    before = (out / "results.csv").read_text()
    proc = momas_in_process("sweep", "--out", str(out), *SMALL_SWEEP, "--jobs", "2")
    assert proc.returncode == 0 and f"{SMALL_SWEEP_RUNS} already done, 0 run now" in proc.stdout
    assert (out / "results.csv").read_text() == before  # nothing re-run: even the wall times are kept

    # Lose some rows and one trace: exactly those runs are redone.
    lines = before.splitlines(keepends=True)
    (out / "results.csv").write_text("".join(lines[:11]))
    first_kept = read_csv(out / "results.csv")[0]["run_id"]
    (out / "traces" / f"{first_kept}.tsv").unlink()
    proc = momas_in_process("sweep", "--out", str(out), *SMALL_SWEEP, "--jobs", "2")
    assert proc.returncode == 0 and f"{SMALL_SWEEP_RUNS - 9} run now" in proc.stdout, proc.stdout
    assert without_runtime(read_csv(out / "results.csv")) == without_runtime(read_csv(small_sweep / "results.csv"))


def test_a_different_mode_in_the_same_folder_is_refused(small_sweep):
    proc = momas_in_process("sweep", "--out", str(small_sweep), "--steps-set", "1,5", "--scenarios", "1,4", "--no-progress")
    assert proc.returncode == 2 and "--out" in proc.stderr and "compat" in proc.stderr


INTERRUPTIBLE = ("--scenarios", "2", "--steps-set", "1,5", "--faults", "none", "--no-progress")


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _start_and_wait_for_first_run(out: Path, jobs: str) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("momas")
    proc = subprocess.Popen([str(exe), "sweep", "--out", str(out), *INTERRUPTIBLE, "--jobs", jobs],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        progress = out / "progress.json"
        if progress.is_file() and json.loads(progress.read_text())["done"] >= 1:
            return proc
        time.sleep(0.01)
    proc.kill()
    raise AssertionError("the sweep never completed a run")


def _assert_consistent(out: Path) -> list[dict[str, str]]:
    """results.csv parses, every row is complete and has its trace; no temporary file is left."""
    rows = read_csv(out / "results.csv")
    for row in rows:
        assert None not in row.values() and float(row["error_mm"]) >= 0
        assert (out / "traces" / f"{row['run_id']}.tsv").is_file()
    json.loads((out / "progress.json").read_text())
    return rows


@pytest.mark.slow
def test_a_killed_worker_stops_the_sweep_cleanly_and_a_rerun_finishes_it(tmp_path):
    out = tmp_path / "killed-worker"
    proc = _start_and_wait_for_first_run(out, "2")
    workers = _children(proc.pid)
    assert workers
    os.kill(workers[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1
    assert len(stderr.strip().splitlines()) == 1 and "re-run to resume" in stderr
    rows = _assert_consistent(out)
    assert 1 <= len(rows) < 8
    assert json.loads((out / "progress.json").read_text())["state"] == "interrupted"
    again = momas("sweep", "--out", str(out), *INTERRUPTIBLE, "--jobs", "2")
    assert again.returncode == 0, again.stderr
    final = _assert_consistent(out)
    assert len(final) == 8 and len({r["run_id"] for r in final}) == 8
    assert not list(out.rglob("*.tmp"))


@pytest.mark.slow
def test_a_killed_sweep_leaves_whole_files(tmp_path):
    out = tmp_path / "killed-sweep"
    proc = _start_and_wait_for_first_run(out, "1")
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    rows = _assert_consistent(out)
    assert 1 <= len(rows) < 8
    assert momas("sweep", "--out", str(out), *INTERRUPTIBLE, "--jobs", "2").returncode == 0
    assert len(_assert_consistent(out)) == 8


def test_longest_first_follows_the_rounds_the_runs_take(small_sweep):
    plan = plan_sweep(SweepSettings(compat="thesis"), (1.0, 5.0), (1, 4))
    rounds = {row["run_id"]: int(row["rounds"]) for row in read_csv(small_sweep / "results.csv")}
    ordered = longest_first(plan.runs)
    costs = [expected_cost(spec) for spec in ordered]
    assert costs == sorted(costs, reverse=True)
    # The estimate ranks the runs as their measured rounds do (Spearman's rank correlation).
    from scipy.stats import spearmanr

    assert spearmanr(costs, [rounds[spec.run_id] for spec in ordered]).statistic > 0.3


@pytest.mark.slow
def test_dask_executor_gives_the_same_rows(tmp_path):
    from distributed import LocalCluster

    plan = ("--compat", "thesis", "--scenarios", "1", "--steps-set", "1,5", "--faults", "none,joints34",
            "--no-progress")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        proc = momas("sweep", "--out", str(tmp_path / "dask"), *plan, "--executor", "dask",
                     "--scheduler", cluster.scheduler_address)
    assert proc.returncode == 0, proc.stderr
    assert momas_in_process("sweep", "--out", str(tmp_path / "local"), *plan, "--jobs", "2").returncode == 0
    dask_rows = read_csv(tmp_path / "dask" / "results.csv")
    assert len(dask_rows) == 16
    assert without_runtime(dask_rows) == without_runtime(read_csv(tmp_path / "local" / "results.csv"))
    for row in dask_rows:
        name = f"{row['run_id']}.tsv"
        assert (tmp_path / "dask" / "traces" / name).read_text() == (tmp_path / "local" / "traces" / name).read_text()


@pytest.mark.spade
def test_a_sweep_on_the_spade_runtime_gives_the_direct_rows_and_leaves_no_server(tmp_path):
    plan = ("--compat", "thesis", "--scenarios", "1,2", "--steps-set", "5", "--faults", "none,base", "--no-progress")
    servers_before = set(Path(tempfile.gettempdir()).glob("momas-xmpp-*"))
    spade = momas("sweep", "--out", str(tmp_path / "spade"), *plan, "--jobs", "2", "--runtime", "spade")
    assert spade.returncode == 0, spade.stderr
    assert set(Path(tempfile.gettempdir()).glob("momas-xmpp-*")) == servers_before  # each worker's server stopped
    assert momas_in_process("sweep", "--out", str(tmp_path / "direct"), *plan, "--jobs", "2").returncode == 0
    rows, direct = read_csv(tmp_path / "spade" / "results.csv"), read_csv(tmp_path / "direct" / "results.csv")
    assert len(rows) == 4 and {row["runtime"] for row in rows} == {"spade"} and {row["runtime"] for row in direct} == {"direct"}
    same = [{k: v for k, v in row.items() if k != "runtime"} for row in without_runtime(rows)]
    assert same == [{k: v for k, v in row.items() if k != "runtime"} for row in without_runtime(direct)]
    for row in rows:
        name = f"{row['run_id']}.tsv"
        assert (tmp_path / "spade" / "traces" / name).read_text() == (tmp_path / "direct" / "traces" / name).read_text()
    assert json.loads((tmp_path / "spade" / "sweep.json").read_text())["runtime"] == "spade"


@pytest.mark.slow
def test_random_targets_with_classical_baselines(tmp_path):
    from momas.experiments.random_targets import random_reachable_targets
    from momas.robot.kinematics import effector_position
    from momas.robot.catalog import load_robot
    from momas.robot.state import RobotState

    out = tmp_path / "random"
    proc = momas_in_process("sweep", "--out", str(out), "--random-targets", "3", "--seed", "11", "--base-radius", "2000",
                 "--steps-set", "5", "--faults", "none", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    rows = read_csv(out / "results.csv")
    assert sorted(r["method"] for r in rows) == ["agents"] * 3 + ["base_then_arm"] * 3 + ["whole_body"] * 3
    model = load_robot()
    targets, _, _ = random_reachable_targets(model, 3, 11, 2000.0)
    for r in rows:
        k = int(r["target_id"].removeprefix("r"))
        target = [float(r[f"target_{c}_mm"]) for c in "xyz"]
        np.testing.assert_allclose(target, targets[k])
        assert r["scenario"] == ""
        # The reported error is the distance of the reported final state, by forward kinematics.
        state = RobotState(float(r["base_x_mm"]), float(r["base_y_mm"]), math.radians(float(r["base_theta"])),
                           tuple(math.radians(float(r[f"q{j}"])) for j in range(1, 7)))
        error = np.linalg.norm(effector_position(model, state) - target)
        assert error == pytest.approx(float(r["error_mm"]), abs=1e-6)
        if r["method"] != "agents":
            assert error < 0.1


@pytest.mark.parametrize("args, field", [
    (["--scenarios", "7"], "--scenarios"),
    (["--scenarios", "one"], "--scenarios"),
    (["--faults", "none,arm"], "--faults"),
    (["--steps-set", "1,0"], "--steps-set"),
    (["--jobs", "0"], "--jobs"),
    (["--executor", "dask"], "--scheduler"),
    (["--random-targets", "0"], "--random-targets"),
    (["--random-targets", "2", "--scenarios", "1"], "--random-targets"),
    (["--tolerance", "-1"], "--tolerance"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(args, field, tmp_path):
    out = tmp_path / "never"
    proc = momas_in_process("sweep", "--out", str(out), "--no-progress", *args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], proc.stderr
    assert not out.exists()


def test_progress_bar_on_stderr(tmp_path):
    proc = momas_in_process("sweep", "--out", str(tmp_path / "bar"), "--scenarios", "1", "--steps-set", "10", "--faults", "none,base",
                 "--jobs", "1")
    assert proc.returncode == 0
    assert "sweep" in proc.stderr and "2/2" in proc.stderr and "run" in proc.stderr
    assert "2 runs (0 already done, 2 run now" in proc.stdout


PLANAR_SWEEP = ("--robot", "planar3", "--scenarios", "1,2", "--steps-set", "5,10", "--faults", "none,base",
                "--no-progress")


@pytest.fixture(scope="module")
def planar_sweep(tmp_path_factory) -> Path:
    return _sweep(tmp_path_factory, "planar3", PLANAR_SWEEP)


def test_a_sweep_on_another_robot_carries_it_in_every_row(planar_sweep):
    rows = read_csv(planar_sweep / "results.csv")
    assert len(rows) == 2 * 8 * 2
    assert {r["robot"] for r in rows} == {"planar3"}
    assert {"q1", "q2", "q3"} <= set(rows[0]) and "q4" not in rows[0]  # one column per joint of the robot
    assert json.loads((planar_sweep / "sweep.json").read_text())["robot"] == "planar3"


@pytest.mark.parametrize("scenario, fault", [("1", "none"), ("2", "base")])
def test_planar_rows_equal_momas_run_on_the_same_robot(planar_sweep, scenario, fault, tmp_path):
    # A sweep's runs take fixed footsteps unless told (its --step-policy default): so does the run.
    _assert_row_equals_momas_run(planar_sweep, scenario, fault, ("5", "10", "5"),
                                 ("--robot", "planar3", "--step-policy", "fixed"), tmp_path)


def test_a_different_robot_in_the_same_folder_is_refused(planar_sweep):
    proc = momas_in_process("sweep", "--out", str(planar_sweep), *PLANAR_SWEEP[2:])  # the same sweep on the default robot
    assert proc.returncode == 2 and "--out" in proc.stderr and "robot='planar3'" in proc.stderr, proc.stderr
    proc = momas_in_process("sweep", "--out", str(planar_sweep), *PLANAR_SWEEP)
    assert proc.returncode == 0 and "32 already done, 0 run now" in proc.stdout


@pytest.mark.parametrize("args, field, fitting", [
    (["--scenarios", "1,3"], "--scenarios", "1, 2"),  # scenario 3 starts from 6 joint angles
    (["--scenarios", "1", "--faults", "joints34"], "--faults", "none, base"),  # planar3 has no joint 4
])
def test_cases_that_do_not_apply_to_the_robot_are_refused(args, field, fitting, tmp_path):
    out = tmp_path / "never"
    proc = momas_in_process("sweep", "--out", str(out), "--robot", "planar3", "--no-progress", *args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and fitting in lines[0], proc.stderr
    assert not out.exists()


def _alive(pid: int) -> bool:
    """`pid` runs and is no zombie."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _wait_until(condition, what: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s  # a bound on a broken test, not a timing it depends on
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signalled_sweep_stops_its_workers_and_says_interrupted(signum, tmp_path):
    out = tmp_path / "signalled"
    proc = _start_and_wait_for_first_run(out, "2")
    workers = _children(proc.pid)
    assert len(workers) == 2
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1 and "Traceback" not in stderr
    assert len(stderr.strip().splitlines()) == 1 and "re-run to resume" in stderr, stderr
    assert json.loads((out / "progress.json").read_text())["state"] == "interrupted"
    _wait_until(lambda: not any(_alive(pid) for pid in workers), "workers outlived the sweep")
    _assert_consistent(out)
    assert not list(out.rglob("*.tmp"))


@pytest.mark.slow
def test_a_sweep_killed_outright_takes_its_workers_and_a_resume_sweeps_its_temporary_files(tmp_path):
    out = tmp_path / "killed"
    proc = _start_and_wait_for_first_run(out, "2")
    workers = _children(proc.pid)
    assert len(workers) == 2
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    _wait_until(lambda: not any(_alive(pid) for pid in workers), "workers outlived the killed sweep")
    stray = [out / ".results.csv.abcd1234.tmp", out / "traces" / ".x.tsv.abcd1234.tmp"]  # as a kill leaves them
    for path in stray:
        path.write_text("half")
    assert momas("sweep", "--out", str(out), *INTERRUPTIBLE, "--jobs", "2").returncode == 0
    assert len(_assert_consistent(out)) == 8
    assert not list(out.rglob("*.tmp"))


@pytest.mark.slow
def test_a_sweep_whose_workers_do_not_stop_has_said_interrupted_already(tmp_path):
    """A signalled sweep ends its workers by SIGKILL, which a worker cannot miss (stopped here by
    SIGSTOP: SIGTERM would stay pending and the pool's shutdown wait for it forever), then writes
    progress.json "interrupted" (a fresh-clone CI run found "running" there after a web cancel: the
    sweep had not ended 10 s after its SIGTERM and was SIGKILLed)."""
    out = tmp_path / "stuck"
    proc = _start_and_wait_for_first_run(out, "2")
    workers = _children(proc.pid)
    for pid in workers:
        os.kill(pid, signal.SIGSTOP)  # SIGTERM stays pending on them: the pool cannot close
    try:
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 1 and "re-run to resume" in stderr, stderr
        assert json.loads((out / "progress.json").read_text())["state"] == "interrupted"
        _assert_consistent(out)
    finally:
        for pid in (proc.pid, *workers):
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        proc.communicate(timeout=60)
