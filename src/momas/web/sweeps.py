"""The footstep sweep from the browser: `momas sweep --out DIR OPTIONS`, then `momas report DIR`, as
subprocesses; cancelled on request; listed again after a restart.

Contract with those commands: the sweep writes DIR/results.csv and DIR/progress.json
({"done": k, "total": n, "state": "running" | "done" | "interrupted"}); the report writes
DIR/report-progress.json ({"stage", "step", "steps"}), DIR/report.html and DIR/figures/*.png. DIR is
always a folder of the app's data folder named by the sweep's id; files are served by id and by a
name taken from the folder's own listing, never by a path from the client. The options are those of
momas.experiments.sweep_options (the CLI's); DIR/web-sweep.json records them with the sweep's state,
replaced atomically at each change, so that a restarted server lists the sweep again (one that was
running when the server stopped is "interrupted").
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path
from typing import Any

from momas.experiments.report import REPORT_PROGRESS
from momas.experiments.sweep import SweepSettings, plan_sweep, write_progress
from momas.experiments.sweep_options import CHOICES, SWEEP_CHOICES, sweep_argv
from momas.errors import must_be
from momas.experiments.vary import check_axis_options, check_vary, vary_argv
from momas.io_atomic import write_text_atomic
from momas.limits import MAX_WEB_ROUNDS

FIGURE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*\.(png|svg)$")  # momas report writes both
SWEEP_ID = re.compile(r"^[0-9a-f]{12}$")
LOG_NAME = "web-sweep.log"
RECORD = "web-sweep.json"
STOP_TIMEOUT_S = 10.0  # after SIGTERM, how long a sweep's processes have to end before SIGKILL
ACTIVE = ("running", "reporting")


def sweep_choices_json() -> list[dict[str, Any]]:
    """The options of a sweep for the page's form: name, option, help, default, choices, labels, many."""
    return [choice.as_json() for choice in SWEEP_CHOICES]


def check_sweep_options(options: dict[str, Any]) -> None:
    """Plan the sweep these options describe, as `momas sweep` will: InvalidInput naming the field
    for a combination it refuses (a step policy the mode does not take...)."""
    default = {name: choice.default for name, choice in CHOICES.items()}
    values = {**default, **options}
    vary = check_vary((options.get("vary") or {}).items())
    vary_argv(vary)  # what the command line would refuse (a too long --vary)
    for rounds in dict(vary).get("max_rounds", ()):
        if rounds > MAX_WEB_ROUNDS:  # the web's cap on a run's rounds (docs/limits.md)
            raise must_be("vary.max_rounds", f"an integer in 0..{MAX_WEB_ROUNDS} on the web", f"{rounds}")
    check_axis_options(vary, options)
    plan_sweep(SweepSettings(compat=values["compat"], step_policy=values["step_policy"], vary=vary),
               values["steps_set"], values["scenarios"], values["faults"])


