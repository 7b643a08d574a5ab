"""Fresh virtual environments for the install tests (tests/test_install_*.py): a venv made from
nothing by the Python running the tests, its packages from the lock (requirements/*.txt, hashes
checked, installed by uv: its cache makes a second run take seconds), momas installed from a
wheel, never editable."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INSTALL_TIMEOUT_S = 900.0
SERVE_START_TIMEOUT_S = 60.0


def build_wheel(out_dir: Path) -> Path:
    """momas's wheel, built from this tree (`pip wheel . --no-deps`)."""
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--wheel-dir", str(out_dir),
                    str(ROOT)], check=True, timeout=INSTALL_TIMEOUT_S)
    (wheel,) = out_dir.glob("momas-*.whl")
    return wheel


def uv() -> str:
    """The uv binary of the dev extra (it installs a lock in seconds, from its own cache)."""
    from uv import find_uv_bin

    return find_uv_bin()


def fresh_venv(path: Path, lock: str, wheel: Path) -> Path:
    """A venv at `path` with requirements/`lock` and then `wheel` (no dependencies); its bin folder."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(path)], check=True, timeout=INSTALL_TIMEOUT_S)
    install = [uv(), "pip", "install", "--quiet", "--python", str(path / "bin" / "python")]
    subprocess.run([*install, "--require-hashes", "-r", str(ROOT / "requirements" / lock)], check=True,
                   timeout=INSTALL_TIMEOUT_S, env=clean_env())
    subprocess.run([*install, "--no-deps", str(wheel)], check=True, timeout=INSTALL_TIMEOUT_S, env=clean_env())
    return path / "bin"


def thesis_result(annex_b) -> tuple[int, str]:
    """Scenario 1's published result: iterations and error (mm, 4 decimals) of Annex B's last row."""
    header, rows = annex_b
    last = dict(zip(header, rows[-1]))
    return int(last[header[0]]), last[header[-1]]


def truncated(value: float, decimals: int = 4) -> str:
    """`value` truncated (not rounded) to `decimals`, as the thesis printed it."""
    scale = 10 ** decimals
    return f"{int(value * scale) / scale:.{decimals}f}"


def clean_env() -> dict[str, str]:
    """This process's environment without PYTHONPATH (the venv must import its own momas)."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def momas(bin_dir: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(bin_dir / "momas"), *args], capture_output=True, text=True, cwd=cwd,
                          env=clean_env(), timeout=300)


def wait_for_http(url: str, process: subprocess.Popen) -> None:
    """Return once `url` answers; fail if `process` exits first or nothing answers in time."""
    deadline = time.monotonic() + SERVE_START_TIMEOUT_S
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise AssertionError(f"momas serve exited with {process.returncode}: {process.stderr.read()}")
        try:
            with urllib.request.urlopen(url, timeout=5):
                return
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"momas serve did not answer {url} in {SERVE_START_TIMEOUT_S} s")
