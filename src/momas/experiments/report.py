"""`momas report DIR`: chapter 4 of the thesis from a sweep folder.

Writes DIR/figures/*.png (each also as .svg), DIR/tables/*.md and *.csv, and DIR/report.html, one
self-contained file (figures embedded as base64 PNG, no external URL); DIR/report-progress.json says which part is
being built (ReportProgress). Sections: the footstep study (bar charts per
scenario and per fault case, means per combination), the step selection and the retained triple,
per-scenario plots with the retained steps, the final-results tables for the three fault cases,
normal vs thesis-compatible mode side by side, the comparison with classical inverse kinematics,
for random targets, solve rates and distributions, and the tracking of moving targets
(momas.experiments.tracking, run here).

What the sweep ran is read, never run again: the agents' outcomes come from results.csv, the
per-scenario plots from the traces the sweep wrote (traces/<run_id>.tsv). The report runs only what
the sweep did not: the other mode of the side-by-side table, the classical methods, the step-policy
and tracking studies, and a sweep run missing from results.csv (an interrupted sweep; the report
says which). A missing trace gives no plots and a paragraph saying so (re-running the sweep into
the folder writes it). Runs made by the report use the sweep's robot, tolerance and round limit
(sweep.json), except the studies, which are the RobuTER/ULM's.
"""

from __future__ import annotations

import base64
import html
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from momas import __version__
from momas.api import DEFAULT_MAX_ROUNDS, DEFAULT_TOLERANCE_MM, TaskRequest, run_task
from momas.errors import InvalidInput
from momas.result import result_json
from momas.experiments import figures
from momas.experiments.compare import compare, markdown_table, method_title
from momas.experiments.fault_cases import FAULTS
from momas.experiments.runs import AGENTS
from momas.experiments.sweep import read_results
from momas.experiments.tables import (Run, Table, Triple, combination_means, final_results, parse_rows,
                                      solve_rates, step_selection, triple_label)
from momas.io_atomic import write_text_atomic
from momas.present import run_figures
from momas.robot.catalog import DEFAULT_ROBOT, load_robot
from momas.versions import software_versions

THETA_EXPLANATION = (
    "Why the two modes differ: the original program stored the base heading as a plain number that "
    "TurnLeft / TurnRight change by the rotation footstep, and its kinematics read that number as radians. "
    "So the thesis's \"1 deg\" rotation step turns the base by 1 rad (57.3 deg) per move, and its "
    "Theta_Base column is in those units (rad, not deg). Thesis-compatible mode copies this (and joint 2's "
    "upper limit of 87 deg, and the iteration count as Contract-Net rounds including the last "
    "non-improving one); normal mode turns by the stated degrees, uses the robot file's limits and counts "
    "the moves made. Coarse 1-rad turns let the base face the target in a few moves, fine 1-deg turns "
    "take longer but can settle closer: the error and iteration columns differ for that reason.")


@dataclass
class Report:
    """The report under construction: HTML sections, and the files written so far."""

    out_dir: Path
    sections: list[str] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    tables: list[Path] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.sections.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str) -> None:
        self.sections.append(f"<p>{html.escape(text)}</p>")

    def table(self, table: Table) -> None:
        for suffix, text in (("md", table.markdown()), ("csv", table.csv())):
            path = self.out_dir / "tables" / f"{table.name}.{suffix}"
            write_text_atomic(path, text)
            self.tables.append(path)
        self.sections.append(table.html())

    def figure(self, path: Path, caption: str) -> None:
        self.figures.append(path)
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self.sections.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
                             f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def html(self, title: str) -> str:
        style = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}"
                 "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
                 "td,th{border:1px solid #bbb;padding:3px 6px;text-align:right}th{background:#eee}"
                 "img{max-width:100%}figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}")
        body = "\n".join(self.sections)
        return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
                f"<style>{style}</style></head><body>\n<h1>{html.escape(title)}</h1>\n{body}\n</body></html>\n")


REPORT_PROGRESS = "report-progress.json"


