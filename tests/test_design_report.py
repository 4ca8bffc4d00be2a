"""The design report (`make design`): a quick run writes BEYOND.md and its figures, a
rerun reuses every simulation, and the library never imports matplotlib."""
import json
import re
import subprocess
import sys

import pytest

from vibrodrive.design.report import QUICK, run


@pytest.fixture(scope="module")
def quick(tmp_path_factory, fmu_path):
    out = tmp_path_factory.mktemp("design")
    from dataclasses import replace
    cfg = replace(QUICK, workers=1)
    run(cfg, out, quiet=True)
    first = (out / "BEYOND.md").read_text()
    run(cfg, out, quiet=True)
    return out, first, (out / "BEYOND.md").read_text()


def test_writes_sections_figures_and_results(quick):
    out, text, _ = quick
    for title in ("## 1. Phase maps", "## 2. The fastest phases", "## 3. Drive frequency", "## 4. Energy per distance"):
        assert title in text
    for name in ("design_map_k0.25.png", "design_map_k0.75.png", "design_omega.png", "design_pareto.png"):
        assert (out / "figures" / name).stat().st_size > 10_000
        assert f"figures/{name}" in text
    assert (out / "sweeps" / "design_phase_maps.parquet").exists()
    res = json.loads((out / "design" / "results.json").read_text())
    ref = res["reference"]["paper's optimum (0, 0, 3.1)"]
    assert f"| {ref['V']:.4f} |" in text
    assert re.search(r"\*\*\(0, 0, 3\.1\) (is|is not) the best phase combination", text)


def test_rerun_reuses_every_simulation(quick):
    _, first, second = quick
    assert "This run: 0 map points and 0 design evaluations computed" in second
    assert not re.search(r"This run: 0 map points and 0 design", first)
    strip = lambda t: re.sub(r"This run:.*", "", t)   # noqa: E731
    assert strip(first) == strip(second)


def test_pareto_rows_trade_speed_for_power(quick):
    _, text, _ = quick
    table = text.split("Pareto front of speed")[1].split("\n\n")[1]
    rows = [r.split("|")[1:-1] for r in table.splitlines()[2:]]
    V = [float(r[2]) for r in rows]
    P = [float(r[4]) for r in rows]
    assert len(rows) >= 2 and V == sorted(V) and P == sorted(P)


def test_library_does_not_import_matplotlib():
    code = ("import sys, vibrodrive.design.optimize, vibrodrive.design.maps, vibrodrive.design.energy, "
            "vibrodrive.design.evaluate, vibrodrive.cli; sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
