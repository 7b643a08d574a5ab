"""A Ctrl-C while `momas` imports its modules (issue 25, 10): one line and exit 130, never a
traceback of the import in progress (before: 15-33 lines). The signal is sent once numpy's
libraries are mapped (the imports under way)."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

MOMAS = str(Path(sys.executable).with_name("momas"))


@pytest.mark.parametrize("attempt", range(5))
def test_sigint_at_start_up_is_one_line_and_exit_130(attempt):
    proc = subprocess.Popen([MOMAS, "run", "--scenario", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    while proc.poll() is None and "numpy" not in Path(f"/proc/{proc.pid}/maps").read_text():
        pass  # until the imports are under way (numpy's libraries mapped), not a time
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, err
    assert proc.returncode == 130, (proc.returncode, err)
