"""docs/notebooks/quickstart.ipynb runs from top to bottom (nbclient, an ipykernel), offline, in a
temporary folder, and shows what it says: the thesis's scenario 1 result (Annex B: reached in 75
iterations, final error 0.7374 mm) and its figures as images. It is committed without outputs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import momas

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "notebooks" / "quickstart.ipynb"


@pytest.fixture
def kernel_env(monkeypatch):
    """The kernel imports the momas these tests import (a worktree's src/ on PYTHONPATH, made absolute)."""
    src = str(Path(momas.__file__).resolve().parents[1])
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))
    monkeypatch.setenv("MPLBACKEND", "agg")


@pytest.mark.slow
def test_the_quickstart_runs_without_a_cell_error(tmp_path, kernel_env):
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()  # raises on a cell error
    outputs = [output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]
    texts = [output.get("data", {}).get("text/plain", "") for output in outputs]
    assert "('reached', 75, 0.7374)" in texts
    assert sum("image/png" in output.get("data", {}) for output in outputs) == 4  # every figure is drawn (error, joints, fault cases, path3d)


def test_the_committed_quickstart_has_no_outputs():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    assert all(not cell.outputs and cell.execution_count is None for cell in notebook.cells if cell.cell_type == "code")
