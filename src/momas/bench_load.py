"""`momas bench --concurrent-tasks N` and `--find-max-concurrent`: many spade tasks at once over one
XMPP server, every result checked against the direct runtime's (docs/performance.md, "Load").

Design: shared agents. One supervisor agent (this process) runs every task as one behaviour of its
own (one conversation each), and one set of contractor agents serves them all, one agent object per
conversation (runtime/spade/desks.py): what the web app and `momas agents` do, and what a cluster
would run (7 contractor accounts, not 7 per task). With --xmpp the contractors are the ones already
served for the deployment (`momas agents` on other hosts: the multi-host rig), or else one child
process (`momas agents`) started here for the run; without --xmpp everything runs in this process
with its embedded server.

The tasks are scenarios 2, 3, 4, 5 in turn (compat thesis), each capped at `rounds` rounds: every
task lasts as long (all four need more than 390 rounds), so the concurrency stays N until the end.
Each task runs in a thread of its own through `momas.api.run_task` (as the web app's requests do),
with a reply-by deadline (LOAD_DEADLINE_MS) that no loaded round misses: a missed round would make
the result differ from direct; how long rounds take is what the percentiles say. A round's time
is the time from its INFORM to the next round's INFORM (ms), measured on the supervisor's side.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any

from momas.acl.message import Performative
from momas.api import TaskRequest, resolve, result_json, run_task
from momas.control.contract_terms import contractor_roster
from momas.control.moves import SUPERVISOR
from momas.errors import InvalidInput, PlatformError, must_be
from momas.runtime.options import RuntimeOptions
from momas.versions import software_versions

LOAD_SCENARIOS = (2, 3, 4, 5)
DEFAULT_LOAD_ROUNDS = 200
MAX_LOAD_ROUNDS = 10_000
MAX_CONCURRENT_TASKS = 1024
LOAD_DEADLINE_MS = 60_000.0
DEFAULT_P99_LIMIT_MS = 100.0
DEFAULT_SEARCH_BUDGET_S = 600.0
AGENTS_START_S = 60.0


def load_requests(tasks: int, rounds: int) -> list[TaskRequest]:
    """The `tasks` task requests of a load run: scenarios 2, 3, 4, 5 in turn, at most `rounds` rounds."""
    return [TaskRequest(scenario=LOAD_SCENARIOS[k % len(LOAD_SCENARIOS)], compat="thesis", max_rounds=rounds)
            for k in range(tasks)]


def without_runtime(data: dict) -> dict:
    return {key: value for key, value in data.items() if key != "runtime"}


class RoundClock:
    """An observer of one task: when each of the supervisor's INFORMs (one per round) went out."""

    def __init__(self):
        self.informs_s: list[float] = []

    def __call__(self, message) -> None:
        if message.performative is Performative.INFORM and message.sender == SUPERVISOR:
            self.informs_s.append(time.perf_counter())

    def round_times_ms(self) -> list[float]:
        times = self.informs_s
        return [(b - a) * 1000.0 for a, b in zip(times, times[1:])]


def percentile_ms(samples: list[float], q: float) -> float | None:
    import numpy as np

    return float(np.percentile(samples, q)) if samples else None


def run_concurrent(tasks: int, rounds: int, options: RuntimeOptions, expected: dict[int, dict]) -> dict[str, Any]:
    """Run `tasks` tasks at once (one thread each), wait for all; their round times and how many
    results equal the direct runtime's (`expected`: scenario -> direct result JSON without runtime)."""
    requests = load_requests(tasks, rounds)
    clocks = [RoundClock() for _ in requests]
    go = threading.Barrier(tasks)

    def one(k: int) -> dict:
        go.wait()  # every thread ready: the tasks start together
        return without_runtime(result_json(run_task(requests[k], "spade", clocks[k], options)))

    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=tasks, thread_name_prefix="momas-load") as pool:
        results = list(pool.map(one, range(tasks)))
    wall_s = time.perf_counter() - start
    samples = [t for clock in clocks for t in clock.round_times_ms()]
    total_rounds = sum(r["rounds"] for r in results)
    mismatched = [k for k, (request, r) in enumerate(zip(requests, results)) if r != expected[request.scenario]]
    return {"tasks": tasks, "rounds": total_rounds, "wall_s": wall_s, "rounds_per_s": total_rounds / wall_s,
            "round_ms": {"p50": percentile_ms(samples, 50), "p90": percentile_ms(samples, 90),
                         "p99": percentile_ms(samples, 99), "max": max(samples, default=None)},
            "degraded": sum(bool(r["degraded"]) for r in results),
            "identical_to_direct": tasks - len(mismatched), "mismatched_tasks": mismatched}


