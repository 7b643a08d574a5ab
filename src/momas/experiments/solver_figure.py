"""The figure of `momas evaluate solvers`: success rate against median CPU time, one point per solver.

One panel per case (robot, fault, knowledge); x: median CPU time to the goal (ms, log scale) over
the targets reached; y: the share of targets reached to the goal (%). A solver that reached none has
no time: it is listed under the panel's title instead of drawn.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from momas.experiments.figures import save

PANEL_IN = (4.2, 3.4)
MARKERS = "osD^v<>ph*X"


def solvers_figure(rows: list[dict[str, Any]], path: Path, goal_mm: float) -> Path:
    """Draw the rows of solver_comparison.compare to the PNG `path`."""
    cases = list(dict.fromkeys((r["robot"], r["fault"], r["knowledge"]) for r in rows))
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    columns = min(3, len(cases))
    lines = math.ceil(len(cases) / columns)
    fig = Figure(figsize=(PANEL_IN[0] * columns, PANEL_IN[1] * lines + 0.8), layout="constrained")
    axes = fig.subplots(lines, columns, squeeze=False).ravel()
    for ax, case in zip(axes, cases):
        missing = []
        for k, solver in enumerate(solvers):
            row = next((r for r in rows if (r["robot"], r["fault"], r["knowledge"]) == case and r["solver"] == solver),
                       None)
            if row is None:
                continue
            if row["median_cpu_ms"] is None:
                missing.append(solver)
                continue
            ax.scatter(row["median_cpu_ms"], 100 * row["reached_goal"], marker=MARKERS[k % len(MARKERS)],
                       color=f"C{k % 10}", label=solver, s=36)
        robot, fault, knowledge = case
        title = f"{robot}, fault {fault}" + ("" if knowledge == "-" else f", {knowledge}")
        ax.set_title(title + (f"\nnone reached: {', '.join(missing)}" if missing else ""), fontsize=8)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # decades only: minor labels overlap on a short range
        ax.set_ylim(-5, 105)
        ax.set_xlabel(f"median CPU time to {goal_mm:g} mm (ms)", fontsize=8)
        ax.set_ylabel(f"targets reached to {goal_mm:g} mm (%)", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    for ax in axes[len(cases):]:
        ax.set_visible(False)
    handles = {label: handle for ax in axes for handle, label in zip(*ax.get_legend_handles_labels())}
    fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=min(len(handles), 5), fontsize=8)
    fig.suptitle("IK solvers on random reachable targets: success against median CPU time (verified by momas's FK)",
                 fontsize=10)
    return save(fig, Path(path))
