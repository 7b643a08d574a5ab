"""`momas bench`: Contract-Net rounds per second of the direct runtime.

Scenario 2 with steps (1, 5, 1) in thesis-compatible mode (810 rounds), real ACL messages
delivered between the agent objects; the best of several repeats (the machine is noisy).
"""

from __future__ import annotations

import platform
import time
from typing import Any

from momas.api import TaskRequest, build_agents, resolve
from momas.runtime.direct import run_direct

BENCH_REQUEST = TaskRequest(scenario=2, steps=(1.0, 5.0, 1.0), compat="thesis")


def bench_direct(repeats: int = 20) -> dict[str, Any]:
    """Time `repeats` full runs of the benchmark task; report the best."""
    task = resolve(BENCH_REQUEST)
    counts = {"messages": 0, "deliveries": 0}

    def count(message) -> None:
        counts["messages"] += 1
        counts["deliveries"] += len(message.receivers)

    supervisor, contractors = build_agents(task)
    run_direct(supervisor, contractors, count)  # also warms the caches (vertical reach)
    rounds = supervisor.rounds
    best = float("inf")
    for _ in range(repeats):
        supervisor, contractors = build_agents(task)
        start = time.perf_counter()
        run_direct(supervisor, contractors)
        best = min(best, time.perf_counter() - start)
    return {
        "benchmark": "direct runtime, scenario 2, steps (1,5,1), compat thesis",
        "rounds": rounds,
        "agents": len(contractors) + 1,
        "messages": counts["messages"],
        "deliveries": counts["deliveries"],
        "repeats": repeats,
        "best_s": best,
        "rounds_per_s": rounds / best,
        "us_per_round": best / rounds * 1e6,
        "deliveries_per_s": counts["deliveries"] / best,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }


def bench_sweep(jobs: int | None = None, compat: str | None = "thesis") -> dict[str, Any]:
    """Time the full default sweep (27 step triples x 5 scenarios x 3 fault cases) into a fresh folder.

    Wall time covers everything `momas sweep` does: planning, worker processes, traces, results.csv.
    """
    import os
    import tempfile

    from momas.experiments.sweep import SweepSettings, plan_sweep, run_sweep

    plan = plan_sweep(SweepSettings(compat=compat))
    with tempfile.TemporaryDirectory(prefix="momas-bench-sweep-") as folder:
        start = time.perf_counter()
        outcome = run_sweep(plan, folder, jobs=jobs, progress=False)
        wall_s = time.perf_counter() - start
    return {
        "benchmark": f"full default sweep, compat {compat or 'none'}",
        "runs": outcome.ran,
        "rounds": outcome.rounds,
        "jobs": jobs or os.cpu_count(),
        "wall_s": wall_s,
        "rounds_per_s": outcome.rounds / wall_s,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
