"""Tracking study: the controller following moving targets (line, zigzag, circle, sine).

Each run starts with the effector on the trajectory (round 0's target is the effector of the
initial configuration), so that the figures measure tracking, not the approach. The figures
(matplotlib, PNG): per trajectory, the target and effector paths seen from above and from the side,
and the tracking error per round.
"""

from __future__ import annotations

import math
from pathlib import Path

from momas.api import TaskRequest, run_task
from momas.control.task import TaskResult
from momas.control.trajectory import TRAJECTORY_KINDS
from momas.robot.catalog import load_robot
from momas.robot.kinematics import effector_position
from momas.robot.state import RobotState

TRACKING_JOINTS_DEG = (0.0, 45.0, 45.0, 0.0, 0.0, 0.0)
TRACKING_STEPS = (1.0, 5.0, 1.0)
TRACKING_PARAMS = {"speed": 2.0, "rounds": 300, "radius": 200.0, "amplitude": 100.0, "period": 100.0}


def tracking_request(kind: str, policy: str = "fuzzy") -> TaskRequest:
    """The study's task for one trajectory kind: start on the trajectory, steps (1, 5, 1)."""
    model = load_robot()
    start_mm = effector_position(model, RobotState(0.0, 0.0, 0.0, tuple(math.radians(q) for q in TRACKING_JOINTS_DEG)))
    x_mm, y_mm, z_mm = (float(v) for v in start_mm)
    # A circle starts at centre + (radius, 0, 0); the other kinds start at the centre.
    centre = (x_mm - TRACKING_PARAMS["radius"], y_mm, z_mm) if kind == "circle" else (x_mm, y_mm, z_mm)
    return TaskRequest(target_mm=centre, joints_q=TRACKING_JOINTS_DEG, steps=TRACKING_STEPS,
                       step_policy=policy, trajectory=kind, trajectory_params=dict(TRACKING_PARAMS))


def run_tracking_study(policies=("fixed", "halving", "fuzzy", "adaptive")) -> dict[str, dict[str, TaskResult]]:
    """{kind: {policy: result}} for every trajectory kind and policy."""
    return {kind: {policy: run_task(tracking_request(kind, policy)) for policy in policies}
            for kind in TRAJECTORY_KINDS}


def tracking_stats(result: TaskResult) -> dict[str, float]:
    """RMS and max tracking error (mm) over the rounds of a moving-target run."""
    errors = result.tracking_errors_mm
    return {"rms_mm": math.sqrt(sum(e * e for e in errors) / len(errors)), "max_mm": max(errors),
            "rounds": len(errors)}


def plot_tracking(kind: str, results: dict[str, TaskResult], path: str | Path) -> None:
    """One figure for a trajectory: paths from above and from the side, error per round (PNG, written atomically)."""
    from matplotlib.figure import Figure

    from momas.experiments.figures import save

    trajectory = next(iter(results.values())).task.trajectory
    targets = [trajectory.target_mm(r) for r in range(trajectory.rounds + 1)]
    fig = Figure(figsize=(15, 4.5), layout="tight")
    top, side, error = fig.subplots(1, 3)
    top.plot([t[0] for t in targets], [t[1] for t in targets], "k--", label="target")
    side.plot([t[0] for t in targets], [t[2] for t in targets], "k--", label="target")
    for policy, result in results.items():
        path_mm = [row.effector_mm for row in result.trace]
        top.plot([p[0] for p in path_mm], [p[1] for p in path_mm], label=policy)
        side.plot([p[0] for p in path_mm], [p[2] for p in path_mm], label=policy)
        stats = tracking_stats(result)
        error.plot(range(1, len(result.tracking_errors_mm) + 1), result.tracking_errors_mm,
                   label=f"{policy} (RMS {stats['rms_mm']:.2f} mm)")
    top.set(title=f"{kind}: from above", xlabel="x (mm)", ylabel="y (mm)", aspect="equal")
    side.set(title=f"{kind}: from the side", xlabel="x (mm)", ylabel="z (mm)")
    error.set(title="tracking error", xlabel="round", ylabel="error (mm)")
    for axes in (top, side, error):
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=8)
    save(fig, Path(path))


def write_tracking_figures(folder: str | Path, studies: dict[str, dict[str, TaskResult]]) -> list[Path]:
    """Write tracking_<kind>.png for every trajectory into `folder`; returns the paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for kind, results in studies.items():
        path = folder / f"tracking_{kind}.png"
        plot_tracking(kind, results, path)
        paths.append(path)
    return paths
