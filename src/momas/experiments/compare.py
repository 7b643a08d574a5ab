"""Agents vs classical inverse kinematics on the thesis's five scenarios x three fault cases.

On any robot (`robot`: a built-in name, synthetic:N or a robot file): the classical methods build
their chain from that robot's model, and the thesis scenarios start there as `momas run --scenario
N --robot R` does (a scenario whose initial joints do not carry over is refused, naming the ones
that do).

Every method is run here (nothing quoted): the Contract-Net agents with one footstep triple, and
the two classical baselines of momas.experiments.classical. The classical methods are told which
parts are locked; the agents are not told anything beyond what the robot reports. Wall time per
solve is the median of `repeats` runs. Errors are distances effector-target by momas's forward
kinematics (mm).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Iterable, Mapping

from momas.api import DEFAULT_STEPS, TaskRequest, run_task
from momas.errors import must_be
from momas.result import result_json
from momas.experiments.classical import METHOD_TITLES, METHODS, solve_classical
from momas.experiments.fault_cases import FAULT_KEYS, FAULTS, check_fault_keys
from momas.experiments.runs import AGENTS, check_cases
from momas.robot.catalog import DEFAULT_ROBOT
from momas.scenarios import THESIS_SCENARIOS

def compare(compat: str | None = None, steps: tuple[float, float, float] = DEFAULT_STEPS, repeats: int = 3,
            scenarios: Iterable[int] = THESIS_SCENARIOS, faults: Iterable[str] = FAULT_KEYS,
            robot: str = DEFAULT_ROBOT, agent_results: Mapping[tuple[int, str], dict] | None = None) -> dict:
    """The comparison as a JSON-ready dict: {"robot", "compat", "steps", "repeats", "joint_units"
    (deg or mm per joint), "rows": [...]}.

    agent_results: the agents' outcomes already known, by (scenario, fault key), each a dict with the
    result JSON's status, error_mm, iterations, base and joints_deg, and solve_s (its wall time, s):
    the rows of a sweep (momas report). The agents run here only for the cases it lacks."""
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise must_be("repeats", "an integer >= 1", f"{repeats!r}")
    scenarios, faults = tuple(dict.fromkeys(scenarios)), check_fault_keys(faults)
    if not scenarios or any(s not in THESIS_SCENARIOS for s in scenarios):
        raise must_be("scenarios", "within 1..5", f"{', '.join(map(str, scenarios)) or 'none'}")
    # One untimed solve of each method first, so that no timing includes a one-off cache fill.
    warm_up = TaskRequest(scenario=scenarios[0], steps=steps, step_policy="fixed", compat=compat, robot=robot)
    model = check_cases(warm_up, scenarios, faults)
    known = agent_results or {}
    if any((s, f) not in known for s in scenarios for f in faults):
        run_task(warm_up)
    for method in METHODS:
        solve_classical(method, warm_up)
    rows = []
    for scenario in scenarios:
        for fault in faults:
            request = TaskRequest(scenario=scenario, steps=steps, step_policy="fixed", compat=compat, robot=robot,
                                  **FAULTS[fault].request_fields)
            if (scenario, fault) in known:
                data = known[(scenario, fault)]
                rows.append(_row(scenario, fault, AGENTS, data, [data["solve_s"]]))
            else:
                rows.append(_row(scenario, fault, AGENTS, *_timed(lambda: result_json(run_task(request)), repeats)))
            for method in METHODS:
                rows.append(_row(scenario, fault, method,
                                 *_timed(lambda method=method: solve_classical(method, request).as_json(), repeats)))
    return {"robot": robot, "compat": compat, "steps": list(steps), "repeats": repeats,
            "joint_units": [spec.surface_unit for spec in model.joints], "rows": rows}


def _timed(solve, repeats: int) -> tuple[dict, list[float]]:
    """The last answer of `repeats` calls of solve(), and the wall time of each (s)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        data = solve()
        times.append(time.perf_counter() - start)
    return data, times


def _row(scenario: int, fault: str, method: str, data: dict, times: list[float]) -> dict:
    faults = data.get("locked") if method != AGENTS else []
    knowledge = ("told: " + ", ".join(faults) + " locked") if faults else ("none needed" if method == AGENTS else "-")
    if method == AGENTS and fault != "none":
        knowledge = "not told (the robot reports the broken part)"
    return {
        "scenario": scenario, "fault": fault, "method": method, "fault_knowledge": knowledge,
        "status": data["status"], "error_mm": data["error_mm"], "iterations": data["iterations"],
        "median_solve_s": statistics.median(times),
        "base": data["base"], "joints_deg": data["joints_deg"],
    }


def markdown_table(comparison: dict) -> str:
    """The comparison as a Markdown table for people (errors in mm, times in ms)."""
    unit = "rad (thesis units)" if comparison["compat"] == "thesis" else "deg"
    units = comparison["joint_units"]
    prismatic = [f"q{k}" for k, u in enumerate(units, 1) if u == "mm"]
    joint_unit = "deg" + (f"; {', '.join(prismatic)} in mm" if prismatic else "")
    lines = [
        "| scenario | fault | method | fault knowledge | status | error (mm) | iterations | median time (ms) "
        f"| base x, y (mm), theta ({unit}) | joints q1..q{len(units)} ({joint_unit}) |",
        "|---|---|---|---|---|---:|---:|---:|---|---|",
    ]
    for row in comparison["rows"]:
        base = row["base"]
        lines.append(
            f"| {row['scenario']} | {FAULTS[row['fault']].title} | {method_title(row['method'])} | "
            f"{row['fault_knowledge']} | {row['status']} | {row['error_mm']:.4f} | {row['iterations']} | "
            f"{row['median_solve_s'] * 1000:.2f} | {base['x_mm']:.2f}, {base['y_mm']:.2f}, {base['theta']:.4f} | "
            f"{', '.join(f'{q:.2f}' for q in row['joints_deg'])} |")
    return "\n".join(lines) + "\n"


def method_title(method: str) -> str:
    return "Contract-Net agents" if method == AGENTS else METHOD_TITLES[method]
