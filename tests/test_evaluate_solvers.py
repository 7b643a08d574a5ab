"""`momas evaluate solvers`: the table's structure, and that its verification is real (an answer is
checked with momas's forward model and limits, never taken from the solver)."""

import json

import numpy as np
import pytest
from conftest import momas, momas_in_process

from momas.control.step_policies import STEP_POLICIES
from momas.experiments import solver_comparison as study
from momas.experiments.random_targets import random_reachable_targets
from momas.experiments.solvers import EXTERNAL_SOLVERS, Problem, load_adapter
from momas.experiments.solvers.momas_policy import MomasPolicy

TINY_SOLVERS = "momas halving,ik_LM,pink,mink,scipy,ikpy"


def _problem(robot: str, broken=frozenset(), told=True, index=0, n=3) -> Problem:
    model = study.parse_robots([robot])[0].model
    start = study.start_key(model)
    targets, _, _ = random_reachable_targets(model, n, 5, locked={j: start[3 + j] for j in broken})
    return Problem(model, tuple(float(v) for v in targets[index]), start, broken if told else frozenset(), broken,
                   study.GOAL_MM)


class Answer:
    """A solver that answers what it is given (to check the verification, not a solver)."""

    differential = False
    title = "fixed answer"

    def __init__(self, name, answer):
        self.name, self.answer = name, answer

    def prepare(self, model, source=None):
        pass

    def solve(self, problem, execute):
        return self.answer(problem), 1


def test_the_solvers_are_every_momas_policy_of_the_registry_then_the_external_ones():
    solvers, skipped = study.all_solvers()
    assert skipped == {}  # the solvers extra is in `all`, which the tests run with
    assert [s.name for s in solvers] == [f"momas {p}" for p in STEP_POLICIES] + list(EXTERNAL_SOLVERS)


def test_a_wrong_answer_is_a_failure_whatever_the_solver_claims():
    problem = _problem("robuter-fixed")
    right = load_adapter("scipy")().solve(problem, None)[0]
    assert study.verify(problem, right).reached(study.GOAL_MM)
    past_limit = right[:3] + (problem.model.upper_limits[0] + 0.1,) + right[4:]
    moved_base = (right[0] + 1.0,) + right[1:]
    off_target = right[:3] + (right[3] + 0.01,) + right[4:]
    assert study.verify(problem, past_limit).violation == "limits"
    assert study.verify(problem, moved_base).violation == "base moved"
    verdict = study.verify(problem, off_target)
    assert verdict.violation is None and verdict.error_mm > 1.0 and not verdict.reached(study.COARSE_MM)
    assert study.verify(problem, (0.0,) * 3).violation == "malformed answer"
    robots = study.parse_robots(["robuter-fixed"])
    rows = study.compare(robots, [frozenset()], [Answer("right", lambda p: load_adapter("scipy")().solve(p, None)[0]),
                                                 Answer("start", lambda p: p.start)], 2, 5)
    assert [(r["solver"], r["reached_goal"]) for r in rows] == [("right", 1.0), ("start", 0.0)]


def test_ik_lm_s_answer_reaches_the_target_by_rtb_s_own_fkine():
    from momas.robot.rtb_bridge import MM_TO_M, place_base, rtb_robot

    problem = _problem("robuter-fixed")
    key, _ = load_adapter("ik_LM")().solve(problem, None)
    robot = rtb_robot(problem.model)  # built by rtb from the robot's DH rows, not from momas's chain
    place_base(robot, problem.model, key[:3])
    effector_m = robot.fkine(np.array(key[3:])).t
    assert np.linalg.norm(effector_m - np.array(problem.target_mm) * MM_TO_M) < study.GOAL_MM * MM_TO_M
    assert study.verify(problem, key).reached(study.GOAL_MM)


@pytest.mark.parametrize("name", ["momas halving", *(pytest.param(name, marks=pytest.mark.slow) if name == "ikpy" else name
                                                    for name in EXTERNAL_SOLVERS)])  # ikpy: seconds a robot
def test_a_solver_told_of_the_locked_joints_moves_none_of_them(name):
    broken = frozenset({2, 3})
    for robot in ("robuter", "kuka_iiwa14-fixed"):
        problem = _problem(robot, broken)
        solver = MomasPolicy("halving") if name.startswith("momas") else load_adapter(name)()
        solver.prepare(problem.model)
        key, _ = study.run_solver(solver, problem, closed_loop=False)
        locked = [key[3 + j] for j in sorted(broken)]  # mink: its QP holds frozen dofs to ~1e-11 rad
        assert locked == pytest.approx([problem.start[3 + j] for j in sorted(broken)], abs=study.LIMIT_SLACK)
        assert study.verify(problem, key).violation is None


