"""The web app's roster is everyone's: joint1..jointn, and base only when the base moves
(control.contract_terms.contractor_roster, as momas.api builds the agents), on either runtime."""

from __future__ import annotations

from pathlib import Path

import pytest

from momas.api import TaskRequest, resolve
from momas.experiments.solver_comparison import fixed_base_file
from momas.web.schemas import TaskBody
from momas.web.tasks import WebTask
from web_helpers import cli_json

JOINTS = ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]  # the ULM arm's six
TARGET = "-330,-630,1080"


def web_task(robot: str, runtime: str, folder: Path) -> WebTask:
    """A web task as TaskManager.create makes one (not started), on any robot file; its outputs in `folder`."""
    task = resolve(TaskRequest(robot=robot, target_mm=tuple(map(float, TARGET.split(","))), max_rounds=5))
    return WebTask("roster", 1, TaskBody(runtime=runtime), task, folder)


def test_a_web_task_on_a_fixed_base_robot_has_no_base_agent(tmp_path):
    fixed = fixed_base_file("robuter_ulm")  # `momas evaluate`'s robuter-fixed: the arm alone
    for runtime in ("direct", "spade"):
        assert list(web_task(fixed, runtime, tmp_path).recorder.agents) == JOINTS, runtime
        assert list(web_task("robuter_ulm", runtime, tmp_path).recorder.agents) == [*JOINTS, "base"], runtime
    task = web_task(fixed, "direct", tmp_path)
    task.run()
    assert [agent["name"] for agent in task.recorder.agents_snapshot()] == JOINTS
    assert task.result_json == cli_json("--robot", fixed, "--target", TARGET, "--max-rounds", "5")


@pytest.mark.spade
def test_a_spade_web_task_on_a_fixed_base_robot_runs_without_a_base_agent(tmp_path):
    fixed = fixed_base_file("robuter_ulm")
    direct, spade = web_task(fixed, "direct", tmp_path), web_task(fixed, "spade", tmp_path)
    for task in (direct, spade):
        task.run()
        assert task.error is None, task.error
    assert {**spade.result_json, "runtime": "direct"} == direct.result_json  # spade = direct
    assert spade.recorder.agents_snapshot() == direct.recorder.agents_snapshot()  # no base, the same counts
