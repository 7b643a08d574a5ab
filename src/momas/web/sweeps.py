"""The footstep sweep from the browser: `momas sweep --out DIR`, then `momas report DIR`, as subprocesses.

Contract with those commands: the sweep writes DIR/results.csv and DIR/progress.json
({"done": k, "total": n, "state": "running" | "done"}); the report writes DIR/report.html and
DIR/figures/*.png. DIR is always a folder of the app's data folder named by the sweep's id; files
are served by id and by a name taken from the folder's own listing, never by a path from the client.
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

FIGURE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*\.png$")
LOG_NAME = "web-sweep.log"
STOP_TIMEOUT_S = 10.0  # after SIGTERM, how long a sweep's processes have to end before SIGKILL


class SweepRun:
    """One sweep and its report, run in a background thread. Each command runs in its own process
    group (the sweep and its pool workers): `terminate()` ends the whole group, so that no worker
    outlives the server."""

    def __init__(self, sweep_id: str, folder: Path):
        self.id = sweep_id
        self.folder = folder
        self.state = "running"
        self.error: str | None = None
        self._process: subprocess.Popen | None = None
        self._terminated = False
        self._lock = threading.Lock()

    def run(self) -> None:
        with open(self.folder.parent / f"{self.id}.{LOG_NAME}", "w") as log:
            for state, args in (("running", ["sweep", "--out", str(self.folder)]),
                                ("reporting", ["report", str(self.folder)])):
                self.state = state
                with self._lock:
                    if self._terminated:  # the server is stopping: no next command
                        self.state, self.error = "failed", "stopped with the server"
                        return
                    self._process = subprocess.Popen([sys.executable, "-m", "momas", *args], start_new_session=True,
                                                     stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
                code = self._process.wait()
                if code != 0:
                    log.flush()
                    self.error = f"momas {args[0]} exited with {code}: {_last_line(Path(log.name))}"
                    self.state = "failed"
                    return
        self.state = "done"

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
        try:
            data = json.loads((self.folder / "progress.json").read_text())
            return int(data["done"]), int(data["total"])
        except (OSError, ValueError, KeyError, TypeError):
            return 0, 0

    def figures(self) -> list[str]:
        folder = self.folder / "figures"
        if not folder.is_dir():
            return []
        return sorted(p.name for p in folder.iterdir() if p.is_file() and FIGURE_NAME.match(p.name))

    def figure_path(self, name: str) -> Path | None:
        return self.folder / "figures" / name if name in self.figures() else None

    def report_path(self) -> Path | None:
        path = self.folder / "report.html"
        return path if path.is_file() else None

    def status(self) -> dict[str, Any]:
        done, total = self.progress()
        return {"id": self.id, "state": self.state, "done": done, "total": total, "figures": self.figures(),
                "report": self.report_path() is not None, "error": self.error}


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
    """Sweeps under DATA/sweeps/<id>; one at a time (the sweep uses the whole machine)."""

    def __init__(self, data_dir: Path):
        self.root = data_dir / "sweeps"
        self._sweeps: dict[str, SweepRun] = {}
        self._lock = threading.Lock()

    def create(self) -> SweepRun:
        with self._lock:
            if any(s.state in ("running", "reporting") for s in self._sweeps.values()):
                raise RuntimeError("a sweep is already running")
            sweep_id = uuid.uuid4().hex[:12]
            folder = self.root / sweep_id
            folder.mkdir(parents=True)
            sweep = self._sweeps[sweep_id] = SweepRun(sweep_id, folder)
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
