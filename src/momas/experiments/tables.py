"""The tables of the report, computed from the rows of a sweep's results.csv.

A `Table` renders to Markdown, CSV and HTML. Rows arrive as dicts of strings (csv.DictReader);
`SweepRows` parses them once. Units: errors in mm; iterations as the sweep's mode counts them
(thesis mode: Contract-Net rounds including the last non-improving one; normal mode: moves).
"""

from __future__ import annotations

import csv
import html
import io
import math
import statistics
from collections import Counter, defaultdict
from dataclasses import dataclass

from momas.experiments.runs import AGENTS

STEP_KINDS = (("joint_step", "joint step (deg)"), ("base_translation_step", "base translation step (mm)"),
              ("base_rotation_step", "base rotation step (deg; rad in thesis mode)"))
SELECTION_FAULTS = ("none", "joints34")  # the cases the thesis ranked the footsteps on
TOP_N = 5


@dataclass(frozen=True)
class Table:
    """A titled table of already formatted cells."""

    name: str  # file stem under tables/
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""

    def markdown(self) -> str:
        lines = [f"### {self.title}", ""]
        if self.note:
            lines += [self.note, ""]
        lines.append("| " + " | ".join(self.columns) + " |")
        lines.append("|" + "---|" * len(self.columns))
        lines += ["| " + " | ".join(row) + " |" for row in self.rows]
        return "\n".join(lines) + "\n"

    def csv(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows(self.rows)
        return buffer.getvalue()

    def html(self) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in self.rows)
        note = f"<p>{html.escape(self.note)}</p>" if self.note else ""
        return f"<h3>{html.escape(self.title)}</h3>{note}<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


Triple = tuple[float, float, float]


@dataclass(frozen=True)
class Run:
    """One parsed row of results.csv."""

    run_id: str
    method: str
    target_id: str
    scenario: int | None
    steps: Triple | None
    fault: str
    status: str
    iterations: int
    rounds: int | None
    error_mm: float
    joints_deg: tuple[float, ...]
    base: tuple[float, float, float]
    theta_unit: str
    compat: str | None
    target_mm: tuple[float, float, float] | None = None
    runtime_s: float | None = None  # wall time of the run in the sweep


def parse_rows(rows: list[dict[str, str]]) -> list[Run]:
    out = []
    for r in rows:
        steps = None if r["method"] != AGENTS else (float(r["joint_step"]), float(r["base_translation_step"]),
                                                      float(r["base_rotation_step"]))
        out.append(Run(
            run_id=r["run_id"], method=r["method"], target_id=r["target_id"],
            scenario=int(r["scenario"]) if r["scenario"] else None, steps=steps, fault=r["fault"],
            status=r["status"], iterations=int(r["iterations"]), rounds=int(r["rounds"]) if r["rounds"] else None,
            error_mm=float(r["error_mm"]), joints_deg=tuple(float(r[f"q{k}"]) for k in range(1, _joint_count(r) + 1)),
            base=(float(r["base_x_mm"]), float(r["base_y_mm"]), float(r["base_theta"])),
            theta_unit=r["theta_unit"], compat=r["compat"] or None,
            target_mm=tuple(float(r[f"target_{axis}_mm"]) for axis in "xyz") if r.get("target_x_mm") else None,
            runtime_s=float(r["runtime_s"]) if r.get("runtime_s") else None))
    return out


def _joint_count(row: dict[str, str]) -> int:
    """The number of joint columns q1..qn of a results.csv row (6 for the RobuTER/ULM)."""
    return sum(1 for column in row if column[:1] == "q" and column[1:].isdigit())


def triple_label(steps: Triple) -> str:
    return ",".join(f"{v:g}" for v in steps)


def ranked(runs: list[Run]) -> list[Run]:
    """Best first: smallest final error, then fewest iterations, then the smallest steps."""
    return sorted(runs, key=lambda r: (r.error_mm, r.iterations, r.steps))


