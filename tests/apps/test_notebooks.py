"""The example notebooks (examples/notebooks, one per task) run from top to bottom in a fresh
kernel; each ends with checks of what it shows.  Their outputs are not kept in git."""
import json

import pytest
from conftest import REPO

nbclient = pytest.importorskip("nbclient", reason="skipped, because nbclient is not installed (the test extra)")
nbformat = pytest.importorskip("nbformat")

NOTEBOOKS = sorted((REPO / "examples" / "notebooks").glob("*.ipynb"))
pytestmark = pytest.mark.xdist_group("notebooks")


def test_every_task_has_a_notebook():
    assert {p.stem for p in NOTEBOOKS} == {"arm", "car", "parking", "needle", "grids", "benchmark"}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_the_notebook_runs_and_its_checks_pass(path, tmp_path, monkeypatch):
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's own inline figures, as a user's notebook has
    raw = json.loads(path.read_text())
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in raw["cells"]
               if c["cell_type"] == "code"), f"{path.name}: outputs are kept in git"
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=180, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    pictures = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                if "image/png" in o.get("data", {})]
    if path.stem in ("arm", "car", "parking", "needle", "benchmark"):
        assert pictures, f"{path.name} shows no picture"
