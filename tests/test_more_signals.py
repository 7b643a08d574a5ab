"""SIGHUP, SIGQUIT and SIGUSR1 end a run as SIGTERM does (issue 25, 10): between rounds, what it did
written, exit 128 + the signal's number, no *.tmp file left."""

from __future__ import annotations

import json
import signal
import subprocess

import pytest

from test_interrupts import LONG_RUN, MOMAS, no_temp_files, sniff_temp_lines, wait_for


@pytest.mark.parametrize("signum", [signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1])
def test_a_hangup_quit_or_usr1_ends_a_run_and_leaves_no_temporary_file(signum, tmp_path):
    trace, sniff = tmp_path / "t.tsv", tmp_path / "s.jsonl"
    proc = subprocess.Popen([MOMAS, "run", *LONG_RUN, "--json", "--trace", str(trace), "--sniff", str(sniff)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(lambda: sniff_temp_lines(tmp_path) >= 50, proc, "sniff lines")
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signum, err
    assert json.loads(out)["status"] == "interrupted" and "Traceback" not in err
    assert no_temp_files(tmp_path) and trace.exists() and sniff.exists()
