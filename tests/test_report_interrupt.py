"""A Ctrl-C ends `momas report` with one line and exit 130, whatever it is doing (issue 25, 10):
before, a SIGINT that landed in a finalizer (matplotlib's WeakKeyDictionary callbacks) was printed
as "Exception ignored in: ..." and ignored, and the report went on to exit 0 (2 of 15 tries).
The signal is sent once a condition holds (matplotlib loaded, the folders made, each stage of
report-progress.json begun), never after a time. docs/interrupts.md."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from conftest import momas_in_process
from sweep_helpers import SMALL_SWEEP

# A sweep and a report per point, seconds each on a 2-core machine.
pytestmark = pytest.mark.slow

MOMAS = str(Path(sys.executable).with_name("momas"))
STAGES = ("footstep study", "retained steps", "modes side by side", "classical comparison", "step policies",
          "tracking", "page")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report-interrupt") / "sweep"
    assert momas_in_process("sweep", "--out", str(out), *SMALL_SWEEP, "--jobs", "2").returncode == 0
    return out


def stage(folder: Path) -> str | None:
    try:
        return json.loads((folder / "report-progress.json").read_text())["stage"]
    except FileNotFoundError:
        return None


def mapped(pid: int, library: str) -> bool:
    try:
        return library in Path(f"/proc/{pid}/maps").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False


def at_or_past(folder: Path, name: str) -> bool:
    """The report has begun stage `name` or a later one (a short stage may pass between two looks)."""
    now = stage(folder)
    return now in STAGES and STAGES.index(now) >= STAGES.index(name)


# Three moments, each reached whatever the pace (a condition that stays true once it holds).
POINTS = {
    "matplotlib loading": lambda proc, folder: mapped(proc.pid, "matplotlib"),
    "folders made": lambda proc, folder: (folder / "tables").is_dir(),
    "stage modes side by side or later": lambda proc, folder: at_or_past(folder, "modes side by side"),
}


@pytest.mark.parametrize("point", POINTS)
def test_sigint_ends_the_report_with_one_line_and_exit_130(point, sweep, tmp_path):
    folder = tmp_path / "sweep"
    shutil.copytree(sweep, folder)
    proc = subprocess.Popen([MOMAS, "report", str(folder), "--repeats", "1"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 600  # a bound on a broken test, not a timing it depends on
    while not POINTS[point](proc, folder):
        assert proc.poll() is None, f"the report ended before {point}: {proc.stderr.read()}"
        assert time.monotonic() < deadline, f"no {point} after 600 s"
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, (proc.returncode, err)
    assert err.strip().splitlines() == ["momas report: interrupted by SIGINT"], err
    assert not (folder / "report.html").exists()


SWALLOWED = textwrap.dedent("""
    import sys, weakref
    from momas.cli.interrupts import raise_swallowed, terminate_like_ctrl_c
    terminate_like_ctrl_c()

    class Thing:
        pass

    def callback(ref):  # as a Ctrl-C landing in a finalizer: Python prints it and goes on
        raise KeyboardInterrupt

    thing = Thing()
    ref = weakref.ref(thing, callback)
    try:
        del thing
        if sys.argv[1] == "working":
            for _ in range(10**9):  # the command goes on working (a bound if it is never raised)
                pass
        raise_swallowed()  # or it ends at once
    except KeyboardInterrupt:
        sys.exit(130)
    sys.exit(0)
""")


@pytest.mark.parametrize("then", ["working", "ending"])
def test_a_ctrl_c_a_finalizer_swallowed_is_raised_again_silently(then):
    proc = subprocess.run([sys.executable, "-c", SWALLOWED, then], capture_output=True, text=True, timeout=300)
    assert (proc.returncode, proc.stderr) == (130, "")
