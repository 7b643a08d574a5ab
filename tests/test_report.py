"""`momas report`: every figure is a valid PNG, the HTML is self-contained, the tables add up."""

from __future__ import annotations

import base64
import re
from collections import Counter, defaultdict
from pathlib import Path

import pytest

from conftest import momas, momas_in_process
from momas.experiments.fault_cases import FAULTS
from sweep_helpers import SMALL_SWEEP, read_csv

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TRAJECTORIES = ("line", "zigzag", "circle", "sine")
POLICIES = ("fixed", "halving", "fuzzy", "adaptive")


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report") / "sweep"
    assert momas_in_process("sweep", "--out", str(out), *SMALL_SWEEP, "--jobs", "2").returncode == 0
    proc = momas_in_process("report", str(out), "--repeats", "1")
    assert proc.returncode == 0, proc.stderr
    return out


def _valid_png(data: bytes) -> tuple[int, int]:
    assert data.startswith(PNG_SIGNATURE) and len(data) > 1000
    from io import BytesIO

    from PIL import Image

    image = Image.open(BytesIO(data))
    image.verify()
    return image.size


def test_every_figure_is_a_valid_png(report_dir):
    figures = sorted((report_dir / "figures").glob("*.png"))
    names = {p.name for p in figures}
    expected = {"combination_means.png", "fault_none_scenarios.png", "fault_joints34_scenarios.png",
                "fault_base_scenarios.png"}
    for s in (1, 4):
        expected.add(f"scenario{s}_combinations.png")
        expected |= {f"scenario{s}_retained_{kind}.png" for kind in ("joints", "base", "error_vs_iteration", "path3d")}
    expected |= {f"tracking_{kind}.png" for kind in TRAJECTORIES}
    assert expected <= names
    for path in figures:
        width, height = _valid_png(path.read_bytes())
        assert width >= 400 and height >= 300


def test_html_is_self_contained(report_dir):
    text = (report_dir / "report.html").read_text()
    assert not re.search(r"(?i)(https?:)?//[a-z0-9]", re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", text))
    references = re.findall(r'(?:src|href)="([^"]*)"', text)
    embedded = [r for r in references if r.startswith("data:image/png;base64,")]
    assert len(embedded) == len(list((report_dir / "figures").glob("*.png")))
    for ref in references:
        if ref.startswith("data:"):
            _valid_png(base64.b64decode(ref.split(",", 1)[1]))
        else:
            assert (report_dir / ref).is_file(), ref
    for section in ("Footstep study", "Choosing the footsteps", "Per-scenario plots", "Final results",
                    "side by side", "classical inverse kinematics", "Adaptive footsteps", "Tracking moving targets"):
        assert section in text
    assert "radians" in text  # the heading unit is explained


def test_tables_exist_in_markdown_and_csv(report_dir):
    for name in ("combination_means", "selection_joint_step", "selection_base_translation_step",
                 "selection_base_rotation_step", "selection_final_choice", "final_none", "final_joints34",
                 "final_base", "modes_side_by_side", "compare", "step_policies", "tracking"):
        assert (report_dir / "tables" / f"{name}.md").read_text().count("|") > 10
        assert len(read_csv(report_dir / "tables" / f"{name}.csv")) >= 1


def test_step_selection_counts_match_the_results(report_dir):
    rows = [r for r in read_csv(report_dir / "results.csv") if r["fault"] in ("none", "joints34")]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["scenario"], r["fault"])].append(r)
    counts = Counter()
    for group in groups.values():
        best = sorted(group, key=lambda r: (float(r["error_mm"]), int(r["iterations"])))[:5]
        counts.update(float(r["joint_step"]) for r in best)
    table = {float(r["value"]): int(r["times among the best five"])
             for r in read_csv(report_dir / "tables" / "selection_joint_step.csv")}
    assert table == {v: counts[v] for v in table} and sum(table.values()) == 5 * len(groups)


def test_side_by_side_thesis_column_equals_momas_run(report_dir):
    import json

    rows = read_csv(report_dir / "tables" / "modes_side_by_side.csv")
    retained = read_csv(report_dir / "tables" / "selection_final_choice.csv")
    steps = next(r["steps J,T,R"] for r in retained if r["retained"] == "yes")
    row = next(r for r in rows if r["scenario"] == "1" and r["fault"] == "no fault")
    # The table compares the modes in the same fixed footsteps (a sweep's runs take them unless told).
    for compat, prefix in ((("--compat", "thesis"), "thesis"), (("--step-policy", "fixed"), "normal")):
        data = json.loads(momas_in_process("run", "--scenario", "1", "--steps", steps, *compat, "--json").stdout)
        assert int(row[next(c for c in row if c.startswith(f"{prefix}: iterations"))]) == data["iterations"]
        assert float(row[f"{prefix}: error (mm)"]) == pytest.approx(data["error_mm"], abs=5e-5)


