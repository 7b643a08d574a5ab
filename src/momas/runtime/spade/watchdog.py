"""The watchdog of an XMPP server a momas process started for itself: the server dies with that
process, however it ends (exit, SIGKILL, a pytest killed), and its folder (keys, data) goes too.

Run as a script (stdlib only, no package import: it must start fast):
    python watchdog.py PGID FOLDER
with stdin a pipe whose write end only the parent holds (`XmppServer.start(watchdog=True)`). The
watchdog ignores the terminal's and the usual kill signals (it has a session of its own) and waits
for its stdin: one byte then EOF is the parent's own stop (it stopped the server: nothing to do);
EOF with no byte is the parent's death: it sends SIGKILL to the server's process group PGID,
waits until the group is gone (at most GONE_TIMEOUT_S) and removes FOLDER.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import time

GONE_TIMEOUT_S = 10.0
STOPPED_BY_PARENT = b"s"


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, of another user (cannot happen: the parent started it)
        return True


def main(argv: list[str]) -> int:
    pgid, folder = int(argv[1]), argv[2]
    for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGUSR1", "SIGUSR2", "SIGPIPE"):
        signal.signal(getattr(signal, name), signal.SIG_IGN)
    if sys.stdin.buffer.read() == STOPPED_BY_PARENT:
        return 0
    try:
        os.killpg(pgid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    deadline = time.monotonic() + GONE_TIMEOUT_S
    while _group_alive(pgid) and time.monotonic() < deadline:
        time.sleep(0.02)
    shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
