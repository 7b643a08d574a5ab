"""Argument parsing shared by the `momas` commands: one-line errors, comma-separated values."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Sequence

from momas.errors import MomasError, is_name, shown
from momas.limits import MAX_INTEGER_DIGITS
from momas.schema import cli_option

MAX_VALUE_CHARS = 1000  # an option's value: longer is refused before int() or float() reads it


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str):  # argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _ascii(text: str, what: str) -> str:
    """`text` if it is ASCII: Python's float() and int() also read other scripts' digits
    ("١٢٣" is 123), which the command line refuses (a value is written as the docs write it)."""
    if not text.isascii():
        raise argparse.ArgumentTypeError(f"expected {what} in ASCII digits (0-9), got {shown(text, 60)}")
    if len(text) > MAX_VALUE_CHARS:
        raise argparse.ArgumentTypeError(f"expected {what} of at most {MAX_VALUE_CHARS} characters, got {len(text)}")
    return text



def floats(count: int | None):
    """An argparse type: `count` comma-separated finite numbers (any number if None)."""

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in _ascii(text, "comma-separated numbers").split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {shown(text, 60)}") from None
        if any(not math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"values must be finite numbers, got {shown(text, 60)}")
        if count is not None and len(values) != count:
            raise argparse.ArgumentTypeError(f"expected {count} comma-separated numbers, got {shown(text, 60)}")
        return values

    return parse


def ints(text: str) -> tuple[int, ...]:
    """An argparse type: comma-separated integers."""
    try:
        return tuple(integer(v) for v in _ascii(text, "comma-separated integers").split(","))
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {shown(text, 60)}") from None


def integer(text: str) -> int:
    """An argparse type: one integer, of at most MAX_INTEGER_DIGITS digits (every bounded option's are fewer)."""
    digits = text.strip().lstrip("+-")
    if len(digits) > MAX_INTEGER_DIGITS:
        raise argparse.ArgumentTypeError(f"expected an integer of at most {MAX_INTEGER_DIGITS} digits, "
                                         f"got {len(digits)} characters")
    try:
        return int(_ascii(text, "an integer"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {shown(text, 60)}") from None


def finite(text: str) -> float:
    """An argparse type: one finite number."""
    try:
        value = float(_ascii(text, "a number"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {shown(text, 60)}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {shown(text, 60)}")
    return value


_NEGATIVE_VALUE = re.compile(r"^-[\d.]")


def join_negative_values(argv: Sequence[str], value_options: set[str]) -> list[str]:
    """Turn "--target -330,-630,1080" into "--target=-330,-630,1080" so argparse takes the value."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token in value_options and i + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[i + 1]):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            out.append(token)
            i += 1
    return out


def option_name(exc: MomasError) -> str:
    """The error's line with its outermost field named as the CLI option it comes from: a task field
    by its schema option ("fault_round: ..." -> "--fault-round: ..."), any other plain name by itself
    ("broken_joints" -> "--broken-joints"); a path ("obstacles[0]"), a file or an option ("--host") as it is."""
    name = exc.outermost
    if not is_name(name):
        return str(exc)
    return ": ".join((cli_option(name) or "--" + name.replace("_", "-"), *exc.parts()[1:]))
