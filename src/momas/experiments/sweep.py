"""The footstep study (docs/spec.md section 6) as a resumable, parallel sweep.

`plan_sweep` lists the runs (targets x step triples x fault cases, plus classical baselines on
random targets); `run_sweep` executes the missing ones on local processes or a Dask cluster and
keeps three files in the output folder up to date, each replaced atomically (an interrupted sweep
leaves no half-written file):

- `results.csv`: one row per completed run (momas.experiments.runs.result_columns: q1..qn for the
  robot's n joints, and the robot), in plan order;
- `traces/<run_id>.tsv`: the trace of each agents run (the format of `momas run --trace`);
- `progress.json`: {"done": k, "total": n, "state": "running" | "done" | "interrupted"};
- `sweep.json`: the settings that every run of the folder shares (robot, mode, tolerance, targets).

Re-running into the same folder skips the runs already in results.csv (whose trace exists) and
removes the temporary files a killed sweep left there. Ctrl-C or SIGTERM stops the workers' runs
under way and writes progress.json "interrupted"; the workers die with the sweep's process however it
ends (`die_with_parent`). docs/interrupts.md.
"""

from __future__ import annotations

import csv
import ctypes
import io
import itertools
import json
import os
import signal
import sys
import time
import uuid
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from momas.api import DEFAULT_MAX_ROUNDS, DEFAULT_TOLERANCE_MM, TaskRequest, resolve
from momas.errors import InvalidInput, MomasError, must_be
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.fault_cases import FAULT_KEYS, check_fault_keys
from momas.experiments.sweep_options import DEFAULT_STEP_VALUES, MAX_STEP_VALUE, MAX_STEP_VALUES
from momas.experiments.runs import (AGENTS, RunInputs, RunSpec, check_cases, execute_run, format_cell,
                                    result_columns)
from momas.experiments.vary import (Vary, check_run_count, combinations, product_size, value_text,
                                    vary_columns)
from momas.io_atomic import sweep_stale_temp_files, write_text_atomic
from momas.robot.catalog import DEFAULT_ROBOT, load_robot
from momas.robot.document import robot_document
from momas.runtime.options import RuntimeOptions
from momas.scenarios import THESIS_SCENARIOS
from momas.versions import momas_version, version_mismatch

DEFAULT_BASE_RADIUS_MM = 5000.0
CLASSICAL_METHODS = ("base_then_arm", "whole_body")
_FLUSH_EVERY_S = 0.5
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


class SweepInterrupted(MomasError):
    """The sweep stopped before its end (a worker died, or Ctrl-C); re-running resumes it."""

    exit_code = 1


@dataclass(frozen=True)
class SweepSettings:
    """What every run of a sweep folder shares; stored in sweep.json."""

    compat: str | None = None
    tolerance_mm: float = DEFAULT_TOLERANCE_MM
    max_rounds: int = DEFAULT_MAX_ROUNDS
    random_targets: int | None = None
    seed: int | None = None
    base_radius_mm: float = DEFAULT_BASE_RADIUS_MM
    robot: str = DEFAULT_ROBOT
    step_policy: str = "fixed"  # momas.control.step_policy, for every agents run
    runtime: str = "direct"  # where the agents run; runtime_options: how (not stored: a deployment detail)
    runtime_options: RuntimeOptions | None = None
    vary: Vary = ()  # the --vary fields and values (momas.experiments.vary.check_vary); sweep.json: their names

    def to_json(self) -> dict:
        varied = {"varied": [name for name, _ in self.vary]} if self.vary else {}
        return {**varied, "robot": self.robot, "runtime": self.runtime, "step_policy": self.step_policy,
                "compat": self.compat, "tolerance_mm": self.tolerance_mm,
                "max_rounds": self.max_rounds, "random_targets": self.random_targets, "seed": self.seed,
                "base_radius_mm": self.base_radius_mm}


@dataclass(frozen=True)
class SweepPlan:
    settings: SweepSettings
    runs: tuple[RunSpec, ...]
    columns: tuple[str, ...]  # of results.csv
    inputs: RunInputs  # shipped with every run: the robot document, the deployment's text, the version


