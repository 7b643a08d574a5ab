"""`momas bench`: Contract-Net rounds per second of the direct runtime.

Scenario 2 with steps (1, 5, 1) in thesis-compatible mode (810 rounds), real ACL messages
delivered between the agent objects; the best of several repeats (the machine is noisy). Each run
goes through momas.api.run_task, timed from its first round (the agents built) to its result.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from momas.api import TaskRequest, resolve, run_task
from momas.bench_load import cpu_s, local_server
from momas.control.contract_terms import contractor_roster
from momas.control.system_agents import system_terms
from momas.robot.catalog import DEFAULT_ROBOT
from momas.versions import software_versions

BENCH_REQUEST = TaskRequest(scenario=2, steps=(1.0, 5.0, 1.0), compat="thesis")


def bench_direct(repeats: int = 20, robot: str = DEFAULT_ROBOT) -> dict[str, Any]:
    """Time `repeats` full runs of the benchmark task (scenario 2; on another robot than the
    RobuTER/ULM in normal mode); report the best."""
    request = BENCH_REQUEST if robot == DEFAULT_ROBOT else replace(BENCH_REQUEST, robot=robot, compat=None)
    task = resolve(request)
    counts = {"messages": 0, "deliveries": 0}

    def count(message) -> None:
        counts["messages"] += 1
        counts["deliveries"] += len(message.receivers)

    rounds = run_task(task, observer=count).rounds  # also warms the caches (vertical reach)
    best, _, agents = _best_time(task, repeats)
    return {
        "benchmark": "direct runtime, scenario 2, steps (1,5,1), compat thesis" if robot == DEFAULT_ROBOT
                     else f"direct runtime, {task.model.name}, scenario 2, steps (1,5,1)",
        "rounds": rounds,
        "agents": agents,
        "messages": counts["messages"],
        "deliveries": counts["deliveries"],
        "repeats": repeats,
        "best_s": best,
        "rounds_per_s": rounds / best,
        "us_per_round": best / rounds * 1e6,
        "deliveries_per_s": counts["deliveries"] / best,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "versions": software_versions(),
    }


def bench_spade(xmpp: str | None = None, deployment: str | None = None, repeats: int = 3,
                floor_rounds: int = 400) -> dict[str, Any]:
    """The benchmark task on the spade runtime, and SPADE's own floor (21 messages, no work).

    Without `xmpp`: everything in this process (its own XMPP server, SPADE's container). With
    `xmpp` ("HOST:PORT" of scripts/xmpp-server): the 7 contractors in a child process (`momas
    agents`), the supervisor here, every message through the server; the floor's echo agents
    likewise in a child process. The deployment's contractor accounts must not be in use. With
    `xmpp`, also the CPU time per round of each process (this one, the agents' child, and the
    server when it runs here from the deployment file's folder) in the best repeat.
    """
    import subprocess
    import sys

    from momas.runtime.options import RuntimeOptions
    from momas.runtime.spade import floor
    from momas.runtime.spade.platform import platform_for
    from momas.runtime.spade.prosody import ProsodyServer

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
        server = local_server(deployment) if xmpp else None
        if xmpp:
            server_kind = server.kind if server else None  # None: a server on another machine
        else:
            server_kind = ProsodyServer.kind  # the platform's embedded server
        processes = {"supervisor process": None, **({"agents process": helper.pid} if helper else {}),
                     **({server.kind: server.pid()} if server else {})}
        best, used_s = float("inf"), {}
        for _ in range(repeats):
            before = {name: cpu_s(pid) for name, pid in processes.items()}
            start = time.perf_counter()
            run_task(task, "spade", None, options)
            elapsed = time.perf_counter() - start
            if elapsed < best:
                best, used_s = elapsed, {name: cpu_s(pid) - before[name] for name, pid in processes.items()}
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
        "cpu_us_per_round": {name: s / rounds * 1e6 for name, s in used_s.items()},
        "floor_us_per_round": floor_s * 1e6,
        "floor_rounds": floor_rounds,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "versions": software_versions(server_kind),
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
        "versions": software_versions(),
    }


def _best_time(task, repeats: int):
    """(best wall time in s of `repeats` runs of `task` through momas.api.run_task, from its first
    round to its result; the last run's result; the agents: the supervisor, the contractors and the
    system agents)."""
    best = float("inf")
    started_s = []

    def start_clock(supervisor) -> None:  # the agents are built: the rounds begin
        started_s.append(time.perf_counter())

    for _ in range(repeats):
        started_s.clear()
        result = run_task(task, on_supervisor=start_clock)
        best = min(best, time.perf_counter() - started_s[0])
    return best, result, 1 + len(contractor_roster(task.model)) + len(system_terms(task))


DOF_STEPS = (1.0, 5.0, 1.0)
DOF_TARGET_SEED = 4
DOF_TARGET_JOINT_DEG = 45.0
DOF_TARGET_BASE_MM = 1000.0
DOF_TARGET_MIN_Z_MM = 300.0


def dof_request(n_joints: int) -> TaskRequest:
    """The scaling task for `synthetic:n`: from the home pose to a target reachable by construction
    (the effector of a seeded random configuration: joints uniform in +-45 deg, base within 1 m;
    the first drawn whose height is at least DOF_TARGET_MIN_Z_MM, above the floor)."""
    import numpy as np

    from momas.robot.catalog import load_robot
    from momas.robot.kinematics import effector_poses

    model = load_robot(f"synthetic:{n_joints}")
    rng = np.random.default_rng(DOF_TARGET_SEED)
    draws = 100
    joints = rng.uniform(-1, 1, (draws, n_joints)) * np.radians(DOF_TARGET_JOINT_DEG)
    bases = np.column_stack([rng.uniform(-DOF_TARGET_BASE_MM, DOF_TARGET_BASE_MM, (draws, 2)),
                             rng.uniform(-np.pi, np.pi, draws)])
    targets = effector_poses(model, bases, joints)[:, :3, 3]
    target = targets[np.argmax(targets[:, 2] >= DOF_TARGET_MIN_Z_MM)]
    return TaskRequest(target_mm=tuple(float(v) for v in target), steps=DOF_STEPS, step_policy="fixed", robot=model.name)


def bench_dof(dofs: tuple[int, ...], repeats: int = 5) -> dict[str, Any]:
    """Rounds per second and time to target on `synthetic:n` for each n, and the measured exponent
    of the cost of a round against n (a least-squares slope of log(us per round) on log(n))."""
    import numpy as np

    rows = []
    for n in dofs:
        task = resolve(dof_request(n))
        run_task(task)  # warms the caches (vertical reach)
        best, result, agents = _best_time(task, repeats)
        rows.append({"joints": n, "agents": agents, "rounds": result.rounds, "moves": result.moves,
                     "status": result.status, "error_mm": result.final.error_mm,
                     "initial_error_mm": result.initial_error_mm, "time_to_target_s": best,
                     "rounds_per_s": result.rounds / best, "us_per_round": best / result.rounds * 1e6})
    exponent = None
    if len(rows) >= 2:
        x = np.log([r["joints"] for r in rows])
        y = np.log([r["us_per_round"] for r in rows])
        exponent = float(np.polyfit(x, y, 1)[0])
    return {"benchmark": "direct runtime, synthetic:n snakes, steps (1,5,1), normal mode", "repeats": repeats,
            "dof": rows, "round_cost_exponent": exponent,
            "python": platform.python_version(), "machine": platform.machine(), "versions": software_versions()}


LONG_RUN_TARGET_MM = (1.0e7, 0.0, 1000.0)  # far along x: the base keeps improving, round after round
LONG_RUN_STEPS = (1e-4, 0.05, 1e-4)


def long_run_args(rounds: int, trace_path: str | None) -> list[str]:
    """`momas run` arguments of a task that improves every round for `rounds` rounds (a target
    10 km away, base steps of 0.05 mm), with a trace file or not."""
    target, steps = (",".join(f"{v:g}" for v in vector) for vector in (LONG_RUN_TARGET_MM, LONG_RUN_STEPS))
    return ["run", "--target", target, "--steps", steps, "--max-rounds", str(rounds), "--json",
            *(["--trace", trace_path] if trace_path else [])]


def bench_long_run(rounds: int) -> dict:
    """Peak resident memory (MiB) of `momas run` for `rounds` rounds, without and with --trace; each
    run in its own process (its peak from wait4), the trace written to a temporary folder."""
    runs = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, trace_path in (("without_trace", None), ("with_trace", str(Path(folder) / "long.tsv"))):
            start_s = time.perf_counter()
            out_path, err_path = Path(folder) / f"{name}.json", Path(folder) / f"{name}.err"
            with open(out_path, "wb") as out, open(err_path, "wb") as err:
                child = subprocess.Popen([sys.executable, "-m", "momas", *long_run_args(rounds, trace_path)],
                                         stdout=out, stderr=err)
                _, status, usage = os.wait4(child.pid, 0)  # the child's own peak memory
            child.returncode = os.waitstatus_to_exitcode(status)
            if child.returncode != 0:
                raise RuntimeError(f"momas run failed: {err_path.read_text(errors='replace').strip()}")
            out = out_path.read_bytes()
            result = json.loads(out)
            runs[name] = {"peak_rss_mib": usage.ru_maxrss / 1024, "wall_s": time.perf_counter() - start_s,
                          "rounds": result["rounds"], "status": result["status"],
                          **({"trace_mib": Path(trace_path).stat().st_size / 2 ** 20} if trace_path else {})}
    return {"benchmark": f"momas run, {rounds:,} rounds (a far target), peak resident memory", "rounds": rounds,
            **runs}
