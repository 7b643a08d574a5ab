"""A local attacker's view of every process (issue 25): what another user reads in /proc.

`Poller` runs a loop, as `nobody` when the tests run as root (runuser), that reads every
/proc/PID/cmdline and /proc/PID/environ it may read, until told to stop; it then hands back every
distinct text it saw. Stdlib only (run by /usr/bin/python3: `nobody` cannot enter the worktree).
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys

_LOOP = r"""
import json, os, sys, threading
seen, stop = set(), threading.Event()
threading.Thread(target=lambda: (sys.stdin.read(), stop.set()), daemon=True).start()
rounds = 0
while not stop.is_set() or rounds < 2:
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            for name in ("cmdline", "environ"):
                try:
                    with open(f"/proc/{pid}/{name}", "rb") as f:
                        seen.add(f.read().decode("utf-8", "replace"))
                except OSError:
                    pass
    rounds += 1
    if rounds == 1:
        print("polling", flush=True)
print(json.dumps(sorted(seen)), flush=True)
"""


class Poller:
    """Start with `with Poller() as poller:`; poller.seen (after the block) is every text read."""

    def __init__(self):
        python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
        command = [python, "-c", _LOOP]
        self.other_user = os.geteuid() == 0
        if self.other_user:
            command = ["runuser", "-u", "nobody", "--", *command]
        self.seen: list[str] = []
        self._proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd="/")

    def __enter__(self) -> Poller:
        ready, _, _ = select.select([self._proc.stdout], [], [], 60)
        assert ready and self._proc.stdout.readline().strip() == "polling", "the poller did not start"
        return self

    def __exit__(self, *exc) -> None:
        out, _ = self._proc.communicate("", timeout=120)  # stdin closed: a last full pass, then the texts
        self.seen = json.loads(out.strip().splitlines()[-1])

    def found(self, secrets: list[str]) -> list[str]:
        """The secrets that appeared in some process's command line or environment."""
        return [s for s in secrets if any(s in text for text in self.seen)]