def step_selection(runs: list[Run]) -> tuple[list[Table], Triple | None, Table | None]:
    """The thesis's footstep choice: top-five counts per step value, then the two best triples.

    For each scenario and each case in SELECTION_FAULTS, the (up to) TOP_N best triples count one
    for each of their step values. The two triples most often in a top five (ties: smaller total
    error) are compared by their total iterations over those cases; the one with fewer is retained.
    """
    groups: dict[tuple[int, str], list[Run]] = defaultdict(list)
    for r in runs:
        if r.method == AGENTS and r.scenario is not None and r.fault in SELECTION_FAULTS:
            groups[(r.scenario, r.fault)].append(r)
    if not groups:
        return [], None, None
    counts = {kind: Counter() for kind, _ in STEP_KINDS}
    triple_counts: Counter = Counter()
    for group in groups.values():
        for r in ranked(group)[:TOP_N]:
            triple_counts[r.steps] += 1
            for i, (kind, _) in enumerate(STEP_KINDS):
                counts[kind][r.steps[i]] += 1
    tables = []
    sets = len(groups)
    for i, (kind, title) in enumerate(STEP_KINDS):
        tried = sorted({r.steps[i] for g in groups.values() for r in g})
        tables.append(Table(
            f"selection_{kind}", f"How often each {title} is among the best {TOP_N} results",
            ("value", "times among the best five", f"out of {sets} (scenario, case) rankings"),
            tuple((f"{v:g}", str(counts[kind][v]), str(sets)) for v in tried),
            note=f"Cases: {' + '.join(SELECTION_FAULTS)}; ranked by final error, then iterations."))
    total_error = defaultdict(float)
    total_iterations = defaultdict(int)
    for group in groups.values():
        for r in group:
            total_error[r.steps] += r.error_mm
            total_iterations[r.steps] += r.iterations
    best_two = sorted(triple_counts, key=lambda t: (-triple_counts[t], total_error[t], t))[:2]
    retained = min(best_two, key=lambda t: (total_iterations[t], total_error[t]))
    choice = Table(
        "selection_final_choice", "Final choice between the two best triples (by iteration count)",
        ("steps J,T,R", "times among the best five", "total iterations", "total final error (mm)", "retained"),
        tuple((triple_label(t), str(triple_counts[t]), str(total_iterations[t]), f"{total_error[t]:.4f}",
               "yes" if t == retained else "") for t in best_two),
        note=f"Totals over the cases {' + '.join(SELECTION_FAULTS)} of every scenario.")
    return tables, retained, choice


def final_results(runs: list[Run], steps: Triple, fault: str, title_fault: str) -> Table:
    """Per scenario with `steps`: final base, joints, error and iterations under `fault`."""
    chosen = sorted((r for r in runs if r.method == AGENTS and r.steps == steps and r.fault == fault
                     and r.scenario is not None), key=lambda r: r.scenario)
    unit = "thesis units" if chosen and chosen[0].theta_unit == "thesis" else "deg"
    return Table(
        f"final_{fault}", f"Final results, {title_fault}, steps ({triple_label(steps)})",
        ("scenario", "status", "iterations", "error (mm)", "base x (mm)", "base y (mm)", f"base theta ({unit})",
         "q1..q6 (deg)"),
        tuple((str(r.scenario), r.status, str(r.iterations), f"{r.error_mm:.4f}", f"{r.base[0]:.2f}",
               f"{r.base[1]:.2f}", f"{r.base[2]:.4f}", ", ".join(f"{q:.4g}" for q in r.joints_deg)) for r in chosen))


def combination_means(runs: list[Run], faults: list[str]) -> Table:
    """Mean final error and iterations per step triple (over the scenarios), per fault case."""
    by: dict[tuple[Triple, str], list[Run]] = defaultdict(list)
    for r in runs:
        if r.method == AGENTS and r.scenario is not None:
            by[(r.steps, r.fault)].append(r)
    triples = sorted({t for t, _ in by})
    columns = ["steps J,T,R"]
    for f in faults:
        columns += [f"mean error {f} (mm)", f"mean iterations {f}"]
    rows = []
    for t in triples:
        cells = [triple_label(t)]
        for f in faults:
            group = by.get((t, f), [])
            cells += ([f"{statistics.fmean(r.error_mm for r in group):.4f}",
                       f"{statistics.fmean(r.iterations for r in group):.1f}"] if group else ["", ""])
        rows.append(tuple(cells))
    return Table("combination_means", "Mean final error and iterations per step combination (over the scenarios)",
                 tuple(columns), tuple(rows))


def solve_rates(runs: list[Run], tolerance_mm: float) -> Table:
    """Random targets: per method / step triple and fault case, the share of runs under the tolerance."""
    by: dict[tuple[str, str], list[Run]] = defaultdict(list)
    for r in runs:
        if r.scenario is None:
            by[(method_key(r), r.fault)].append(r)
    rows = []
    for (key, fault), group in sorted(by.items()):
        errors = sorted(r.error_mm for r in group)
        iterations = [r.iterations for r in group]
        solved = sum(e < tolerance_mm for e in errors)
        rows.append((key, fault, str(len(group)), f"{100.0 * solved / len(group):.1f}",
                     f"{statistics.median(errors):.4f}", f"{_percentile(errors, 0.9):.4f}",
                     f"{statistics.median(iterations):.0f}", f"{max(iterations)}"))
    return Table("random_solve_rate", f"Random targets: solve rate (error < {tolerance_mm:g} mm) and distributions",
                 ("method / steps J,T,R", "fault", "targets", "solved (%)", "median error (mm)",
                  "90th percentile error (mm)", "median iterations", "max iterations"), tuple(rows),
                 note="Classical methods: iterations are solver iterations (Jacobian evaluations), not rounds.")


def method_key(r: Run) -> str:
    return f"agents {triple_label(r.steps)}" if r.method == AGENTS else r.method


def _percentile(sorted_values: list[float], q: float) -> float:
    if not sorted_values:
        return math.nan
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]
