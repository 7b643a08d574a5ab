"""The CLI and its files under careless use and interruption (issue 16, "CLI and files"): one line
and exit 2 for every unusable path or file, nothing half-written, SIGINT/SIGTERM ending a run with
what it did, temporary files never left behind. docs/interrupts.md."""

from __future__ import annotations

import errno
import os
import resource
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

from conftest import momas_in_process

# Subprocesses of momas, each a second or two: in `make test`, not in `make test-fast`.
pytestmark = pytest.mark.slow

MOMAS = str(Path(sys.executable).with_name("momas"))
CYCLIC_URDF = """<robot name="cycle"><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>
"""


def assert_one_line_error(proc, field: str, code: int = 2) -> str:
    assert proc.returncode == code, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def no_temp_files(folder: Path) -> bool:
    return not [p for p in folder.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("option", ["--sniff", "--trace"])
def test_an_output_path_that_is_a_folder_is_one_line(option, tmp_path):
    proc = momas_in_process("run", "--scenario", "1", "--max-rounds", "3", option, str(tmp_path))
    assert "folder" in assert_one_line_error(proc, option)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", ["--sniff", "--trace"])
def test_an_output_path_in_an_unwritable_folder_is_one_line(option, tmp_path):
    # /proc refuses new files even to root (a chmod-ed folder would not stop root).
    proc = momas_in_process("run", "--scenario", "1", "--max-rounds", "3", option, "/proc/momas-test.out")
    assert_one_line_error(proc, option)


@pytest.mark.parametrize("option", ["--sniff", "--trace"])
def test_an_output_path_that_is_not_a_regular_file_is_refused(option, tmp_path):
    # Written through a rename, a device (/dev/full) or a FIFO would be replaced, not written. A FIFO
    # of the test's own stands for the device: code that renamed over it breaks nothing outside.
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    proc = momas_in_process("run", "--scenario", "1", "--max-rounds", "3", option, str(fifo))
    assert "not a regular file" in assert_one_line_error(proc, option)
    assert fifo.is_fifo()


def _small_file_size_limit():
    """In the child: files may not grow beyond 4 KiB (a write past it fails with EFBIG, as on a
    full disk), SIGXFSZ ignored so that the write fails instead of killing the process."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


@pytest.mark.parametrize("option", ["--sniff", "--trace"])
def test_a_full_disk_is_one_line_and_leaves_nothing(option, tmp_path):
    out = tmp_path / "out"
    # Fixed footsteps: scenario 1's thesis run writes far more than 4 KiB (the default policy's
    # handful of rounds fits in it).
    # Not measured under `make coverage`: coverage.py's data file, written when the process ends, may
    # not grow past the limit either (it would fail, and say so on stderr).
    unmeasured = {name: value for name, value in os.environ.items() if not name.startswith("COVERAGE_")}
    proc = subprocess.run([MOMAS, "run", "--scenario", "1", "--step-policy", "fixed", option, str(out)], env=unmeasured,
                          capture_output=True, text=True, timeout=300, preexec_fn=_small_file_size_limit)
    assert "cannot write" in assert_one_line_error(proc, option)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", ["--sniff", "--trace"])
def test_an_empty_output_path_is_refused(option):
    assert "empty" in assert_one_line_error(momas_in_process("run", "--scenario", "1", option, ""), option)


def test_a_scenario_file_not_in_utf8_is_one_line(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_bytes(b"target_mm: [100, 0, 900]\n# caf\xe9\n")
    assert "UTF-8" in assert_one_line_error(momas_in_process("run", "--scenario-file", str(path)), "--scenario-file")


def test_a_robot_file_not_in_utf8_is_one_line(tmp_path):
    path = tmp_path / "r.yaml"
    path.write_bytes(b"name: caf\xe9\n")
    assert "UTF-8" in assert_one_line_error(momas_in_process("run", "--scenario", "1", "--robot", str(path)), "--robot")


def test_a_urdf_whose_joints_form_a_cycle_is_one_line(tmp_path):
    path = tmp_path / "cycle.urdf"
    path.write_text(CYCLIC_URDF)
    assert "loop" in assert_one_line_error(momas_in_process("run", "--target", "100,0,100", "--robot", str(path)), "urdf")


def test_a_malformed_urdf_is_one_line(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="x"><link')
    assert "XML" in assert_one_line_error(momas_in_process("run", "--target", "100,0,100", "--robot", str(path)), "urdf")


def test_a_reader_closing_stdout_ends_the_run_quietly():
    # `momas run ... | head -2` once printed a BrokenPipeError traceback: the reader is gone before
    # the summary is written; the shell's status of a tool SIGPIPE ended, and nothing on stderr.
    proc = subprocess.Popen([MOMAS, "run", "--scenario", "1", "--max-rounds", "5"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    assert proc.wait(timeout=300) == 128 + signal.SIGPIPE
    assert proc.stderr.read() == b""


@pytest.mark.parametrize("args, option", [
    (["--target", "١٢٣,0,900"], "--target"),  # Arabic-Indic digits: float() reads them as 123
    (["--scenario", "٢"], "--scenario"),
    (["--scenario", "1", "--max-rounds", "٥"], "--max-rounds"),
    (["--scenario", "1", "--steps", "１,5,1"], "--steps"),  # a full-width digit one
    (["--scenario", "1", "--broken-joints", "٣"], "--broken-joints"),
    (["--target", "100,0,900", "--trajectory", "circle", "--trajectory-params", "radius=٢٠٠"], "--trajectory-params"),
    (["--scenario", "1", "--broken-joints", "3,3"], "--broken-joints"),
])
def test_values_accepted_once_although_invalid_are_refused(args, option):
    proc = momas_in_process("run", *args, *([] if "--max-rounds" in args else ["--max-rounds", "2"]))
    assert_one_line_error(proc, option)
    assert proc.stdout == ""


def test_duplicate_broken_joints_are_refused_on_every_surface(tmp_path):
    from momas.errors import InvalidInput
    from momas.scenario_files import load_scenario_file
    from momas.schema import TaskRequest, task_json_schema

    with pytest.raises(InvalidInput, match=r"^broken_joints: .*at most once"):
        TaskRequest(scenario=1, broken_joints=(3, 3))
    path = tmp_path / "s.yaml"
    path.write_text("scenario: 1\nfaults: {joints: [4, 3, 4]}\n")
    with pytest.raises(InvalidInput, match=r"faults\.joints: .*at most once"):
        load_scenario_file(path)
    assert task_json_schema()["properties"]["broken_joints"]["uniqueItems"] is True
    assert TaskRequest(scenario=1, broken_joints=(4, 3)).broken_joints == (4, 3)


# A run that lasts: a far target in tiny fixed footsteps (hundreds of thousands of rounds; the
# default policy's exact moves would reach it in a handful).
LONG_RUN = ["--target", "2000,0,900", "--step-policy", "fixed", "--steps", "0.001,0.01,0.001", "--tolerance", "0.0001",
            "--max-rounds", "10000000"]


def wait_for(condition, proc, what: str, timeout_s: float = 120.0):
    """Poll `condition()` until true; fail if `proc` ends first or after `timeout_s` (a bound on a
    broken test, not a timing the test depends on)."""
    import time

    deadline = time.monotonic() + timeout_s
    while not condition():
        assert proc.poll() is None, f"the run ended before {what}: {proc.stderr.read()}"
        assert time.monotonic() < deadline, f"no {what} after {timeout_s} s"
        time.sleep(0.05)


def sniff_temp_lines(folder: Path) -> int:
    temps = [p for p in folder.iterdir() if p.name.startswith(".s.jsonl.") and p.name.endswith(".tmp")]
    return temps[0].read_bytes().count(b"\n") if temps else 0


# SIGHUP, SIGQUIT and SIGUSR1 as SIGTERM (issue 25: their default left *.tmp files)
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1])
def test_a_signal_ends_a_run_between_rounds_and_writes_what_it_did(signum, tmp_path):
    import json

    trace, sniff = tmp_path / "t.tsv", tmp_path / "s.jsonl"
    proc = subprocess.Popen([MOMAS, "run", *LONG_RUN, "--json", "--trace", str(trace), "--sniff", str(sniff)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(lambda: sniff_temp_lines(tmp_path) >= 50, proc, "sniff lines")
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signum
    lines = err.strip().splitlines()
    assert len(lines) == 1 and signal.Signals(signum).name in lines[0] and "interrupted" in lines[0], err
    data = json.loads(out)
    assert data["status"] == "interrupted" and data["iterations"] > 0
    rows = trace.read_text().splitlines()[1:]
    assert len(rows) == data["moves"] + 1
    assert float(rows[-1].split("\t")[-1]) == data["error_mm"]
    records = [json.loads(line) for line in sniff.read_text().splitlines()]
    assert records[-1]["performative"] == "cancel" and records[-1]["content"] == {"status": "interrupted"}
    assert no_temp_files(tmp_path)


def test_an_interrupted_run_prints_its_summary(tmp_path):
    proc = subprocess.Popen([MOMAS, "run", *LONG_RUN, "--sniff", str(tmp_path / "s.jsonl")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(lambda: sniff_temp_lines(tmp_path) >= 50, proc, "sniff lines")
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert ": interrupted after " in out.splitlines()[0], out


def test_atomic_files_are_fsynced_before_the_rename_and_the_folder_after(tmp_path, monkeypatch):
    from momas import io_atomic

    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(io_atomic.os, "fsync", lambda fd: (calls.append(("fsync", os.path.isdir(f"/proc/self/fd/{fd}"))),
                                                         real_fsync(fd)))
    monkeypatch.setattr(io_atomic.os, "replace", lambda a, b: (calls.append(("replace", None)), real_replace(a, b)))
    io_atomic.write_text_atomic(tmp_path / "f.txt", "data\n")
    assert calls == [("fsync", False), ("replace", None), ("fsync", True)]  # the file, the rename, the folder
    assert (tmp_path / "f.txt").read_text() == "data\n" and no_temp_files(tmp_path)


def test_a_failed_atomic_write_leaves_no_temporary_file(tmp_path):
    from momas.io_atomic import AtomicFile

    out = AtomicFile(tmp_path / "f.txt")
    out.file.write("half")
    out.discard()
    assert list(tmp_path.iterdir()) == []


@contextmanager
def full_disk_in_this_process(limit_bytes: int = 4096):
    """The kernel refuses to let this process's files grow beyond `limit_bytes` (EFBIG, as a full disk
    refuses with ENOSPC) until the block ends: the soft limit only, SIGXFSZ ignored meanwhile."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, handler)


