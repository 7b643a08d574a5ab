"""scripts/multihost demo --short: momas on seven network hosts (Linux network namespaces) of this
machine: ejabberd, two agent hosts, the supervisor, a Dask scheduler and two workers. Each result
equals the direct runtime's; an added delay shows in the round time; the rig leaves nothing behind."""

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from conftest import ROOT, momas_in_process

pytestmark = [pytest.mark.slow, pytest.mark.xmpp, pytest.mark.spade]
RIG = ROOT / "scripts" / "multihost"
PREFIX = "momas-mh-"  # every namespace and device the rig makes (scripts/multihost_rig/netns.py)
DEMO_TIMEOUT_S = 600


def why_no_namespaces() -> str | None:
    if os.geteuid() != 0:
        return "scripts/multihost needs root (it creates network namespaces)"
    if shutil.which("ip") is None:
        return "scripts/multihost needs iproute2 (ip)"
    if not os.path.exists("/dev/net/tun"):
        return "scripts/multihost needs /dev/net/tun (its hosts' links are TAP devices)"
    probe = subprocess.run(["ip", "netns", "add", f"{PREFIX}probe"], capture_output=True, text=True)
    if probe.returncode != 0:
        return f"cannot create a network namespace here: {probe.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", f"{PREFIX}probe"], capture_output=True)
    return None


def leftovers() -> list[str]:
    """Namespaces and links of the rig that still exist."""
    names = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout.split()
    links = subprocess.run(["ip", "-o", "link"], capture_output=True, text=True).stdout
    return [n for n in names if n.startswith(PREFIX)] + [n for n in links.split() if n.startswith("momas-mh")]


@pytest.fixture(scope="module")
def namespaces():
    if (reason := why_no_namespaces()) is not None:
        pytest.skip(reason)


@pytest.fixture(scope="module")
def demo(namespaces, tmp_path_factory):
    out = tmp_path_factory.mktemp("multihost")
    proc = subprocess.run([str(RIG), "demo", "--short", "--json", "--out", str(out)], capture_output=True, text=True,
                          timeout=DEMO_TIMEOUT_S)
    return out, proc


def without_runtime(result: dict) -> dict:
    return {k: v for k, v in result.items() if k != "runtime"}


def test_the_tasks_across_hosts_give_the_direct_result(demo):
    out, proc = demo
    report = json.loads((out / "report.json").read_text())
    assert json.loads(proc.stdout) == report
    for name, task in [("scenario2", ["--scenario", "2"]),
                       ("circle", ["--scenario", "1", "--trajectory", "circle", "--trajectory-params",
                                   "radius=150", "speed=6", "rounds=25"])]:
        spade = json.loads((out / f"task_{name}.json").read_text())
        direct = json.loads(momas_in_process("run", *task, "--json", check=True).stdout)
        assert spade["runtime"] == "spade" and without_runtime(spade) == without_runtime(direct)
        assert report["tasks"][name]["equal_to_direct"] is True
    assert report["placement"]["agents-a"] == ["joint1", "joint2", "joint3"]
    assert len(set(report["hosts"].values())) == 7 and not any(a.startswith("127.") for a in report["hosts"].values())


def test_an_added_delay_shows_in_the_round_and_loss_keeps_the_result(demo):
    out, _ = demo
    report = json.loads((out / "report.json").read_text())
    delays = {row["one_way_delay_ms"]: row for row in report["delay"]}
    assert sorted(delays) == [0, 1, 5, 20] and all(row["equal_to_direct"] for row in delays.values())
    # A round is at least a call for proposals and the proposals, each through the server: 4 one-way trips.
    assert delays[20]["ms_per_round"] >= 4 * 20
    loss = report["loss"]
    assert loss["equal_to_direct"] and loss["frames_dropped"] > 0 and loss["status"] == "max_iterations"


def test_a_partitioned_agent_host_does_not_hang_the_task(demo):
    out, _ = demo
    partition = json.loads((out / "report.json").read_text())["partition"]
    assert partition["completed"] and partition["host"] == "agents-a"
    lost = {agent["name"] if isinstance(agent, dict) else agent for agent in partition["lost_agents"]}
    assert partition["equal_to_direct"] or lost <= {"joint1", "joint2", "joint3"} and lost