def direct_results(rounds: int) -> dict[int, dict]:
    """Scenario -> its direct result JSON (without runtime), for the load's tasks."""
    return {request.scenario: without_runtime(result_json(run_task(request)))
            for request in load_requests(len(LOAD_SCENARIOS), rounds)}


@contextmanager
def contractors(xmpp: str | None, deployment: str | None):
    """The contractors for the load: in this process (no xmpp), the ones already served for the
    deployment, or one `momas agents` child process for the run. Yields how they are served."""
    roster = contractor_roster(resolve(load_requests(1, 1)[0]).model)
    if xmpp is None:
        yield {"where": "this process (embedded server)", "pids": [os.getpid()]}
        return
    from momas.runtime.spade.deployment import load_deployment
    from momas.runtime.spade.serve import LIST_WAIT_S, agent_status

    served = load_deployment(deployment, xmpp)
    # A deployment without the contractors' accounts (a supervisor host's credentials file) cannot
    # serve them: they are served elsewhere, so wait for every one to answer (after a server
    # restart they may take a while) rather than start a child that cannot log in.
    servable = all(name in served.accounts for name in roster)
    deadline = time.monotonic() + (0.0 if servable else AGENTS_START_S)
    while True:
        # As long as `momas agents --list` waits: the status query ends once every agent has answered.
        rows = agent_status(served, roster, LIST_WAIT_S)
        up = [row for row in rows if row["up"]]
        if len(up) == len(rows):
            yield {"where": "already served", "pids": sorted({row["pid"] for row in up}),
                   "hosts": sorted({row["host"] for row in up})}
            return
        if time.monotonic() >= deadline:
            break
    if up:
        raise InvalidInput("agents", ", ".join(row["agent"] for row in up) + " already served elsewhere, "
                           "the others not: serve all of " + ",".join(roster) + " or none")
    if not servable:
        raise PlatformError("agents", f"{', '.join(roster)} not served after {AGENTS_START_S:g} s, and this "
                            "deployment does not hold their accounts: start `momas agents` where they are")
    with tempfile.TemporaryFile(mode="w+") as errors:  # the child's reason if it does not start
        child = subprocess.Popen([sys.executable, "-m", "momas", "agents", "--agents", ",".join(roster), "--xmpp", xmpp,
                                  *(["--deployment", deployment] if deployment else [])],
                                 stdout=subprocess.PIPE, stderr=errors, text=True)
        try:
            if "serving" not in (child.stdout.readline() or ""):
                try:
                    code = child.wait(timeout=AGENTS_START_S)
                except subprocess.TimeoutExpired:
                    code = None
                errors.seek(0)
                why = (errors.read().strip().splitlines() or ["no message"])[-1]
                raise PlatformError("agents", "the `momas agents` process for the load did not start "
                                    f"(exit {code}: {why})")
            yield {"where": "one child process (momas agents)", "pids": [child.pid]}
        finally:
            child.terminate()
            try:
                child.wait(timeout=AGENTS_START_S)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()


def _options(xmpp: str | None, deployment: str | None, roster) -> RuntimeOptions:
    return RuntimeOptions(deadline_ms=LOAD_DEADLINE_MS, xmpp=xmpp, deployment=deployment,
                          remote_agents=tuple(roster) if xmpp else ())


def local_server(deployment: str | None):
    """The project's XMPP server running on this machine from the deployment file's folder, or None."""
    from momas.runtime.spade.deployment import deployment_path
    from momas.runtime.spade.servers import running_server

    return running_server(deployment_path(deployment).resolve().parent)


