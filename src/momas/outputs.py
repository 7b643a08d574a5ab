"""Output sinks: what a run writes besides its result, attached the same way by every surface.

An `OutputSink` is one output of a run: the trace (TSV, `--trace`), the sniff (JSON lines,
`--sniff`), the timed trajectory (JSON, `--timed-trajectory`; with the MuJoCo backend also executed
and its tracking error reported), the ROS 2 bag (MCAP, `--rosbag`) and the result JSON (`--json`).
The CLI (`momas run`), the web app's tasks, `momas.run` (the facade) and the sweep's runs hand
their sinks to `momas.api.run_task(..., outputs=[...])` (which attaches them through an
`OutputRun`; the web app also checks them with one when a task is created: a 422 before it
starts); nothing else wires an output in.

A sink's life, in order: `check(task)` before the run (an output path, the robot's limits:
InvalidInput naming the field); during the run, `on_row` sees every trace row and `on_message` every
ACL message (None: it does not listen); after it, `finish(result)` makes the output and returns what
the result JSON says of it (merged in `result.outputs`: momas.result.result_json carries them);
then `commit()` makes the files appear whole, or `discard()` (a failed run) leaves nothing.

To add an output format: a subclass here (or in its own module) and the surface's option that
builds it (CONTRIBUTING.md "Output sinks").
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from momas.control.task import Task, TaskResult, TraceRow
from momas.control.trace_log import TraceLog
from momas.errors import InvalidInput
from momas.io_atomic import check_output_path, output_error, sweep_stale_temp_files, write_text_atomic
from momas.result import result_json
from momas.robot.timed_trajectory import (BASE, DEFAULT_SAMPLE_HZ, check_sample_hz, coordinate_limits,
                                          timed_trajectory, trajectory_json)
from momas.trace import TraceFile, header_line, row_cells


class OutputSink:
    """One output of a run (the module's docstring: check, on_row / on_message, finish, commit or
    discard). `field`: the task option it comes from, named in its errors; `every_row`: it needs
    every trace row of the result (a long run then keeps them all)."""

    field = "output"
    every_row = False
    on_row: Callable[[TraceRow], None] | None = None
    on_message: Callable[[Any], None] | None = None

    def check(self, task: Task) -> None:
        """Refuse, before the run, what cannot be written (InvalidInput naming `field`)."""

    def finish(self, result: TaskResult) -> dict[str, Any]:
        """Make the output of the finished run; returns the result JSON's keys for it ({}: none)."""
        return {}

    def commit(self) -> None:
        """Make the output appear whole (after every sink has finished)."""

    def discard(self) -> None:
        """Leave nothing of the output (the run or another output failed)."""


class TraceSink(OutputSink):
    """The trace TSV (momas.trace), written row by row as the run records them: at `path` (whole at
    commit), or kept as text (`path` None: `text`, the sweep's runs, whose files the coordinating
    process writes)."""

    field = "trace"

    def __init__(self, path: str | Path | None = None):
        self.path = path
        self._file: TraceFile | None = None
        self._lines: list[str] = []
        self._task: Task | None = None

    def check(self, task: Task) -> None:
        self._task = task
        if self.path is None:
            self._lines.append(header_line(task))
            self.on_row = self._keep
            return
        check_output_path("trace", self.path)
        sweep_stale_temp_files(Path(self.path).resolve().parent, Path(self.path).name)
        try:
            self._file = TraceFile(self.path, task)
        except OSError as exc:
            raise output_error("trace", self.path, exc) from None
        self.on_row = self._file

    def _keep(self, row: TraceRow) -> None:
        self._lines.append("\t".join(row_cells(self._task, row)))

    @property
    def text(self) -> str:
        """The trace file's text (`path` None)."""
        return "\n".join(self._lines) + "\n"

    def commit(self) -> None:
        if self._file is not None:
            try:
                self._file.commit()
            except OSError as exc:
                raise output_error("trace", self.path, exc) from None

    def discard(self) -> None:
        if self._file is not None:
            self._file.discard()


class SniffSink(OutputSink):
    """Every ACL message as JSON lines (momas.sniffer.SniffLog), whole at commit."""

    field = "sniff"

    def __init__(self, path: str | Path):
        self.path = path
        self._log = None

    def check(self, task: Task) -> None:
        from momas.sniffer import SniffLog

        self._log = self.on_message = SniffLog(self.path)

    def commit(self) -> None:
        if self._log is not None:
            self._log.close()

    def discard(self) -> None:
        if self._log is not None:
            self._log.discard()


