"""The facade behind `momas.run`: one call from keyword arguments to a result a notebook can read.

`run(scenario=1, compat="thesis")` takes the fields of the task schema (momas.schema.TaskRequest,
surface units: mm, deg, joints from 1) as keywords and returns a `RunResult`: the task's
`momas.control.task.TaskResult` (status, iterations, trace...) with helpers to look at it:
`to_json()` (momas.result.result_json), `to_pandas()` (the trace as a DataFrame; needs pandas, the
`notebook` extra) and `plot(name)` (the figures of momas.present.run_figures; needs matplotlib).

`Controller(robot, **fields)` is the warm form, as an IK solver object: the task's fields resolved,
the agents and the kinematics built once; `.solve(target_mm)` runs one task per target (direct
runtime, the kinematic robot; through momas.api.run_task, with the controller's agents) and returns
the same RunResult as `run`.

Stability, as Mesa labels its features: the thesis's task (STABLE_FIELDS) is stable; the features
beyond the thesis (EXPERIMENTAL_FIELDS) are experimental: their fields, results and defaults may
still change between versions.
"""

from __future__ import annotations

import dataclasses
import math
import uuid
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from momas.api import build_agents, initial_state, resolve, run_task
from momas.control.supervisor import Supervisor
from momas.control.system_agents import system_agents
from momas.control.task import TaskResult
from momas.errors import InvalidInput, must_be
from momas.optional import require
from momas.outputs import OutputSink
from momas.result import result_json
from momas.runtime.options import RuntimeOptions
from momas.runtime.run_control import RunControl
from momas.robot.catalog import DEFAULT_ROBOT
from momas.schema import FIELDS, TaskRequest, warn_renamed
from momas.sim import DEFAULT_ROBOT_BACKEND
from momas.trace import TARGET_COLUMNS, surface_values, trace_header

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

STABLE_FIELDS = ("scenario", "target_mm", "base", "joints_q", "steps", "broken_joints", "broken_base", "compat",
                 "tolerance_mm", "max_rounds", "robot")
EXPERIMENTAL_FIELDS = tuple(name for name in FIELDS if name not in STABLE_FIELDS)

# Trace columns (momas.trace) -> DataFrame columns; the joints' and the heading's names take their unit.
_FRAME_NAMES = {"iteration": "round", "X_Base": "base_x_mm", "Y_Base": "base_y_mm", "X_E": "effector_x_mm", "Y_E": "effector_y_mm",
                "Z_E": "effector_z_mm", "Error_mm": "error_mm",
                **{name: f"target_{name[0].lower()}_mm" for name in TARGET_COLUMNS}}


@dataclasses.dataclass
class RunResult(TaskResult):
    """A finished task (every field and property of TaskResult) with helpers for a notebook.

    Units: the surface units of momas.result (mm; each joint in deg, or mm if prismatic; the base
    heading in deg, or in the original program's units, rad, with compat="thesis")."""

    @classmethod
    def of(cls, result: TaskResult) -> "RunResult":
        """`result` as a RunResult (a shallow copy: the trace and the task are shared)."""
        return cls(**{f.name: getattr(result, f.name) for f in dataclasses.fields(TaskResult)})

    def to_json(self) -> dict[str, Any]:
        """The result as the JSON object of `momas run --json` (momas.result.result_json)."""
        return result_json(self)

    def to_pandas(self) -> "pandas.DataFrame":
        """The trace as a DataFrame, one row per accepted move (row 0: the initial state).

        Columns: round (the round of the row's move); iteration, its deprecated name (the same values;
        docs/cli.md, Vocabulary); q1_deg..qn_deg (q3_mm for a prismatic joint 3); base_x_mm, base_y_mm,
        base_theta_deg (base_theta_rad with compat="thesis"); effector_x_mm, effector_y_mm,
        effector_z_mm (world frame); error_mm; and target_x_mm.. with a moving target."""
        require("pandas", "to_pandas")
        import pandas

        header = trace_header(self.task.model.n_joints, self.task.trajectory is not None)
        rows = [[row.round, *values] for row, values in zip(self.trace, surface_values(self))]
        frame = pandas.DataFrame(rows, columns=[self._column(name) for name in header])
        frame.insert(1, "iteration", frame["round"])  # deprecated: round
        return frame

    def _column(self, trace_name: str) -> str:
        if trace_name.startswith("Q"):
            return f"q{trace_name[1:]}_{self.task.model.joints[int(trace_name[1:]) - 1].surface_unit}"
        if trace_name == "Theta_Base":
            return "base_theta_rad" if self.task.mode.thesis else "base_theta_deg"
        return _FRAME_NAMES.get(trace_name, trace_name)

    def plot(self, name: str = "error", title: str | None = None) -> "Figure":
        """The figure `name` of this run: "error", "joints", "base" or "path3d" (RUN_FIGURES of
        momas.present.run_figures), a matplotlib Figure titled by the scenario or the target."""
        require("matplotlib", "plot")
        from momas.present.run_figures import RUN_FIGURES, run_figure, run_title, trace_columns

        if name not in RUN_FIGURES:
            raise must_be("name", f"one of {', '.join(RUN_FIGURES)}", f"{name!r}")
        return run_figure(trace_columns(self), name, title or run_title(self.task))