@pytest.mark.slow
def test_report_of_a_missing_sweep_is_an_error(tmp_path):
    proc = momas_in_process("report", str(tmp_path))
    assert proc.returncode == 2 and "results.csv" in proc.stderr and not (tmp_path / "report.html").exists()


def test_tracking_section_embeds_its_figures_and_table(report_dir, tmp_path):
    import json

    text = (report_dir / "report.html").read_text()
    section = text[text.index("Tracking moving targets"):]
    for kind in TRAJECTORIES:
        data = base64.b64encode((report_dir / "figures" / f"tracking_{kind}.png").read_bytes()).decode("ascii")
        assert f"data:image/png;base64,{data}" in section, kind
    rows = read_csv(report_dir / "tables" / "tracking.csv")
    assert [(r["trajectory"], r["step policy"]) for r in rows] == [(k, p) for k in TRAJECTORIES for p in POLICIES]
    assert "<td>circle</td><td>fuzzy</td>" in section
    # The same study as `momas evaluate tracking` (RMS and max to the table's 2 decimals).
    proc = momas_in_process("evaluate", "tracking", "--out", str(tmp_path), "--json")
    study = json.loads(proc.stdout)
    for r in rows:
        stats = study[r["trajectory"]][r["step policy"]]
        assert float(r["RMS error (mm)"]) == pytest.approx(stats["rms_mm"], abs=0.005)
        assert float(r["max error (mm)"]) == pytest.approx(stats["max_mm"], abs=0.005)
        assert int(r["rounds"]) == stats["rounds"] > 0


def test_step_policy_table_is_the_study_of_momas_evaluate_policies(report_dir):
    import json

    rows = read_csv(report_dir / "tables" / "step_policies.csv")
    study = json.loads(momas_in_process("evaluate", "policies", "--json", check=True).stdout)
    assert [(r["scenario"], r["fault"]) for r in rows] == [(str(s["scenario"]), FAULTS[s["fault"]].title) for s in study]
    assert len(rows) == 15  # 5 scenarios x 3 fault cases
    for r, s in zip(rows, study):
        for policy, column in (("fixed", "fixed (1,5,1)"), ("halving", "halving"), ("fuzzy", "fuzzy"),
                               ("adaptive", "adaptive")):
            rounds, error = r[column].split(" / ")
            assert int(rounds) == s[policy]["rounds"] and float(error) == pytest.approx(s[policy]["error_mm"], abs=5e-5)
    assert {r["diagnosis"] for r in rows} >= {"reached", "local minimum", "unreachable"}


def test_the_report_reads_the_sweeps_runs_and_traces_instead_of_running_them(report_dir, tmp_path, monkeypatch):
    import json
    import shutil

    import momas.api
    from momas.experiments.report import build_report

    folder = tmp_path / "sweep"
    shutil.copytree(report_dir, folder)
    settings = json.loads((folder / "sweep.json").read_text())
    rows = [r for r in read_csv(folder / "results.csv") if r["method"] == "agents"]
    swept = {(int(r["scenario"]), (float(r["joint_step"]), float(r["base_translation_step"]),
                                   float(r["base_rotation_step"])),
              tuple(FAULTS[r["fault"]].request_fields.get("broken_joints", ())),
              bool(FAULTS[r["fault"]].request_fields.get("broken_base", False)), settings["compat"],
              settings["tolerance_mm"], settings["max_rounds"]) for r in rows}
    ran = []
    run = momas.api._run  # every run of momas.api.run_task goes through it

    def counting(task, *args):
        ran.append((task.scenario, tuple(task.steps_given), tuple(sorted(j + 1 for j in task.broken_joints)),
                    task.base_broken, task.mode.compat, task.tolerance_mm, task.max_rounds))
        return run(task, *args)

    monkeypatch.setattr(momas.api, "_run", counting)
    choice = read_csv(folder / "tables" / "selection_final_choice.csv")
    steps = next(r["steps J,T,R"] for r in choice if r["retained"] == "yes")
    retained = next(r for r in rows if r["scenario"] == "4" and r["fault"] == "none" and ",".join(
        f"{float(r[k]):g}" for k in ("joint_step", "base_translation_step", "base_rotation_step")) == steps)
    (folder / "traces" / f"{retained['run_id']}.tsv").unlink()
    for old in (folder / "figures").glob("scenario*_retained_*.png"):
        old.unlink()
    text = build_report(folder, compare_repeats=1).read_text()
    assert ran and not [task for task in ran if task in swept]  # it ran other things, none of the sweep's runs
    assert f"traces/{retained['run_id']}.tsv" in text and "trace is missing" in text
    assert not list((folder / "figures").glob("scenario4_retained_*.png"))
    assert len(list((folder / "figures").glob("scenario1_retained_*.png"))) == 4  # from its trace file



def test_the_report_records_the_versions_it_was_built_with(report_dir):
    import platform

    import numpy

    page = (report_dir / "report.html").read_text()
    assert f"python {platform.python_version()}, numpy {numpy.__version__}," in page
