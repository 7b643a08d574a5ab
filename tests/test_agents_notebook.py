"""docs/notebooks/agents.ipynb runs from top to bottom in a kernel (nbclient, ipykernel), whose
event loop is running while each cell executes: the spade runtime, the sniffer's table and
sequence, two tasks awaited at once. It shows the direct runtime's results. Committed without
outputs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import momas
from momas.api import TaskRequest, run_task

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "notebooks" / "agents.ipynb"


@pytest.fixture
def kernel_env(monkeypatch):
    """The kernel imports the momas these tests import (a worktree's src/ on PYTHONPATH, made absolute)."""
    src = str(Path(momas.__file__).resolve().parents[1])
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))


def plain_outputs(notebook) -> list[str]:
    return [output.get("data", {}).get("text/plain", "") or output.get("text", "")
            for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]


@pytest.mark.spade
@pytest.mark.slow
def test_the_agents_notebook_runs_without_a_cell_error(tmp_path, kernel_env):
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()  # raises on a cell error
    texts = plain_outputs(notebook)
    assert texts[0] == "True"  # the cells ran inside a running event loop
    assert "('reached', 75, 0.7374)" in texts
    assert "(True, False)" in texts  # spade == direct, not degraded
    assert any("propose" in t and "inform" in t and "cfp" in t for t in texts)  # the table's counts
    assert any("supervisor" in t and "joint1" in t and "round 1" in t.lower() for t in texts)  # the sequence
    expected = [(n, r.status, r.moves, round(r.final.error_mm, 4), False)
                for n, r in ((n, run_task(TaskRequest(scenario=n, compat="thesis"))) for n in (2, 3))]
    assert repr(expected) in texts
    assert (tmp_path / "scenario1.sniff.jsonl").is_file()


def test_the_committed_agents_notebook_has_no_outputs():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    assert all(not cell.outputs and cell.execution_count is None for cell in notebook.cells if cell.cell_type == "code")
