"""The rig's processes: every command of momas, Dask and the XMPP server, run inside a host.

Each runs in a session of its own (a Ctrl-C at the terminal reaches the rig only, which then stops
them) with the clone's `src` first on PYTHONPATH, so the clone being tested is what runs on every host.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

from multihost_rig.netns import Host, RigError

ROOT = Path(__file__).resolve().parents[2]
PYTHON = str(ROOT / ".venv" / "bin" / "python") if (ROOT / ".venv" / "bin" / "python").exists() else sys.executable
STOP_WAIT_S = 10.0


def environment() -> dict[str, str]:
    """This environment with the clone's src and the rig's folder first on PYTHONPATH."""
    path = [str(ROOT / "src"), str(ROOT / "scripts"), *filter(None, [os.environ.get("PYTHONPATH")])]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(path), "PYTHONUNBUFFERED": "1"}


def momas(*argv: str) -> list[str]:
    return [PYTHON, "-m", "momas", *argv]


class Background:
    """A long-running process on `host` (None: this machine's own namespace), output in `log`."""

    def __init__(self, name: str, host: Host | None, argv: list[str], log: Path, cwd: Path | None = None):
        self.name, self.log = name, log
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "wb") as out:
            self.process = subprocess.Popen(host.command(*argv) if host else argv, stdin=subprocess.DEVNULL,
                                            stdout=out, stderr=subprocess.STDOUT, cwd=cwd, env=environment(),
                                            start_new_session=True)

    def matches(self, pattern: str) -> int:
        """How many lines of the output so far match `pattern` (regex)."""
        return len(re.findall(f"^.*{pattern}.*$", self.log.read_text(errors="replace"), re.MULTILINE))

    def wait_for(self, pattern: str, timeout_s: float, after: int = 0, last_of: str | None = None) -> str:
        """Wait until the output has more than `after` lines matching `pattern` (regex: `after` is
        `matches(pattern)` before the event awaited, so that an earlier line does not count) and,
        with `last_of` (a regex matching `pattern`'s lines and others), its last line matching
        `last_of` matches `pattern` (the state the lines tell is the one awaited); that line."""
        deadline = time.monotonic() + timeout_s
        while True:
            text = self.log.read_text(errors="replace")
            found = re.findall(f"^.*{pattern}.*$", text, re.MULTILINE)
            latest = re.findall(f"^.*(?:{last_of}).*$", text, re.MULTILINE)[-1:] if last_of else found[-1:]
            if len(found) > after and latest and re.search(pattern, latest[0]):
                return found[-1]
            if self.process.poll() is not None:
                raise RigError(f"{self.name} ended (exit {self.process.returncode}) before it was ready; "
                               f"see {self.log}: {text.strip().splitlines()[-1:]}")
            if time.monotonic() > deadline:
                raise RigError(f"{self.name} not ready after {timeout_s:g} s; see {self.log}")
            time.sleep(0.05)

    def stop(self) -> None:
        """SIGTERM to its process group, SIGKILL after STOP_WAIT_S."""
        if self.process.poll() is None:
            _signal_group(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout=STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                _signal_group(self.process.pid, signal.SIGKILL)
                self.process.wait()


class Session:
    """A process on `host` spoken to in JSON lines: one object per line each way."""

    def __init__(self, host: Host, argv: list[str], log: Path):
        self.log = open(log, "wb")
        self.process = subprocess.Popen(host.command(*argv), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=self.log, env=environment(), start_new_session=True)
        self._buffer = b""

    def send(self, data: dict) -> None:
        self.process.stdin.write(json.dumps(data).encode() + b"\n")
        self.process.stdin.flush()

    def receive(self, timeout_s: float) -> dict:
        """The next line's object; RigError if none comes within `timeout_s` or the process ended."""
        deadline = time.monotonic() + timeout_s
        fd = self.process.stdout.fileno()
        while b"\n" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise RigError(f"{self.process.args[4:7]}: no answer within {timeout_s:g} s (see {self.log.name})")
            if select.select([fd], [], [], remaining)[0]:
                chunk = os.read(fd, 65536)
                if not chunk:
                    raise RigError(f"{self.process.args[4:7]} ended (see {self.log.name})")
                self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        return json.loads(line)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.stdin.close()
            try:
                self.process.wait(timeout=STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                _signal_group(self.process.pid, signal.SIGKILL)
                self.process.wait()
        self.log.close()


def run(host: Host | None, argv: list[str], timeout_s: float, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run `argv` on `host` (None: this machine's namespace) to its end."""
    return run_all([(host, argv)], timeout_s, cwd)[0]


def run_all(commands: list[tuple[Host | None, list[str]]], timeout_s: float,
            cwd: Path | None = None) -> list[subprocess.CompletedProcess]:
    """Run the commands at once, each on its host, to their end; each one's whole process group is
    killed on timeout or interruption."""
    processes = [subprocess.Popen(host.command(*argv) if host else argv, stdin=subprocess.DEVNULL,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                                  env=environment(), start_new_session=True) for host, argv in commands]
    deadline = time.monotonic() + timeout_s
    try:
        outputs = [p.communicate(timeout=max(0.0, deadline - time.monotonic())) for p in processes]
    except subprocess.TimeoutExpired as exc:
        raise RigError(f"{' '.join(map(str, exc.cmd[-6:]))}: no end after {timeout_s:g} s") from None
    finally:
        for process in processes:
            if process.poll() is None:
                _signal_group(process.pid, signal.SIGKILL)
                process.wait()
    return [subprocess.CompletedProcess(argv, p.returncode, out, err)
            for (_, argv), p, (out, err) in zip(commands, processes, outputs)]


def _signal_group(pid: int, sig: int) -> None:
    try:
        os.killpg(pid, sig)
    except ProcessLookupError:
        pass
