"""The sweep page's API: the options of `momas sweep` (the same list the CLI is made from), bad
options refused before anything runs, cancel, and the sweeps listed again by a server started on
the same data folder (progress through the report: tests/test_web_sweep.py)."""

from __future__ import annotations

import argparse
import json
import os
import signal
from pathlib import Path

import pytest

from conftest import momas_in_process
from momas.cli.main import build_parser
from momas.limits import MAX_WEB_ROUNDS
from web_helpers import wait_for, web_app, web_client

SMALL = {"compat": "thesis", "scenarios": [1], "faults": ["none", "base"], "steps_set": [10], "step_policy": "fixed"}
LONG = {"compat": "thesis", "scenarios": [1, 2, 3, 4, 5], "steps_set": [1, 2, 5]}  # 405 runs: minutes


def _sweep_parser() -> argparse.ArgumentParser:
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices["sweep"]


def test_the_options_are_the_command_lines(tmp_path):
    actions = {a.option_strings[0]: a for a in _sweep_parser()._actions if a.option_strings}
    with web_client(web_app(tmp_path / "data")) as client:
        options = client.get("/api/sweeps/options").json()
    assert [o["name"] for o in options] == ["compat", "scenarios", "faults", "steps_set", "step_policy"]
    for option in options:
        action = actions[option["option"]]
        assert option["help"] == action.help
        if option["name"] == "compat":
            assert option["choices"] == [None, *action.choices] and action.default is None is option["default"]
        elif option["name"] == "step_policy":
            assert option["choices"] == list(action.choices) and option["default"] == action.default
        elif option["name"] != "scenarios":  # --scenarios: default None, meaning 1-5
            assert option["default"] == list(action.default)
    assert {o["name"]: o["labels"] for o in options}["faults"] == ["no fault", "joints 3-4 broken", "base broken"]


@pytest.mark.parametrize("body, field", [
    ({"scenarios": [7]}, "scenarios"),
    ({"faults": ["arm"]}, "faults"),
    ({"steps_set": [1, 2, 3, 4, 5, 6]}, "steps_set"),
    ({"steps_set": [0]}, "steps_set"),
    ({"step_policy": "random"}, "step_policy"),
    ({"robot": "my_robot.yaml"}, "robot"),  # no path ever comes from a request
    ({"max_rounds": 20_001}, "max_rounds"),  # a web task's cap (MAX_WEB_ROUNDS), per run
    ({"max_rounds": 10**12}, "max_rounds"),
])
def test_bad_options_are_refused_naming_the_field_and_start_nothing(tmp_path, body, field):
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json=body)
        assert response.status_code == 422
        assert field in json.dumps(response.json()["detail"])
        assert client.get("/api/sweeps").json() == []
    assert not (tmp_path / "data" / "sweeps").exists() or not any((tmp_path / "data" / "sweeps").iterdir())


@pytest.mark.slow
def test_a_sweep_cancels_and_is_listed_after_a_restart(tmp_path):
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        long_id = client.post("/api/sweeps", json=LONG).json()["id"]
        assert client.post("/api/sweeps", json=LONG).status_code == 429  # one at a time
        wait_for(lambda: client.get(f"/api/sweeps/{long_id}").json()["done"] > 0, "a first run", timeout_s=120)
        cancelled = client.post(f"/api/sweeps/{long_id}/cancel")
        assert cancelled.status_code == 200
        status = client.get(f"/api/sweeps/{long_id}").json()
        assert status["state"] == "cancelled" and 0 < status["done"] < status["total"] == 405, status
        assert status["error"] == "cancelled by the user" and status["report_progress"]["stage"] is None
        assert json.loads((data / "sweeps" / long_id / "progress.json").read_text())["state"] == "interrupted"
        stored = json.loads((data / "sweeps" / long_id / "sweep.json").read_text())
        assert (stored["compat"], stored["step_policy"]) == ("thesis", "fixed")
        assert client.post(f"/api/sweeps/{long_id}/cancel").status_code == 409
        before = client.get("/api/sweeps").json()
    # A record as a server killed during a sweep leaves it: listed as interrupted by the next one.
    killed = data / "sweeps" / "0123456789ab"
    killed.mkdir()
    (killed / "web-sweep.json").write_text(json.dumps({"id": killed.name, "options": SMALL, "created_s": 2e9,
                                                       "state": "running", "error": None}))
    with web_client(web_app(data)) as client:
        after = client.get("/api/sweeps").json()
        assert [s["id"] for s in after] == [long_id, killed.name]
        assert after[0] == before[0] and after[0]["options"] == LONG
        assert after[1]["state"] == "interrupted" and after[1]["options"] == SMALL
        assert client.post(f"/api/sweeps/{long_id}/cancel").status_code == 409
        sweep_id = client.post("/api/sweeps", json=SMALL).json()["id"]  # nothing runs: a new one may start
        client.post(f"/api/sweeps/{sweep_id}/cancel")


