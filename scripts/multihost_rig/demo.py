"""`scripts/multihost demo`: the XMPP server, the agents, the supervisor and a Dask cluster on the
rig's hosts, the tasks compared with the direct runtime, the network made to misbehave, the sweep
compared with a local one; everything in OUT/report.json.

Placement (netns.HOSTS): ejabberd on `xmpp`; joints 1-3 on `agents-a`; joints 4-6, the base,
target-localisation and perception on `agents-b`; every supervisor on `supervisor`; the Dask
scheduler and two workers (each in a working folder of its own) on `dask-*`. Every connection
between two of them goes through their addresses and the rig's switch, never loopback.
"""

from __future__ import annotations

import csv
import json
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from multihost_rig.netns import HOSTS, RigError
from multihost_rig.processes import PYTHON, ROOT, Background, Session, momas, run, run_all
from multihost_rig.switch import Switch
from momas.runtime.spade.credentials import SUFFIX as CREDENTIALS_SUFFIX, accounts_by_host
from momas.runtime.spade.ejabberd import EjabberdServer

XMPP_PORT = 5222
XMPP_DOMAIN = "momas.test"  # resolved by no host: the agents connect to the server's address
DASK_PORT = 8786
GROUPS = {"agents-a": ("joint1", "joint2", "joint3"),
          "agents-b": ("joint4", "joint5", "joint6", "base", "target-localisation", "perception")}
CONTRACTORS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "base")
SCENARIO2 = ("--scenario", "2")
CIRCLE = ("--scenario", "1", "--trajectory", "circle", "--trajectory-params", "radius=150", "speed=6", "rounds=25")
DEADLINE_MS = "20000"  # a round waits for every proposal: no lost round where the network is only slow
DELAYS_MS = (0, 1, 5, 20)
LOSS_PERCENT = 2.0
PARTITION_S = 3.0
PARTITION_ROUND = 5
PARTITION_DEADLINE_MS = 1500.0
RESTART_ROUNDS = 2000  # scenario 2 stalls after 1085: long enough for the restart to come mid-task
LOGGED_IN_AGAIN = "logged in again"  # what `momas agents` says once the server is back (runtime/spade/serve.py)
LOST_SERVER = "lost the XMPP server"  # and when it loses it
READY_TIMEOUT_S = 60.0
TASK_TIMEOUT_S = 300.0
ROBOT_COPY = Path("robots") / "my_robuter.yaml"  # the sweep's --robot, relative to the supervisor's folder


@dataclass(frozen=True)
class Size:
    """How much the demo runs: the network runs' round limits, the load and the sweep's extent."""

    network_rounds: int
    loss_rounds: int
    partition_rounds: int
    load: tuple[int, int]  # tasks at once, rounds each
    sweep: tuple[str, ...]


FULL = Size(200, 100, 100, (50, 200), ())
SHORT = Size(15, 15, 15, (10, 15), ("--scenarios", "1", "--faults", "none", "--steps-set", "5,10"))


@dataclass
class Rig:
    out: Path
    size: Size
    switch: Switch
    report: dict = field(default_factory=dict)
    background: list[Background] = field(default_factory=list)
    xmpp_folder: Path | None = None
    session: Session | None = None

    def log(self, name: str) -> Path:
        return self.out / "logs" / f"{name}.log"

    def start(self, name: str, host: str, argv: list[str], cwd: Path | None = None) -> Background:
        """Start `argv` on `host` in the background (wait_for its ready line)."""
        process = Background(name, HOSTS[host], argv, self.log(name), cwd)
        self.background.append(process)
        return process

    def stop_all(self) -> None:
        for process in reversed(self.background):
            process.stop()
        if self.session is not None:
            self.session.stop()
            self.session = None
        self.background.clear()
        if self.xmpp_folder is not None:
            run(HOSTS["xmpp"], [str(ROOT / "scripts" / "xmpp-server"), "stop", "--folder", str(self.xmpp_folder)], 60)
            shutil.rmtree(self.xmpp_folder, ignore_errors=True)
            self.xmpp_folder = None


