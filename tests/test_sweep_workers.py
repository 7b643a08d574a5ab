"""`momas sweep --executor dask` with workers that share nothing with the sweep but the network:
started in another folder (the robot file is not there), one with another momas version (a real
copy of the package whose __version__ differs, first on its PYTHONPATH), refused in one line.
What the sweep ships with each run (robot document, deployment text) and its longest-first order."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import momas as momas_package
from momas.errors import InvalidInput
from conftest import momas
from momas.experiments.runs import RunInputs, deployment_file, execute_run
from momas.experiments.sweep import SweepSettings, plan_sweep, run_inputs, run_sweep
from momas.robot.catalog import load_robot
from momas.robot.document import robot_document
from momas.runtime.options import RuntimeOptions
from momas.runtime.spade.deployment import load_deployment
from sweep_helpers import read_csv, without_runtime

BIN = Path(sys.executable).parent
PLAN = ("--compat", "thesis", "--robot", "my_robot.yaml", "--scenarios", "1", "--steps-set", "5",
        "--faults", "none,base", "--no-progress")
ROBOT_YAML = Path(momas_package.__file__).parent / "robots" / "robuter_ulm.yaml"


def _env(first: str | None = None) -> dict[str, str]:
    """This environment with `first` at the head of PYTHONPATH, every entry made absolute (the
    processes started here run in other folders)."""
    paths = [first, *os.environ.get("PYTHONPATH", "").split(os.pathsep)]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(os.path.abspath(p) for p in paths if p)}


def _sweep(cwd: Path, out: str, *options: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "momas"), "sweep", "--out", out, *PLAN, *options], cwd=cwd, env=_env(),
                          capture_output=True, text=True, timeout=300)


def _worker(address: str, cwd: Path, name: str, pythonpath: str | None = None) -> subprocess.Popen:
    """`dask worker` in `cwd`, with `pythonpath` first on its PYTHONPATH."""
    cwd.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([str(BIN / "dask"), "worker", address, "--name", name, "--nthreads", "1", "--no-nanny",
                             "--no-dashboard"], cwd=cwd, env=_env(pythonpath), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def _momas_copy(folder: Path, version: str) -> Path:
    """A copy of the momas package whose __version__ is `version`, importable from `folder`."""
    copy = folder / "momas"
    shutil.copytree(Path(momas_package.__file__).parent, copy, ignore=shutil.ignore_patterns("vendor", "__pycache__"))
    init = copy / "__init__.py"
    text, count = re.subn(r'^__version__ = ".*"$', f'__version__ = "{version}"', init.read_text(), flags=re.M)
    assert count == 1
    init.write_text(text)
    return folder


@pytest.mark.slow
def test_workers_in_another_folder_give_the_local_rows_and_another_version_is_refused(tmp_path, monkeypatch):
    from distributed import Client, LocalCluster

    here = tmp_path / "here"
    here.mkdir()
    shutil.copy(ROBOT_YAML, here / "my_robot.yaml")
    monkeypatch.chdir(here)  # the same sweep as PLAN, run locally here (in this process: one start-up less)
    settings = SweepSettings(compat="thesis", robot="my_robot.yaml")
    run_sweep(plan_sweep(settings, (5.0,), (1,), ("none", "base")), "local", jobs=1, progress=False)
    workers = []
    with LocalCluster(n_workers=0, dashboard_address=None) as cluster, Client(cluster) as client:
        try:
            workers.append(_worker(cluster.scheduler_address, tmp_path / "other", "elsewhere"))
            client.wait_for_workers(1, timeout=120)
            dask = _sweep(here, "dask", "--executor", "dask", "--scheduler", cluster.scheduler_address)
            assert dask.returncode == 0, dask.stderr
            rows = read_csv(here / "dask" / "results.csv")
            assert len(rows) == 2 and {r["robot"] for r in rows} == {"my_robot.yaml"}
            assert without_runtime(rows) == without_runtime(read_csv(here / "local" / "results.csv"))
            for row in rows:
                name = f"{row['run_id']}.tsv"
                assert (here / "dask" / "traces" / name).read_text() == (here / "local" / "traces" / name).read_text()

            other = f"{momas_package.__version__}.post99"
            workers.append(_worker(cluster.scheduler_address, tmp_path / "old", "old",
                                   str(_momas_copy(tmp_path / "old-momas", other))))
            client.wait_for_workers(2, timeout=120)
            refused = _sweep(here, "mixed", "--executor", "dask", "--scheduler", cluster.scheduler_address)
        finally:
            for worker in workers:
                worker.terminate()
            for worker in workers:
                worker.wait(timeout=60)
    assert refused.returncode == 2
    lines = refused.stderr.strip().splitlines()
    assert len(lines) == 1, refused.stderr
    assert f"runs momas {other}" in lines[0] and f"this sweep momas {momas_package.__version__}" in lines[0]
    assert read_csv(here / "mixed" / "results.csv") == [] and not list((here / "mixed" / "traces").iterdir())


def test_a_run_with_its_inputs_needs_no_robot_file(tmp_path):
    robot = tmp_path / "my_robot.yaml"
    shutil.copy(ROBOT_YAML, robot)
    plan = plan_sweep(SweepSettings(compat="thesis", robot=str(robot)), (5.0,), (1,), ("none",))
    assert plan.inputs.robot_document == robot_document(load_robot(robot))
    before = execute_run(plan.runs[0], plan.inputs)
    robot.unlink()  # what a worker in another folder sees: no such file
    after = execute_run(plan.runs[0], plan.inputs)
    assert {k: v for k, v in after[0].items() if k != "runtime_s"} == {k: v for k, v in before[0].items()
                                                                       if k != "runtime_s"}
    assert after[1] == before[1]


def test_a_worker_of_another_version_refuses_the_run(tmp_path):
    plan = plan_sweep(SweepSettings(compat="thesis"), (5.0,), (1,), ("none",))
    inputs = RunInputs(plan.inputs.robot_document, None, "0.0.0-elsewhere")
    with pytest.raises(InvalidInput, match=r"runs momas .*, this sweep momas 0\.0\.0-elsewhere"):
        execute_run(plan.runs[0], inputs)


def test_the_deployment_travels_as_text_and_lands_in_a_private_file(tmp_path):
    path = tmp_path / "deployment.json"
    path.write_text(json.dumps({"domain": "xmpp.example", "host": "10.0.0.2", "port": 5222,
                                "accounts": {"supervisor": "s3cret", "joint1": "pw1"}}) + "\n")
    options = RuntimeOptions(xmpp="10.0.0.2:5222", deployment=str(path))
    settings = SweepSettings(runtime="spade", runtime_options=options)
    inputs = run_inputs(settings)
    assert inputs.deployment_text == path.read_text()
    landed = Path(deployment_file(inputs.deployment_text))
    assert landed.parent != path.parent and landed.read_text() == path.read_text()
    assert stat.S_IMODE(landed.stat().st_mode) == 0o600 and stat.S_IMODE(landed.parent.stat().st_mode) == 0o700
    landed_deployment, given = (load_deployment(str(p), "10.0.0.2:5222") for p in (landed, path))
    assert dataclasses.replace(landed_deployment, source=given.source) == given  # the same but for the file read
    assert deployment_file(inputs.deployment_text) == str(landed)  # one file per distinct text
    assert run_inputs(SweepSettings()).deployment_text is None  # the direct runtime needs none

