"""Finished tasks of the web app, kept on disk under DATA/tasks so that they outlive the server.

Per task, written once when it ends (atomic files, docs/security.md):
- `ID.json`: the status of GET /api/tasks/ID (its `result` is the JSON of `momas run --json`), the
  request, and what the page shows of an ended task (world, agents panel, console);
- `ID.trace.tsv`: the trace (the file of `momas run --trace`);
- `ID.trajectory.json`: the states the 3-D view and the plots replay (tasks.TRAJECTORY_ROWS at most);
- `ID.timed_trajectory.json`, `ID.rosbag.zip`: the motion outputs its body asked for (task_outputs.py).
A running task is saved as `ID.running.json` (with its trajectory so far) when it starts and every
tasks.CHECKPOINT_ROUNDS rounds; one left at the next start (the server was stopped or killed while
it ran) becomes an ended task of state `failed` and status `interrupted`, with the rounds it had done.
A retention (`momas serve --keep-tasks N`; default: keep every task) deletes the oldest ended tasks
beyond N, and DELETE /api/tasks/ID deletes one; their ids are listed in `removed.txt` (one a line,
followed by "deleted" for a DELETE) and answer 410 Gone. The sniffer's messages are not stored: a
task read back from disk has none.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

from momas.io_atomic import write_text_atomic
from momas.present.run_figures import figure_bytes, read_trace, run_figure

REMOVED = "removed.txt"
RETENTION, DELETED = "retention", "deleted"  # why a task was removed
RUNNING, INTERRUPTED = ".running.json", "interrupted"  # a running task's checkpoint; its status after a server stop
# The record first: a task without it is not listed; then the motion outputs (task_outputs.py).
TASK_FILES = (".json", ".trace.tsv", ".trajectory.json", RUNNING, ".timed_trajectory.json", ".rosbag.zip")


class TaskFinished(Exception):
    """The task has ended: it can no longer be stopped or broken (HTTP 409)."""


def task_summary(task, status: dict[str, Any], error_mm: float | None, initial_error_mm: float | None) -> dict[str, Any]:
    """A task as the task list shows it (GET /api/tasks, the live stream): the status without its
    result and summary, the error now and at the start (mm), the moves made once it has ended (the
    result's `moves`), the controls, when it was created, its number."""
    return {"id": task.id, "number": task.number, "state": status["state"], "status": status["status"], "error": status["error"],
            "round": status["round"], "moves": (status.get("result") or {}).get("moves"),
            "error_mm": error_mm, "initial_error_mm": initial_error_mm,
            "paused": status.get("paused", False), "held": status.get("held", False),
            "pace_rounds_per_s": status.get("pace_rounds_per_s", task.request_json().get("pace_rounds_per_s")),
            "created_s": task.created_s}


class StoredTask:
    """An ended task read back from disk: what the API serves of it, without its live views. Only
    its summary (the task list's entry), its request and its console's length stay in memory; the
    rest (status with the result, world, agents, console) is read from ID.json when asked for."""

    def __init__(self, folder: Path, record: dict[str, Any]):
        self._folder = folder
        self.id: str = record["status"]["id"]
        self.state: str = record["status"]["state"]
        self.created_s: float = record["created_s"]
        self.number: int | None = record.get("number")  # None: a record of an older version (TaskManager numbers it)
        self.target_mm: list[float] = record["world"]["target_mm"]
        self._request: dict[str, Any] = record["request"]
        self._has_result = record["status"]["result"] is not None
        self._summary = self._entry(record)
        self.recorder = _StoredViews(self._record, len(record["views"]["console"]), record["status"]["round"])

    finished = threading.Event()
    finished.set()  # a stored task has ended

    def _record(self) -> dict[str, Any]:
        return json.loads((self._folder / f"{self.id}.json").read_text())

    def _entry(self, record: dict[str, Any]) -> dict[str, Any]:
        result = record["status"]["result"] or {}
        return task_summary(self, record["status"], result.get("error_mm"), result.get("initial_error_mm"))

    def status(self) -> dict[str, Any]:
        return self._record()["status"]

    def request_json(self) -> dict[str, Any]:
        return self._request

    def world(self) -> dict[str, Any]:
        return self._record()["world"]

    def has_result(self) -> bool:
        return self._has_result

    def trace_tsv(self) -> str:
        return (self._folder / f"{self.id}.trace.tsv").read_text()

    def trajectory(self) -> dict[str, Any]:
        return json.loads((self._folder / f"{self.id}.trajectory.json").read_text())

    def figure_file(self, name: str, fmt: str) -> bytes:
        figure = self._record()["figure"]
        run = read_trace(self._folder / f"{self.id}.trace.tsv", figure["joint_units"], figure["theta_unit"],
                         figure["target_mm"])
        return figure_bytes(run_figure(run, name, figure["title"]), fmt)

    def list_entry(self) -> dict[str, Any]:
        return {**self._summary, "number": self.number}  # the manager numbers a record that had none

    def stop(self) -> None:
        raise TaskFinished(f"task {self.id} has ended")

    def break_part(self, _part: str, _silent: bool = False) -> None:
        self.stop()

    pause = resume = step = stop

    def set_pace(self, _rounds_per_s: float | None) -> None:
        self.stop()


class _StoredViews:
    """The agents panel, console and sniffer window of a stored task, as they were when it ended
    (read from its record when asked for; the console's length is known without reading it)."""

    def __init__(self, record, console_lines: int, round_no: int):
        self._record = record
        self._console_lines = console_lines
        self.round = round_no

    def agents_snapshot(self) -> list[dict[str, Any]]:
        return self._record()["views"]["agents"]

    def console_since(self, index: int) -> list[str]:
        return self._record()["views"]["console"][index:] if index < self._console_lines else []

    def rounds_logged(self) -> tuple[int, int]:
        return (0, 0)  # the messages are not stored

    def messages(self, _first_round: int, _last_round: int) -> list[dict[str, Any]]:
        return []

    def sniff_text(self, _first_round: int, _last_round: int) -> str:
        return ""


class TaskStore:
    """DATA/tasks: ended tasks saved as they end, read back at start, pruned to `keep` (None: all)."""

    def __init__(self, folder: Path, keep: int | None = None):
        self.folder = folder
        self.keep = keep
        folder.mkdir(parents=True, exist_ok=True)
        removed = folder / REMOVED
        self._removed: dict[str, str] = {}  # id -> why (RETENTION or DELETED)
        for line in (removed.read_text().splitlines() if removed.exists() else ()):
            if words := line.split():
                self._removed[words[0]] = words[1] if len(words) > 1 else RETENTION
        self._lock = threading.Lock()

    def save_running(self, task_id: str, record: dict[str, Any], trajectory: dict[str, Any]) -> None:
        """Save what a running task has done (ID.running.json and its trajectory so far); `save`
        replaces it when the task ends. One left at a start is a task the server's stop interrupted."""
        write_text_atomic(self.folder / f"{task_id}.trajectory.json", json.dumps(trajectory, separators=(",", ":")))
        write_text_atomic(self.folder / f"{task_id}{RUNNING}", json.dumps(record, separators=(",", ":")))

    def _interrupted(self) -> None:
        """Each task that was running when the server stopped (SIGTERM, SIGKILL, a crash): stored
        as failed, status `interrupted`, with the rounds it had done at its last checkpoint."""
        for path in self.folder.glob(f"*{RUNNING}"):
            try:
                record = json.loads(path.read_text())
                status = record["status"]
                status.update(state="failed", status=INTERRUPTED, result=None, summary=None,
                              error=f"interrupted: the server stopped while the task ran (after round {status['round']})")
                record["views"]["console"].append(status["error"])
                write_text_atomic(self.folder / f"{status['id']}.json", json.dumps(record, separators=(",", ":")))
            except (OSError, ValueError, KeyError, TypeError):
                pass  # a torn file: nothing to keep
            path.unlink(missing_ok=True)

    def load(self) -> list[StoredTask]:
        """The stored tasks, oldest first (the interrupted ones among them)."""
        self._interrupted()
        tasks = []
        for path in self.folder.glob("*.json"):
            if path.name.endswith((".trajectory.json", ".timed_trajectory.json", RUNNING)):
                continue
            try:
                tasks.append(StoredTask(self.folder, json.loads(path.read_text())))
            except (OSError, ValueError, KeyError, TypeError):
                continue  # not a task record (a file of another version, a torn copy): skipped
        return sorted(tasks, key=lambda t: (t.created_s, t.id))

    def save(self, task_id: str, record: dict[str, Any], trace_tsv: str | None, trajectory: dict[str, Any]) -> StoredTask:
        """Write an ended task's files (the record last: a task is listed once all its files are there)."""
        if trace_tsv is not None:
            write_text_atomic(self.folder / f"{task_id}.trace.tsv", trace_tsv)
        write_text_atomic(self.folder / f"{task_id}.trajectory.json", json.dumps(trajectory, separators=(",", ":")))
        write_text_atomic(self.folder / f"{task_id}.json", json.dumps(record, separators=(",", ":")))
        (self.folder / f"{task_id}{RUNNING}").unlink(missing_ok=True)
        return StoredTask(self.folder, record)

    def prune(self, ended: list[str]) -> list[str]:
        """Delete the oldest of `ended` (ids, oldest first) beyond `keep`; returns the ids deleted."""
        if self.keep is None or len(ended) <= self.keep:
            return []
        gone = ended[:len(ended) - self.keep]
        self._remove(gone, RETENTION)
        return gone

    def delete(self, task_id: str) -> None:
        """Delete a task's files (DELETE /api/tasks/ID); it answers 410 Gone from then on."""
        self._remove([task_id], DELETED)

    def _remove(self, task_ids: list[str], why: str) -> None:
        with self._lock:
            with open(self.folder / REMOVED, "a") as removed:
                removed.write("".join(f"{task_id}{'' if why == RETENTION else ' ' + why}\n" for task_id in task_ids))
            for task_id in task_ids:
                self._removed[task_id] = why
                for suffix in TASK_FILES:
                    (self.folder / f"{task_id}{suffix}").unlink(missing_ok=True)

    def removed(self, task_id: str) -> str | None:
        """Why this task was removed (RETENTION or DELETED: 410 Gone), None if it was not."""
        with self._lock:
            return self._removed.get(task_id)
