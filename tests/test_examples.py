"""examples/ run as a user runs them, so they cannot fall behind the code."""
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _stream_text(nb) -> str:
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                   if o.output_type == "stream")


def test_quickstart_notebook_runs_and_shows_the_papers_numbers(tmp_path):
    nb = nbformat.read(EXAMPLES / "quickstart.ipynb", as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit it without outputs"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = _stream_text(nb)
    assert float(re.search(r"V_s optimum\s+= ([0-9.]+)", text).group(1)) == pytest.approx(0.4491, abs=5e-4)
    assert float(re.search(r"V_s uncontrolled = ([0-9.]+)", text).group(1)) == pytest.approx(0.1079, abs=5e-4)
    stuck = [float(x) for x in re.findall(r"module \d: stuck ([0-9.]+)%", text)]
    assert len(stuck) == 3 and stuck[0] > 10 and stuck[1] == 0 and stuck[2] > 10   # the paper's Fig. 7
    figures = sum(o.output_type == "display_data" for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert figures == 3
