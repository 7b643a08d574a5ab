"""scripts/coverage-compare (issue 21): a module that lost covered lines is LOST (exit 1), unless
they left it with their statements (code moved out or deleted: "moved", exit 0)."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT


def report(modules: dict[str, tuple[int, int]]) -> dict:
    """A coverage.json of modules: path -> (covered lines, statements)."""
    return {"files": {f"src/momas/{name}": {"executed_lines": list(range(1, covered + 1)),
                                             "summary": {"num_statements": statements}}
                      for name, (covered, statements) in modules.items()}}


def compare(tmp_path, before: dict, after: dict) -> subprocess.CompletedProcess:
    (tmp_path / "before.json").write_text(json.dumps(report(before)))
    (tmp_path / "after.json").write_text(json.dumps(report(after)))
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "coverage-compare"), str(tmp_path / "before.json"),
                           str(tmp_path / "after.json")], capture_output=True, text=True, timeout=60)


def row(proc, module: str) -> str:
    return next(line for line in proc.stdout.splitlines() if line.startswith(f"momas/{module} "))


def test_covered_lines_that_left_with_their_statements_are_moved_not_lost(tmp_path):
    proc = compare(tmp_path, {"a.py": (10, 12), "gone.py": (5, 5)}, {"a.py": (6, 8), "b.py": (9, 9)})
    assert proc.returncode == 0, proc.stdout
    assert row(proc, "a.py").endswith("moved") and row(proc, "gone.py").endswith("moved")
    assert proc.stdout.splitlines()[-1].split()[1:] == ["15/17", "15/17"]


def test_a_module_whose_tests_run_fewer_of_its_lines_is_lost(tmp_path):
    proc = compare(tmp_path, {"a.py": (10, 12), "b.py": (4, 4)}, {"a.py": (7, 11), "b.py": (4, 4)})
    assert proc.returncode == 1
    assert row(proc, "a.py").endswith("LOST 2")  # 3 fewer covered lines, 1 of them left with its statement
    assert "LOST" not in row(proc, "b.py") and "moved" not in row(proc, "b.py")
