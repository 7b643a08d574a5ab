"""No NaN or infinity ever reaches a result's JSON (issue 25, 9), and synthetic:N takes ASCII digits
only (10): refused in one line with exit 2, never `Infinity` or `NaN` tokens on stdout."""

from __future__ import annotations

import json
import math

import pytest

from conftest import momas_in_process
from momas.api import TaskRequest, run_task
from momas.errors import InvalidInput
from momas.result import check_finite, result_json


@pytest.mark.parametrize("args, field", [
    (["--scenario", "1", "--base", "1e308,1e308,0"], "--base"),  # refused by its range (it was Infinity in the JSON)
    (["--robot", "synthetic:١٢", "--target", "500,0,900"], "--robot"),
    (["--robot", "synthetic:٣", "--target", "500,0,900"], "--robot"),
])
def test_refused_in_one_line_with_exit_2_and_no_non_finite_token(args, field):
    proc = momas_in_process("run", *args, "--json")
    assert proc.returncode == 2 and proc.stdout == "", (proc.returncode, proc.stdout[:200])
    line, = proc.stderr.strip().splitlines()
    assert field in line and "Traceback" not in proc.stderr


def test_a_result_is_strict_json():
    data = result_json(run_task(TaskRequest(scenario=1, compat="thesis")))
    json.loads(json.dumps(data, allow_nan=False))  # a strict encoder accepts it


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_the_check_names_the_field_of_a_non_finite_number(value):
    with pytest.raises(InvalidInput, match=r"result\.base\.x_mm\[1\]: is not a finite number"):
        check_finite({"ok": 1.0, "base": {"x_mm": [0.0, value]}})
