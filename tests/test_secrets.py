"""Secret files and the XMPP servers' folders: never readable by another local user (docs/security.md)."""

from __future__ import annotations

import json
import os
import pwd
import shutil
import stat
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT, free_port
from momas.io_atomic import SECRET_MODE, write_text_atomic
from momas.runtime.spade.deployment import Deployment, load_deployment


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture()
def modes_at_rename(monkeypatch):
    """The mode of every file at the moment it is renamed to its final name (a spy on os.replace)."""
    seen: list[int] = []
    real_replace = os.replace

    def spy(src, dst, *args, **kwargs):
        seen.append(mode(Path(src)))
        return real_replace(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "replace", spy)
    return seen


@pytest.fixture()
def usual_umask():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_a_secret_file_is_0600_before_and_after_its_rename(tmp_path, modes_at_rename, usual_umask):
    path = tmp_path / "secret"
    path.write_text("old")
    path.chmod(0o644)  # an older, readable copy is replaced, not reused
    write_text_atomic(path, "password", SECRET_MODE)
    assert modes_at_rename == [0o600] and mode(path) == 0o600 and path.read_text() == "password"


def test_other_files_keep_the_usual_mode(tmp_path, usual_umask):
    write_text_atomic(tmp_path / "trace.tsv", "rows")
    assert mode(tmp_path / "trace.tsv") == 0o644


def test_the_deployment_file_is_never_readable_by_others(tmp_path, modes_at_rename, usual_umask):
    path = tmp_path / "deployment.json"
    Deployment("localhost", "127.0.0.1", 5222, {"supervisor": "pw1"}).save(path)
    Deployment("localhost", "127.0.0.1", 5222, {"supervisor": "pw1", "joint7": "pw2"}).save(path)  # register
    assert modes_at_rename == [0o600, 0o600] and mode(path) == 0o600
    assert load_deployment(str(path)).accounts == {"supervisor": "pw1", "joint7": "pw2"}


def xmpp_server(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROOT / "scripts" / "xmpp-server"), *args], capture_output=True, text=True, timeout=120)


@pytest.mark.xmpp
@pytest.mark.parametrize("kind, account_files", [("prosody", "data/localhost/accounts/*.dat"),
                                                 ("ejabberd", "data/passwd.DAT")])
def test_server_folders_are_private_and_passwords_hashed(kind, account_files):
    folder = Path(tempfile.mkdtemp(prefix=f"momas-test-secrets-{kind}-"))
    try:
        started = xmpp_server("start", "--server", kind, "--folder", str(folder), "--port", str(free_port()))
        assert started.returncode == 0, started.stderr
        registered = xmpp_server("register", "joint7", "--folder", str(folder))
        assert registered.returncode == 0, registered.stderr
        owner = kind if os.geteuid() == 0 else pwd.getpwuid(os.geteuid()).pw_name
        for private in (folder, folder / "data"):
            assert mode(private) == 0o700 and pwd.getpwuid(private.stat().st_uid).pw_name == owner, private
        for secret in ("deployment.json", "localhost.key", *(["localhost.pem"] if kind == "ejabberd" else [])):
            assert mode(folder / secret) == 0o600, secret
        readable = [str(p) for p in (folder / "data").rglob("*") if mode(p) & 0o077]
        assert readable == []  # nothing the server stores is readable by its group or others
        passwords = json.loads((folder / "deployment.json").read_text())["accounts"]
        assert set(passwords) >= {"supervisor", "joint7"}
        stored = b"".join(p.read_bytes() for p in folder.glob(account_files))
        assert stored and not [name for name, pw in passwords.items() if pw.encode() in stored]
    finally:
        xmpp_server("stop", "--folder", str(folder))
        shutil.rmtree(folder, ignore_errors=True)
