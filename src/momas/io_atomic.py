"""Atomic file output: a file appears whole under its final name, or not at all."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write `text` (UTF-8) to `path` through a temporary file in the same folder and a rename."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write `data` to `path` through a temporary file in the same folder and a rename."""
    out = AtomicFile(path, "wb")
    try:
        out.file.write(data)
    except BaseException:
        out.discard()
        raise
    out.commit()


class AtomicFile:
    """A file written little by little that appears under `path` at `commit()`, whole, with the
    usual mode, or not at all (`discard()`). `file`: the open temporary file (`mode` "w" or "wb")."""

    def __init__(self, path: str | Path, mode: str = "w"):
        self.path = Path(path)
        fd, self._tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent or ".")
        self.file = os.fdopen(fd, mode)

    def commit(self) -> None:
        try:
            self.file.close()
            os.chmod(self._tmp, _FILE_MODE)  # mkstemp makes the file private; give it the usual mode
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
