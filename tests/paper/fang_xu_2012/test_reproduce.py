"""`python -m vibrodrive.paper.fang_xu_2012 --quick` end to end, into a temporary directory:
every figure, every claim of the registry, and each claim's verdict pinned by its id."""
import re
import subprocess
import sys

import pytest
from report_table import verdicts

from vibrodrive.paper.fang_xu_2012.claims import REGISTRY
from vibrodrive.paper.fang_xu_2012.figures import FIGURES

# the paper's figures of Sects. 4-6, by file name, and Fig. 16 rerun with f- = 0.8 (claim S15)
EXPECTED = (["fig02a", "fig02b", "fig03", "fig04", "fig05a", "fig05b"]
            + [f"fig{n:02d}" for n in range(6, 16)]
            + ["fig16a", "fig16b", "fig16c", "fig16_fminus08", "fig17", "fig18"])
# The verdicts of the quick run (coarse grids, short windows), by claim id.  A change of
# code or rule that changes one of them fails here: look at the claim, then update the pin.
QUICK_VERDICTS = {
    "T1": "disagreed", "T2": "agreed", "T3": "disagreed", "R1": "agreed", "P1": "disagreed", "P2": "agreed",
    "P3": "disagreed", "N1": "agreed", "A-2a": "agreed", "A-2b": "agreed", "A-2a-stick": "disagreed",
    "A-2b-stick": "disagreed", "A-diag": "agreed", "B1": "agreed", "B-5a-trend": "agreed", "B-5b-trend": "agreed",
    "B-5a-B": "disagreed", "B-5b-B": "disagreed", "B-5a-C": "disagreed", "B-5b-C": "disagreed",
    "B-5a-rest": "disagreed", "B-5b-rest": "disagreed", "K0": "agreed", "E1": "agreed", "M1a": "agreed",
    "M1h": "disagreed", "M1b": "disagreed", "M1c": "agreed", "M1d": "agreed", "M1e": "agreed", "M1f": "agreed",
    "M1g": "agreed", "M2a": "agreed", "M2b": "agreed", "M2c": "agreed", "M2d": "disagreed", "M2e": "agreed",
    "M2f": "agreed", "K1": "disagreed", "K2": "agreed", "K3": "disagreed", "S1": "agreed", "S2": "agreed",
    "S3": "agreed", "S4": "agreed", "S4b": "disagreed", "S5": "agreed", "S6": "agreed", "S7": "disagreed",
    "S8": "agreed", "S9": "agreed", "S10": "agreed", "S11": "agreed", "S12": "agreed", "S13": "agreed",
    "S13b": "agreed", "S14": "disagreed", "S15": "disagreed", "K4": "disagreed"}


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.paper.fang_xu_2012", "--quick", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out, proc.stdout


def test_figure_registry_covers_the_paper():
    assert sorted(FIGURES) == sorted(EXPECTED)


@pytest.mark.slow
def test_quick_writes_every_figure(quick_run):
    out, _ = quick_run
    for name in EXPECTED:
        png = out / "figures" / f"{name}.png"
        assert png.exists(), name
        data = png.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        assert len(data) > 20_000, f"{name} is suspiciously small ({len(data)} bytes)"


@pytest.mark.slow
def test_quick_writes_sweeps(quick_run):
    import pandas as pd
    out, _ = quick_run
    for name in ("fig02a", "fig02b", "fig05a", "fig05b", "fig16"):
        df = pd.read_parquet(out / "sweeps" / f"{name}.parquet")
        assert len(df) > 10 and df["error"].isna().all() and df["V"].notna().all()


def test_every_claim_has_a_pinned_verdict():
    assert set(QUICK_VERDICTS) == set(REGISTRY)


@pytest.mark.slow
def test_report_has_a_row_per_claim(quick_run):
    out, stdout = quick_run
    text = (out / "REPORT.md").read_text()
    found = verdicts(text)
    assert list(found) == list(REGISTRY)
    m = re.search(r"(\d+) claims, (\d+) agreed, (\d+) disagreed", text)
    assert m and int(m.group(1)) == len(REGISTRY) == int(m.group(2)) + int(m.group(3))
    assert int(m.group(2)) == sum(v == "agreed" for v in found.values())
    rows = [line for line in text.splitlines() if line.startswith("| ") and "**" in line]
    # the headline numbers are computed, not typed: the Fig. 17 row carries the FMU value
    s7 = next(line for line in rows if line.startswith("| S7 "))
    assert re.search(r"FMU 0\.10\d{3}", s7) and "rounds to 0.108, not 0.107" in s7
    # the rule of every kind is written at the top, before the table
    head = text.split("| id |")[0]
    for kind in {spec.kind for spec in REGISTRY.values()}:
        assert f"- **{kind}**:" in head
    assert "total" in stdout


@pytest.mark.slow
@pytest.mark.parametrize("cid", list(QUICK_VERDICTS))
def test_quick_verdict(quick_run, cid):
    out, _ = quick_run
    assert verdicts((out / "REPORT.md").read_text())[cid] == QUICK_VERDICTS[cid]