class SweepRun:
    """One sweep and its report, run in a background thread. Each command runs in its own process
    group (the sweep and its pool workers): `terminate()` ends the whole group, so that no worker
    outlives the server. `options`: {choice name: value} (momas.experiments.sweep_options)."""

    def __init__(self, sweep_id: str, folder: Path, options: dict[str, Any], created_s: float,
                 state: str = "running", error: str | None = None):
        self.id = sweep_id
        self.folder = folder
        self.options = options
        self.created_s = created_s
        self.state = state
        self.error = error
        self._process: subprocess.Popen | None = None
        self._terminated = False
        self._cancelled = False
        self._lock = threading.Lock()
        self._ended = threading.Event()  # run() has recorded how the sweep ended

    def record_state(self, state: str, error: str | None = None) -> None:
        """Set the state (and why it failed) and write DIR/web-sweep.json."""
        self.state, self.error = state, error
        write_text_atomic(self.folder / RECORD, json.dumps(
            {"id": self.id, "options": self.options, "created_s": self.created_s, "state": state,
             "error": error}, indent=2) + "\n")

    def run(self) -> None:
        try:
            self._run()
        finally:
            self._ended.set()

    def _run(self) -> None:
        with open(self.folder.parent / f"{self.id}.{LOG_NAME}", "w") as log:
            rounds = self.options.get("max_rounds", MAX_WEB_ROUNDS)  # a web task's cap, per run
            for state, args in (("running", ["sweep", "--out", str(self.folder), "--no-progress",
                                             "--max-rounds", str(rounds), *sweep_argv(self.options)]),
                                ("reporting", ["report", str(self.folder)])):
                with self._lock:
                    if self._terminated:  # cancelled, or the server is stopping: no next command
                        self.record_state(*self._why_stopped())
                        return
                    self.record_state(state)
                    self._process = subprocess.Popen([sys.executable, "-m", "momas", *args], start_new_session=True,
                                                     stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
                code = self._process.wait()
                if code != 0:
                    log.flush()
                    with self._lock:
                        if self._terminated:
                            self._progress_interrupted()
                            self.record_state(*self._why_stopped())
                        else:
                            why = f"momas {args[0]} exited with {code}: {_last_line(Path(log.name))}"
                            self.record_state("failed", why)
                    return
        self.record_state("done")

    def _progress_interrupted(self) -> None:
        """A sweep stopped by SIGKILL (it had not ended STOP_TIMEOUT_S after SIGTERM) could not write
        progress.json "interrupted" itself: written here, the runs done kept."""
        data = _read_json(self.folder / "progress.json")
        if isinstance(data, dict) and data.get("state") == "running":
            write_progress(self.folder, int(data.get("done", 0)), int(data.get("total", 0)), "interrupted")

    def _why_stopped(self) -> tuple[str, str]:
        return ("cancelled", "cancelled by the user") if self._cancelled else ("interrupted", "stopped with the server")

    def cancel(self) -> None:
        """Stop the sweep or its report now (the folder keeps the runs done: results.csv, traces);
        returns once its state says so."""
        self._cancelled = True
        self.terminate()
        self._ended.wait(STOP_TIMEOUT_S)

    def terminate(self) -> None:
        """End the running command and every process of its group (SIGTERM, SIGKILL after
        STOP_TIMEOUT_S); returns once they are gone."""
        with self._lock:
            self._terminated = True
            process = self._process
        if process is None:
            return
        _signal_group(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + STOP_TIMEOUT_S
        while _group_alive(process) and time.monotonic() < deadline:
            time.sleep(0.05)
        if _group_alive(process):
            _signal_group(process.pid, signal.SIGKILL)
        process.wait()

    def progress(self) -> tuple[int, int]:
        """(runs done, runs in all) of the sweep's progress.json ((0, 0) before it is written)."""
        data = _read_json(self.folder / "progress.json")
        try:
            return int(data["done"]), int(data["total"])
        except (KeyError, TypeError, ValueError):
            return 0, 0

    def report_progress(self) -> dict[str, Any]:
        """{"stage", "step", "steps"} of the report being built (stage None before it starts)."""
        data = _read_json(self.folder / REPORT_PROGRESS)
        try:
            return {"stage": str(data["stage"]), "step": int(data["step"]), "steps": int(data["steps"])}
        except (KeyError, TypeError, ValueError):
            return {"stage": None, "step": 0, "steps": 0}

    def figures(self) -> list[str]:
        folder = self.folder / "figures"
        if not folder.is_dir():
            return []
        return sorted(p.name for p in folder.iterdir() if p.is_file() and FIGURE_NAME.match(p.name)
                      and p.suffix == ".png")

    def figure_path(self, name: str) -> Path | None:
        """The file of figure `name` (a PNG of figures(), or the SVG beside it), None if there is none."""
        folder = self.folder / "figures"
        png = name[:-len(".svg")] + ".png" if name.endswith(".svg") else name
        return folder / name if FIGURE_NAME.match(name) and png in self.figures() and (folder / name).is_file() else None

    def report_path(self) -> Path | None:
        path = self.folder / "report.html"
        return path if path.is_file() else None

    def status(self) -> dict[str, Any]:
        done, total = self.progress()
        return {"id": self.id, "state": self.state, "options": self.options, "created_s": self.created_s,
                "done": done, "total": total, "report_progress": self.report_progress(),
                "figures": self.figures(), "report": self.report_path() is not None, "error": self.error}


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _signal_group(pgid: int, signum: int) -> None:
    try:
        os.killpg(pgid, signum)
    except ProcessLookupError:
        pass  # already gone


def _group_alive(process: subprocess.Popen) -> bool:
    """True while the command or any process of its group (a pool worker) runs."""
    process.poll()  # reaps the command if it has ended
    try:
        os.killpg(process.pid, 0)
        return True
    except ProcessLookupError:
        return False


def _last_line(path: Path) -> str:
    lines = [line for line in path.read_text(errors="replace").splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


class SweepManager:
    """Sweeps under DATA/sweeps/<id>, those of earlier servers included; one running at a time
    (a sweep uses the whole machine)."""

    def __init__(self, data_dir: Path):
        self.root = data_dir / "sweeps"
        self._sweeps: dict[str, SweepRun] = {sweep.id: sweep for sweep in self._stored()}
        self._lock = threading.Lock()

    def _stored(self) -> list[SweepRun]:
        """The sweeps of earlier servers, oldest first; one that was running then is interrupted."""
        found = []
        for folder in self.root.iterdir() if self.root.is_dir() else ():
            record = _read_json(folder / RECORD)
            if not SWEEP_ID.match(folder.name) or not isinstance(record, dict) or record.get("id") != folder.name:
                continue  # not a sweep of the web app (or from before it kept records)
            try:
                sweep = SweepRun(folder.name, folder, dict(record.get("options") or {}), float(record["created_s"]),
                                 str(record["state"]), record.get("error"))
            except (KeyError, TypeError, ValueError):
                continue  # a record cut short: not listed
            if sweep.state in ACTIVE:
                sweep.record_state("interrupted", "stopped with the server")
            found.append(sweep)
        return sorted(found, key=lambda sweep: sweep.created_s)

    def create(self, options: dict[str, Any]) -> SweepRun:
        """Start a sweep with `options` (checked by the caller); RuntimeError if one is running."""
        with self._lock:
            if any(s.state in ACTIVE for s in self._sweeps.values()):
                raise RuntimeError("a sweep is already running")
            sweep_id = uuid.uuid4().hex[:12]
            folder = self.root / sweep_id
            folder.mkdir(parents=True)
            sweep = self._sweeps[sweep_id] = SweepRun(sweep_id, folder, options, time.time())
            sweep.record_state("running")
        threading.Thread(target=sweep.run, name=f"momas-sweep-{sweep_id}", daemon=True).start()
        return sweep

    def get(self, sweep_id: str) -> SweepRun:
        with self._lock:
            return self._sweeps[sweep_id]

    def all(self) -> list[SweepRun]:
        with self._lock:
            return list(self._sweeps.values())

    def terminate_all(self) -> None:
        for sweep in self.all():
            sweep.terminate()
