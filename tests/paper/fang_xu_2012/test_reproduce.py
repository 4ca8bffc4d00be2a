"""`python -m vibrodrive.paper.fang_xu_2012 --quick` end to end, into a temporary directory."""
import re
import subprocess
import sys

import pytest

from verdicts import EXPECTED_VERDICTS, report_verdicts, summary_counts
from vibrodrive.paper.fang_xu_2012.figures import FIGURES

# the paper's figures of Sects. 4-6, by file name
EXPECTED = (["fig02a", "fig02b", "fig03", "fig04", "fig05a", "fig05b"]
            + [f"fig{n:02d}" for n in range(6, 16)] + ["fig16a", "fig16b", "fig16c", "fig17", "fig18"])
# claims REPORT.md must cover (ids of claims.build_claims), one per quantitative or
# qualitative statement of Sects. 4-7
CLAIM_IDS = ["P1", "P2", "P3", "N1", "A-2a", "A-2a-stick", "A-2b", "A-2b-stick", "B1", "B-5a-trend", "B-5a-B",
             "B-5a-C", "B-5b-trend", "B-5b-B", "B-5b-C", "K0", "E1", "M1a", "M1b", "M1c", "M1d", "M1e", "M1f",
             "M1g", "M2a", "M2b", "M2c", "M2d", "M2e", "M2f", "K1", "K2", "K3", "S1", "S2", "S3", "S4", "S5",
             "S6", "S7", "S8", "S9", "S10", "S11", "S12", "S13", "S14", "S15", "K4"]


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


@pytest.mark.slow
def test_report_has_a_row_per_claim(quick_run):
    out, stdout = quick_run
    text = (out / "REPORT.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and "**" in line]
    ids = [line.split("|")[1].strip() for line in rows]
    assert ids == CLAIM_IDS
    for line in rows:
        assert "**agreed**" in line or "**disagreed**" in line
    n, agreed, disagreed = summary_counts(text)
    assert n == len(CLAIM_IDS) == agreed + disagreed
    # the headline numbers are computed, not typed: the Fig. 17 row carries the FMU value
    s7 = next(line for line in rows if line.startswith("| S7 "))
    assert re.search(r"FMU 0\.10\d{3}", s7)
    assert "total" in stdout


@pytest.mark.slow
def test_quick_run_verdicts_are_the_pinned_ones(quick_run):
    """A fresh quick run gives every claim its pinned verdict (tests/verdicts.py): a bug
    that flips a claim (e.g. a wrong RK4 stiffness entry flips N1) fails here."""
    out, _ = quick_run
    got = report_verdicts((out / "REPORT.md").read_text())
    assert list(got) == list(EXPECTED_VERDICTS)
    changed = {c: (EXPECTED_VERDICTS[c], v) for c, v in got.items() if v != EXPECTED_VERDICTS[c]}
    assert not changed, f"verdicts changed (expected, found): {changed}"
