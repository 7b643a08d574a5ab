"""Atomic file output: a file appears whole under its final name, or not at all."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


SECRET_MODE = 0o600
"""The mode of a file holding secrets (passwords, private keys): the owner reads and writes, nobody else."""


def write_text_atomic(path: str | Path, text: str, mode: int | None = None) -> None:
    """Write `text` (UTF-8) to `path` through a temporary file in the same folder and a rename;
    `mode`: the file's permission bits (default 0666 less the umask; SECRET_MODE for secrets)."""
    write_bytes_atomic(path, text.encode("utf-8"), mode)


def write_bytes_atomic(path: str | Path, data: bytes, mode: int | None = None) -> None:
    """Write `data` to `path` through a temporary file in the same folder and a rename (`mode`: as
    `write_text_atomic`)."""
    out = AtomicFile(path, "wb", mode)
    try:
        out.file.write(data)
    except BaseException:
        out.discard()
        raise
    out.commit()


class AtomicFile:
    """A file written little by little that appears under `path` at `commit()`, whole, with its
    permission bits, or not at all (`discard()`). `file`: the open temporary file (`mode` "w" or "wb").

    The temporary file is created 0600 (mkstemp) and keeps that mode until the rename when
    `permissions` is SECRET_MODE: a secret is never readable by others, not even for a moment.
    Otherwise it gets `permissions` (default 0666 less the umask) just before the rename.
    """

    def __init__(self, path: str | Path, mode: str = "w", permissions: int | None = None):
        self.path = Path(path)
        self._permissions = _FILE_MODE if permissions is None else permissions
        fd, self._tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent or ".")
        self.file = os.fdopen(fd, mode)

    def commit(self) -> None:
        try:
            self.file.flush()
            os.fchmod(self.file.fileno(), self._permissions)  # mkstemp made it 0600
            self.file.close()
            os.replace(self._tmp, self.path)
        except BaseException:
            self.discard()
            raise

    def discard(self) -> None:
        self.file.close()
        Path(self._tmp).unlink(missing_ok=True)


def _file_mode() -> int:
    """0666 less the process's umask (read once: setting it to read it is not thread-safe)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()
