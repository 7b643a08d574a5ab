"""The notebooks of docs/notebooks/ run from top to bottom in a kernel (nbclient, ipykernel), offline,
in a temporary folder, and show what they say; they are committed without outputs.

- quickstart.ipynb: the thesis's scenario 1 result (Annex B: reached in 75 iterations, final error
  0.7374 mm) and its figures as images.
- agents.ipynb: the spade runtime inside the kernel's running event loop, the sniffer's table and
  sequence, two tasks awaited at once; its results are the direct runtime's.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import momas
from momas.api import TaskRequest, run_task

NOTEBOOKS = Path(__file__).resolve().parents[1] / "docs" / "notebooks"


@pytest.fixture
def kernel_env(monkeypatch):
    """The kernel imports the momas these tests import (a worktree's src/ on PYTHONPATH, made
    absolute) and draws with the non-interactive backend."""
    src = str(Path(momas.__file__).resolve().parents[1])
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))
    monkeypatch.setenv("MPLBACKEND", "agg")


def executed(name: str, folder: Path) -> list[dict]:
    """The outputs of every code cell of notebook `name`, run in `folder` (raises on a cell error)."""
    import nbclient
    import nbformat

    notebook = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(folder)}}).execute()
    return [output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]


def plain_text(output: dict) -> str:
    return output.get("data", {}).get("text/plain", "") or output.get("text", "")


@pytest.mark.slow
def test_the_quickstart_runs_without_a_cell_error(tmp_path, kernel_env):
    outputs = executed("quickstart.ipynb", tmp_path)
    assert "('reached', 75, 0.7374)" in [plain_text(output) for output in outputs]
    assert sum("image/png" in output.get("data", {}) for output in outputs) == 4  # every figure is drawn (error, joints, fault cases, path3d)


@pytest.mark.spade
@pytest.mark.slow
def test_the_agents_notebook_runs_without_a_cell_error(tmp_path, kernel_env):
    texts = [plain_text(output) for output in executed("agents.ipynb", tmp_path)]
    assert texts[0] == "True"  # the cells ran inside a running event loop
    assert "('reached', 75, 0.7374)" in texts
    assert "(True, False)" in texts  # spade == direct, not degraded
    assert any("propose" in t and "inform" in t and "cfp" in t for t in texts)  # the table's counts
    assert any("supervisor" in t and "joint1" in t and "round 1" in t.lower() for t in texts)  # the sequence
    expected = [(n, r.status, r.moves, round(r.final.error_mm, 4), False)
                for n, r in ((n, run_task(TaskRequest(scenario=n, compat="thesis"))) for n in (2, 3))]
    assert repr(expected) in texts
    assert (tmp_path / "scenario1.sniff.jsonl").is_file()


@pytest.mark.parametrize("name", ["quickstart.ipynb", "agents.ipynb"])
def test_the_committed_notebook_has_no_outputs(name):
    import nbformat

    notebook = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbformat.validate(notebook)
    assert all(not cell.outputs and cell.execution_count is None for cell in notebook.cells if cell.cell_type == "code")