@dataclass
class ReportProgress:
    """DIR/report-progress.json, for pollers (the web app's sweep page): {"stage": the part being
    built, "step": parts done before it, "steps": parts in all}, replaced atomically as each part
    starts; stage "done" (step = steps) at the end."""

    out_dir: Path
    stages: list[str]
    step: int = 0

    def start(self, stage: str) -> None:
        self.step = self.stages.index(stage)
        self._write(stage)

    def done(self) -> None:
        self.step = len(self.stages)
        self._write("done")

    def _write(self, stage: str) -> None:
        write_text_atomic(self.out_dir / REPORT_PROGRESS,
                          json.dumps({"stage": stage, "step": self.step, "steps": len(self.stages)}) + "\n")


def build_report(out_dir: str | Path, compare_repeats: int = 3) -> Path:
    """Build the report of the sweep in `out_dir`; return the path of report.html."""
    out_dir = Path(out_dir)
    rows = read_results(out_dir)
    if not rows:
        raise InvalidInput("dir", f"no results.csv with runs in {out_dir} (run momas sweep --out {out_dir} first)")
    settings = json.loads((out_dir / "sweep.json").read_text()) if (out_dir / "sweep.json").is_file() else {}
    compat, robot = settings.get("compat"), settings.get("robot", DEFAULT_ROBOT)
    runs = parse_rows(rows)
    scenario_runs = [r for r in runs if r.scenario is not None and r.method == AGENTS]
    random_runs = [r for r in runs if r.scenario is None]
    progress = ReportProgress(out_dir, [
        *(("footstep study", "retained steps", "modes side by side", "classical comparison") if scenario_runs else ()),
        *(("random targets",) if random_runs else ()), "step policies", "tracking", "page"])
    (out_dir / "figures").mkdir(exist_ok=True)
    (out_dir / "tables").mkdir(exist_ok=True)
    report = Report(out_dir)
    iterations_label = ("iterations (Contract-Net rounds)" if compat == "thesis" else "iterations (moves)")
    mode = "thesis-compatible mode (--compat thesis)" if compat == "thesis" else "normal mode"
    report.paragraph(f"momas {__version__}; {len(runs)} runs of robot {robot} in {mode}; tolerance "
                     f"{settings.get('tolerance_mm', 1.0):g} mm. Errors are distances effector-target (mm); "
                     f"{iterations_label}.")
    report.paragraph("Built with " + ", ".join(f"{name} {version or 'not installed'}"
                                              for name, version in software_versions().items() if name != "momas") + ".")

    faults = [f for f in FAULTS if any(r.fault == f for r in runs)]
    if scenario_runs:
        progress.start("footstep study")
        retained = _footstep_study(report, scenario_runs, faults, iterations_label)
        progress.start("retained steps")
        _retained_plots(report, scenario_runs, retained, out_dir, robot)
        report.heading("Final results with the retained steps")
        for fault in faults:
            report.table(final_results(scenario_runs, retained, fault, FAULTS[fault].title))
        swept = SweptRuns(scenario_runs, retained, compat, robot, settings)
        progress.start("modes side by side")
        _modes_side_by_side(report, swept, faults)
        progress.start("classical comparison")
        _classical(report, swept, compare_repeats, faults)
    if random_runs:
        progress.start("random targets")
        report.heading("Random reachable targets")
        report.paragraph(f"{settings.get('random_targets')} targets drawn with seed {settings.get('seed')} "
                         f"(effector positions of random configurations within the limits, base within "
                         f"{settings.get('base_radius_mm', 5000.0):g} mm of the origin); every method starts "
                         "from the base at (0, 0, 0) and the arm at zero.")
        report.table(solve_rates(random_runs, float(settings.get("tolerance_mm", 1.0))))
        path = figures.random_distributions(random_runs, faults, iterations_label,
                                            out_dir / "figures" / "random_distributions.png")
        report.figure(path, "Final error and iterations over the random targets, per method / steps and fault case.")
    progress.start("step policies")
    _policies(report)
    progress.start("tracking")
    _tracking(report)
    progress.start("page")
    path = out_dir / "report.html"
    write_text_atomic(path, report.html("momas: the thesis's experiments (chapter 4)"))
    progress.done()
    return path


