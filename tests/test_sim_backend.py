"""Simulator backends: the supervisor's INFORMs carry the state read back from the simulator."""

import numpy as np
import pytest

from momas.api import TaskRequest, result_json, run_task
from momas.robot.kinematics import effector_position
from momas.robot.state import RobotState


# The thesis's fixed footsteps: the same moves whatever the servo residuals, so the simulated run
# ends within the settle tolerance of the kinematic one. (The composed policy's exact moves are
# solved from the state read back, so its runs in the two backends part by tens of mm while both
# reach: test_composed_moves_reach_in_the_simulator.)
SCENARIO_1 = TaskRequest(scenario=1, step_policy="fixed")


@pytest.fixture(scope="module")
def kinematic():
    return run_task(SCENARIO_1)


def within_settle_tolerance(model, key_a, key_b, tolerance):
    """Both states agree to the settle tolerance (rad for angles, m for lengths)."""
    scale = np.array([1e-3, 1e-3, 1.0] + [1e-3 if j.prismatic else 1.0 for j in model.joints])
    return np.abs((np.array(key_a) - np.array(key_b)) * scale).max() < tolerance


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_scenario_1_in_the_simulator_reaches_the_kinematic_result(kinematic, backend):
    result = run_task(SCENARIO_1, robot_backend=backend)
    data, sim = result_json(result), result_json(result)["simulator"]
    tolerance = sim["settle_tolerance"]["position"]
    assert data["robot_backend"] == backend and sim["backend"] == backend
    assert result.moves == kinematic.moves and sim["settle_timeouts"] == 0
    assert within_settle_tolerance(result.task.model, result.final.state_key, kinematic.final.state_key, tolerance)
    # The error the simulator measures (its own effector frame) is the kinematic result's, to the
    # effect of the settle tolerance (at most ~2 m of arm times the tolerance).
    assert abs(sim["error_mm"] - kinematic.final.error_mm) < 2000 * tolerance + 1e-6
    # The INFORMed states were read back from the simulator: close to, but not exactly, the commands.
    differences = [np.abs(np.array(a.state_key) - np.array(b.state_key)).max()
                   for a, b in zip(result.trace[1:], kinematic.trace[1:])]
    assert max(differences) > 0


def test_fixed_base_arm_in_mujoco():
    request = TaskRequest(target_mm=(150.0, 250.0, 450.0), robot="tests/robots/user_arm.urdf",
                          base=(100.0, -50.0, 30.0), steps=(1.0, 2.0, 1.0), max_rounds=400)
    kin, sim = run_task(request), run_task(request, robot_backend="mujoco")
    assert sim.moves == kin.moves > 0
    report = sim.simulator
    measured = np.array(report["effector_mm"])
    ours = effector_position(sim.task.model, RobotState.from_key(sim.final.state_key))
    assert np.abs(measured - ours).max() < 1e-6  # the fixed base stands where --base put it
    assert within_settle_tolerance(sim.task.model, sim.final.state_key, kin.final.state_key,
                                   report["settle_tolerance"]["position"])


@pytest.mark.slow
def test_cli_backend_option():
    import json

    from conftest import momas_in_process

    # Fixed footsteps: one simulator move per accepted move (a composed round moves several parts).
    proc = momas_in_process("run", "--scenario", "1", "--robot", "planar3", "--step-policy", "fixed", "--robot-backend", "mujoco",
                 "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["robot_backend"] == "mujoco" and data["simulator"]["moves_executed"] == data["moves"]
    assert momas_in_process("run", "--scenario", "1", "--robot-backend", "gazebo").returncode == 2


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_composed_moves_reach_in_the_simulator(backend):
    """The default policy's large moves (up to 86 deg, 5000 mm a part a round) settle in the
    simulator, and the effector the simulator measures is within the task's tolerance."""
    result = run_task(TaskRequest(scenario=1), robot_backend=backend)
    sim = result_json(result)["simulator"]
    assert result.task.step_policy == "composed" and result.status == "reached"
    assert sim["settle_timeouts"] == 0 and sim["moves_executed"] >= result.moves > 0
    assert sim["error_mm"] <= result.task.tolerance_mm


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_an_adaptive_policy_drives_the_simulator_with_the_steps_it_sends(backend):
    request = TaskRequest(scenario=1, steps=(8, 100, 8), step_policy="halving", tolerance_mm=0.01)
    result = run_task(request, robot_backend=backend)
    sim = result_json(result)["simulator"]
    assert result.status == "reached" and sim["error_mm"] < 0.01 and sim["moves_executed"] == result.moves
    # Halving shrinks the steps: the last moves are far below the initial 8 deg / 100 mm.
    moved = [max(abs(a - b) for a, b in zip(before.state_key, after.state_key))
             for before, after in zip(result.trace, result.trace[1:])]
    assert min(moved) < 0.01 * max(moved)
