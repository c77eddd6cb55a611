"""The shipped examples run as a user would run them, and show what they say.

``examples/flat-ride.ipynb`` is executed cell by cell in a fresh Jupyter
kernel (nbclient) running this interpreter, in a temporary working
directory; any cell error fails the test, and the sync error the notebook
prints must be round-off. ``examples/flat_ride.py`` runs as a script in a
subprocess. The notebook is kept in the repository without outputs.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOK = EXAMPLES / "flat-ride.ipynb"
SCRIPT = EXAMPLES / "flat_ride.py"
#: Generous: the first run in a fresh checkout compiles the numba kernels.
CELL_TIMEOUT = 900


def _stdout_of(cell):
    return "".join(o.get("text", "") for o in cell.get("outputs", [])
                   if o.get("output_type") == "stream" and o.get("name") == "stdout")


def _kernel_for_this_python(folder):
    """A kernelspec that starts ipykernel with this interpreter (so the
    notebook sees this environment's halfcar, whatever other kernels the
    machine has): its name, and the folder to put first on JUPYTER_PATH."""
    spec = folder / "kernels" / "halfcar-tests"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "halfcar tests", "language": "python"}))
    return "halfcar-tests", str(folder)


def test_notebook_is_stored_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "the notebook has no code cells"
    for i, cell in enumerate(code):
        assert cell.outputs == [] and cell.execution_count is None, (
            f"code cell {i} of {NOTEBOOK.name} is saved with outputs; clear them")


def test_flat_ride_notebook_runs(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    name, jupyter_path = _kernel_for_this_python(tmp_path / "jupyter")
    monkeypatch.setenv("JUPYTER_PATH", jupyter_path)
    work = tmp_path / "work"
    work.mkdir()
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name=name,
                                     resources={"metadata": {"path": str(work)}})
    try:
        client.execute()
    except nbclient.exceptions.CellExecutionError as err:
        pytest.fail(f"{NOTEBOOK.name}: a cell failed:\n{err}")
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.get("output_type") == "error"]
    assert not errors, errors
    text = "\n".join(_stdout_of(c) for c in nb.cells if c.cell_type == "code")
    found = re.search(r"sync_height_error = (\S+)", text)
    assert found, f"the notebook printed no sync error:\n{text}"
    assert float(found.group(1)) < 1e-12
    # The notebook writes nothing where it runs.
    assert list(work.iterdir()) == []


def test_flat_ride_script_runs(tmp_path):
    done = subprocess.run([sys.executable, str(SCRIPT)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=CELL_TIMEOUT)
    assert done.returncode == 0, done.stderr
    found = re.search(r"\|x1 - x2\|/h = (\S+),", done.stdout)
    assert found, done.stdout
    assert float(found.group(1)) < 1e-12
