"""The fault cases of the experiments (docs/spec.md section 3): one registry for the sweep, compare,
the studies, the report, the figures, the CLI's options and the tests.

A case's `key` is what results.csv, the JSON outputs and the `--faults` option use; `title` is how
tables and figures name it (the word is "broken", as in docs/spec.md); `request_fields` are the
momas.api.TaskRequest fields that break its parts; `cli_options` are the `momas run` options that
do the same.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from momas.errors import must_be


@dataclass(frozen=True)
class FaultCase:
    """One fault case: key (results.csv, --faults), request fields, title, `momas run` options."""

    key: str
    request_fields: Mapping[str, Any]
    title: str
    cli_options: tuple[str, ...]


FAULT_CASES = (
    FaultCase("none", MappingProxyType({}), "no fault", ()),
    FaultCase("joints34", MappingProxyType({"broken_joints": (3, 4)}), "joints 3-4 broken", ("--broken-joints", "3,4")),
    FaultCase("base", MappingProxyType({"broken_base": True}), "base broken", ("--broken-base",)),
)
FAULTS: Mapping[str, FaultCase] = MappingProxyType({case.key: case for case in FAULT_CASES})
FAULT_KEYS = tuple(FAULTS)


def fault_keys_help() -> str:
    """The cases as a CLI help text: "none (no fault), joints34 (joints 3-4 broken), base (base broken)"."""
    return ", ".join(f"{case.key} ({case.title})" for case in FAULT_CASES)


def check_fault_keys(keys: Iterable[str], field_name: str = "faults") -> tuple[str, ...]:
    """`keys` without repeats, each a key of FAULTS; raises InvalidInput naming `field_name`."""
    keys = tuple(dict.fromkeys(keys))
    bad = [k for k in keys if k not in FAULTS]
    if bad or not keys:
        got = ", ".join(map(str, bad or keys)) or "none given"
        raise must_be(field_name, f"among {', '.join(FAULT_KEYS)}", f"{got}")
    return keys
