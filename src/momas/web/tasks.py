"""Tasks of the web app: each runs in a worker thread, observed by a TaskRecorder.

Every task runs through momas.api.run_task, on either runtime, with a run control
(momas.runtime.run_control) that carries the browser's controls: pace (rounds per second, so that
a person can watch), pause, single rounds, stop and faults (applied when the next round opens).
Pacing and pausing never change the result.
"""

from __future__ import annotations

import threading
import time
import uuid
from collections import OrderedDict
from pathlib import Path
from typing import Any

from momas.api import resolve, run_task
from momas.control.contract_terms import contractor_roster
from momas.control.task import Task, TaskResult
from momas.limits import DEFAULT_MAX_RUNNING_TASKS
from momas.optional import require
from momas.outputs import OutputRun
from momas.present.run_figures import result_figure_png, run_title
from momas.present.summary import result_summary
from momas.result import result_json
from momas.robot.catalog import DEFAULT_ROBOT
from momas.runtime.run_control import RunControl
from momas.sim import DEFAULT_ROBOT_BACKEND
from momas.trace import trace_text
from momas.web.recorder import TaskRecorder
from momas.web.scene import states_payload, task_world, thin_indices
from momas.web.schemas import TaskBody, body_json
from momas.web.task_outputs import output_sinks, pack_outputs
from momas.web.task_store import (RETENTION, StoredTask, TaskFinished, TaskStore,  # noqa: F401 (TaskFinished: the app's)
                                  task_summary)

ENDED_IN_MEMORY = 5  # ended tasks kept whole in memory (with the sniffer's messages); older ones: summaries (docs/limits.md)
CHECKPOINT_ROUNDS = 1000  # a running task's record is saved this often: what was done survives a server kill
TRAJECTORY_ROWS = 5000  # states in a trajectory download for the 3-D replay and plots (thinned beyond)


class TooManyTasks(Exception):
    """The concurrent task limit is reached (HTTP 429)."""


class TaskNotPaused(Exception):
    """A single round was asked of a task that is not paused (HTTP 409)."""


class TaskRunning(Exception):
    """A running task cannot be deleted (HTTP 409)."""


class TaskGone(KeyError):
    """The task was deleted by the retention (HTTP 410)."""