def without_runtime(result: dict) -> dict:
    return {k: v for k, v in result.items() if k != "runtime"}


def demo(rig: Rig) -> bool:
    """Every step; True when every check held."""
    report = rig.report
    report["hosts"] = {name: host.address for name, host in HOSTS.items()}
    report["link"] = ("the rig's switch over TAP devices (netem's delay and loss done there: this kernel "
                      "may lack sch_netem); one-way delay between two hosts = the switch's delay")
    dask = start_dask(rig)  # while the XMPP server starts
    xmpp = start_xmpp(rig)
    for process in [rig.start(f"agents-{host}", host, momas("agents", "--agents", ",".join(names), *xmpp[host]))
                    for host, names in GROUPS.items()]:
        process.wait_for("momas agents: serving", READY_TIMEOUT_S)
    report["placement"] = {**{host: list(names) for host, names in GROUPS.items()}, "xmpp": ["ejabberd"],
                           "supervisor": ["supervisor"]}
    checks = report["checks"] = {}
    checks["scenario2_equal_to_direct"] = task_across_hosts(rig, xmpp["supervisor"], "scenario2", SCENARIO2,
                                                            CONTRACTORS)
    checks["circle_equal_to_direct"] = task_across_hosts(rig, xmpp["supervisor"], "circle", CIRCLE,
                                                         (*CONTRACTORS, "target-localisation"))
    checks.update(network_runs(rig, xmpp["supervisor"]))
    checks["sweep_equal_to_local"] = sweep_across_hosts(rig, dask)
    report["ok"] = all(checks.values())
    return report["ok"]


def start_xmpp(rig: Rig) -> dict[str, list[str]]:
    """ejabberd on the `xmpp` host, listening on its address, for a domain no host resolves (the
    agents connect to the address and verify the server's certificate against the deployment's
    CA); one credentials file per host, copied into that host's folder. Returns each host's
    --xmpp/--deployment options."""
    server = HOSTS["xmpp"]
    rig.xmpp_folder = Path(tempfile.mkdtemp(prefix="momas-multihost-xmpp-"))  # the ejabberd user must reach it
    xmpp_server = [str(ROOT / "scripts" / "xmpp-server")]
    started = run(server, [*xmpp_server, "start", "--server", "ejabberd", "--folder", str(rig.xmpp_folder),
                           "--port", str(XMPP_PORT), "--interface", server.address, "--domain", XMPP_DOMAIN], 120)
    if started.returncode != 0:
        raise RigError(f"xmpp-server start on {server.name}: {started.stderr.strip()}")
    hosts = {**GROUPS, "supervisor": ("supervisor",)}
    made = run(None, [*xmpp_server, "credentials", "--folder", str(rig.xmpp_folder), "--out",
                      str(rig.xmpp_folder / "hosts"), *(f"--host={h}={','.join(n)}" for h, n in hosts.items())], 60)
    if made.returncode != 0:
        raise RigError(f"xmpp-server credentials: {made.stderr.strip()}")
    options = {}
    for host in hosts:  # "copy HOST.credentials.json to HOST": each host's folder, 0700, the file 0600
        folder = rig.out / "hosts" / host
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        shutil.copy2(rig.xmpp_folder / "hosts" / f"{host}{CREDENTIALS_SUFFIX}", folder)
        options[host] = ["--xmpp", f"{server.address}:{XMPP_PORT}",
                         "--deployment", str(folder / f"{host}{CREDENTIALS_SUFFIX}")]
    rig.report["xmpp"] = {"server": "ejabberd", "host": server.name, "address": f"{server.address}:{XMPP_PORT}",
                          "domain": XMPP_DOMAIN, "domain_resolves": False, "tls": "STARTTLS required",
                          "certificate": "signed by the deployment's CA; the agents verify it (ca_cert)"}
    rig.report["credentials"] = {host: {"file": str(Path("hosts") / host / f"{host}{CREDENTIALS_SUFFIX}"),
                                        "accounts": accounts_by_host(rig.out / "hosts" / host)[host]}
                                 for host in hosts}
    return options


