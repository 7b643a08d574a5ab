"""Atomic file output: a file appears whole under its final name, or not at all.

A file is written to a temporary file beside it (`.NAME.XXXXXXXX.tmp`), flushed to the disk
(fsync), renamed over NAME, and the folder is fsynced so that the rename itself survives a power
loss. The temporary file is removed on every exit path the process controls (an error, an
exception, a signal turned into one); a process killed outright (SIGKILL, a power loss) can leave
one behind, and `sweep_stale_temp_files` removes them at the next start.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

from momas.errors import InvalidInput

TEMP_SUFFIX = ".tmp"
# mkstemp's names: "." + the final name + "." + 8 random characters + ".tmp"
_TEMP_NAME = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp$")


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
        fd, self._tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=TEMP_SUFFIX, dir=self.path.parent or ".")
        self.file = os.fdopen(fd, mode)

    def commit(self) -> None:
        """Flush the file, give it its permission bits, fsync it, rename it over `path`, fsync the folder."""
        try:
            self.file.flush()
            os.fchmod(self.file.fileno(), self._permissions)  # mkstemp made it 0600
            os.fsync(self.file.fileno())
            self.file.close()
            os.replace(self._tmp, self.path)
        except BaseException:
            self.discard()
            raise
        _fsync_folder(self.path.parent)

    def discard(self) -> None:
        """Close and remove the temporary file (a failing close, a full disk say, is not raised again)."""
        try:
            self.file.close()
        except OSError:
            pass
        finally:
            Path(self._tmp).unlink(missing_ok=True)


def _fsync_folder(folder: Path) -> None:
    """fsync a folder so that a rename in it is on the disk (a no-op where folders cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems refuse fsync on a folder; the rename is done all the same
    finally:
        os.close(fd)


def check_output_path(field: str, path: str | Path) -> None:
    """Refuse, before any work, an output path that cannot be written: empty, not a regular file
    (a folder, a device), in a missing folder or in one this process cannot write.
    InvalidInput("field", "why")."""
    text = str(path)
    if not text:
        raise InvalidInput(field, "the path is empty")
    target = Path(text)
    if target.exists() and not target.is_file():
        raise InvalidInput(field, f"{text} is {'a folder' if target.is_dir() else 'not a regular file'}")
    folder = target.resolve().parent
    if not folder.is_dir():
        raise InvalidInput(field, f"the folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidInput(field, f"cannot write in the folder {folder}: permission denied")


def output_error(field: str, path: str | Path, exc: OSError) -> InvalidInput:
    """An OSError met writing output file `path` as one line naming the field ("trace: cannot write
    t.tsv: No space left on device")."""
    return InvalidInput(field, f"cannot write {path}: {exc.strerror or exc}")


def sweep_stale_temp_files(folder: str | Path, name: str | None = None) -> list[Path]:
    """Remove the temporary files killed writers left in `folder` (all of them, or only those of
    final name `name`); returns what was removed. Call it at the start, before writing there."""
    removed = []
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return removed
    for entry in entries:
        if _TEMP_NAME.match(entry.name) and (name is None or entry.name.startswith(f".{name}.")) and entry.is_file():
            try:
                entry.unlink()
                removed.append(entry)
            except OSError:
                pass
    return removed


def _file_mode() -> int:
    """0666 less the process's umask (read once: setting it to read it is not thread-safe)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()