class WebTask:
    """One task: its request, its live views, and its result when done. `number`: its place in the
    order the server started its tasks (1, 2, ...), what every tab calls it ("#3")."""

    def __init__(self, task_id: str, number: int, body: TaskBody, task: Task, folder: Path):
        self.id = task_id
        self.folder = folder  # where its outputs are written (the task store's)
        self.number = number
        self.body = body
        self.task = task
        self.runtime = body.runtime
        self._outcome = "running"  # "done" or "failed" once run() has its result; `state` waits for the store
        self.error: str | None = None
        self.result: TaskResult | None = None
        self.result_json: dict[str, Any] | None = None
        self.summary: str | None = None
        self.finished = threading.Event()
        self.created_s = time.time()
        self.stored: StoredTask | None = None  # its copy on disk once ended (TaskManager)
        self.on_checkpoint = None  # called with this task every CHECKPOINT_ROUNDS rounds (the manager saves it)
        self._checkpoint_round = 0
        # The outputs it asked for (a timed trajectory, a bag; task_outputs.py), checked now: 422.
        self.outputs = OutputRun(output_sinks(body, folder, task_id))
        self.outputs.check(task)
        if body.robot_backend != DEFAULT_ROBOT_BACKEND:
            require(body.robot_backend, "robot_backend")
        roster = contractor_roster(task.model)  # as every runtime's
        # The target shown until round 1's CFP says it: a moving target's position at round 0.
        self.recorder = TaskRecorder(roster, task.target_mm if task.trajectory is None else task.trajectory.target_mm(0))
        # The browser's controls, on either runtime: the runtime waits at the rounds (run_control.py).
        self.control = RunControl(roster, body.pace_rounds_per_s, on_hold=lambda: self.recorder.log(
            f"round {self.recorder.round}: paused (its agents not asked yet)"))
        if body.paused:
            self.control.pause()  # held when round 1 opens
        self.supervisor = None  # the running task's, once its agents are built (run_task's on_supervisor)
        self.recorder.log(f"started: {describe(body)}")

    def run(self, on_end=None) -> None:
        """The worker thread's body: run to the end, keep the result or the error, then `on_end(self)`
        (the manager stores it) before the task says it has ended."""
        try:
            result = run_task(self.task, runtime=self.runtime, observer=self._observe,
                              robot_backend=self.body.robot_backend, outputs=self.outputs.sinks,
                              control=self.control, on_supervisor=self._started)
            pack_outputs(result, self.folder, self.id)
            data = result_json(result)
            self.result, self.result_json, self.summary = result, data, result_summary(result, data)
            for line in self.summary.splitlines():
                self.recorder.log(line)
            self._outcome = "done"
        except Exception as exc:  # a runtime error must reach the browser, not kill the server
            self.error = f"{exc.__class__.__name__}: {exc}"
            self.recorder.log(f"failed: {self.error}")
            self._outcome = "failed"
        finally:
            if on_end is not None:
                on_end(self)
            self.finished.set()

    def _started(self, supervisor) -> None:
        self.supervisor = supervisor

    def _observe(self, message) -> None:
        self.recorder.observe(message)
        if self.on_checkpoint is not None and self.recorder.round >= self._checkpoint_round + CHECKPOINT_ROUNDS:
            self._checkpoint_round = self.recorder.round
            self.on_checkpoint(self)

    def break_part(self, part: str, silent: bool = False) -> None:
        """Break `part` (joint1..jointn, base) from the next round on."""
        self._live_control().break_part(part, silent)  # InvalidInput("part", ...) for a name not in the roster
        self.recorder.log(f"round {self.recorder.round}: {part} broken by the operator"
                          f"{' (silently)' if silent else ''}, from the next round")

    def stop(self) -> None:
        self._live_control().stop()
        self.recorder.log(f"round {self.recorder.round}: stop requested")

    def pause(self) -> None:
        """Hold the task at the next round it opens (run_control.py)."""
        self._live_control().pause()
        self.recorder.log(f"round {self.recorder.round}: pause asked (held when the next round opens)")

    def resume(self) -> None:
        self._live_control().resume()
        self.recorder.log(f"round {self.recorder.round}: resumed")

    def step(self) -> None:
        """Let a paused task run exactly one more round (TaskNotPaused if it is not paused)."""
        control = self._live_control()
        if not control.paused:
            raise TaskNotPaused(f"task {self.id} is not paused: pause it first")
        control.step()

    def set_pace(self, rounds_per_s: float | None) -> None:
        """Run at `rounds_per_s` from the next round on (None: full speed)."""
        self._live_control().set_pace(rounds_per_s)
        self.recorder.log(f"round {self.recorder.round}: pace "
                          + (f"{rounds_per_s:g} rounds/s" if rounds_per_s else "full speed"))

    def controls(self) -> dict[str, Any]:
        """The simulator controls' state: paused (asked), held (waiting at a round), the pace."""
        control = self.control
        running = not self.finished.is_set()
        return {"paused": running and control.paused, "held": running and control.held,
                "pace_rounds_per_s": control.rounds_per_s}

    def _live_control(self) -> RunControl:
        if self.finished.is_set():
            raise TaskFinished(f"task {self.id} has ended")
        return self.control

    def rows(self, start: int) -> tuple[list[int], list[tuple[float, ...]], list[float], list[tuple[float, ...]]]:
        """Rounds, state keys, errors and targets (mm) of the states from index `start`.

        While running: the states the supervisor sent in its INFORMs (row i is state i) with
        their round's target; once done: the trace (a static target's rows carry the task's target).
        """
        if self.result is not None:
            trace, static = self.result.trace[start:], self.task.target_mm
            return ([r.round for r in trace], [r.state_key for r in trace], [r.error_mm for r in trace],
                    [r.target_mm or static for r in trace])
        recorder = self.recorder
        states, errors, targets = recorder.states[start:], recorder.errors_mm[start:], recorder.targets_mm[start:]
        count = min(len(states), len(errors), len(targets))
        return list(range(start, start + count)), states[:count], errors[:count], targets[:count]

    @property
    def state(self) -> str:
        """"running" until the task has ended and been stored (a client that sees "done" then finds it
        in the task list and on disk), then "done" or "failed"."""
        return self._outcome if self.finished.is_set() else "running"

    def status(self) -> dict[str, Any]:
        return {**self._status(self.state), **self.controls()}

    def list_entry(self) -> dict[str, Any]:
        """What the task list shows (task_summary), without the trajectory."""
        errors = self.recorder.errors_mm
        if self.result_json is not None:
            last, initial = self.result_json["error_mm"], self.result_json["initial_error_mm"]
        else:
            last, initial = (errors[-1], errors[0]) if errors else (None, None)
        return task_summary(self, self.status(), last, initial)

    def _status(self, state: str) -> dict[str, Any]:
        return {"id": self.id, "state": state, "status": self.result.status if self.result else None,
                "error": self.error, "round": self.recorder.round, "result": self.result_json,
                "summary": self.summary}

    @property
    def target_mm(self) -> list[float]:
        return list(self.task.target_mm)

    def request_json(self) -> dict[str, Any]:
        return body_json(self.body)

    def world(self) -> dict[str, Any]:
        return task_world(self.task)

    def has_result(self) -> bool:
        return self.result is not None

    def trace_tsv(self) -> str:
        return trace_text(self.result)

    def trajectory(self) -> dict[str, Any]:
        return rows_payload(self, 0, TRAJECTORY_ROWS)

    def figure_file(self, name: str, fmt: str) -> bytes:
        """The figure `name` as a `fmt` file (run_figures.FIGURE_FORMATS)."""
        return result_figure_png(self.result, name, fmt)

    def record(self) -> dict[str, Any]:
        """What the task store keeps of this ended task (task_store.StoredTask reads it back)."""
        model = self.task.model
        return {"status": self._status(self._outcome), "request": self.request_json(), "created_s": self.created_s,
                "number": self.number, "world": self.world(),
                "views": {"agents": self.recorder.agents_snapshot(), "console": self.recorder.console_since(0)},
                "figure": {"joint_units": [j.surface_unit for j in model.joints], "theta_unit": self.task.mode.theta_unit,
                           "target_mm": list(self.task.target_mm), "title": run_title(self.task)}}