@pytest.mark.parametrize("steps", ["0,5", "1,2,3,4,5,6", "5,2000"])
def test_steps_are_refused_with_the_command_lines_own_line(tmp_path, steps):
    proc = momas_in_process("sweep", "--steps-set", steps, "--out", str(tmp_path / "cli"))
    assert proc.returncode == 2
    cli_line = proc.stderr.strip().splitlines()[-1].removeprefix("momas sweep: error: ").removeprefix("--steps-set: ")
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={"steps_set": [float(v) for v in steps.split(",")]})
    assert response.status_code == 422
    assert cli_line.removeprefix("steps_set: ") in json.dumps(response.json()["detail"]), (cli_line, response.json())


def test_a_repeated_step_value_counts_once_as_on_the_command_line(tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        response = client.post("/api/sweeps", json={**SMALL, "steps_set": [5, 5]})
        assert response.status_code == 201, response.text
        sweep_id = response.json()["id"]
        status = wait_for(lambda: (s := client.get(f"/api/sweeps/{sweep_id}").json())["total"] and s, "the plan")
    assert status["total"] == 2  # 1 scenario x 2 fault cases x one step triple, as momas sweep --steps-set 5,5 plans


@pytest.mark.parametrize("body, rounds", [({}, MAX_WEB_ROUNDS), ({"max_rounds": 50}, 50)])
def test_a_web_sweeps_runs_have_a_web_tasks_rounds_cap(tmp_path, body, rounds):
    """Each run of a web sweep stops after at most MAX_WEB_ROUNDS rounds, also its default there
    (`momas sweep` has no cap, default 100,000): the limit of a web task (docs/limits.md)."""
    assert MAX_WEB_ROUNDS == 20_000  # the documented value
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        over = client.post("/api/sweeps", json={**SMALL, "max_rounds": MAX_WEB_ROUNDS + 1})
        assert over.status_code == 422 and over.json()["detail"][0]["loc"] == ["body", "max_rounds"], over.text
        response = client.post("/api/sweeps", json={**SMALL, **body})
        assert response.status_code == 201, response.text
        sweep_id = response.json()["id"]
        stored = data / "sweeps" / sweep_id / "sweep.json"
        settings = wait_for(lambda: stored.is_file() and json.loads(stored.read_text()), "sweep.json", timeout_s=120)
        client.post(f"/api/sweeps/{sweep_id}/cancel")
    assert settings["max_rounds"] == rounds


def _group_of_command_with(text: str) -> int:
    """The process group of the one process whose command line holds `text`."""
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if text in cmdline.read_bytes().decode(errors="replace"):
                return os.getpgid(int(cmdline.parent.name))
        except OSError:
            continue
    raise AssertionError(f"no process runs with {text!r}")


@pytest.mark.slow
def test_a_sweep_that_does_not_stop_is_killed_and_its_progress_says_interrupted(tmp_path, monkeypatch):
    """Cancel SIGTERMs the sweep's processes, SIGKILLs them after STOP_TIMEOUT_S: then the sweep
    could not write progress.json, and the web app writes "interrupted" there itself."""
    from momas.web import sweeps

    monkeypatch.setattr(sweeps, "STOP_TIMEOUT_S", 1.0)  # the processes are stopped: none will end sooner
    data = tmp_path / "data"
    with web_client(web_app(data)) as client:
        sweep_id = client.post("/api/sweeps", json=LONG).json()["id"]
        wait_for(lambda: client.get(f"/api/sweeps/{sweep_id}").json()["done"] > 0, "a first run", timeout_s=120)
        os.killpg(_group_of_command_with(str(data / "sweeps" / sweep_id)), signal.SIGSTOP)  # SIGTERM stays pending
        assert client.post(f"/api/sweeps/{sweep_id}/cancel").status_code == 200
        assert client.get(f"/api/sweeps/{sweep_id}").json()["state"] == "cancelled"
        progress = json.loads((data / "sweeps" / sweep_id / "progress.json").read_text())
        assert progress["state"] == "interrupted" and 0 < progress["done"] < progress["total"] == 405, progress