def _footstep_study(report: Report, runs: list[Run], faults: list[str], iterations_label: str) -> Triple:
    triples = sorted({r.steps for r in runs})
    scenarios = sorted({r.scenario for r in runs})
    figs = report.out_dir / "figures"
    report.heading("Footstep study")
    for s in scenarios:
        path = figures.combination_bars(
            [r for r in runs if r.scenario == s], triples, f"Scenario {s}: final error and iterations per footstep triple",
            lambda r: r.fault, faults, {f: FAULTS[f].title for f in faults}, iterations_label, figs / f"scenario{s}_combinations.png")
        report.figure(path, f"Scenario {s}: the {len(triples)} combinations under the fault cases.")
    for fault in faults:
        path = figures.combination_bars(
            [r for r in runs if r.fault == fault], triples,
            f"{FAULTS[fault].title.capitalize()}: final error and iterations across the scenarios",
            lambda r: r.scenario, scenarios, {s: f"scenario {s}" for s in scenarios}, iterations_label,
            figs / f"fault_{fault}_scenarios.png")
        report.figure(path, f"{FAULTS[fault].title.capitalize()}: the combinations across the scenarios.")
    path = figures.combination_means_figure(runs, triples, faults, iterations_label, figs / "combination_means.png")
    report.figure(path, "Mean final error and mean iterations per combination.")
    report.table(combination_means(runs, faults))

    report.heading("Choosing the footsteps")
    tables, retained, choice = step_selection(runs)
    for table in tables:
        report.table(table)
    if retained is None:  # no "none"/"joints34" runs: keep the thesis's retained triple if swept
        retained = (1.0, 5.0, 1.0) if (1.0, 5.0, 1.0) in triples else triples[0]
        report.paragraph(f"No fault-free or joints 3-4 runs to rank; using steps ({triple_label(retained)}).")
    else:
        report.table(choice)  # type: ignore[arg-type]
        report.paragraph(f"Retained footsteps: ({triple_label(retained)}) (the thesis retained (1, 5, 1)).")
    return retained


@dataclass
class SweptRuns:
    """The sweep's agents runs at the retained steps, read by (scenario, fault key); a case the sweep
    did not run (the other mode, an interrupted sweep) is run here with the sweep's settings."""

    runs: list[Run]
    steps: Triple
    compat: str | None
    robot: str
    settings: dict
    made_here: list[str] = field(default_factory=list)  # sweep runs missing from results.csv, run by the report

    def __post_init__(self) -> None:
        self._rows = {(r.scenario, r.fault): r for r in self.runs if r.method == AGENTS and r.steps == self.steps}

    @property
    def scenarios(self) -> list[int]:
        return sorted({r.scenario for r in self.runs})

    def outcome(self, scenario: int, fault: str, compat: str | None) -> dict:
        """status, iterations, error_mm, base {x_mm, y_mm, theta}, joints_deg and solve_s (wall time, s)."""
        row = self._rows.get((scenario, fault)) if compat == self.compat else None
        if row is not None:
            return {"status": row.status, "iterations": row.iterations, "error_mm": row.error_mm,
                    "base": dict(zip(("x_mm", "y_mm", "theta"), row.base)), "joints_deg": list(row.joints_deg),
                    "solve_s": row.runtime_s}
        if compat == self.compat:
            self.made_here.append(f"scenario {scenario}, {FAULTS[fault].title}")
        rounds = self.settings.get("max_rounds", self.settings.get("max_iterations", DEFAULT_MAX_ROUNDS))  # older sweeps'
        request = TaskRequest(scenario=scenario, steps=self.steps, step_policy="fixed", compat=compat, robot=self.robot,
                              tolerance_mm=self.settings.get("tolerance_mm", DEFAULT_TOLERANCE_MM), max_rounds=rounds,
                              **FAULTS[fault].request_fields)
        start = time.perf_counter()
        data = result_json(run_task(request))
        return {**data, "solve_s": time.perf_counter() - start}


