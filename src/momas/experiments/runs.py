"""One run of an experiment: what it is (`RunSpec`), how it runs, and the row it gives.

A run is one target (a thesis scenario or a random reachable target) solved by one method under
one fault case: the Contract-Net agents with one footstep triple, or a classical IK baseline
(momas.experiments.classical). Runs are plain frozen dataclasses so that they pickle to worker
processes and Dask workers; `execute_run` is the worker function and returns the result row
(surface units: mm, deg) with the trace text, so that only the coordinating process writes files.
What every run of a sweep shares travels by value with the runs (`RunInputs`: the robot model as a
document, the deployment file's text, the momas version), so that a worker started in another
folder or on another host reads no file of the coordinator's.

To add a dimension (for example an adaptive step policy), add a field to `RunSpec`, give it a
part in `run_id`, pass it on in `request`, and list its column in `result_columns`.
"""

from __future__ import annotations

import atexit
import math
import os
import shutil
import socket
import tempfile
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from momas.api import TaskRequest, resolve, run_task
from momas.errors import InvalidInput
from momas.experiments.fault_cases import FAULTS
from momas.experiments.vary import COLUMN_FIELDS, value_text
from momas.io_atomic import SECRET_MODE, write_text_atomic
from momas.outputs import TraceSink
from momas.result import result_json
from momas.robot.document import model_from_document
from momas.robot.model import RobotModel
from momas.runtime.options import RuntimeOptions
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario
from momas.schema import DEFAULT_STEPS, default_of
from momas.versions import momas_version

AGENTS = "agents"


def result_columns(n_joints: int) -> tuple[str, ...]:
    """The columns of a result row for a robot of `n_joints` joints (q1..qn: deg, mm if prismatic)."""
    return (
        "run_id", "method", "target_id", "scenario", "joint_step", "base_translation_step", "base_rotation_step",
        "fault", "status", "iterations", "rounds", "moves", "initial_error_mm", "error_mm",
        *(f"q{k}" for k in range(1, n_joints + 1)), "base_x_mm", "base_y_mm", "base_theta", "theta_unit",
        "target_x_mm", "target_y_mm", "target_z_mm", "robot", "compat", "runtime", "runtime_s",
    )


@dataclass(frozen=True)
class RunSpec:
    """One run in surface units.

    target_id: "s1".."s5" for a thesis scenario, "r<k>" for the k-th random target; scenario: the
    scenario number or None; target_mm: the target (world frame, mm) when it is not a scenario
    (base and arm then start at zero); steps: (joint deg, base translation mm, base rotation deg or
    thesis units), None for classical methods; fault: a key of momas.experiments.fault_cases.FAULTS; method: AGENTS or a
    classical method name; robot: a built-in robot name, synthetic:N or a robot file (--robot);
    step_policy: how the agents' footsteps change during the run (momas.control.step_policy);
    runtime, runtime_options: where the agents run (momas.runtime; classical methods ignore them);
    varied: the `--vary` fields of the run, ((field, value), ...), applied last (momas.experiments.vary).
    The task fields' defaults and ranges are the task schema's (momas.schema).
    """

    target_id: str
    scenario: int | None
    target_mm: tuple[float, float, float] | None
    steps: tuple[float, float, float] | None
    fault: str
    compat: str | None = None
    method: str = AGENTS
    tolerance_mm: float = default_of("tolerance_mm")
    max_rounds: int = default_of("max_rounds")
    robot: str = default_of("robot")
    step_policy: str = "fixed"  # a sweep compares footsteps: the thesis's fixed ones unless told
    runtime: str = "direct"
    runtime_options: RuntimeOptions | None = None
    varied: tuple[tuple[str, Any], ...] = ()

    @property
    def run_id(self) -> str:
        """A file-name-safe identifier, unique within a sweep."""
        varied = "".join(f"_{name}-{value_text(value)}" for name, value in self.varied)
        if self.method == AGENTS:
            j, t, r = self.steps  # type: ignore[misc]
            return f"{self.target_id}_j{j:g}_t{t:g}_r{r:g}_{self.fault}{varied}"
        return f"{self.target_id}_{self.method}_{self.fault}{varied}"

    def request(self) -> TaskRequest:
        """The task this run solves, checked by the task schema (for classical methods the steps are
        irrelevant: the schema's default)."""
        fields = {"scenario": self.scenario, "target_mm": self.target_mm, "steps": self.steps or DEFAULT_STEPS,
                  "compat": self.compat, "tolerance_mm": self.tolerance_mm, "max_rounds": self.max_rounds,
                  "robot": self.robot, "step_policy": self.step_policy, **FAULTS[self.fault].request_fields}
        return TaskRequest(**{**fields, **dict(self.varied)})


