"""The notebooks of examples/notebooks run top to bottom on Debian's Jupyter kernel
(python3-nbclient, python3-ipykernel); each asserts the numbers it shows. The executed copies,
plots included, are written beside the build (python/notebooks/) to be looked at; the committed
notebooks carry no outputs."""

import os
import pathlib

import pytest

from conftest import SOURCE_DIR

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((SOURCE_DIR / "examples" / "notebooks").glob("*.ipynb"))


def test_every_notebook_of_the_issue_is_there():
    names = {path.stem for path in NOTEBOOKS}
    assert {"quickstart", "model_family", "delays", "monte_carlo", "frequency"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_notebook_runs_and_its_assertions_hold(path):
    notebook = nbformat.read(path, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"), \
        f"{path.name} is committed with outputs"
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ["PYDEVD_DISABLE_FILE_VALIDATION"] = "1"  # the kernel's debugger warning
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    images = sum("image/png" in output.get("data", {})
                 for cell in notebook.cells if cell.cell_type == "code"
                 for output in cell.get("outputs", []))
    assert images >= 1, f"{path.name} drew no figure"
    out = pathlib.Path.cwd() / "notebooks"
    out.mkdir(exist_ok=True)
    nbformat.write(notebook, out / path.name)
