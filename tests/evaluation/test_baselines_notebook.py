"""The reproduction notebook runs on a short horizon without a cell error."""

import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "notebooks" / "reproduce_paper.ipynb"


def test_the_reproduction_notebook_executes_on_a_short_horizon(tmp_path, monkeypatch):
    monkeypatch.setenv("HQP_ENV_SHORT", "1")
    monkeypatch.setenv("HQP_ENV_OUT", str(tmp_path))
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    # The kernel runs in tmp_path: let it import the project's packages from the checkout.
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    )
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=120,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError on any cell error
    outputs = [
        output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs
    ]
    images = [output for output in outputs if "image/png" in output.get("data", {})]
    assert len(images) == 16, "four figures for each of the paper's four runs"
    assert (tmp_path / "summary.md").is_file()