@dataclass
class SweepOutcome:
    out_dir: Path
    total: int
    skipped: int
    ran: int
    rounds: int
    wall_s: float
    rows: list[dict] = field(default_factory=list)


def plan_sweep(settings: SweepSettings, step_values: Iterable[float] = DEFAULT_STEP_VALUES,
               scenarios: Iterable[int] = THESIS_SCENARIOS, faults: Iterable[str] = FAULT_KEYS,
               baselines: bool = True) -> SweepPlan:
    """The runs of a sweep: every target x fault case x (joint, translation, rotation) triple x
    combination of the varied fields' values (`settings.vary`, momas.experiments.vary).

    Targets are the thesis scenarios (`vary` "scenario": its values), or `settings.random_targets`
    random reachable targets (arm and base started at zero); on random targets the classical
    baselines run too unless `baselines` is False. The triples are the product of `step_values`
    (`vary` "steps": its triples). Every run is on `settings.robot`. Raises InvalidInput naming the
    option for bad values, for scenarios, fault cases or varied values that do not apply to the
    robot, and for more than MAX_SWEEP_RUNS runs.
    """
    vary = settings.vary
    axes = dict(vary)
    if "steps" in axes:
        triples = list(axes["steps"])
    else:
        step_values = tuple(dict.fromkeys(float(v) for v in step_values))
        if not 1 <= len(step_values) <= MAX_STEP_VALUES or any(not 0 < v <= MAX_STEP_VALUE for v in step_values):
            raise InvalidInput("steps_set", f"1 to {MAX_STEP_VALUES} distinct values, each in (0, {MAX_STEP_VALUE:g}], "
                               f"got {','.join(f'{v:g}' for v in step_values) or 'none'}")
        triples = list(itertools.product(step_values, repeat=3))
    faults = check_fault_keys(faults)
    common = {"compat": settings.compat, "tolerance_mm": settings.tolerance_mm,
              "max_rounds": settings.max_rounds, "robot": settings.robot}
    agents = {"runtime": settings.runtime, "runtime_options": settings.runtime_options,
              "step_policy": settings.step_policy}
    if settings.random_targets is None:
        scenarios = tuple(dict.fromkeys(axes.get("scenario", scenarios)))
        for s in scenarios:
            if s not in THESIS_SCENARIOS:
                raise must_be("scenarios", "within 1..5", f"{s}")
        check_run_count(len(scenarios) * len(faults) * len(triples) * product_size(vary))
        targets = [(f"s{s}", s, None) for s in scenarios]
    elif "scenario" in axes:
        raise InvalidInput("vary.scenario", "not with random targets: give either one")
    else:
        check_run_count(settings.random_targets * len(faults) * len(triples) * product_size(vary))
        targets = [(f"r{k}", None, t) for k, t in enumerate(draw_random_targets(settings))]
    combos = combinations(vary)
    runs = [varied_spec(RunSpec(tid, s, t, steps, fault, **common, **agents), combo)
            for (tid, s, t), fault, steps, combo in itertools.product(targets, faults, triples, combos)]
    if settings.random_targets is not None and baselines:
        runs += [varied_spec(RunSpec(tid, s, t, None, fault, method=method, **common), combo)
                 for (tid, s, t), fault, method, combo in itertools.product(targets, faults, CLASSICAL_METHODS, combos)]
    # Validate once here (bad tolerance, robot, scenario or fault for the robot...) rather than in every worker.
    first = RunSpec(*targets[0], triples[0], faults[0], **common, **agents)  # without the varied values
    model = check_cases(first.request(), tuple(s for _, s, _ in targets if s is not None), faults)
    if combos != [()]:
        check_combinations(first, combos, model)
    columns = result_columns(model.n_joints) + vary_columns(vary)
    return SweepPlan(settings, tuple(runs), columns, run_inputs(settings))