class TimedTrajectorySink(OutputSink):
    """The accepted states as a timed trajectory within the robot's limits, at `sample_hz`
    (momas.robot.timed_trajectory; JSON, compact); with `robot_backend` "mujoco" it is also
    executed in MuJoCo and the tracking error reported (momas.sim.mujoco_robot.track_trajectory).
    `trajectory`: the trajectory once finished (the bag's time line)."""

    field = "timed_trajectory"
    every_row = True

    def __init__(self, path: str | Path, sample_hz: float | None = None, robot_backend: str = "kinematic"):
        self.path, self.robot_backend = path, robot_backend
        self.sample_hz = DEFAULT_SAMPLE_HZ if sample_hz is None else sample_hz
        self.trajectory = None
        self._text: str | None = None

    def check(self, task: Task) -> None:
        check_output_path("timed_trajectory", self.path)
        check_sample_hz(self.sample_hz)
        movable = np.ones(BASE + task.model.n_joints, dtype=bool)
        movable[:BASE] = task.model.base.mobile
        coordinate_limits(task.model, movable)

    def finish(self, result: TaskResult) -> dict[str, Any]:
        rows = result.trace
        self.trajectory = trajectory = timed_trajectory(result.task.model, [row.state_key for row in rows],
                                                        self.sample_hz)
        self._text = json.dumps(trajectory_json(trajectory), separators=(",", ":"))
        summary = {"path": str(self.path), "duration_s": trajectory.duration_s, "samples": len(trajectory.t_s),
                   "sample_hz": trajectory.sample_hz, "states": len(rows)}
        if self.robot_backend == "mujoco":
            from momas.sim.mujoco_robot import track_trajectory

            summary["execution"] = track_trajectory(trajectory)
        return {"timed_trajectory": summary}

    def commit(self) -> None:
        if self._text is not None:
            try:
                write_text_atomic(self.path, self._text)
            except OSError as exc:
                raise output_error("timed_trajectory", self.path, exc) from None


class RosBagSink(OutputSink):
    """The run as a ROS 2 bag folder (MCAP; momas.ros_bag), on the time line of `timed` (a
    TimedTrajectorySink of the same run, finished before this one) or of the wall clock. The bag is
    made whole at finish (a folder renamed into place)."""

    field = "rosbag"
    every_row = True

    def __init__(self, path: str | Path, timed: TimedTrajectorySink | None = None):
        self.path, self.timed = path, timed
        self._recorder = None

    def check(self, task: Task) -> None:
        from momas.ros_bag import RunRecorder, check_bag_path

        check_bag_path(self.path)
        self._recorder = RunRecorder()
        self.on_row, self.on_message = self._recorder.row, self._recorder.message

    def finish(self, result: TaskResult) -> dict[str, Any]:
        from momas.ros_bag import write_bag

        trajectory = self.timed.trajectory if self.timed is not None else None
        return {"rosbag": write_bag(self.path, result.task, result.trace, self._recorder, trajectory)}


class ResultJsonSink(OutputSink):
    """The result JSON (momas.result.result_json, with every other sink's keys: put it last), as one
    line on `stream` at commit (`momas run --json`: stdout)."""

    field = "json"

    def __init__(self, stream: TextIO | None = None):
        self.stream = stream
        self.data: dict[str, Any] | None = None

    def finish(self, result: TaskResult) -> dict[str, Any]:
        self.data = result_json(result)
        return {}

    def commit(self) -> None:
        if self.data is not None:
            print(json.dumps(self.data), file=self.stream or sys.stdout)


def motion_sinks(timed_trajectory: str | Path | None, sample_hz: float | None, rosbag: str | Path | None,
                 robot_backend: str) -> list[OutputSink]:
    """The timed trajectory and bag sinks of a task's options (the bag on the trajectory's time line
    when there is one); sample_hz without a timed trajectory is InvalidInput."""
    if sample_hz is not None and timed_trajectory is None:
        raise InvalidInput("sample_hz", "only with --timed-trajectory (the rate of its samples)")
    sinks: list[OutputSink] = []
    timed = None
    if timed_trajectory is not None:
        timed = TimedTrajectorySink(timed_trajectory, sample_hz, robot_backend)
        sinks.append(timed)
    if rosbag is not None:
        sinks.append(RosBagSink(rosbag, timed))
    return sinks


class OutputRun:
    """The sinks of one run, attached: `check` them, then give the run `trace_log()` and
    `observer(...)`, then `finish(result)` (fills `result.outputs`), `commit()`; `discard()` on failure."""

    def __init__(self, sinks: Iterable[OutputSink] = ()):
        self.sinks = tuple(sinks)

    def check(self, task: Task) -> None:
        """Check every sink before the run (InvalidInput); the ones checked before a refusal are discarded."""
        for k, sink in enumerate(self.sinks):
            try:
                sink.check(task)
            except BaseException:
                for checked in self.sinks[:k]:
                    checked.discard()
                raise

    def trace_log(self, base: TraceLog | None = None) -> TraceLog | None:
        """The run's TraceLog: `base`'s (None: every row kept; a long run may keep only its first and
        last rows) with every row kept if a sink needs them, and the sinks' listeners after `base`'s."""
        if not self.sinks:
            return base
        listeners = [*(base.listeners if base is not None else ()),
                     *(sink.on_row for sink in self.sinks if sink.on_row is not None)]
        keep_all = base is None or base.keep_all or any(sink.every_row for sink in self.sinks)
        return TraceLog(keep_all=keep_all, listeners=listeners)

    def observer(self, first=None):
        """One observer calling `first` (if any), then each sink's (None for none)."""
        if not self.sinks:
            return first
        observers = [o for o in (first, *(sink.on_message for sink in self.sinks)) if o is not None]
        if len(observers) < 2:
            return observers[0] if observers else None
        return lambda message: [observer(message) for observer in observers]

    def finish(self, result: TaskResult) -> TaskResult:
        for sink in self.sinks:
            result.outputs.update(sink.finish(result))
        return result

    def commit(self) -> None:
        """Commit the sinks in order; one that fails discards the ones after it."""
        for k, sink in enumerate(self.sinks):
            try:
                sink.commit()
            except BaseException:
                for later in self.sinks[k + 1:]:
                    later.discard()
                raise

    def discard(self) -> None:
        for sink in self.sinks:
            sink.discard()