def rows_payload(task: WebTask, start: int, limit: int) -> dict:
    """The states of `task` from index `start`, at most `limit` (evenly thinned), for the browser."""
    iterations, keys, errors, targets = task.rows(start)
    picked = thin_indices(len(keys), limit)
    payload = states_payload(task.task.model, task.task.mode, [iterations[i] for i in picked],
                             [keys[i] for i in picked], [errors[i] for i in picked], [targets[i] for i in picked])
    payload["next"] = start + len(keys)  # where the next batch starts
    return payload


def describe(body: TaskBody) -> str:
    """A one-line description of a task for the console."""
    what = f"scenario {body.scenario}" if body.scenario is not None else f"target {tuple(body.target_mm or ())}"
    parts = [what, "steps (" + ", ".join(f"{v:g}" for v in body.steps) + ")"]
    if body.robot != DEFAULT_ROBOT:
        parts.insert(0, f"robot {body.robot}")
    if body.step_policy not in (None, "fixed"):
        parts.append(f"{body.step_policy} footsteps")
    if body.broken_joints:
        parts.append("joints " + ",".join(map(str, body.broken_joints)) + " broken")
    if body.broken_base:
        parts.append("base broken")
    parts.append("thesis-compatible" if body.compat else "normal mode")
    parts.append(f"{body.runtime} runtime")
    if body.robot_backend != DEFAULT_ROBOT_BACKEND:
        parts.append(f"{body.robot_backend} backend")
    if body.pace_rounds_per_s:
        parts.append(f"{body.pace_rounds_per_s:g} rounds/s")
    if body.paused:
        parts.append("paused before round 1")
    return ", ".join(parts)