def varied_spec(spec: RunSpec, combo: tuple[tuple[str, Any], ...]) -> RunSpec:
    """`spec` with the varied values `combo`, also in its own fields when it has them (compat, tolerance_mm...)."""
    own = {name: value for name, value in combo if name in RunSpec.__dataclass_fields__}
    return replace(spec, **own, varied=combo) if combo else spec


def check_combinations(spec: RunSpec, combos: list[tuple[tuple[str, Any], ...]], model) -> None:
    """Refuse a combination of varied values that the task does not accept on the sweep's robot
    (resolve's checks: joints within their limits, a fault's parts...), naming its first field."""
    for combo in combos:
        try:
            resolve(varied_spec(spec, combo).request(), model)
        except InvalidInput as exc:
            name = exc.field if exc.field in dict(combo) else combo[0][0]
            why = exc.message if exc.field == name else str(exc)
            given = f" (with {', '.join(f'{n}={value_text(v)}' for n, v in combo)})" if len(combo) > 1 else ""
            raise exc.replaced(field=f"vary.{name}", message=why + given) from None


def run_inputs(settings: SweepSettings) -> RunInputs:
    """What the sweep ships with each run, read here once: the robot file parsed into a document,
    and with the spade runtime on an XMPP server (--xmpp) the deployment file's text (the workers
    then need neither file, whatever their folder or host)."""
    deployment_text = None
    options = settings.runtime_options
    if settings.runtime == "spade" and options is not None and options.xmpp is not None:
        from momas.runtime.spade.deployment import deployment_path, load_deployment

        load_deployment(options.deployment, options.xmpp)  # a missing or malformed file: its one line, now
        deployment_text = deployment_path(options.deployment).read_text()
    return RunInputs(robot_document(load_robot(settings.robot)), deployment_text)


def draw_random_targets(settings: SweepSettings) -> list[tuple[float, float, float]]:
    """The sweep's random reachable targets (mm), reproducible from (n, seed, radius, mode)."""
    n, seed = settings.random_targets, settings.seed
    if not isinstance(n, int) or n < 1:
        raise must_be("random_targets", "an integer >= 1", f"{n!r}")
    if not isinstance(seed, int) or seed < 0:
        raise must_be("seed", "an integer >= 0", f"{seed!r}")
    if not settings.base_radius_mm > 0:
        raise must_be("base_radius", "> 0 mm", f"{settings.base_radius_mm:g}")
    model = resolve(TaskRequest(scenario=1, compat=settings.compat, robot=settings.robot)).model
    targets, _, _ = random_reachable_targets(model, n, seed, settings.base_radius_mm)
    return [tuple(float(v) for v in t) for t in targets]


# ---------------------------------------------------------------------------------------------
# Files of a sweep folder


