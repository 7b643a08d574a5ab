"""Argument parsing shared by the `momas` commands: one-line errors, comma-separated values."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Sequence

from momas.schema import cli_option


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str):  # argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _ascii(text: str, what: str) -> str:
    """`text` if it is ASCII: Python's float() and int() also read other scripts' digits
    ("١٢٣" is 123), which the command line refuses (a value is written as the docs write it)."""
    if not text.isascii():
        raise argparse.ArgumentTypeError(f"expected {what} in ASCII digits (0-9), got {text!r}")
    return text


def floats(count: int | None):
    """An argparse type: `count` comma-separated finite numbers (any number if None)."""

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in _ascii(text, "comma-separated numbers").split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
        if any(not math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"values must be finite numbers, got {text!r}")
        if count is not None and len(values) != count:
            raise argparse.ArgumentTypeError(f"expected {count} comma-separated numbers, got {text!r}")
        return values

    return parse


def ints(text: str) -> tuple[int, ...]:
    """An argparse type: comma-separated integers."""
    try:
        return tuple(int(v) for v in _ascii(text, "comma-separated integers").split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None


def integer(text: str) -> int:
    """An argparse type: one integer."""
    try:
        return int(_ascii(text, "an integer"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def finite(text: str) -> float:
    """An argparse type: one finite number."""
    try:
        value = float(_ascii(text, "a number"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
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


_FIELD = re.compile(r"^([a-z_]+): ")


def option_name(message: str) -> str:
    """Name fields as the CLI options they come from: a task field by its schema option
    ("fault_at_round: ..." -> "--fault-at: ..."), any other by its name ("fail_joints" -> "--fail-joints")."""
    return _FIELD.sub(lambda m: (cli_option(m.group(1)) or "--" + m.group(1).replace("_", "-")) + ": ",
                      message, count=1)
