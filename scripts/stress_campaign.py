"""The stress and fault campaign of issue 16 (run it with scripts/stress).

Each case runs the real `momas` command line in a subprocess (the momas of this interpreter, with
PYTHONPATH as given) as a careless or hostile user would, and checks what a user must see: one
line on stderr and the documented exit code, no traceback, nothing half-written, no temporary
file, no process left behind. Cases wait for conditions (a file's lines, a progress count), never
for a time; the timeouts only bound a broken case. The table at the end counts the cases tried,
passed and failed per category, then names each failure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

MOMAS = [sys.executable, "-m", "momas"]
ROOT = Path(__file__).resolve().parents[1]
CASE_TIMEOUT_S = 300
LONG_RUN = ["--target", "2000,0,900", "--steps", "0.001,0.01,0.001", "--tolerance", "0.0001",
            "--max-iterations", "10000000"]
SMALL_SWEEP = ["--scenarios", "2", "--steps-set", "1,5", "--faults", "none", "--no-progress", "--jobs", "2"]
CYCLIC_URDF = ('<robot name="c"><link name="a"/><link name="b"/>'
               '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
               '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
               '<joint name="j2" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/>'
               '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')
MEMORY_CAP_BYTES = 2 * 1024 ** 3  # a case that would exhaust the machine stops at this instead


class CaseFailed(AssertionError):
    pass


def check(condition: bool, why: str) -> None:
    if not condition:
        raise CaseFailed(why)


@dataclass
class Case:
    category: str
    name: str
    run: Callable[[Path], None]  # raises CaseFailed (or anything) when the case fails


def capped() -> None:
    """In a child: memory capped (a runaway case fails instead of swapping the machine)."""
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP_BYTES, MEMORY_CAP_BYTES))


def small_files() -> None:
    """In a child: files may not grow beyond 4 KiB (EFBIG, as a full disk), SIGXFSZ ignored."""
    capped()
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def momas(*args: str, preexec=capped, timeout_s: float = CASE_TIMEOUT_S) -> subprocess.CompletedProcess:
    return subprocess.run([*MOMAS, *args], capture_output=True, text=True, timeout=timeout_s, preexec_fn=preexec)


def one_line(proc, code: int, field: str | None) -> None:
    lines = proc.stderr.strip().splitlines()
    check(proc.returncode == code, f"exit {proc.returncode}, wanted {code}: {proc.stderr.strip()[-300:]}")
    check("Traceback" not in proc.stderr, "a traceback: " + proc.stderr.strip()[-300:])
    check(len(lines) == 1, f"{len(lines)} lines on stderr: {proc.stderr.strip()[:300]}")
    if field:
        check(field in lines[0], f"{field} not named: {lines[0]}")


def no_temp_files(folder: Path) -> None:
    left = [p.name for p in folder.rglob("*.tmp")]
    check(not left, f"temporary files left: {left}")


def refused(args: list[str], field: str, files: dict[str, bytes] | None = None, preexec=capped) -> Callable:
    """A case: `momas run ARGS` exits 2 with one line naming `field`; {} in ARGS is the case's folder."""
    def run(folder: Path) -> None:
        for name, data in (files or {}).items():
            (folder / name).write_bytes(data)
        proc = momas("run", *(a.replace("{}", str(folder)) for a in args), preexec=preexec)
        one_line(proc, 2, field)
        check(proc.stdout == "", "output on stdout")
        no_temp_files(folder)
    return run


def to_fifo(folder: Path) -> None:
    """A FIFO of the case's own stands for /dev/full: a writer that renamed over it breaks nothing."""
    os.mkfifo(folder / "fifo")
    refused(["--scenario", "1", "--trace", "{}/fifo"], "--trace")(folder)
    check((folder / "fifo").is_fifo(), "the FIFO was replaced")