RETAINED_FIGURES = (("joints", "joints", "joint values vs iteration"), ("base", "base", "base x, y, theta vs iteration"),
                    ("error", "error_vs_iteration", "error vs iteration"),
                    ("path3d", "path3d", "3-D path of the effector (target marked x)"))


def _retained_plots(report: Report, runs: list[Run], retained: Triple, out_dir: Path, robot: str) -> None:
    """The plots of the sweep's fault-free runs with the retained steps, from the traces it wrote."""
    report.heading(f"Per-scenario plots with the retained steps ({triple_label(retained)}), no fault")
    joint_units = tuple(spec.surface_unit for spec in load_robot(robot).joints)
    missing = []
    for r in sorted((r for r in runs if r.steps == retained and r.fault == "none"), key=lambda r: r.scenario):
        trace_path = out_dir / "traces" / f"{r.run_id}.tsv"
        if not trace_path.is_file():
            missing.append(f"traces/{r.run_id}.tsv")
            continue
        trace = run_figures.read_trace(trace_path, joint_units, r.theta_unit, r.target_mm)
        for name, suffix, what in RETAINED_FIGURES:
            path = out_dir / "figures" / f"scenario{r.scenario}_retained_{suffix}.png"
            figures.save(run_figures.run_figure(trace, name, f"Scenario {r.scenario}"), path)
            report.figure(path, f"Scenario {r.scenario}, steps ({triple_label(retained)}): {what}.")
    if missing:
        report.paragraph(f"No plots for {len(missing)} run(s) of results.csv whose trace is missing "
                         f"({', '.join(missing)}); running the sweep again into this folder writes them.")


def _modes_side_by_side(report: Report, swept: SweptRuns, faults: list[str]) -> None:
    report.heading("Normal mode and thesis-compatible mode side by side")
    rows = []
    for s in swept.scenarios:
        for fault in faults:
            cells = [str(s), FAULTS[fault].title]
            for compat in (None, "thesis"):
                data = swept.outcome(s, fault, compat)
                cells += [str(data["iterations"]), f"{data['error_mm']:.4f}", f"{data['base']['theta']:.4f}"]
            rows.append(tuple(cells))
    mode = "thesis-compatible" if swept.compat == "thesis" else "normal"
    other = "normal" if swept.compat == "thesis" else "thesis-compatible"
    report.table(Table(
        "modes_side_by_side", f"Steps ({triple_label(swept.steps)}) in both modes "
                              f"({mode} mode: the sweep's runs; {other} mode: run by the report)",
        ("scenario", "fault", "normal: iterations (moves)", "normal: error (mm)", "normal: final theta (deg)",
         "thesis: iterations (rounds)", "thesis: error (mm)", "thesis: final theta (thesis units = rad)"),
        tuple(rows)))
    report.paragraph(THETA_EXPLANATION)


