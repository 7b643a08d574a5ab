"""PNG figures of one task (matplotlib, no display): error, joints, base vs iteration, 3-D path."""

from __future__ import annotations

import io
import math

from matplotlib.figure import Figure

from momas.control.task import TaskResult

FIGURES = {
    "error": "error vs iteration",
    "joints": "joint angles vs iteration",
    "base": "base x, y and heading vs iteration",
    "path3d": "3-D path of the effector",
}


def figure_png(result: TaskResult, name: str) -> bytes:
    """The figure `name` (a key of FIGURES) of `result` as PNG bytes."""
    task, trace = result.task, result.trace
    iterations = [row.iteration for row in trace]
    figure = Figure(figsize=(7.0, 4.2), dpi=110, layout="constrained")
    title = (f"scenario {task.scenario}" if task.scenario is not None else "target") + f": {FIGURES[name]}"
    if name == "path3d":
        axes = figure.add_subplot(projection="3d")
        xs, ys, zs = zip(*(row.effector_mm for row in trace))
        axes.plot(xs, ys, zs, color="#2563eb", label="effector")
        axes.plot([row.state_key[0] for row in trace], [row.state_key[1] for row in trace], [0.0] * len(trace),
                  color="#9ca3af", label="base")
        axes.scatter(*([v] for v in task.target_mm), color="#dc2626", s=40, label="target")
        axes.set_xlabel("x (mm)"), axes.set_ylabel("y (mm)"), axes.set_zlabel("z (mm)")
        axes.legend(loc="upper left")
    else:
        axes = figure.add_subplot()
        if name == "error":
            axes.plot(iterations, [row.error_mm for row in trace], color="#dc2626")
            axes.set_yscale("log")
            axes.set_ylabel("error (mm)")
        elif name == "joints":
            for k in range(task.model.n_joints):
                axes.plot(iterations, [math.degrees(row.state_key[3 + k]) for row in trace], label=f"q{k + 1}")
            axes.set_ylabel("angle (deg)")
            axes.legend(ncol=6, fontsize="small")
        else:
            axes.plot(iterations, [row.state_key[0] for row in trace], label="x (mm)")
            axes.plot(iterations, [row.state_key[1] for row in trace], label="y (mm)")
            axes.set_ylabel("position (mm)")
            heading = axes.twinx()
            heading.plot(iterations, [task.mode.heading_from_rad(row.state_key[2]) for row in trace],
                         color="#16a34a", label="heading")
            heading.set_ylabel(f"heading ({task.mode.theta_unit})")
            axes.legend(loc="upper left")
        axes.set_xlabel("iteration")
        axes.grid(alpha=0.3)
    axes.set_title(title)
    out = io.BytesIO()
    figure.savefig(out, format="png")
    return out.getvalue()