def bad_input_cases() -> list[Case]:
    """Every task option with values it must refuse, and the cases the campaign found."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from momas.schema import properties, value_schema

    bad_values = {"number": ["nan", "inf", "x", "", "١٢"], "integer": ["x", "1.5", "٢", ""],
                  "array-number": ["nan,0,0", "1,,2", "١٢٣,0,900", "a,b,c"], "array-integer": ["x", "٣", "1.5"],
                  "enum": ["nope"]}
    cases = []
    for name, prop in properties().items():
        option, value = prop.get("x-cli-option"), value_schema(prop)
        if option is None or value.get("type") in ("boolean", "object", "string") and "enum" not in value:
            continue
        kind = "enum" if "enum" in value else value["type"]
        if kind == "array":
            kind = "array-" + value.get("items", {}).get("type", "number")
        where = [] if option in ("--scenario", "--target") else ["--scenario", "1"]
        for text in bad_values.get(kind, []):
            cases.append(Case("bad input", f"{option} {text!r}", refused([*where, option, text, "--max-iterations", "2"]
                                                                         if option != "--max-iterations"
                                                                         else [*where, option, text], option)))
    cases += [
        Case("bad input", "--fail-joints 3,3", refused(["--scenario", "1", "--fail-joints", "3,3"], "--fail-joints")),
        Case("bad input", "--trace ''", refused(["--scenario", "1", "--trace", ""], "--trace")),
        Case("bad input", "--sniff ''", refused(["--scenario", "1", "--sniff", ""], "--sniff")),
        Case("bad input", "--sniff to a folder", refused(["--scenario", "1", "--sniff", "{}"], "--sniff")),
        Case("bad input", "--trace to a folder", refused(["--scenario", "1", "--trace", "{}"], "--trace")),
        Case("bad input", "--sniff in /proc", refused(["--scenario", "1", "--sniff", "/proc/momas.jsonl"], "--sniff")),
        Case("bad input", "--trace to a FIFO (as to a device)", to_fifo),
        Case("bad input", "--scenario-file not UTF-8",
             refused(["--scenario-file", "{}/s.yaml"], "--scenario-file", {"s.yaml": b"scenario: 1\n# \xff\n"})),
        Case("bad input", "--robot file not UTF-8",
             refused(["--scenario", "1", "--robot", "{}/r.yaml"], "--robot", {"r.yaml": b"name: \xe9\n"})),
        Case("bad input", "URDF with a cycle",
             refused(["--target", "100,0,100", "--robot", "{}/c.urdf"], "urdf", {"c.urdf": CYCLIC_URDF.encode()})),
        Case("bad input", "malformed URDF",
             refused(["--target", "100,0,100", "--robot", "{}/m.urdf"], "urdf", {"m.urdf": b'<robot name="x"><link'})),
        Case("bad input", "--scenario-file a folder", refused(["--scenario-file", "{}"], "--scenario-file")),
    ]
    return cases


def limit_cases() -> list[Case]:
    return [
        Case("limits", "synthetic:513 joints", refused(["--scenario", "1", "--robot", "synthetic:513"], "--robot")),
        Case("limits", "--scenario-file /dev/zero", refused(["--scenario-file", "/dev/zero"], "--scenario-file")),
    ]


def full_disk_cases() -> list[Case]:
    cases = [Case("full disk", f"{option} past the file-size limit",
                  refused(["--scenario", "1", option, "{}/out"], option, preexec=small_files))
             for option in ("--trace", "--sniff")]
    if os.geteuid() == 0:
        cases += [Case("full disk", f"{option} on a full tmpfs", on_tmpfs(option)) for option in ("--trace", "--sniff")]
    return cases


def on_tmpfs(option: str) -> Callable:
    def run(folder: Path) -> None:
        mount = folder / "full"
        mount.mkdir()
        subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(mount)], check=True)
        try:
            refused(["--scenario", "1", option, f"{mount}/out"], option)(mount)
            check(list(mount.iterdir()) == [], "files left on the full disk")
        finally:
            subprocess.run(["umount", str(mount)], check=True)
    return run


def file_mode_cases() -> list[Case]:
    def trace_mode(folder: Path) -> None:
        proc = momas("run", "--scenario", "1", "--max-iterations", "2", "--trace", str(folder / "t.tsv"))
        check(proc.returncode == 0, proc.stderr)
        mask = os.umask(0)
        os.umask(mask)
        mode = (folder / "t.tsv").stat().st_mode & 0o777
        check(mode == 0o666 & ~mask, f"trace mode {mode:o}, wanted {0o666 & ~mask:o}")

    def secret_mode(folder: Path) -> None:
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
        from momas.runtime.spade.deployment import Deployment

        path = folder / "deployment.json"
        Deployment("localhost", "127.0.0.1", 5222, {"supervisor": "secret"}).save(path)
        mode = path.stat().st_mode & 0o777
        check(mode == 0o600, f"credentials mode {mode:o}, wanted 600")

    return [Case("file modes", "trace file: 0666 less the umask", trace_mode),
            Case("file modes", "credentials file: 0600", secret_mode)]


def wait_for(condition: Callable[[], bool], proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + CASE_TIMEOUT_S
    while not condition():
        check(proc.poll() is None, f"ended before {what}")
        check(time.monotonic() < deadline, f"no {what}")
        time.sleep(0.05)


def sniff_lines(folder: Path) -> int:
    temps = list(folder.glob(".s.jsonl.*.tmp"))
    return temps[0].read_bytes().count(b"\n") if temps else 0


def signalled_run(signum: int) -> Callable:
    def run(folder: Path) -> None:
        trace, sniff = folder / "t.tsv", folder / "s.jsonl"
        proc = subprocess.Popen([*MOMAS, "run", *LONG_RUN, "--json", "--trace", str(trace), "--sniff", str(sniff)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=capped)
        wait_for(lambda: sniff_lines(folder) >= 50, proc, "sniff lines")
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=CASE_TIMEOUT_S)
        one_line(subprocess.CompletedProcess(proc.args, proc.returncode, out, err), 128 + signum, "interrupted")
        data = json.loads(out)
        check(data["status"] == "interrupted", f"status {data['status']}")
        check(len(trace.read_text().splitlines()) == data["moves"] + 2, "trace rows != moves + 1")
        check(json.loads(sniff.read_text().splitlines()[-1])["content"] == {"status": "interrupted"}, "sniff end")
        no_temp_files(folder)
    return run


def killed_run(folder: Path) -> None:
    sniff = folder / "s.jsonl"
    proc = subprocess.Popen([*MOMAS, "run", *LONG_RUN, "--sniff", str(sniff)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, preexec_fn=capped)
    wait_for(lambda: sniff_lines(folder) >= 50, proc, "sniff lines")
    proc.kill()
    proc.wait(timeout=60)
    check(momas("run", "--scenario", "1", "--max-iterations", "2", "--sniff", str(sniff)).returncode == 0, "rerun")
    no_temp_files(folder)


def closed_stdout(folder: Path) -> None:
    proc = subprocess.Popen([*MOMAS, "run", "--scenario", "1", "--max-iterations", "5"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, preexec_fn=capped)
    proc.stdout.close()
    check(proc.wait(timeout=CASE_TIMEOUT_S) == 141, f"exit {proc.returncode}")
    check(proc.stderr.read() == b"", "stderr not empty")


def children(pid: int) -> list[int]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
    return [int(line) for line in found.stdout.split()]


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def signalled_sweep(signum: int) -> Callable:
    def run(folder: Path) -> None:
        out = folder / "sweep"
        proc = subprocess.Popen([*MOMAS, "sweep", "--out", str(out), *SMALL_SWEEP], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, preexec_fn=capped)
        progress = out / "progress.json"
        wait_for(lambda: progress.is_file() and json.loads(progress.read_text())["done"] >= 1, proc, "a finished run")
        workers = children(proc.pid)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=CASE_TIMEOUT_S)
        deadline = time.monotonic() + 60
        while any(alive(p) for p in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        check(not any(alive(p) for p in workers), "workers outlived the sweep")
        if signum != signal.SIGKILL:
            one_line(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), 1, "re-run to resume")
            check(json.loads(progress.read_text())["state"] == "interrupted", "progress.json not interrupted")
        (out / ".results.csv.abcd1234.tmp").write_text("half")
        again = momas("sweep", "--out", str(out), *SMALL_SWEEP)
        check(again.returncode == 0, again.stderr[-300:])
        no_temp_files(out)
    return run


def signal_cases() -> list[Case]:
    return [
        Case("signals", "run: SIGINT", signalled_run(signal.SIGINT)),
        Case("signals", "run: SIGTERM", signalled_run(signal.SIGTERM)),
        Case("signals", "run: SIGKILL, then the next run", killed_run),
        Case("signals", "run: stdout closed by its reader", closed_stdout),
        Case("signals", "sweep: SIGINT", signalled_sweep(signal.SIGINT)),
        Case("signals", "sweep: SIGTERM", signalled_sweep(signal.SIGTERM)),
        Case("signals", "sweep: SIGKILL, then a resume", signalled_sweep(signal.SIGKILL)),
    ]


def pytest_case(category: str, name: str, node: str) -> Case:
    """A case that is a test of the suite (tests/NODE): it passes when pytest passes it."""
    def run(_folder: Path) -> None:
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"tests/{node}"],
                              capture_output=True, text=True, timeout=3 * CASE_TIMEOUT_S, cwd=ROOT)
        check(proc.returncode == 0, proc.stdout.strip()[-400:])
    return Case(category, name, run)


def reliability_cases() -> list[Case]:
    """The second campaign (issue 25): secrets in /proc, the web server's memory, orphaned servers."""
    cmdline = "test_secrets_cmdline.py::test_no_password_is_readable_in_proc_during_the_server_commands_and_a_spade_run"
    orphans = "test_orphans.py::test_a_killed_"
    return [
        pytest_case("secrets", "no password in /proc: Prosody", f"{cmdline}[prosody]"),
        pytest_case("secrets", "no password in /proc: ejabberd", f"{cmdline}[ejabberd]"),
        pytest_case("orphans", "SIGKILL of a spade run", f"{orphans}spade_run_leaves_no_server_and_no_keys"),
        pytest_case("orphans", "SIGKILL of a spade sweep --jobs 2",
                    f"{orphans}spade_sweep_of_two_workers_leaves_no_server_and_no_keys"),
        pytest_case("orphans", "SIGKILL of momas serve after a spade task",
                    f"{orphans}server_of_the_web_app_after_a_spade_task_leaves_no_xmpp_server_and_no_keys"),
        pytest_case("xmpp-server", "stop with a stale pid file", "test_xmpp_server_script.py::test_stop_with_a_stale_pid_file_leaves_the_process_of_that_pid_alone"),
        pytest_case("xmpp-server", "a restart keeps the passwords, the agents log in again",
                    "test_xmpp_server_script.py::test_a_restart_through_the_script_keeps_the_passwords_and_the_agents_log_in_again"),
        pytest_case("xmpp-server", "no stray supervisor session from a stopped agent (momas agents' check)",
                    "test_distributed_agents.py::test_a_stopped_agent_does_not_log_in_again_later"),
        pytest_case("web", "rounds over the limit: 422", "test_web_memory.py::test_a_web_task_over_the_rounds_limit_is_refused_naming_the_field"),
        pytest_case("web", "a web sweep's runs: the web rounds cap (20,000), over it 422",
                    "test_web_sweep_options.py::test_a_web_sweeps_runs_have_a_web_tasks_rounds_cap"),
        pytest_case("web", "RSS bound: 500 ended and 20 tasks at the limits",
                    "test_web_memory.py::test_the_server_rss_stays_under_the_bound_with_500_ended_and_20_tasks_at_the_limits"),
        pytest_case("web", "long integers, deep bodies of any Content-Type case, deep /api/live messages",
                    "test_web_hostile_bodies.py"),
        pytest_case("web", "a task running at SIGTERM / SIGKILL: interrupted", "test_web_interrupted.py"),
        pytest_case("non-finite", "no NaN or infinity in the JSON; synthetic:N ASCII digits", "test_non_finite.py"),
        pytest_case("signals", "run: SIGHUP, SIGQUIT, SIGUSR1 leave no *.tmp",
                    "test_interrupts.py::test_a_signal_ends_a_run_between_rounds_and_writes_what_it_did"),
        pytest_case("signals", "SIGINT during the start-up imports: one line, exit 130", "test_start_up_signal.py"),
        pytest_case("signals", "report: SIGINT at each stage, and one a finalizer swallowed: one line, exit 130",
                    "test_report_interrupt.py"),
    ]