def results_text(rows: Iterable[dict], columns: tuple[str, ...]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([format_cell(row.get(c)) for c in columns])
    return buffer.getvalue()


def read_results(out_dir: str | Path) -> list[dict[str, str]]:
    """The rows of DIR/results.csv as dicts of strings ([] when there is none)."""
    path = Path(out_dir) / "results.csv"
    if not path.is_file():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def write_progress(out_dir: Path, done: int, total: int, state: str) -> None:
    write_text_atomic(out_dir / "progress.json", json.dumps({"done": done, "total": total, "state": state}) + "\n")


def _check_settings(out_dir: Path, settings: SweepSettings) -> None:
    path = out_dir / "sweep.json"
    wanted = settings.to_json()
    if path.is_file():
        stored = {"robot": DEFAULT_ROBOT, "runtime": "direct", "step_policy": "fixed",  # from before those options
                  "varied": [], **json.loads(path.read_text())}
        if "max_iterations" in stored:  # a sweep from before the vocabulary (docs/cli.md): the same round limit
            stored.setdefault("max_rounds", stored.pop("max_iterations"))
        for key, value in {"varied": [], **wanted}.items():
            if stored.get(key) != value:
                raise InvalidInput("out", f"{out_dir} holds a sweep with {key}={stored.get(key)!r}, "
                                   f"not {value!r}; use another folder")
    else:
        write_text_atomic(path, json.dumps(wanted, indent=2) + "\n")


# ---------------------------------------------------------------------------------------------
# Running


def run_sweep(plan: SweepPlan, out_dir: str | Path, jobs: int | None = None, executor: str = "process",
              scheduler: str | None = None, progress: bool = True) -> SweepOutcome:
    """Run the plan's missing runs into `out_dir` (created if needed) and return what happened."""
    out_dir = Path(out_dir)
    if jobs is not None and jobs < 1:
        raise must_be("jobs", "an integer >= 1", f"{jobs}")
    if executor not in ("process", "dask"):
        raise must_be("executor", "process or dask", f"{executor!r}")
    if executor == "dask" and not scheduler:
        raise InvalidInput("scheduler", "--executor dask needs the address of a Dask scheduler")
    try:
        (out_dir / "traces").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInput("out", f"cannot create {out_dir}: {exc.strerror or exc}") from None
    _check_settings(out_dir, plan.settings)
    for folder in (out_dir, out_dir / "traces"):  # what a killed sweep was writing (its own folder)
        sweep_stale_temp_files(folder)

    order = {spec.run_id: i for i, spec in enumerate(plan.runs)}
    rows = {row["run_id"]: row for row in read_results(out_dir)
            if row["method"] != AGENTS or (out_dir / "traces" / f"{row['run_id']}.tsv").is_file()}
    todo = [spec for spec in plan.runs if spec.run_id not in rows]
    total = len(plan.runs)
    skipped = total - len(todo)
    start = time.perf_counter()
    new_rows: list[dict] = []
    last_flush = 0.0
    flush_every_s = _FLUSH_EVERY_S

    def flush(state: str) -> None:
        ordered = sorted(rows.values(), key=lambda r: (order.get(r["run_id"], total), r["run_id"]))
        write_text_atomic(out_dir / "results.csv", results_text(ordered, plan.columns))
        write_progress(out_dir, sum(1 for r in rows if r in order), total, state)

    bar = _progress_bar(total, skipped, progress)
    flush("running")
    state = "interrupted"
    results = _execute(todo, plan.inputs, jobs, executor, scheduler)
    try:
        for spec, row, text in results:
            if text is not None:
                write_text_atomic(out_dir / "traces" / f"{spec.run_id}.tsv", text)
            rows[spec.run_id] = row
            new_rows.append(row)
            bar.update(1)
            now = time.perf_counter()
            if now - last_flush >= flush_every_s:
                flush("running")
                last_flush = time.perf_counter()
                # Large sweeps: rewriting results.csv must not dominate; keep it under ~5% of the time.
                flush_every_s = max(_FLUSH_EVERY_S, 20 * (last_flush - now))
        state = "done"
    except KeyboardInterrupt:
        raise SweepInterrupted("out", f"interrupted after {len(new_rows)} new runs; re-run to resume") from None
    except MomasError:
        raise
    except Exception as exc:  # a worker died (BrokenProcessPool), the cluster went away, ...
        raise SweepInterrupted("out", f"the sweep stopped after {len(new_rows)} new runs "
                               f"({type(exc).__name__}: {exc}); re-run to resume") from None
    finally:
        bar.close()
        try:
            flush(state)  # first: closing the pool can take long (a loaded machine), or the process be killed then
        finally:
            results.close()  # interrupted: the workers' runs under way are stopped now, not waited for
    rounds = sum(int(r["rounds"]) for r in new_rows if r["rounds"] not in (None, ""))
    return SweepOutcome(out_dir, total, skipped, len(new_rows), rounds, time.perf_counter() - start, new_rows)


def _progress_bar(total: int, initial: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", desc="sweep", file=sys.stderr,
                disable=not enabled, dynamic_ncols=True)


def _execute(specs: list[RunSpec], inputs: RunInputs, jobs: int | None, executor: str,
             scheduler: str | None) -> Iterator[tuple[RunSpec, dict, str | None]]:
    """Yield (spec, row, trace text) as runs complete, in completion order."""
    if not specs:
        return
    if executor == "dask":
        yield from _execute_dask(specs, inputs, scheduler)  # type: ignore[arg-type]
        return
    jobs = jobs or os.cpu_count() or 1
    if jobs == 1:
        for spec in specs:
            yield (spec, *execute_run(spec, inputs))
        return
    with ProcessPoolExecutor(max_workers=jobs, initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
        pending = {pool.submit(execute_run, spec, inputs): spec for spec in longest_first(specs)}
        try:
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    spec = pending.pop(future)
                    yield (spec, *future.result())
        except BaseException:  # Ctrl-C, SIGTERM, closed before the end, a worker lost: stop the runs under way
            _kill_workers(pool)  # the pool then fails the pending runs itself (no cancel: in Python
            raise                     # 3.11 the pool's thread would fail on a cancelled future)


def die_with_parent(parent_pid: int) -> None:
    """A pool worker's initializer: the kernel sends the worker SIGTERM when the sweep's process
    ends, however it ends (SIGKILL included), so that no worker outlives it (Linux's
    PR_SET_PDEATHSIG; elsewhere nothing). A parent already gone: exit now. SIGTERM gets its default
    action back (a forked worker inherits the command line's handler, which would make it unwind
    instead of ending)."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent_pid:  # the parent died before the prctl: no signal will come
        os._exit(1)


def _kill_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now, by SIGKILL: a worker writes nothing (the sweep's process writes
    every file), and SIGKILL also ends a worker that cannot take SIGTERM (a stopped one: then the
    pool's shutdown would wait for it forever). ProcessPoolExecutor.kill_workers from Python 3.14;
    before, its processes are only reachable through the private `_processes`."""
    kill = getattr(pool, "kill_workers", None)
    if kill is not None:
        kill()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.kill()


def expected_cost(spec: RunSpec) -> float:
    """A run's expected length, in arbitrary units, to start the longest runs first (so that the
    workers stay busy to the end instead of waiting for one long run started last).

    A run takes about as many rounds as its moves: the distance to cover divided by the step that
    covers it. The base covers most of the distance in the thesis scenarios, so the cost is
    1 / translation step (mm) plus 0.1 / joint step (deg), without the base term when the base is
    broken (fault "base"); classical baselines (no steps) cost 0: they solve in milliseconds.
    """
    if spec.steps is None:
        return 0.0
    joint, translation, _ = spec.steps
    return (0.0 if spec.fault == "base" else 1.0 / translation) + 0.1 / joint


def longest_first(specs: Iterable[RunSpec]) -> list[RunSpec]:
    """`specs` by decreasing expected_cost (plan order among equals)."""
    return sorted(specs, key=expected_cost, reverse=True)


def _execute_dask(specs: list[RunSpec], inputs: RunInputs,
                  scheduler: str) -> Iterator[tuple[RunSpec, dict, str | None]]:
    """The runs on a Dask cluster: every worker's momas version checked first (InvalidInput, one
    line, naming the first that differs), `inputs` sent once to every worker, the runs submitted
    longest first with decreasing priorities (Dask starts the highest first)."""
    from distributed import Client, as_completed

    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InvalidInput("scheduler", f"cannot reach a Dask scheduler at {scheduler} ({exc})") from None
    with client:
        mismatch = version_mismatch(client.run(momas_version, on_error="return"))
        if mismatch is not None:
            raise mismatch
        shared = client.scatter(inputs, broadcast=True, hash=False)
        sweep_token = uuid.uuid4().hex[:12]
        ordered = longest_first(specs)
        futures = [client.submit(execute_run, spec, shared, key=f"momas-{sweep_token}-{spec.run_id}", pure=False,
                                 priority=len(ordered) - rank)
                   for rank, spec in enumerate(ordered)]
        spec_of = {future.key: spec for future, spec in zip(futures, ordered)}
        for future in as_completed(futures):
            yield (spec_of[future.key], *future.result())