def task_across_hosts(rig: Rig, xmpp: list[str], name: str, task: tuple[str, ...], remote: tuple[str, ...]) -> bool:
    """`momas run --json` of `task` on the supervisor's host, the agents on theirs; equal to direct?"""
    spade, direct = run_all([(HOSTS["supervisor"], momas("run", *task, "--json", "--runtime", "spade", *xmpp,
                                                         "--deadline-ms", DEADLINE_MS, "--remote-agents", ",".join(remote))),
                             (None, momas("run", *task, "--json"))], TASK_TIMEOUT_S)
    entry = {"command": f"momas run {' '.join(task)} --json --runtime spade --xmpp ... --remote-agents {','.join(remote)}",
             "exit": spade.returncode}
    rig.report.setdefault("tasks", {})[name] = entry
    if spade.returncode != 0 or direct.returncode != 0:
        entry["error"] = (spade.stderr or direct.stderr).strip().splitlines()[-1:]
        return False
    (rig.out / f"task_{name}.json").write_text(spade.stdout)
    a, b = json.loads(spade.stdout), json.loads(direct.stdout)
    entry.update(runtime=a["runtime"], status=a["status"], rounds=a["rounds"],
                 equal_to_direct=without_runtime(a) == without_runtime(b),
                 differing_fields=sorted(k for k in a if k != "runtime" and a[k] != b.get(k)))
    return entry["equal_to_direct"]


def timed(rig: Rig, rounds: int, deadline_ms: float = float(DEADLINE_MS)) -> dict:
    """Scenario 2 for `rounds` rounds in the timed-task session on the supervisor's host."""
    rig.session.send({"max_rounds": rounds, "deadline_ms": deadline_ms})
    return summary_of(rig.session.receive(TASK_TIMEOUT_S))


def summary_of(data: dict) -> dict:
    if "error" in data:
        return {"error": data["error"], "exit_code": data["exit_code"], "equal_to_direct": False}
    spade = data["spade"]
    return {"rounds": data["rounds"], "ms_per_round": round(data["ms_per_round"], 3), "wall_s": round(data["wall_s"], 3),
            "status": spade["status"], "lost_agents": spade["lost_agents"],
            "equal_to_direct": without_runtime(spade) == without_runtime(data["direct"])}


def network_runs(rig: Rig, xmpp: list[str]) -> dict[str, bool]:
    """Scenario 2 across hosts with each added one-way delay, then with loss, then agents-a cut off
    for PARTITION_S mid-task; one supervisor process (multihost_rig.timed_task) for all of them."""
    rig.session = Session(HOSTS["supervisor"], [PYTHON, "-m", "multihost_rig.timed_task", *xmpp,
                                                "--remote", ",".join(CONTRACTORS)], rig.log("timed-task"))
    rig.session.receive(READY_TIMEOUT_S)
    delays = []
    for delay_ms in DELAYS_MS:
        rig.switch.set_link(delay_ms=delay_ms)
        delays.append({"one_way_delay_ms": delay_ms, **timed(rig, rig.size.network_rounds)})
    before = dict(rig.switch.counts)
    rig.switch.set_link(loss_percent=LOSS_PERCENT)
    loss = {"loss_percent": LOSS_PERCENT, **timed(rig, rig.size.loss_rounds)}
    loss["frames_dropped"] = rig.switch.counts["dropped_loss"] - before["dropped_loss"]
    rig.switch.set_link()
    rig.report["delay"] = delays
    rig.report["loss"] = loss
    rig.report["partition"] = partition(rig)
    rig.report["server_restart"] = server_restart(rig)
    rig.session.stop()
    rig.session = None
    rig.report["load"] = load(rig, xmpp)
    return {"delays_equal_to_direct": all(row["equal_to_direct"] for row in delays),
            "loss_equal_to_direct": loss["equal_to_direct"],
            "partition_completed_or_reported": rig.report["partition"]["ok"],
            "server_restart_survived": rig.report["server_restart"]["ok"],
            "load_equal_to_direct": rig.report["load"]["ok"]}


