"""REPORT.md's verdicts pinned by claim id (issue 12, item 3); see tests/verdicts.py."""
from pathlib import Path

import pytest

from verdicts import DISAGREED, EXPECTED_VERDICTS, report_verdicts, summary_counts

REPORT = Path(__file__).resolve().parents[3] / "results" / "REPORT.md"


def test_committed_report_verdicts_are_the_pinned_ones():
    text = REPORT.read_text()
    got = report_verdicts(text)
    assert list(got) == list(EXPECTED_VERDICTS)             # every claim, in the report's order
    changed = {c: (EXPECTED_VERDICTS[c], v) for c, v in got.items() if v != EXPECTED_VERDICTS[c]}
    assert not changed, f"verdicts changed (expected, found): {changed}"
    n, agreed, disagreed = summary_counts(text)
    assert (n, agreed, disagreed) == (len(got), sum(v != DISAGREED for v in got.values()),
                                      sum(v == DISAGREED for v in got.values()))
    # the "Disagreed:" line lists exactly the disagreed claims
    line = next(x for x in text.splitlines() if x.startswith("Disagreed: "))
    listed = [part.split(" (")[0] for part in line[len("Disagreed: "):].rstrip(".").split("; ")]
    assert listed == [c for c, v in got.items() if v == DISAGREED]


def test_parser_sees_a_flipped_verdict():
    text = REPORT.read_text()
    row = next(x for x in text.splitlines() if x.startswith("| N1 |"))
    flipped = text.replace(row, row.replace("**agreed**", "**disagreed**"))
    assert report_verdicts(flipped)["N1"] == DISAGREED
    with pytest.raises(AssertionError):
        report_verdicts(text + "\n" + row + "\n")