def test_a_restarted_server_never_hangs_the_supervisor(demo):
    """ejabberd restarted mid-task: the task ends (completed, or one line and exit 4) and the next
    one is tried, within the rig's timeouts (a hang would be an "error" of the rig)."""
    out, _ = demo
    restart = json.loads((out / "report.json").read_text())["server_restart"]
    assert restart["restart_exit"] == 0 and "error" not in restart, restart
    assert "rounds" in restart["during"] or restart["during"]["exit_code"] == 4
    assert "next_task" in restart


def test_many_tasks_at_once_from_the_supervisor_host_give_the_direct_results(demo):
    out, _ = demo
    load = json.loads((out / "report.json").read_text())["load"]
    assert load["ok"] and load["identical_to_direct"] == load["tasks"] == 10, load
    assert load["round_ms"]["p50"] <= load["round_ms"]["p99"]


def test_the_sweep_on_dask_workers_of_other_hosts_has_the_local_rows(demo):
    out, _ = demo
    sweep = json.loads((out / "report.json").read_text())["sweep"]
    assert sweep["equal_to_local"], sweep.get("error")
    assert sweep["runs"] == 8


def test_the_rig_leaves_nothing_behind(demo):
    out, proc = demo
    assert proc.returncode == (0 if json.loads(proc.stdout)["ok"] else 1), proc.stderr
    assert leftovers() == []


def wait_for(condition, what: str, timeout_s: float = 300.0):
    deadline = time.monotonic() + timeout_s
    while not (value := condition()):
        assert time.monotonic() < deadline, f"no {what} after {timeout_s:g} s"
        time.sleep(0.1)
    return value


def test_a_rig_stopped_mid_way_takes_everything_down(namespaces, tmp_path):
    """SIGTERM once the agents serve (the server, two agent hosts and the Dask cluster up)."""
    rig = subprocess.Popen([str(RIG), "demo", "--short", "--out", str(tmp_path)], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        log = tmp_path / "logs" / "agents-agents-b.log"
        wait_for(lambda: log.is_file() and "momas agents: serving" in log.read_text(), "agents serving")
        pids = [int(p) for p in subprocess.run(["ip", "netns", "pids", f"{PREFIX}agents-b"], capture_output=True,
                                               text=True).stdout.split()]
        assert pids
        rig.send_signal(signal.SIGTERM)
        out, err = rig.communicate(timeout=120)
    finally:
        if rig.poll() is None:
            rig.kill()
    assert rig.returncode == 128 + signal.SIGTERM and "taking the rig down" in err, err
    assert leftovers() == []
    for pid in pids:
        assert not Path(f"/proc/{pid}").exists()
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["ok"] is False and "signal" in report["error"]


def test_a_taken_name_is_refused_and_clean_removes_it(namespaces, tmp_path):
    subprocess.run(["ip", "netns", "add", f"{PREFIX}xmpp"], check=True)
    sleeper = subprocess.Popen(["ip", "netns", "exec", f"{PREFIX}xmpp", "sleep", "600"])
    try:
        proc = subprocess.run([str(RIG), "demo", "--out", str(tmp_path / "out")], capture_output=True, text=True)
        assert proc.returncode == 2 and proc.stdout == "" and not (tmp_path / "out").exists()
        line, = proc.stderr.strip().splitlines()
        assert f"{PREFIX}xmpp already exist" in line and "scripts/multihost clean" in line
        cleaned = subprocess.run([str(RIG), "clean"], capture_output=True, text=True)
        assert cleaned.returncode == 0 and f"namespace {PREFIX}xmpp" in cleaned.stdout
        assert sleeper.wait(timeout=30) != 0 and leftovers() == []
    finally:
        if sleeper.poll() is None:
            sleeper.kill()
        subprocess.run(["ip", "netns", "del", f"{PREFIX}xmpp"], capture_output=True)
