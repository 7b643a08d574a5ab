"""Reading the text files a user names (scenario files, robot files, sniff files): one function,
so that every check on what is read (its size, its encoding) applies to all of them."""

from __future__ import annotations

from pathlib import Path

from momas.errors import InvalidInput
from momas.limits import file_too_large, max_file_bytes


def read_text_file(path: str | Path, field: str, error: type[InvalidInput] = InvalidInput,
                   limit_bytes: int | None = None) -> str:
    """The UTF-8 text of the file at `path`, reading at most `limit_bytes` + 1 bytes whatever the
    file is (a device, a pipe, a growing file); `limit_bytes` defaults to momas.limits.max_file_bytes().
    A file that cannot be read, is over the limit or is not UTF-8 text is `error("field: PATH: why")`,
    one line (the byte offset of the first bad byte, from 0)."""
    limit = max_file_bytes() if limit_bytes is None else limit_bytes
    try:
        with open(path, "rb") as stream:
            data = stream.read(limit + 1)
    except OSError as exc:
        raise error(f"{field}: cannot read {path}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise error(str(file_too_large(field, path, limit))) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{field}: {path}: not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})") from None