def test_an_atomic_write_that_meets_a_full_disk_raises_and_leaves_nothing(tmp_path):
    """The write itself fails (more than the buffer at once), or the flush at commit (small pieces,
    buffered: the close of the discard fails again, and is not raised twice). Without the child
    process of test_a_full_disk_is_one_line_and_leaves_nothing, so that `make coverage` sees it."""
    from momas.io_atomic import AtomicFile, write_bytes_atomic

    with full_disk_in_this_process(), pytest.raises(OSError) as at_write:
        write_bytes_atomic(tmp_path / "whole.bin", b"x" * 65536)
    out = AtomicFile(tmp_path / "pieces.txt")
    with full_disk_in_this_process(), pytest.raises(OSError) as at_commit:
        for _ in range(6):
            out.file.write("y" * 1000)  # 6 KB in the buffer, past the limit
        out.commit()
    assert {at_write.value.errno, at_commit.value.errno} == {errno.EFBIG}
    assert list(tmp_path.iterdir()) == []  # no file, no temporary file


def test_a_run_killed_outright_leaves_a_temporary_file_the_next_start_removes(tmp_path):
    sniff = tmp_path / "s.jsonl"
    other = tmp_path / ".other.jsonl.abcdefgh.tmp"  # another file's: left alone (its writer may be alive)
    other.write_text("x")
    proc = subprocess.Popen([MOMAS, "run", *LONG_RUN, "--sniff", str(sniff)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    wait_for(lambda: sniff_temp_lines(tmp_path) >= 50, proc, "sniff lines")
    proc.kill()
    proc.communicate(timeout=60)
    stale = [p for p in tmp_path.iterdir() if p.name.startswith(".s.jsonl.")]
    assert len(stale) == 1 and not sniff.exists()  # SIGKILL: nothing can clean up
    assert momas_in_process("run", "--scenario", "1", "--max-rounds", "3", "--sniff", str(sniff)).returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [other.name, "s.jsonl"]