class TaskManager:
    """Creates tasks, enforces the concurrent task limit, finds tasks by id; ended tasks go to the
    store (DATA/tasks) and are read back from it at start."""

    def __init__(self, store: TaskStore, max_running: int = DEFAULT_MAX_RUNNING_TASKS):
        self.max_running = max_running
        self.store = store
        self._tasks: OrderedDict[str, WebTask | StoredTask] = OrderedDict((t.id, t) for t in store.load())
        self._last_number = 0  # the number of the last task started; a record of an older version has none
        for stored in self._tasks.values():
            stored.number = stored.number or self._last_number + 1
            self._last_number = max(self._last_number, stored.number)
        self._lock = threading.Lock()

    def create(self, body: TaskBody) -> WebTask:
        """Validate `body` (InvalidInput naming the field) and start the task in a worker thread; over
        the limit, TooManyTasks before the task is even resolved (and again after: another may have started)."""
        self._check_limit()
        task = resolve(body.request())
        with self._lock:
            self._check_limit()
            self._last_number += 1
            web_task = WebTask(uuid.uuid4().hex[:12], self._last_number, body, task, self.store.folder)
            self._tasks[web_task.id] = web_task
        web_task.on_checkpoint = self._checkpoint
        self._checkpoint(web_task)  # a server stopped or killed while it runs: `interrupted` at the next start
        threading.Thread(target=web_task.run, args=(self._ended,), name=f"momas-task-{web_task.id}", daemon=True).start()
        return web_task

    def _check_limit(self) -> None:
        running = sum(1 for t in list(self._tasks.values()) if not t.finished.is_set())
        if running >= self.max_running:
            raise TooManyTasks(f"{running} tasks are running (the limit is {self.max_running}); "
                               "wait for one to end or stop one")

    def _checkpoint(self, web_task: WebTask) -> None:
        """Save what a running task has done (task_store.TaskStore.save_running)."""
        try:
            self.store.save_running(web_task.id, web_task.record(), web_task.trajectory())
        except OSError as exc:
            web_task.recorder.log(f"not saved on disk: {exc.strerror or exc}")

    def _ended(self, web_task: WebTask) -> None:
        """Store an ended task, apply the retention, and keep at most ENDED_IN_MEMORY ended tasks whole."""
        try:
            trace = web_task.trace_tsv() if web_task.has_result() else None
            stored = self.store.save(web_task.id, web_task.record(), trace, web_task.trajectory())
        except OSError as exc:  # a full disk must not lose the task while the server runs
            web_task.recorder.log(f"not stored on disk: {exc.strerror or exc}")
            return
        with self._lock:
            ended = [tid for tid, t in self._tasks.items() if t.finished.is_set() or t is web_task]
            for tid in self.store.prune(ended):
                del self._tasks[tid]
            web_task.stored = stored
            whole = [tid for tid in ended if getattr(self._tasks.get(tid), "stored", None) is not None]
            for tid in whole[:max(0, len(whole) - ENDED_IN_MEMORY)]:
                self._tasks[tid] = self._tasks[tid].stored

    def get(self, task_id: str) -> WebTask | StoredTask:
        """The task `task_id`; KeyError if there is none (TaskGone if the retention deleted it)."""
        with self._lock:
            if task_id in self._tasks:
                return self._tasks[task_id]
        why = self.store.removed(task_id)
        if why is not None:
            raise TaskGone(f"task {task_id} was deleted " + ("by the retention (momas serve --keep-tasks)"
                                                             if why == RETENTION else "(DELETE /api/tasks/{id})"))
        raise KeyError(task_id)

    def all(self) -> list[WebTask | StoredTask]:
        with self._lock:
            return list(self._tasks.values())

    def delete(self, task_id: str) -> None:
        """Forget an ended task and delete its files (TaskRunning if it runs; KeyError, TaskGone as `get`)."""
        if not self.get(task_id).finished.is_set():
            raise TaskRunning(f"task {task_id} is running: stop it first")
        with self._lock:
            self._tasks.pop(task_id, None)
        self.store.delete(task_id)

    def stop_all(self) -> None:
        for task in self.all():
            if isinstance(task, WebTask) and not task.finished.is_set():
                task.control.stop()