def run(*, runtime: str = "direct", robot_backend: str = DEFAULT_ROBOT_BACKEND, observer=None,
        options: RuntimeOptions | None = None, outputs: Iterable[OutputSink] = (), control: RunControl | None = None,
        **fields: Any) -> RunResult:
    """Run one task to its end and return its RunResult.

    fields: the task, as the keywords of momas.schema.TaskRequest (`momas schema` lists them with
    their units and ranges), e.g. run(scenario=1, compat="thesis") or
    run(target_mm=(600, 0, 900), robot="planar3"). Bad input raises momas.errors.InvalidInput
    "field: why". runtime, robot_backend, observer, options, outputs, control: as momas.api.run_task (outputs:
    the files to write, momas.outputs sinks, e.g. [TraceSink("t.tsv"), TimedTrajectorySink("t.json")];
    what they report is in `to_json()`).

    Stable: scenario, target_mm, base, joints_q, steps, broken_joints, broken_base, compat,
    tolerance_mm, max_rounds, robot.
    Experimental (beyond the thesis; may change): step_policy, min_steps, escapes, seed,
    fault_round, silent_fault, target_orientation_deg, orientation_weight_mm_per_deg,
    trajectory, trajectory_params, obstacles, clearance_mm; runtime "spade" and the simulator robot backends.
    """
    result = run_task(TaskRequest(**fields), runtime=runtime, observer=observer, options=options,
                      robot_backend=robot_backend, outputs=outputs, control=control)
    return RunResult.of(result)


# Fields a Controller does not take: the target is solve's, and a moving target needs its own task.
_PER_TARGET_FIELDS = ("scenario", "target_mm", "trajectory", "trajectory_params")


class Controller:
    """A controller kept warm between targets, as an inverse-kinematics solver object is.

    Controller(robot="robuter_ulm", tolerance_mm=0.01) takes the task schema's fields (momas.schema,
    surface units) except scenario, target_mm and the trajectory ones; they are checked and resolved
    once, the agents, their kinematics and the supervisor's set-up built once. `solve(target_mm)`
    runs one task to that target (direct runtime, kinematic robot) from the controller's initial
    state, or from `base` / `joints_q` if given (surface units), and returns its RunResult, the
    same as momas.run with the same fields. Not thread-safe: one solve at a time.
    """

    def __init__(self, robot: str = DEFAULT_ROBOT, **fields: Any):
        given = sorted(set(fields) & set(_PER_TARGET_FIELDS))
        if given:
            raise InvalidInput(given[0], "a Controller takes the target in solve(target_mm); "
                               f"not allowed: {', '.join(_PER_TARGET_FIELDS)}")
        self.request = TaskRequest(robot=robot, target_mm=(0.0, 0.0, 0.0), **fields)
        self.task = resolve(self.request)
        supervisor, agents = build_agents(self.task)
        self._roster, self._kinematics = supervisor.roster, supervisor.kinematics
        self._contractors = [agent for agent in agents if agent.name in self._roster]

    def solve(self, target_mm, *, base=None, joints_q=None, joints_deg=None) -> RunResult:
        """Run the task to `target_mm` (X, Y, Z, world frame, mm); returns its RunResult. `joints_deg`:
        the deprecated name of `joints_q` (a DeprecationWarning; docs/cli.md, Vocabulary)."""
        if joints_deg is not None:
            warn_renamed("joints_deg", "joints_q")
            joints_q = joints_deg if joints_q is None else joints_q
        target = tuple(target_mm) if isinstance(target_mm, (tuple, list)) else ()
        if len(target) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                        for v in target):
            raise must_be("target_mm", "3 finite numbers (mm)", f"{target_mm!r}")
        task = self.task
        initial = task.initial
        if base is not None or joints_q is not None:
            state = initial
            initial = initial_state(task.model, task.mode,
                                    tuple(base) if base is not None else
                                    (state.base_x_mm, state.base_y_mm, task.mode.heading_from_rad(state.base_theta_rad)),
                                    tuple(joints_q) if joints_q is not None else
                                    tuple(spec.to_surface(q) for q, spec in zip(state.q, task.model.joints)))
        task = dataclasses.replace(task, target_mm=tuple(float(v) for v in target), initial=initial)
        return RunResult.of(run_task(task, agents=self._warm_agents))

    def _warm_agents(self, task, robot, trace, control) -> tuple[Supervisor, list]:
        """The agents of `task` for momas.api.run_task: the controller's contractors reset, a new
        supervisor on their kinematics, the system agents the task needs."""
        for agent in self._contractors:
            agent.reset()
        supervisor = Supervisor(task, self._roster, self._kinematics, conversation_id=f"task-{uuid.uuid4().hex[:12]}",
                                robot=robot, trace=trace, control=control)
        return supervisor, [*self._contractors, *system_agents(task)]
