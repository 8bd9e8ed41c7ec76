"""Every notebook in notebooks/ runs from a clean kernel, without errors, so none can rot."""
import json
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


def test_there_is_a_notebook():
    assert NOTEBOOKS, "notebooks/ should hold at least the paper walkthrough"


@pytest.fixture
def this_python_kernel(tmp_path, monkeypatch):
    """A kernel spec for the interpreter running the tests, found first (JUPYTER_PATH precedes the user's
    own kernels, which may point at another Python without synth)."""
    spec = tmp_path / "kernels" / "synth-tests"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "synth tests", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    return "synth-tests"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, this_python_kernel):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name=this_python_kernel,
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()                 # raises CellExecutionError on the first failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    # the committed copy carries its outputs (figures show without running it)
    committed = nbformat.read(path, as_version=4)
    images = sum("image/png" in o.get("data", {}) for c in committed.cells if c.cell_type == "code"
                 for o in c.get("outputs", []))
    assert images >= 3, f"{path.name} should be committed with its figures ({images} found)"
