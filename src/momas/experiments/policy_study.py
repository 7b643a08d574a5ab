"""Footstep-policy study: the five thesis scenarios x three fault cases x four step policies.

Policies: fixed (1, 5, 1) (the thesis's retained steps), halving, fuzzy and adaptive from
(8, 100, 8), all in normal mode with a 0.01 mm tolerance. Where halving stays above it, the classical whole-body
numerical IK with the same parts locked (experiments/classical.py, "whole_body") tells whether the
target is out of reach or the controller stopped in a local minimum, and halving with escapes (random restarts, then back
to the best minimum) is run. A random-target study measures halving on reachable targets.
"""

from __future__ import annotations

import statistics
from typing import Any

from momas.api import TaskRequest, run_task
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.classical import solve_classical
from momas.experiments.fault_cases import FAULT_CASES, FAULTS
from momas.scenarios import THESIS_SCENARIOS

GOAL_MM = 0.01
ADAPTIVE_STEPS = (8.0, 100.0, 8.0)
FIXED_STEPS = (1.0, 5.0, 1.0)
STUDY_ESCAPES = 10
# The IK's reachable distance is a local optimum too: a controller within this of it is "at the best".
REACHABLE_SLACK_MM = 0.05


def _outcome(request: TaskRequest) -> dict[str, Any]:
    result = run_task(request)
    return {"status": result.status, "rounds": result.rounds, "moves": result.moves, "error_mm": result.final.error_mm,
            **({"escapes": result.escapes} if result.escapes is not None else {})}


def policy_study(scenarios=THESIS_SCENARIOS) -> list[dict[str, Any]]:
    """One row per (scenario, fault case): the outcome of every policy and, where needed, the analysis."""
    rows = []
    for number in scenarios:
        for case in FAULT_CASES:
            common = {"scenario": number, "tolerance_mm": GOAL_MM, **case.request_fields}
            row: dict[str, Any] = {
                "scenario": number, "fault": case.key,
                "fixed": _outcome(TaskRequest(steps=FIXED_STEPS, step_policy="fixed", **common)),
                "halving": _outcome(TaskRequest(steps=ADAPTIVE_STEPS, step_policy="halving", **common)),
                "fuzzy": _outcome(TaskRequest(steps=ADAPTIVE_STEPS, step_policy="fuzzy", **common)),
                "adaptive": _outcome(TaskRequest(steps=ADAPTIVE_STEPS, step_policy="adaptive", **common)),
            }
            if row["halving"]["error_mm"] >= GOAL_MM:
                reachable = solve_classical("whole_body", TaskRequest(**common)).error_mm
                row["best_reachable_mm"] = reachable
                row["halving_escapes"] = _outcome(TaskRequest(steps=ADAPTIVE_STEPS, step_policy="halving",
                                                              escapes=STUDY_ESCAPES, **common))
                local = row["halving"]["error_mm"] > reachable + REACHABLE_SLACK_MM
                row["diagnosis"] = "local minimum" if local else ("unreachable" if reachable >= GOAL_MM else "reached")
            rows.append(row)
    return rows


def _cell(outcome: dict[str, Any]) -> str:
    return f"{outcome['rounds']} / {outcome['error_mm']:.4f}"


POLICY_COLUMNS = ("scenario", "fault", "fixed (1,5,1)", "halving", "fuzzy", "adaptive", "best reachable (IK)",
                  "diagnosis", f"halving + {STUDY_ESCAPES} escapes")


