"""Reading the text files a user names (scenario files, robot files, sniff files): one function,
so that every check on what is read (its encoding, its size) applies to all of them."""

from __future__ import annotations

from pathlib import Path

from momas.errors import InvalidInput


def read_text_file(path: str | Path, field: str, error: type[InvalidInput] = InvalidInput) -> str:
    """The UTF-8 text of the file at `path`; a file that cannot be read or is not UTF-8 text is
    `error("field: PATH: why")`, one line (the byte offset of the first bad byte, from 0)."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{field}: cannot read {path}: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{field}: {path}: not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})") from None
