"""Helpers shared by the sweep, report and compare tests."""

from __future__ import annotations

import csv
from pathlib import Path

SMALL_SWEEP = ("--compat", "thesis", "--steps-set", "1,5", "--scenarios", "1,4", "--no-progress")
SMALL_SWEEP_RUNS = 2 * 8 * 3  # scenarios x step triples ({1,5}^3) x fault cases
FAULT_OPTIONS = {"none": (), "joints34": ("--fail-joints", "3,4"), "base": ("--fail-base",)}


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def without_runtime(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    """Rows minus the wall-time column, which differs from run to run."""
    return [{k: v for k, v in row.items() if k != "runtime_s"} for row in rows]
