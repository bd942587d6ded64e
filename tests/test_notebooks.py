"""Every task notebook, and the physics benchmark's, runs top to bottom on the vendored data (a
small version of its experiment, GRASPKIT_NOTEBOOK_QUICK=1), and is committed without outputs.
The executions (marker `notebook`) run in their own lane, `make test-notebooks`, which .ci/run
runs after `make test`: they re-run experiments the suite already covers piece by piece, and
take about 5 min of the 2 cores."""


import nbformat
import pytest

from tests.helpers import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_one_notebook_per_task():
    from graspkit.registry import tasks

    assert sorted(p.stem for p in NOTEBOOKS) == sorted([*tasks(), "sim"])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stripped(path):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{path.name}: outputs committed"


def _execute(path):
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=1200, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    # the paper table (ours beside theirs) and at least one figure were displayed
    assert any("text/markdown" in o.get("data", {}) and ("(ours)" in o["data"]["text/markdown"]
                                                         or "GIGA's Table I" in o["data"]["text/markdown"]) for o in outputs)
    assert any("image/png" in o.get("data", {}) for o in outputs)


def _notebook_test(path):
    @pytest.mark.slow
    @pytest.mark.notebook
    def test_executes(self, monkeypatch):
        monkeypatch.setenv("GRASPKIT_NOTEBOOK_QUICK", "1")
        _execute(path)

    return test_executes


# One class per notebook: `--dist loadscope` then runs the notebooks on both workers (a module
# is one scope, kept on one worker; each class is its own).
for _path in NOTEBOOKS:
    _name = f"TestNotebook{_path.stem.title().replace('_', '')}"
    globals()[_name] = type(_name, (), {"test_executes": _notebook_test(_path)})
