"""The residual-RL notebook runs top to bottom on the committed policies, on a tiny budget."""

from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "residual_rl.ipynb"


def test_residual_rl_notebook_runs_on_the_committed_policies(monkeypatch):
    assert list((ROOT / "results" / "rl").glob("*/residual/seed0/model.zip"))  # committed
    monkeypatch.setenv("HQP_ENV_SHORT", "1")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(
        notebook, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}
    ).execute()  # raises on a cell error
    outputs = [
        output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs
    ]
    text = "".join(output.get("text", "") for output in outputs)
    assert "residual PPO" in text and "HQP alone" in text and "radius oracle" in text
    images = [output for output in outputs if "image/png" in output.get("data", {})]
    assert len(images) >= 2  # at least one learning-curve figure and the frames