def test_a_plan_on_the_full_chain_is_executed_with_the_broken_joints_where_they_were():
    problem = _problem("robuter-fixed", frozenset({2, 3}), told=False)
    plan, _ = load_adapter("scipy")().solve(problem, None)
    assert plan[5] != problem.start[5]  # planned as if joint 3 moved
    executed = problem.execute(plan)
    assert executed[5:7] == problem.start[5:7] and executed[3:5] == plan[3:5]


def test_a_solver_that_cannot_be_imported_is_left_out_with_the_reason(monkeypatch):
    monkeypatch.setitem(EXTERNAL_SOLVERS, "ghost", "momas.experiments.solvers.no_such_solver")
    solvers, skipped = study.all_solvers(["momas halving", "ghost"])
    assert [s.name for s in solvers] == ["momas halving"]
    assert "not installed" in skipped["ghost"] and "momas[solvers]" in skipped["ghost"]


@pytest.mark.parametrize("args, field", [
    (("--n", "0"), "n:"), (("--n", "10001"), "n:"), (("--robots", "robuter,nowhere"), "robots:"),
    (("--faults", "3+99"), "faults:"), (("--faults", "3+3"), "faults:"), (("--solvers", "momas nothing"), "solvers:"),
    (("--seed", "-1"), "seed:"), (("--out", "/nowhere/at/all"), "out:"),
])
def test_bad_input_is_one_line_naming_the_option(args, field):
    run = momas_in_process("evaluate", "solvers", *args)  # the real command line: the tiny run below
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and field in run.stderr, run.stderr


def _check_report(report, robots, solvers):
    expected = [(robot, fault, knowledge, solver) for robot in robots for fault in ("none", "3+4")
                for knowledge in study.cases_of(frozenset() if fault == "none" else frozenset({2, 3}))
                for solver in solvers if not (knowledge == "open loop" and solver.startswith("momas"))]
    assert [(r["robot"], r["fault"], r["knowledge"], r["solver"]) for r in report["rows"]] == expected
    assert report["degraded"] is False and report["skipped"] == {}
    for row in report["rows"]:
        assert 0.0 <= row["reached_goal"] <= row["reached_1mm"] <= 1.0
        assert (row["median_cpu_ms"] is None) == (row["reached_goal"] == 0.0)
        if row["median_cpu_ms"] is not None:
            assert 0.0 <= row["median_cpu_ms"] <= row["p90_cpu_ms"]
    open_loop = [r for r in report["rows"] if r["knowledge"] == "open loop"]
    assert open_loop and all(r["reached_goal"] == 0.0 for r in open_loop)  # the plans move q3, q4 by construction


@pytest.mark.slow
def test_a_tiny_run_of_one_robot_gives_the_table_the_json_and_the_figure(tmp_path):
    out = tmp_path / "solvers"
    run = momas_in_process("evaluate", "solvers", "--n", "2", "--robots", "robuter-fixed", "--solvers", "momas halving,pink",
                "--out", str(out), "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    _check_report(report, ["robuter-fixed"], ["momas halving", "pink"])
    assert json.loads((out / "solvers.json").read_text())["rows"] == report["rows"]
    table = (out / "solvers.md").read_text().splitlines()
    assert table[0].startswith("| robot | fault | knowledge | solver | reached 1 mm | reached 0.01 mm |")
    assert len(table) == 2 + len(report["rows"])
    assert (out / "solvers.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_every_robot_kind_and_every_solver_on_one_target(tmp_path):
    # One target: each robot kind through each solver (ikpy is slow); two targets: the tiny run above.
    robots = ["robuter", "robuter-fixed", "kuka_iiwa14-fixed", "synthetic:6"]
    run = momas_in_process("evaluate", "solvers", "--n", "1", "--robots", ",".join(robots), "--solvers", TINY_SOLVERS, "--json")
    assert run.returncode == 0, run.stderr
    _check_report(json.loads(run.stdout), robots, TINY_SOLVERS.split(","))


def test_momas_warm_controller_gives_what_a_task_per_target_gives():
    import momas

    robot = study.parse_robots(["robuter-fixed"])[0]
    assert robot.model.base.kind == "fixed" and robot.source.endswith("robuter_ulm-fixed.yaml")
    cold, warm = MomasPolicy("halving"), MomasPolicy("halving", momas.Controller)
    for solver in (cold, warm):
        solver.prepare(robot.model, robot.source)
    for index in range(2):
        problem = _problem("robuter-fixed", index=index)
        assert warm.solve(problem, None) == cold.solve(problem, None)
