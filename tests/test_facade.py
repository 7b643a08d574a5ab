"""The facade: `import momas` stays light, `momas.run(...)` takes the schema's keywords, and the
result helpers (to_json, to_pandas, plot) show the run in surface units."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import momas
from momas.api import run_task
from momas.errors import InvalidInput
from momas.facade import EXPERIMENTAL_FIELDS, STABLE_FIELDS
from momas.result import result_json
from momas.schema import FIELDS, TaskRequest

ROBOTS = Path(__file__).parent / "robots"
HEAVY = ("numpy", "pydantic", "spade", "fastapi", "matplotlib", "pandas", "roboticstoolbox")


def test_importing_momas_loads_none_of_the_heavy_packages():
    code = f"import sys, momas; print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_facade_exports_what_all_names():
    assert set(momas.__all__) <= set(dir(momas))
    for name in momas.__all__:
        assert getattr(momas, name) is not None
    assert momas.TaskRequest is TaskRequest and momas.result_json is result_json
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        momas.nothing  # noqa: B018


def test_run_reproduces_the_published_annex_b_trace(annex_b):
    header, rows = annex_b
    result = momas.run(scenario=1, compat="thesis")
    assert (result.status, result.iterations) == ("reached", 75)
    frame = result.to_pandas()
    assert list(frame.columns) == ["round", "iteration", *(f"q{k}_deg" for k in range(1, 7)), "base_x_mm",
                                   "base_y_mm", "base_theta_rad", "effector_x_mm", "effector_y_mm", "effector_z_mm",
                                   "error_mm"]  # iteration: the deprecated name of round, the same values
    assert frame["iteration"].equals(frame["round"])
    by_iteration = frame.drop(columns="iteration").set_index("round")
    for row in rows:
        published = np.array(row[1:], dtype=float)
        ours = by_iteration.loc[int(row[0])].to_numpy()
        np.testing.assert_allclose(ours, published, atol=0.006)  # published: 4 decimals (2 for the base)


def test_run_takes_the_schema_keywords_and_gives_the_result_of_run_task():
    fields = dict(scenario=2, steps=(2, 10, 2), broken_joints=(3, 4))
    assert momas.run(**fields).to_json() | {"runtime": None} == result_json(run_task(TaskRequest(**fields))) | {
        "runtime": None}


def test_run_names_a_bad_keyword_as_the_schema_does():
    with pytest.raises(InvalidInput, match=r"^scenario: must be an integer in 1\.\.5"):
        momas.run(scenario=9)
    with pytest.raises(InvalidInput, match="^targets: unknown field"):
        momas.run(targets=(1, 2, 3))


def test_every_schema_field_is_labelled_stable_or_experimental():
    assert sorted(STABLE_FIELDS + EXPERIMENTAL_FIELDS) == sorted(FIELDS)
    doc = " ".join(momas.run.__doc__.split())
    stable, experimental = doc.split("Stable: ")[1].split(" Experimental")
    assert [name.strip(" .") for name in stable.split(",")] == list(STABLE_FIELDS)
    assert all(f" {name}," in experimental or f" {name};" in experimental for name in EXPERIMENTAL_FIELDS)


def test_to_pandas_names_a_prismatic_joint_in_mm_and_a_heading_in_deg():
    result = momas.run(robot=str(ROBOTS / "user_dh_prismatic.yaml"), target_mm=(900, 300, 700), max_rounds=30)
    frame = result.to_pandas()
    assert list(frame.columns[2:6]) == ["q1_deg", "q2_mm", "q3_deg", "base_x_mm"]
    assert "base_theta_deg" in frame.columns
    last = result.to_json()
    assert frame["q2_mm"].iloc[-1] == last["joints_q"][1] and last["joint_units"][1] == "mm"
    assert frame["error_mm"].iloc[-1] == last["error_mm"] and len(frame) == result.moves + 1


def test_to_pandas_adds_the_moving_target():
    result = momas.run(scenario=1, trajectory="line", max_rounds=20)
    assert list(result.to_pandas().columns[-3:]) == ["target_x_mm", "target_y_mm", "target_z_mm"]


def test_plot_draws_the_named_figure_of_the_run():
    result = momas.run(scenario=1, compat="thesis")
    figure = result.plot("error")
    (axes,) = figure.axes
    assert axes.get_title() == "Scenario 1: error vs iteration"
    np.testing.assert_array_equal(axes.get_lines()[0].get_ydata(), [row.error_mm for row in result.trace])
    with pytest.raises(InvalidInput, match="^name: must be one of joints, base, error, path3d, got 'errors'"):
        result.plot("errors")


def test_a_missing_pandas_is_one_line_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    with pytest.raises(InvalidInput, match=r"^to_pandas: needs the Python package pandas \(pip install 'momas\[notebook\]'\)$"):
        momas.run(scenario=1, compat="thesis").to_pandas()
