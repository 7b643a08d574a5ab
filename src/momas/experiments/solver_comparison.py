"""`momas evaluate solvers`: momas's step policies beside the inverse-kinematics solvers people use.

Cases: per robot (`robuter`: the RobuTER/ULM, base free; `NAME-fixed`: that robot's arm with its base
fixed at the origin; any built-in or `synthetic:N`), per fault (`none`; `3+4`: joints 3 and 4 broken,
stuck at their start values) and, with a fault, per knowledge: `told` (the classical solvers solve
the locked chain; momas's robot reports the fault), `open loop` (not told: the solver plans once on
the full chain, the plan is executed on the broken robot) and `closed loop` (not told: each step is
executed on the broken robot and the next one computed from the measured state; a whole solver
re-plans from it, up to REPLANS times; momas: a silent fault).

Targets: N seeded random reachable targets (momas.experiments.random_targets; with a fault, drawn
with the broken joints at their start values, so that each is reachable with them locked). Start:
base at the origin, every joint at 0 (within its limits). For every target every solver runs in
turn in this process, in an order rotated by one each target (interleaved: the machine's load falls
on all alike), from the same start, timed in CPU time (time.process_time: the time this process
spent, whatever the other processes on the machine). A solver's model is built before the run
(`prepare`: once per robot, as an IK solver object is kept), not in its time.

Verification (a solver's own claim is never used): the answer is executed (the broken joints stay
at their start values), then checked with momas's forward model (momas.robot.kinematics) and
limits: every joint within its limits (LIMIT_SLACK), a fixed base where it was, a joint told locked
not moved; the distance to the target decides success at 1 mm and at the goal (0.01 mm).
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from momas.control.step_policies import STEP_POLICIES
from momas.errors import InvalidInput, must_be
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.solvers import EXTERNAL_SOLVERS, Problem, load_adapter
from momas.experiments.solvers.momas_policy import MomasPolicy
from momas.robot.catalog import BUILTIN_ROBOTS, SYNTHETIC_PREFIX, load_robot
from momas.robot.kinematics import effector_position
from momas.robot.model import RobotModel
from momas.robot.state import RobotState
from momas.robot.state_key import joint_index, joint_of

GOAL_MM = 0.01
COARSE_MM = 1.0
LIMIT_SLACK = 1e-6  # rad, or mm for a prismatic joint: above the QP solvers' tolerance (pink: 5e-7 rad seen)
REPLANS = 10  # closed loop of a whole solver: plans, each executed, then measured
MAX_TARGETS = 10_000
MAX_ROBOTS = 8
FIXED_SUFFIX = "-fixed"
ROBOT_ALIASES = {"robuter": "robuter_ulm"}
DEFAULT_ROBOTS = ("robuter", "robuter-fixed", "kuka_iiwa14-fixed", "synthetic:12")
DEFAULT_FAULTS = ("none", "3+4")
KNOWLEDGE = ("told", "open loop", "closed loop")


@dataclass(frozen=True)
class RobotCase:
    """A robot of the comparison: its `--robots` name, its model (base free or fixed) and what
    momas.robot.catalog.load_robot reads it from (`source`: a built-in name, synthetic:N or a file)."""

    name: str
    model: RobotModel
    source: str


_FIXED_FILES = tempfile.TemporaryDirectory(prefix="momas-fixed-base-")  # removed at exit


def fixed_base_file(builtin: str) -> str:
    """A robot file of the built-in robot `builtin` with its base fixed (the arm alone, at the origin)."""
    path = Path(_FIXED_FILES.name) / f"{builtin}{FIXED_SUFFIX}.yaml"
    if not path.exists():
        data = yaml.safe_load(resources.files("momas.robots").joinpath(f"{builtin}.yaml").read_text())
        data["base"] = {"type": "fixed", **({"footprint_mm": data["base"]["footprint_mm"]}
                                            if "footprint_mm" in data.get("base", {}) else {})}
        data.get("motion_limits", {}).pop("base", None)
        path.write_text(yaml.safe_dump(data))
    return str(path)


def parse_robots(names: Sequence[str]) -> list[RobotCase]:
    """`--robots`: built-ins (`robuter` = robuter_ulm) and `synthetic:N`; a built-in NAME-fixed: its base fixed."""
    names = list(dict.fromkeys(n.strip() for n in names if n.strip()))
    if not 1 <= len(names) <= MAX_ROBOTS:
        raise InvalidInput("robots", f"give 1 to {MAX_ROBOTS} robots, got {len(names)}")
    cases = []
    for name in names:
        base_name = name.removesuffix(FIXED_SUFFIX)
        robot = ROBOT_ALIASES.get(base_name, base_name)
        fixed = name.endswith(FIXED_SUFFIX)
        if robot not in BUILTIN_ROBOTS and (fixed or not robot.startswith(SYNTHETIC_PREFIX)):
            raise InvalidInput("robots", f"{name!r} is not robuter, a built-in ({', '.join(BUILTIN_ROBOTS)}) "
                               f"or synthetic:N; a built-in may be followed by {FIXED_SUFFIX}")
        source = fixed_base_file(robot) if fixed else robot
        cases.append(RobotCase(name, load_robot(source), source))
    return cases


def parse_faults(keys: Sequence[str], robots: Sequence[RobotCase]) -> list[frozenset[int]]:
    """`--faults`: `none` or broken joints joined by + (numbered from 1), e.g. `3+4`; 0-based sets."""
    keys = list(dict.fromkeys(k.strip() for k in keys if k.strip()))
    if not 1 <= len(keys) <= 4:
        raise InvalidInput("faults", f"give 1 to 4 fault cases (none, or joints like 3+4), got {len(keys)}")
    n = min(case.model.n_joints for case in robots)
    faults = []
    for key in keys:
        if key == "none":
            faults.append(frozenset())
            continue
        parts = key.split("+")
        if not all(p.isdigit() and 1 <= int(p) <= n for p in parts) or len(set(parts)) != len(parts):
            raise InvalidInput("faults", f"{key!r} must be none or distinct joints in 1..{n} joined by + (e.g. 3+4)")
        faults.append(frozenset(int(p) - 1 for p in parts))
    return faults


def fault_key(broken: frozenset[int]) -> str:
    return "+".join(str(j + 1) for j in sorted(broken)) or "none"


def all_solvers(names: Sequence[str] | None = None, controller=None) -> tuple[list, dict[str, str]]:
    """The solvers to compare (momas's policies, from the registry, then the external ones) and, for
    each one that cannot run here, why. `names`: a subset (None: all); `controller`: momas.Controller
    (warm controllers for momas's rows; None: a run_task per target)."""
    known = [f"momas {p}" for p in STEP_POLICIES] + list(EXTERNAL_SOLVERS)
    chosen = known if names is None else list(dict.fromkeys(names))
    bad = [n for n in chosen if n not in known]
    if bad or not chosen:
        raise must_be("solvers", f"among {', '.join(known)}", f"{', '.join(bad) or 'none'}")
    solvers, skipped = [], {}
    for name in chosen:
        if name.startswith("momas "):
            solvers.append(MomasPolicy(name.removeprefix("momas "), controller))
            continue
        try:
            solvers.append(load_adapter(name)())
        except ImportError as error:
            skipped[name] = (f"not installed ({error.name or error}): pip install 'momas[solvers]'")
    return solvers, skipped


@dataclass(frozen=True)
class Verdict:
    """A verified answer: distance to the target (mm, momas's FK of the executed answer), and why it fails."""

    error_mm: float
    violation: str | None  # "limits", "locked joint moved", "base moved", "solver error: ..."

    def reached(self, goal_mm: float) -> bool:
        return self.violation is None and self.error_mm < goal_mm


def verify(problem: Problem, key: Sequence[float]) -> Verdict:
    """Execute `key` on the (broken) robot and check it with momas's forward model and limits."""
    model = problem.model
    key = tuple(float(v) for v in key)
    if len(key) != joint_index(model.n_joints) or not all(math.isfinite(v) for v in key):
        return Verdict(math.inf, "malformed answer")
    executed = RobotState.from_key(problem.execute(key))
    commanded, start = RobotState.from_key(key), RobotState.from_key(problem.start)
    error_mm = float(np.linalg.norm(effector_position(model, executed) - np.asarray(problem.target_mm)))
    joints = np.asarray(executed.q)
    violation = None
    if np.any(joints < model.lower_limits - LIMIT_SLACK) or np.any(joints > model.upper_limits + LIMIT_SLACK):
        violation = "limits"
    elif any(abs(commanded.q[j] - start.q[j]) > LIMIT_SLACK for j in problem.locked):
        violation = "locked joint moved"
    elif not model.base.mobile and any(abs(a - b) > LIMIT_SLACK for a, b in zip(commanded.base_pose, start.base_pose)):
        violation = "base moved"
    return Verdict(error_mm, violation)


def run_solver(solver, problem: Problem, closed_loop: bool) -> tuple[tuple[float, ...], int | None]:
    """One solve; a whole solver in closed loop plans from the measured state, up to REPLANS times."""
    execute = problem.execute if closed_loop else (lambda key: key)
    if not closed_loop or solver.differential:
        return solver.solve(problem, execute)
    total, key, current = 0, problem.start, problem
    for _ in range(REPLANS):
        key, iterations = solver.solve(current, execute)
        total = None if iterations is None or total is None else total + iterations
        key = problem.execute(key)
        if verify(problem, key).reached(problem.goal_mm):
            break
        current = replace(problem, start=key)
    return key, total


def cases_of(broken: frozenset[int]) -> tuple[str, ...]:
    return KNOWLEDGE if broken else ("-",)


def start_key(model: RobotModel) -> tuple[float, ...]:
    """The common start: base at the origin (heading 0), every joint at 0 clipped to its limits."""
    return RobotState(0.0, 0.0, 0.0, tuple(float(np.clip(0.0, j.lower, j.upper)) for j in model.joints)).key()


def compare(robots: Sequence[RobotCase], faults: Sequence[frozenset[int]], solvers: Sequence, n: int, seed: int,
            goal_mm: float = GOAL_MM, progress: Callable[[], None] | None = None) -> list[dict[str, Any]]:
    """Every (robot, fault, knowledge, solver) on `n` targets: one row of statistics each."""
    if not 1 <= n <= MAX_TARGETS:
        raise must_be("n", f"an integer in 1..{MAX_TARGETS}", f"{n}")
    rows = []
    for robot in robots:
        model, start = robot.model, start_key(robot.model)
        for solver in solvers:
            solver.prepare(model, robot.source)
        for broken in faults:
            if broken and max(broken) >= model.n_joints:
                raise InvalidInput("faults", f"robot {robot.name} has {model.n_joints} joints, "
                                   f"fault {fault_key(broken)} breaks joint {max(broken) + 1}")
            targets, _, _ = random_reachable_targets(model, n, seed, locked={j: joint_of(start, j) for j in broken})
            runs = [(knowledge, solver) for knowledge in cases_of(broken) for solver in solvers
                    if not (knowledge == "open loop" and isinstance(solver, MomasPolicy))]
            outcomes: dict[int, list] = {k: [] for k in range(len(runs))}
            for i, target in enumerate(targets):
                for k in np.roll(np.arange(len(runs)), -i):
                    knowledge, solver = runs[k]
                    problem = Problem(model, tuple(float(v) for v in target), start,
                                      broken if knowledge in ("told", "-") else frozenset(), broken, goal_mm)
                    outcomes[k].append(_timed(solver, problem, knowledge == "closed loop"))
                if progress is not None:
                    progress()
            for k, (knowledge, solver) in enumerate(runs):
                rows.append({"robot": robot.name, "fault": fault_key(broken), "knowledge": knowledge,
                             "solver": solver.name, "title": solver.title, **_stats(outcomes[k], goal_mm)})
    return rows


def _timed(solver, problem: Problem, closed_loop: bool) -> tuple[Verdict, float, int | None]:
    start_s = time.process_time()
    try:
        key, iterations = run_solver(solver, problem, closed_loop)
    except Exception as error:  # a solver that fails on a target counts as a failure there, and says why
        return Verdict(math.inf, f"solver error: {type(error).__name__}: {error}"), time.process_time() - start_s, None
    cpu_s = time.process_time() - start_s
    return verify(problem, key), cpu_s, iterations


def _percentile(values: list[float], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def _stats(outcomes: list[tuple[Verdict, float, int | None]], goal_mm: float) -> dict[str, Any]:
    """Success at 1 mm and at the goal; CPU ms of the targets reached to the goal; iterations; failures."""
    reached_ms = [cpu_s * 1e3 for verdict, cpu_s, _ in outcomes if verdict.reached(goal_mm)]
    iterations = [its for _, _, its in outcomes if its is not None]
    violations: dict[str, int] = {}
    for verdict, _, _ in outcomes:
        if verdict.violation is not None:
            reason = verdict.violation.split(":")[0]
            violations[reason] = violations.get(reason, 0) + 1
    errors = [verdict.error_mm for verdict, _, _ in outcomes]
    return {
        "targets": len(outcomes),
        "reached_1mm": sum(v.reached(COARSE_MM) for v, _, _ in outcomes) / len(outcomes),
        "reached_goal": len(reached_ms) / len(outcomes),
        "median_cpu_ms": _percentile(reached_ms, 50), "p90_cpu_ms": _percentile(reached_ms, 90),
        "median_iterations": _percentile(iterations, 50) if iterations else None,
        "median_error_mm": _percentile(errors, 50),
        "violations": violations,
        "first_violation": next((v.violation for v, _, _ in outcomes if v.violation is not None), None),
    }


def _ms(value: float | None) -> str:
    return "–" if value is None else f"{value:.3g}"


def table_markdown(rows: list[dict[str, Any]], goal_mm: float = GOAL_MM) -> str:
    """The comparison as one Markdown table (a row per robot, fault, knowledge and solver)."""
    header = ("robot", "fault", "knowledge", "solver", "reached 1 mm", f"reached {goal_mm:g} mm",
              f"median CPU ms to {goal_mm:g} mm", "p90 CPU ms", "median rounds / iterations", "failures")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        failures = ", ".join(f"{reason} {count}" for reason, count in row["violations"].items()) or "–"
        its = row["median_iterations"]
        lines.append("| " + " | ".join((
            row["robot"], row["fault"], row["knowledge"], row["title"], f"{100 * row['reached_1mm']:.1f} %",
            f"{100 * row['reached_goal']:.1f} %", _ms(row["median_cpu_ms"]), _ms(row["p90_cpu_ms"]),
            "–" if its is None else f"{its:g}", failures)) + " |")
    return "\n".join(lines)


def run_report(robots: Sequence[RobotCase], faults: Sequence[frozenset[int]], solvers: Sequence,
               skipped: dict[str, str], n: int, seed: int, goal_mm: float = GOAL_MM,
               progress: Callable[[], None] | None = None) -> dict[str, Any]:
    """`compare`'s rows with what they were measured on: the JSON of `momas evaluate solvers`.

    `degraded`: some solver could not run here (`skipped`: why), so the comparison is incomplete."""
    import datetime
    import os
    import platform

    started = datetime.datetime.now(datetime.timezone.utc)
    load_before = os.getloadavg()
    rows = compare(robots, faults, solvers, n, seed, goal_mm, progress)
    return {
        "targets": n, "seed": seed, "goal_mm": goal_mm, "coarse_mm": COARSE_MM,
        "robots": [r.name for r in robots], "faults": [fault_key(f) for f in faults],
        "solvers": [s.name for s in solvers], "skipped": skipped, "degraded": bool(skipped),
        "started_utc": started.isoformat(timespec="seconds"),
        "machine": {"cpus": os.cpu_count(), "load_average_before": list(load_before),
                    "load_average_after": list(os.getloadavg()), "python": platform.python_version()},
        "rows": rows,
    }