CATEGORIES = {"bad input": bad_input_cases, "limits": limit_cases, "full disk": full_disk_cases,
              "file modes": file_mode_cases, "signals": signal_cases, "reliability": reliability_cases}


def main() -> int:
    parser = argparse.ArgumentParser(prog="scripts/stress", description=__doc__.splitlines()[0])
    parser.add_argument("--only", help=f"comma-separated categories among: {', '.join(CATEGORIES)}")
    parser.add_argument("--list", action="store_true", help="list the cases, run none")
    args = parser.parse_args()
    chosen = args.only.split(",") if args.only else list(CATEGORIES)
    unknown = [c for c in chosen if c not in CATEGORIES]
    if unknown:
        parser.error(f"--only: unknown category {unknown[0]!r} (among: {', '.join(CATEGORIES)})")
    cases = [case for category in chosen for case in CATEGORIES[category]()]
    if args.list:
        print("\n".join(f"{case.category}: {case.name}" for case in cases))
        return 0
    failures: list[tuple[Case, str]] = []
    counts = {category: [0, 0] for category in chosen}
    for number, case in enumerate(cases, 1):
        print(f"\r[{number}/{len(cases)}] {case.category}: {case.name}"[:100].ljust(100), end="", file=sys.stderr,
              flush=True)
        counts[case.category][0] += 1
        with tempfile.TemporaryDirectory(prefix="momas-stress-") as folder:
            try:
                case.run(Path(folder))
                counts[case.category][1] += 1
            except Exception as exc:  # any failure of a case is reported, and the campaign goes on
                failures.append((case, f"{type(exc).__name__}: {exc}" if not isinstance(exc, CaseFailed) else str(exc)))
    print(file=sys.stderr)
    print(f"{'category':<12} {'tried':>6} {'passed':>7} {'failed':>7}")
    for category, (tried, passed) in counts.items():
        print(f"{category:<12} {tried:>6} {passed:>7} {tried - passed:>7}")
    tried, passed = sum(c[0] for c in counts.values()), sum(c[1] for c in counts.values())
    print(f"{'total':<12} {tried:>6} {passed:>7} {tried - passed:>7}")
    for case, why in failures:
        print(f"FAILED {case.category}: {case.name}: {why}")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