def _classical(report: Report, swept: SweptRuns, repeats: int, faults: list[str]) -> None:
    report.heading("Comparison with classical inverse kinematics (run, not quoted)")
    agents = {(s, f): swept.outcome(s, f, swept.compat) for s in swept.scenarios for f in faults}
    data = compare(swept.compat, swept.steps, repeats, swept.scenarios, faults, swept.robot, agent_results=agents)
    report.paragraph(
        "Classical methods, computed here: (a) the thesis's scheme, base driven towards the target until "
        "the arm reaches it, then the arm's IK solved numerically; (b) whole-body IK of the base and every joint. "
        "Both solve the position only, within the joint limits (SciPy bounded least squares on a Robotics "
        "Toolbox chain), and are told which parts are broken (they lock them); the agents are not. Errors are "
        f"checked with momas's forward kinematics. Wall time: median of {repeats} solves for the classical "
        "methods; for the agents, the sweep's run (results.csv runtime_s). The thesis quoted 4.8689, 5.4928, "
        "6.67, 12.3714 and 33.762 mm for a classical method on scenarios 1-5 (no fault).")
    rows = tuple(
        (str(r["scenario"]), FAULTS[r["fault"]].title, method_title(r["method"]), r["fault_knowledge"], r["status"],
         f"{r['error_mm']:.4f}", str(r["iterations"]), f"{r['median_solve_s'] * 1000:.2f}",
         f"{r['base']['x_mm']:.2f}, {r['base']['y_mm']:.2f}, {r['base']['theta']:.4f}",
         ", ".join(f"{q:.2f}" for q in r["joints_deg"])) for r in data["rows"])
    columns = tuple(markdown_table(data).splitlines()[0].strip("| ").split(" | "))
    report.table(Table("compare", "Agents vs classical inverse kinematics", columns, rows))
    if swept.made_here:
        report.paragraph("Not in results.csv (an interrupted sweep?), so run by the report: "
                         + "; ".join(dict.fromkeys(swept.made_here)) + ".")


def _policies(report: Report) -> None:
    """The step-policy study (momas evaluate policies): rounds and final error per scenario and fault case."""
    from momas.experiments.policy_study import (ADAPTIVE_STEPS, GOAL_MM, POLICY_COLUMNS, STUDY_ESCAPES,
                                                policy_study, policy_table_cells)

    report.heading("Adaptive footsteps (beyond the thesis)")
    report.paragraph(
        f"The five thesis scenarios on the RobuTER/ULM under each fault case, tolerance {GOAL_MM:g} mm: fixed "
        f"footsteps (1,5,1) against the adaptive step policies from ({triple_label(ADAPTIVE_STEPS)}). Cells: "
        "rounds / final error (mm). Where halving stops above the tolerance, the classical whole-body IK with "
        f"the same parts locked gives the best reachable error, and halving with {STUDY_ESCAPES} escapes from "
        "local minima runs too. Same runs as momas evaluate policies.")
    report.table(Table("step_policies", "Rounds / final error per scenario, fault case and step policy",
                       POLICY_COLUMNS, tuple(policy_table_cells(policy_study()))))


def _tracking(report: Report) -> None:
    """The tracking study (momas evaluate tracking): RMS / max error table and one figure per trajectory."""
    from momas.experiments.tracking import (TRACKING_JOINTS_DEG, TRACKING_PARAMS, TRACKING_STEPS, run_tracking_study,
                                            tracking_stats, write_tracking_figures)

    report.heading("Tracking moving targets (beyond the thesis)")
    studies = run_tracking_study()
    params = ", ".join(f"{k} {v:g}" for k, v in TRACKING_PARAMS.items())
    report.paragraph(
        "The RobuTER/ULM in normal mode follows a moving target that the target-localisation agent publishes "
        f"every round ({params}; speed in mm per round, lengths in mm), starting on the trajectory (joints "
        f"{', '.join(f'{q:g}' for q in TRACKING_JOINTS_DEG)} deg, base at the origin), footsteps "
        f"({triple_label(TRACKING_STEPS)}), under each step policy. Tracking error: distance effector-target "
        "after each round (mm). Same runs as momas evaluate tracking.")
    rows = tuple((kind, policy, f"{stats['rms_mm']:.2f}", f"{stats['max_mm']:.2f}", str(stats["rounds"]))
                 for kind, results in studies.items() for policy, result in results.items()
                 for stats in (tracking_stats(result),))
    report.table(Table("tracking", "Tracking error per trajectory and step policy",
                       ("trajectory", "step policy", "RMS error (mm)", "max error (mm)", "rounds"), rows))
    for path, kind in zip(write_tracking_figures(report.out_dir / "figures", studies), studies):
        report.figure(path, f"{kind.capitalize()} trajectory: target and effector paths from above and from the "
                            "side, and the tracking error per round, per step policy.")
