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


def bench_spade(xmpp: str | None = None, deployment: str | None = None, repeats: int = 3,
                floor_rounds: int = 400) -> dict[str, Any]:
    """The benchmark task on the spade runtime, and SPADE's own floor (21 messages, no work).

    Without `xmpp`: everything in this process (its own XMPP server, SPADE's container). With
    `xmpp` ("HOST:PORT" of scripts/xmpp-server): the 7 contractors in a child process (`momas
    agents`), the supervisor here, every message through the server; the floor's echo agents
    likewise in a child process. The deployment's contractor accounts must not be in use.
    """
    import subprocess
    import sys

    from momas.api import run_task
    from momas.control.contract_terms import contractor_roster
    from momas.runtime.options import RuntimeOptions
    from momas.runtime.spade import floor
    from momas.runtime.spade.platform import platform_for

    task = resolve(BENCH_REQUEST)
    roster = contractor_roster(task.model)
    options = RuntimeOptions(deadline_ms=20_000, xmpp=xmpp, deployment=deployment,
                             remote_agents=roster if xmpp else ())

    def child(*command: str) -> subprocess.Popen:
        proc = subprocess.Popen([sys.executable, *command], stdout=subprocess.PIPE, text=True)
        if not proc.stdout.readline():
            raise RuntimeError(f"could not start {' '.join(command)}")
        return proc

    xmpp_args = ["--xmpp", xmpp, *(["--deployment", deployment] if deployment else [])] if xmpp else []
    helper = child("-m", "momas", "agents", "--agents", ",".join(roster), *xmpp_args) if xmpp else None
    try:
        counts = {"deliveries": 0}

        def count(message) -> None:
            counts["deliveries"] += len(message.receivers)

        result = run_task(task, "spade", count, options)  # also starts the platform
        rounds, deliveries = result.rounds, counts["deliveries"]
        best = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            run_task(task, "spade", None, options)
            best = min(best, time.perf_counter() - start)
    finally:
        if helper is not None:
            helper.terminate()
            helper.wait(timeout=20)
    deployment_used = platform_for(options, roster).deployment
    echo_names = [f"floor{k}" for k in range(1, 8)] if xmpp is None else list(roster)
    echo = None
    if xmpp is None:
        echo = floor.start_echo_agents(deployment_used, echo_names)
    else:
        echo_proc = child("-m", "momas.runtime.spade.floor", "--agents", ",".join(echo_names), *xmpp_args)
    try:
        floor_s = floor.measure_floor(deployment_used, "floor0" if xmpp is None else "supervisor",
                                      echo_names, floor_rounds)
    finally:
        if echo is not None:
            from momas.runtime.spade.platform import SpadePlatform, run_on_loop

            run_on_loop(SpadePlatform._stop_agents(echo))
        else:
            echo_proc.terminate()
            echo_proc.wait(timeout=20)
    where = f"across processes through {xmpp}" if xmpp else "one process (SPADE container)"
    return {
        "benchmark": f"spade runtime, {where}, scenario 2, steps (1,5,1), compat thesis",
        "rounds": rounds,
        "agents": len(roster) + 1,
        "deliveries": deliveries,
        "repeats": repeats,
        "best_s": best,
        "rounds_per_s": rounds / best,
        "us_per_round": best / rounds * 1e6,
        "messages_per_s": deliveries / best,
        "floor_us_per_round": floor_s * 1e6,
        "floor_rounds": floor_rounds,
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