def partition(rig: Rig) -> dict:
    """agents-a cut off (nothing in, nothing out) for PARTITION_S from round PARTITION_ROUND, the
    round deadline PARTITION_DEADLINE_MS: does the task complete, and how?"""
    rig.session.send({"max_rounds": rig.size.partition_rounds, "deadline_ms": PARTITION_DEADLINE_MS,
                      "mark_round": PARTITION_ROUND})
    entry = {"host": "agents-a", "cut_s": PARTITION_S, "from_round": PARTITION_ROUND,
             "deadline_ms": PARTITION_DEADLINE_MS}
    rig.session.receive(TASK_TIMEOUT_S)  # {"mark": round}
    rig.switch.set_cut("agents-a", True)
    time.sleep(PARTITION_S)  # the partition's length (what is tested is what the task does meanwhile)
    rig.switch.set_cut("agents-a", False)
    try:
        data = rig.session.receive(TASK_TIMEOUT_S)
    except RigError as exc:
        return {**entry, "completed": False, "ok": False, "error": str(exc)}
    entry.update(completed="error" not in data, **summary_of(data))
    # Either the direct result, or the lost agents said (a missed round counts as no proposal).
    entry["ok"] = entry["completed"] and (entry["equal_to_direct"] or bool(entry["lost_agents"]))
    return entry


def server_restart(rig: Rig) -> dict:
    """ejabberd restarted (`ejabberdctl restart`: every connection dropped, the accounts kept)
    when the supervisor announces round PARTITION_ROUND: the task completes, or fails with one line
    and exit 4, within TASK_TIMEOUT_S; the agents log in again; the supervisor's next task gives the
    direct result."""
    rig.session.send({"max_rounds": RESTART_ROUNDS, "deadline_ms": PARTITION_DEADLINE_MS,
                      "mark_round": PARTITION_ROUND})
    rig.session.receive(TASK_TIMEOUT_S)  # {"mark": round}
    agents = [process for process in rig.background if process.name.startswith("agents-")]
    logins = {process.name: process.matches(LOGGED_IN_AGAIN) for process in agents}  # the partition's count
    server = EjabberdServer(rig.xmpp_folder, XMPP_PORT, XMPP_DOMAIN)  # the folder's own node
    entry = {"at_round": PARTITION_ROUND, "restart_exit": run(HOSTS["xmpp"], server._ctl("restart"), 120).returncode}
    try:
        entry["during"] = summary_of(rig.session.receive(TASK_TIMEOUT_S))
        # `ejabberdctl restart` returns before the node has restarted, which may drop the clients
        # more than once: wait until it says it is started, then until each agents process has
        # logged in again since the restart and is logged in (its last word).
        entry["started_exit"] = run(HOSTS["xmpp"], server._ctl("started"), 120).returncode
        for process in agents:
            process.wait_for(LOGGED_IN_AGAIN, READY_TIMEOUT_S, after=logins[process.name],
                             last_of=f"{LOGGED_IN_AGAIN}|{LOST_SERVER}")
        entry["next_task"] = timed(rig, rig.size.partition_rounds)
    except RigError as exc:
        return {**entry, "ok": False, "error": str(exc)}
    during = entry["during"]
    entry["ok"] = ("rounds" in during or during.get("exit_code") == 4) and entry["next_task"]["equal_to_direct"]
    return entry