def cpu_s(pid: int | None) -> float:
    """CPU seconds (user + system) used so far by process `pid` (None: this process; Linux /proc)."""
    if pid is None:
        return time.process_time()
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class _Load:
    """The platform, contractors and direct results of a load benchmark, for one or more runs."""

    def __init__(self, xmpp: str | None, deployment: str | None, rounds: int, served: dict):
        self.rounds, self.served = rounds, served
        self.roster = contractor_roster(resolve(load_requests(1, 1)[0]).model)
        self.options = _options(xmpp, deployment, self.roster)
        self.expected = direct_results(rounds)
        server = local_server(deployment) if xmpp else None
        self.server_kind = "prosody (embedded)" if xmpp is None else (server.kind if server else "on another host")
        self.processes = {"supervisor process": None}
        if served["where"].startswith("one child"):
            self.processes["agents process"] = served["pids"][0]
        if server is not None:
            self.processes[server.kind] = server.pid()
        run_task(load_requests(1, 1)[0], "spade", None, self.options)  # starts the platform, warms the caches
        self.header = {"xmpp": xmpp or "embedded", "server": self.server_kind, "agents": served,
                       "tasks_mix": f"scenarios {','.join(map(str, LOAD_SCENARIOS))} in turn, compat thesis, "
                                    f"at most {rounds} rounds each",
                       "rounds_per_task": rounds, "deadline_ms": LOAD_DEADLINE_MS, "cpus": os.cpu_count(),
                       "python": platform.python_version(), "machine": platform.machine(),
                       "versions": software_versions(None if server is None else server.kind)}

    def run(self, tasks: int) -> dict[str, Any]:
        """One run of `tasks` tasks at once, with the CPU time per round of each process."""
        before = {name: cpu_s(pid) for name, pid in self.processes.items()}
        run = run_concurrent(tasks, self.rounds, self.options, self.expected)
        run["cpu_us_per_round"] = {name: (cpu_s(pid) - before[name]) / run["rounds"] * 1e6
                                   for name, pid in self.processes.items()}
        return run


def bench_load(tasks: int, rounds: int = DEFAULT_LOAD_ROUNDS, xmpp: str | None = None,
               deployment: str | None = None) -> dict[str, Any]:
    """`tasks` spade tasks at once: aggregate rounds per second, round-time percentiles (ms), and
    whether every result equals the direct runtime's."""
    check_load_args(tasks, rounds)
    with contractors(xmpp, deployment) as served:
        load = _Load(xmpp, deployment, rounds, served)
        run = load.run(tasks)
    return {"benchmark": f"{tasks} spade tasks at once over one XMPP server ({load.server_kind})",
            **run, **load.header}


def find_max_concurrent(rounds: int = DEFAULT_LOAD_ROUNDS, xmpp: str | None = None, deployment: str | None = None,
                        p99_limit_ms: float = DEFAULT_P99_LIMIT_MS, budget_s: float = DEFAULT_SEARCH_BUDGET_S,
                        max_tasks: int = MAX_CONCURRENT_TASKS) -> dict[str, Any]:
    """The largest number of concurrent tasks whose p99 round time stays under `p99_limit_ms` and
    whose results all equal direct: doubling from 1 until a run fails the bar, then bisection
    between the last that held and the first that did not; no new run starts after `budget_s`
    seconds of search (the answer is then the best found, and says the search was cut short)."""
    check_load_args(None, rounds)
    if not 0 < budget_s <= 86_400:
        raise must_be("search_budget_s", "a number in (0, 86400] s", f"{budget_s:g}")
    runs: list[dict] = []

    def holds(tasks: int) -> bool:
        run = load.run(tasks)
        run["holds"] = run["round_ms"]["p99"] < p99_limit_ms and not run["mismatched_tasks"]
        runs.append(run)
        return run["holds"]

    def time_left() -> bool:
        return time.perf_counter() - started < budget_s

    with contractors(xmpp, deployment) as served:
        load = _Load(xmpp, deployment, rounds, served)
        started = time.perf_counter()
        good, bad = 0, None
        while bad is None and time_left():
            tasks = min(max(1, 2 * good), max_tasks)
            if holds(tasks):
                good = tasks
                if tasks == max_tasks:
                    break
            else:
                bad = tasks
        while bad is not None and bad - good > 1 and time_left():
            middle = (good + bad) // 2
            if holds(middle):
                good = middle
            else:
                bad = middle
    complete = good == max_tasks or (bad is not None and bad - good <= 1)
    return {"benchmark": f"the most spade tasks at once with p99 round time under {p99_limit_ms:g} ms "
                         f"({load.server_kind})",
            "max_concurrent_tasks": good, "first_failing": bad, "search_complete": complete,
            "p99_limit_ms": p99_limit_ms, "search_s": time.perf_counter() - started, "runs": runs, **load.header}


def check_load_args(tasks: int | None, rounds: int) -> None:
    if tasks is not None and not 1 <= tasks <= MAX_CONCURRENT_TASKS:
        raise must_be("concurrent_tasks", f"an integer in 1..{MAX_CONCURRENT_TASKS}", f"{tasks}")
    if not 1 <= rounds <= MAX_LOAD_ROUNDS:
        raise must_be("rounds", f"an integer in 1..{MAX_LOAD_ROUNDS}", f"{rounds}")