def check_cases(request: TaskRequest, scenarios: tuple[int, ...], faults: tuple[str, ...]) -> RobotModel:
    """Validate the settings of a set of runs before any of them runs; return their robot model.

    `request`: any one of the runs (its robot, mode, tolerance... are shared by all). Then each
    thesis scenario must apply to the robot (its initial joints carry over, momas.api) and each
    fault case (its parts exist). Raises InvalidInput naming the field, for a case that does not
    apply the option (scenarios, faults) and the cases that do.
    """
    shared = replace(request, scenario=None, target_mm=request.target_mm or (0.0, 0.0, 0.0), broken_joints=(),
                     broken_base=False)
    model = resolve(shared).model

    def applies(**fields) -> str | None:
        try:
            resolve(replace(shared, **fields))
        except InvalidInput as exc:
            return str(exc)
        return None

    for scenario in scenarios:
        if applies(scenario=scenario, target_mm=None) is not None:
            joints = ",".join(f"{q:g}" for q in thesis_scenario(scenario).joints_deg)
            fitting = [str(s) for s in THESIS_SCENARIOS if applies(scenario=s, target_mm=None) is None]
            raise InvalidInput("scenarios", f"scenario {scenario} starts from joints {joints} (deg), which robot "
                               f"{request.robot} ({model.n_joints} joints) cannot take; scenarios that can: "
                               f"{', '.join(fitting) or 'none'}")
    for fault in faults:
        why = applies(**FAULTS[fault].request_fields)
        if why is not None:
            fitting = [key for key, case in FAULTS.items() if applies(**case.request_fields) is None]
            raise InvalidInput("faults", f"{fault} does not apply to robot {request.robot} ({why}); "
                               f"fault cases that do: {', '.join(fitting)}")
    return model


@dataclass(frozen=True)
class RunInputs:
    """What the runs of a sweep share besides their RunSpec, shipped by value to the workers.

    robot_document: the robot as loaded from the sweep's --robot, before any mode applies
    (momas.robot.document.robot_document: mm, rad); deployment_text: the deployment file's text
    (the spade runtime with --xmpp; None otherwise); momas_version: the coordinator's, which the
    worker's momas must equal (InvalidInput naming the worker's version otherwise).
    """

    robot_document: dict[str, Any]
    deployment_text: str | None = None
    momas_version: str = field(default_factory=momas_version)

    def check_version(self) -> None:
        """Raise InvalidInput (one line) if this process's momas is not the coordinator's (a worker
        that joined the cluster after the sweep checked them all)."""
        if self.momas_version != momas_version():
            raise InvalidInput("scheduler", f"a worker on {socket.gethostname()} (pid {os.getpid()}) runs momas "
                               f"{momas_version()}, this sweep momas {self.momas_version}; install momas "
                               f"{self.momas_version} on every worker")


_deployment_files: dict[str, str] = {}
_deployment_lock = threading.Lock()


def deployment_file(text: str) -> str:
    """The path of a private file (mode 0600, in a folder of this process removed at exit) holding
    `text`, the deployment a sweep shipped: one file per distinct text, for the spade runtime,
    which reads its deployment from a file."""
    with _deployment_lock:
        path = _deployment_files.get(text)
        if path is None:
            folder = Path(tempfile.mkdtemp(prefix="momas-deployment-"))  # 0700
            atexit.register(shutil.rmtree, folder, True)
            path = _deployment_files[text] = str(folder / "deployment.json")
            write_text_atomic(path, text, SECRET_MODE)
        return path


def execute_run(spec: RunSpec, inputs: RunInputs | None = None) -> tuple[dict[str, object], str | None]:
    """Run `spec`; return its result row (result_columns) and its trace text (None for classical).
    `inputs`: the robot and deployment shipped with the run (None: read spec.robot and the
    deployment option's file here)."""
    start = time.perf_counter()
    model, options = None, spec.runtime_options
    if inputs is not None:
        inputs.check_version()
        model = model_from_document(inputs.robot_document)
        if inputs.deployment_text is not None and options is not None:
            options = replace(options, deployment=deployment_file(inputs.deployment_text))
    task = resolve(spec.request(), model)
    if spec.method == AGENTS:
        trace = TraceSink()  # kept as text: the coordinating process writes the files
        data = result_json(run_task(task, spec.runtime, None, options, outputs=[trace]))
        text = trace.text
    else:
        from momas.experiments.classical import solve_classical

        data = solve_classical(spec.method, task).as_json()
        text = None
    return result_row(spec, data, time.perf_counter() - start), text


def result_row(spec: RunSpec, data: dict, runtime_s: float) -> dict[str, object]:
    """A CSV row from a result JSON (the shape of `momas run --json`)."""
    steps = spec.steps or (None, None, None)
    row: dict[str, object] = {
        "run_id": spec.run_id, "method": spec.method, "target_id": spec.target_id,
        "scenario": spec.scenario, "joint_step": steps[0], "base_translation_step": steps[1],
        "base_rotation_step": steps[2], "fault": spec.fault, "status": data["status"],
        "iterations": data["iterations"], "rounds": data.get("rounds"), "moves": data.get("moves"),
        "initial_error_mm": data["initial_error_mm"], "error_mm": data["error_mm"],
    }
    for k, q in enumerate(data["joints_deg"]):  # the result JSON and the classical solvers both give joints_deg
        row[f"q{k + 1}"] = q
    base = data["base"]
    row.update(base_x_mm=base["x_mm"], base_y_mm=base["y_mm"], base_theta=base["theta"],
               theta_unit=base["theta_unit"])
    row.update(zip(("target_x_mm", "target_y_mm", "target_z_mm"), data["target_mm"]))
    row.update(robot=spec.robot, compat=spec.compat or "", runtime=data.get("runtime", ""), runtime_s=runtime_s)
    row.update((name, value_text(value)) for name, value in spec.varied if name not in COLUMN_FIELDS)
    return row


def format_cell(value: object) -> str:
    """CSV text of a cell: full-precision floats, empty for None."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return str(value)