def policy_table_cells(rows: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    """The study's table (POLICY_COLUMNS; rounds / final error in mm), one tuple of cells per row."""
    cells = []
    for row in rows:
        extra = ((f"{row['best_reachable_mm']:.4f}", row["diagnosis"], _cell(row["halving_escapes"]))
                 if "best_reachable_mm" in row else ("–", "reached", "–"))
        cells.append((str(row["scenario"]), FAULTS[row["fault"]].title, _cell(row["fixed"]), _cell(row["halving"]),
                      _cell(row["fuzzy"]), _cell(row["adaptive"]), *extra))
    return cells


def policy_table_markdown(rows: list[dict[str, Any]]) -> str:
    """The study as a Markdown table (rounds / final error in mm)."""
    lines = ["| " + " | ".join(POLICY_COLUMNS) + " |", "|" + "---|" * len(POLICY_COLUMNS)]
    lines += ["| " + " | ".join(cells) + " |" for cells in policy_table_cells(rows)]
    return "\n".join(lines)


def random_target_study(model, n: int = 1000, seed: int = 0, policy: str = "halving",
                        max_rounds: int = 5000, progress=None) -> dict[str, Any]:
    """`policy` from (8, 100, 8) on `n` random reachable targets, arm and base starting at zero."""
    targets, _, _ = random_reachable_targets(model, n, seed)
    rounds, solved = [], 0
    for target in targets:
        result = run_task(TaskRequest(target_mm=tuple(float(v) for v in target), steps=ADAPTIVE_STEPS,
                                      step_policy=policy, tolerance_mm=GOAL_MM, max_rounds=max_rounds))
        rounds.append(result.rounds)
        solved += result.final.error_mm < GOAL_MM
        if progress is not None:
            progress()
    return {"policy": policy, "targets": n, "seed": seed, "solved": solved, "solved_fraction": solved / n,
            "median_rounds": statistics.median(rounds), "max_rounds": max(rounds), "goal_mm": GOAL_MM}


# The gripper horizontal, pointing along +x of the world, at every target: the classical whole-body
# pose IK (experiments/classical.py) reaches it within the joint limits at all five.
ORIENTATION_DEG = (90.0, 90.0, 90.0)
ORIENTATION_ROUNDS = 20000
ORIENTATION_ESCAPES = 8
# The study's columns: (step policy, escapes), seed 0.
ORIENTATION_RUNS = (("fuzzy", 0), ("fuzzy", ORIENTATION_ESCAPES), ("adaptive", 0), ("adaptive", ORIENTATION_ESCAPES))


def orientation_request(number: int, policy: str = "adaptive", escapes: int = ORIENTATION_ESCAPES,
                        orientation_deg=ORIENTATION_DEG) -> TaskRequest:
    """Scenario `number`'s target with `orientation_deg` (psi, theta, phi), `policy` from (8, 100, 8),
    tolerance 0.01, seed 0."""
    return TaskRequest(scenario=number, steps=ADAPTIVE_STEPS, step_policy=policy, tolerance_mm=GOAL_MM,
                       target_orientation_deg=tuple(orientation_deg), escapes=escapes,
                       max_rounds=ORIENTATION_ROUNDS)


def orientation_study(scenarios=THESIS_SCENARIOS, runs=ORIENTATION_RUNS,
                      orientation_deg=ORIENTATION_DEG) -> list[dict[str, Any]]:
    """Full 6-D poses: each scenario's target with `orientation_deg`, every (policy, escapes) of
    `runs`, and the classical whole-body pose IK's error (is the pose reachable within the limits?)."""
    rows = []
    for number in scenarios:
        row: dict[str, Any] = {"scenario": number}
        for policy, count in runs:
            result = run_task(orientation_request(number, policy, count, orientation_deg))
            row[f"{policy}_{count}"] = {"status": result.status, "rounds": result.rounds,
                                        "error_mm": result.final.error_mm,
                                        "orientation_error_deg": result.orientation_error_deg}
        classical = solve_classical("whole_body", orientation_request(number, orientation_deg=orientation_deg))
        row["classical"] = {"error_mm": classical.error_mm, "orientation_error_deg": classical.orientation_error_deg}
        rows.append(row)
    return rows


def orientation_table_markdown(rows: list[dict[str, Any]]) -> str:
    """The orientation study as a Markdown table (rounds / position error mm / orientation error deg)."""
    keys = [k for k in rows[0] if k not in ("scenario", "classical")]
    lines = ["| scenario | " + " | ".join(f"{k.split('_')[0]}, {k.split('_')[1]} escapes" for k in keys)
             + " | classical whole-body pose IK |",
             "|---|" + "---|" * (len(keys) + 1)]
    for row in rows:
        cells = [f"{row[k]['rounds']} / {row[k]['error_mm']:.4f} mm / {row[k]['orientation_error_deg']:.4f} deg"
                 for k in keys]
        classical = row["classical"]
        cells.append(f"{classical['error_mm']:.3g} mm / {classical['orientation_error_deg']:.3g} deg")
        lines.append(f"| {row['scenario']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
