"""The figures of one run (momas.present.run_figures): units from the joint spec, the same columns
whether the run is in memory (the web app) or a trace file (the report)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from momas.api import TaskRequest, run_task
from momas.trace import write_trace

PRISMATIC_ROBOT = Path(__file__).with_name("robots") / "user_dh_prismatic.yaml"  # q1 revolute, q2 prismatic, q3 revolute


@pytest.fixture(scope="module")
def prismatic_run():
    return run_task(TaskRequest(target_mm=(500.0, 300.0, 650.0), robot=str(PRISMATIC_ROBOT), steps=(1.0, 2.0, 1.0),
                                joints_q=(0.0, 100.0, 0.0), max_rounds=300))


def test_a_prismatic_joint_is_plotted_in_mm_on_its_own_axis(prismatic_run):
    from momas.present.run_figures import run_figure, trace_columns  # matplotlib: imported when used

    figure = run_figure(trace_columns(prismatic_run), "joints", "test")
    angles, lengths = figure.axes
    assert angles.get_ylabel() == "joint angle (deg)" and lengths.get_ylabel() == "joint position (mm)"
    assert [line.get_label() for line in angles.get_lines()] == ["q1 (deg)", "q3 (deg)"]
    (q2,) = lengths.get_lines()
    assert q2.get_label() == "q2 (mm)"
    # Internal units: rad for revolute joints, mm for prismatic ones (RobotState).
    assert list(q2.get_ydata()) == pytest.approx([row.state_key[4] for row in prismatic_run.trace])
    assert max(q2.get_ydata()) > 100.0  # mm: in degrees 100 mm would have read as 5730
    assert list(angles.get_lines()[0].get_ydata()) == pytest.approx(
        [math.degrees(row.state_key[3]) for row in prismatic_run.trace])


def test_an_all_revolute_robot_has_one_joint_axis_in_deg():
    from momas.present.run_figures import run_figure, trace_columns  # matplotlib: imported when used

    figure = run_figure(trace_columns(run_task(TaskRequest(scenario=1, max_rounds=30))), "joints", "test")
    (axes,) = figure.axes
    assert axes.get_ylabel() == "joint angle (deg)" and len(axes.get_lines()) == 6


def test_the_trace_file_gives_the_columns_of_the_run_in_memory(prismatic_run, tmp_path):
    from momas.present.run_figures import read_trace, trace_columns  # matplotlib: imported when used

    path = tmp_path / "trace.tsv"
    write_trace(prismatic_run, path)
    in_memory = trace_columns(prismatic_run)
    from_file = read_trace(path, in_memory.joint_units, in_memory.theta_unit, in_memory.target_mm)
    assert from_file.columns.keys() == in_memory.columns.keys()
    for name, column in in_memory.columns.items():
        assert np.array_equal(from_file.columns[name], column), name


def test_every_figure_renders_as_png(prismatic_run):
    from momas.present.run_figures import RUN_FIGURES, result_figure_png  # matplotlib: imported when used

    for name in RUN_FIGURES:
        assert result_figure_png(prismatic_run, name)[:8] == b"\x89PNG\r\n\x1a\n"
