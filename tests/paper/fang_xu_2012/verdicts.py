"""The verdict REPORT.md gives each claim, pinned in one place (issue 12, item 3).

A run whose verdicts differ from these fails test_verdicts (the committed
results/REPORT.md) and test_reproduce (a fresh quick run): a changed verdict must be
explained in the commit that changes this table.  The quick and the full run agree
on every verdict (checked when the table was written)."""
from __future__ import annotations

import re

AGREED, DISAGREED = "agreed", "disagreed"

EXPECTED_VERDICTS = {
    "P1": AGREED, "P2": AGREED, "P3": AGREED,
    "N1": AGREED,                       # RK4 h = 0.01 within 4e-5 of the FMU at the Fig. 17 pair
    "A-2a": AGREED, "A-2a-stick": DISAGREED, "A-2b": AGREED, "A-2b-stick": DISAGREED,
    "B1": AGREED, "B-5a-trend": AGREED, "B-5a-B": AGREED, "B-5a-C": AGREED,
    "B-5b-trend": AGREED, "B-5b-B": AGREED, "B-5b-C": AGREED,
    "K0": AGREED, "E1": AGREED,
    "M1a": AGREED, "M1b": DISAGREED, "M1c": AGREED, "M1d": AGREED, "M1e": AGREED, "M1f": AGREED,
    "M1g": AGREED,
    "M2a": AGREED, "M2b": AGREED, "M2c": AGREED, "M2d": AGREED, "M2e": AGREED, "M2f": AGREED,
    "K1": AGREED, "K2": AGREED, "K3": DISAGREED,
    "S1": AGREED, "S2": AGREED, "S3": AGREED, "S4": AGREED, "S5": AGREED, "S6": AGREED,
    "S7": AGREED, "S8": AGREED, "S9": AGREED, "S10": AGREED, "S11": AGREED, "S12": AGREED,
    "S13": AGREED, "S14": DISAGREED, "S15": DISAGREED,
    "K4": DISAGREED,
}

_ROW = re.compile(r"^\| (?P<id>[^|]+?) \|.*\| \*\*(?P<verdict>agreed|disagreed)\*\* \|")


def report_verdicts(text: str) -> dict[str, str]:
    """Claim id -> verdict of every claim row of a REPORT.md, in table order."""
    out = {}
    for line in text.splitlines():
        m = _ROW.match(line)
        if m:
            assert m["id"] not in out, f"claim {m['id']} appears twice"
            out[m["id"]] = m["verdict"]
    return out


def summary_counts(text: str) -> tuple[int, int, int]:
    m = re.search(r"\*\*Summary: (\d+) claims, (\d+) agreed, (\d+) disagreed\.\*\*", text)
    assert m, "REPORT.md has no summary line"
    return tuple(int(g) for g in m.groups())