def load(rig: Rig, xmpp: list[str]) -> dict:
    """`momas bench --concurrent-tasks N` from the supervisor's host: N tasks at once over the
    agents of agents-a and agents-b; rounds per second, p50/p99 round time, each result vs direct."""
    tasks, rounds = rig.size.load
    proc = run(HOSTS["supervisor"], momas("bench", "--concurrent-tasks", str(tasks), "--rounds", str(rounds), *xmpp,
                                          "--json"), TASK_TIMEOUT_S * 4)
    entry = {"command": f"momas bench --concurrent-tasks {tasks} --rounds {rounds} --xmpp ... --json", "exit": proc.returncode}
    if proc.returncode not in (0, 5):  # 5: a result differed from direct
        return {**entry, "ok": False, "error": proc.stderr.strip().splitlines()[-1:]}
    data = json.loads(proc.stdout)
    return {**entry, **{k: data[k] for k in ("tasks", "rounds", "wall_s", "rounds_per_s", "round_ms",
                                             "identical_to_direct", "degraded") if k in data},
            "ok": bool(data["identical"])}


def start_dask(rig: Rig) -> str:
    """The Dask scheduler and two workers on their hosts (each worker in its own folder), started
    in the background (sweep_across_hosts waits for them); the scheduler's address."""
    scheduler = HOSTS["dask-scheduler"]
    address = f"tcp://{scheduler.address}:{DASK_PORT}"
    rig.start("dask-scheduler", "dask-scheduler", [PYTHON, "-m", "dask", "scheduler", "--host", scheduler.address,
                                                   "--port", str(DASK_PORT), "--no-dashboard"])
    for name in ("dask-worker-1", "dask-worker-2"):
        folder = rig.out / "hosts" / name
        folder.mkdir(parents=True, exist_ok=True)
        rig.start(name, name, [PYTHON, "-m", "dask", "worker", address, "--host", HOSTS[name].address,
                               "--no-nanny", "--nthreads", "1", "--no-dashboard", "--local-directory", str(folder)],
                  cwd=folder)
    return address


def sweep_across_hosts(rig: Rig, address: str) -> bool:
    """The sweep from the supervisor's host on the Dask cluster, with a relative --robot path (a
    copy of robuter_ulm.yaml in the supervisor's folder, which no worker has); its rows against
    those of the same sweep run locally."""
    for worker in rig.background:
        if worker.name.startswith("dask-worker"):
            worker.wait_for("Registered to", READY_TIMEOUT_S)
    here = rig.out / "hosts" / "supervisor"
    (here / ROBOT_COPY.parent).mkdir(parents=True, exist_ok=True)
    shutil.copyfile(resources.files("momas.robots").joinpath("robuter_ulm.yaml"), here / ROBOT_COPY)
    common = ("--compat", "thesis", "--robot", str(ROBOT_COPY), "--no-progress", *rig.size.sweep)
    remote = run(HOSTS["supervisor"], momas("sweep", "--out", str(rig.out / "sweep"), *common,
                                            "--executor", "dask", "--scheduler", address), 1800, cwd=here)
    local = run(None, momas("sweep", "--out", str(rig.out / "sweep-local"), *common, "--jobs", "1"), 1800, cwd=here)
    entry = {"scheduler": address, "workers": ["dask-worker-1", "dask-worker-2"], "robot": str(ROBOT_COPY),
             "exit": remote.returncode, "local_exit": local.returncode}
    rig.report["sweep"] = entry
    if remote.returncode != 0 or local.returncode != 0:
        entry["error"] = (remote.stderr if remote.returncode else local.stderr).strip().splitlines()[-1:]
        entry["equal_to_local"] = False
        return False
    a, b = sweep_rows(rig.out / "sweep"), sweep_rows(rig.out / "sweep-local")
    entry.update(runs=len(a), equal_to_local=a == b)
    return entry["equal_to_local"]


def sweep_rows(folder: Path) -> list[dict]:
    """results.csv's rows by run id, without the run's wall time."""
    with open(folder / "results.csv", newline="") as f:
        rows = [{k: v for k, v in row.items() if k != "runtime_s"} for row in csv.DictReader(f)]
    return sorted(rows, key=lambda row: row["run_id"])
