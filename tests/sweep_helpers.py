"""Helpers shared by the sweep, report and compare tests."""

from __future__ import annotations

import csv
from pathlib import Path

from momas.experiments.fault_cases import FAULTS

SMALL_SWEEP = ("--compat", "thesis", "--steps-set", "1,5", "--scenarios", "1,4", "--no-progress")
SMALL_SWEEP_RUNS = 2 * 8 * 3  # scenarios x step triples ({1,5}^3) x fault cases
FAULT_OPTIONS = {key: case.cli_options for key, case in FAULTS.items()}  # the `momas run` options of each case


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def without_runtime(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    """Rows minus the wall-time column, which differs from run to run."""
    return [{k: v for k, v in row.items() if k != "runtime_s"} for row in rows]
