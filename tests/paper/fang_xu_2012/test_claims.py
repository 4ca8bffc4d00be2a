"""The claims registry and its rules (one rule per kind of claim), and the verdicts of the
committed results/REPORT.md (the full `make reproduce` run), pinned by claim id."""
from pathlib import Path

import numpy as np
import pytest
from report_table import verdicts

from vibrodrive.paper.fang_xu_2012 import claims as C

REPORT = Path(__file__).resolve().parents[3] / "results" / "REPORT.md"
# The verdicts of results/REPORT.md as committed, by claim id: regenerating results/ with
# code or rules that change a verdict fails here until the pin is updated on purpose.
FULL_VERDICTS = {
    "T1": "disagreed", "T2": "agreed", "T3": "disagreed", "R1": "agreed", "P1": "disagreed",
    "P2": "agreed", "P3": "disagreed", "N1": "agreed", "A-2a": "agreed", "A-2b": "agreed",
    "A-2a-stick": "disagreed", "A-2b-stick": "disagreed", "A-diag": "agreed", "B1": "agreed", "B-5a-trend": "agreed",
    "B-5b-trend": "agreed", "B-5a-B": "disagreed", "B-5b-B": "disagreed", "B-5a-C": "disagreed", "B-5b-C": "disagreed",
    "B-5a-rest": "disagreed", "B-5b-rest": "disagreed", "K0": "agreed", "E1": "agreed", "M1a": "agreed",
    "M1h": "disagreed", "M1b": "disagreed", "M1c": "agreed", "M1d": "agreed", "M1e": "agreed",
    "M1f": "agreed", "M1g": "agreed", "M2a": "agreed", "M2b": "agreed", "M2c": "agreed",
    "M2d": "disagreed", "M2e": "agreed", "M2f": "agreed", "K1": "disagreed", "K2": "agreed",
    "K3": "disagreed", "S1": "agreed", "S2": "agreed", "S3": "agreed", "S4": "agreed",
    "S4b": "disagreed", "S5": "agreed", "S6": "agreed", "S7": "disagreed", "S8": "agreed",
    "S9": "agreed", "S10": "agreed", "S11": "agreed", "S12": "agreed", "S13": "agreed",
    "S13b": "agreed", "S14": "disagreed", "S15": "disagreed", "K4": "disagreed",
}


def test_every_claim_is_registered_once_with_a_kind_that_has_a_rule():
    assert len(C.REGISTRY) == len({s.id for s in C.REGISTRY.values()})
    assert {s.kind for s in C.REGISTRY.values()} <= set(C.RULES)
    assert all(s.words and s.where for s in C.REGISTRY.values())


def test_registry_refuses_duplicates_and_unknown_kinds():
    with pytest.raises(ValueError, match="registered twice"):
        C.claim("P1", "x", "y", "quoted")(lambda run: ("", True, ""))
    with pytest.raises(ValueError, match="unknown kind"):
        C.claim("Z9", "x", "y", "vibes")


def test_quoted_rule_rounds_to_the_quoted_digits():
    assert C.rounds(0.10792, "0.107") == "0.108"
    assert C.quoted("V_s", 0.10792, "0.107") == (False, "V_s = 0.10792 rounds to 0.108, not 0.107")
    assert C.quoted("V_s", 0.44913, "0.45")[0]
    assert C.rounds(0.685, "0.68") == "0.69"          # half up, on the decimal value
    assert C.quoted("w", 17.3205, "17.32")[0] and C.quoted("w", 10.0, "10")[0]


def test_trend_rule_is_monotonicity_with_a_resolution():
    k = np.array([0.1, 0.2, 0.3, 0.4])
    assert C.monotone(k, [0.0, 0.0, 0.2, 0.3], +1, 0.01)[0]
    ok, why = C.monotone(k, [0.0, 0.3, 0.2, 0.3], +1, 0.01)      # a threshold, then a fall
    assert not ok and "falls by 0.1 from k = 0.2 to 0.3" in why
    assert C.monotone(k, [0.3, 0.2, 0.205, 0.0], -1, 0.01)[0]   # a step within the resolution


def test_cause_much_and_same_rules():
    ok, share, n = C.cause([True, True, True, True, False], [True, True, True, False, True])
    assert (ok, share, n) == (False, 0.75, 4)
    assert C.cause([True] * 5, [True] * 4 + [False])[0]         # 80 % is enough
    assert not C.cause([False, False], [True, True])[0]           # no effect, nothing explained
    assert C.much_smaller(0.09, 1.0) and not C.much_smaller(0.2, 1.0)
    assert C.much_larger(44.0, 1.0) and not C.much_larger(9.0, 1.0)
    assert C.same(0.449132, 0.449133) and not C.same(0.449, 0.452)


def test_the_committed_report_has_every_registered_claim():
    found = verdicts(REPORT.read_text())
    assert list(found) == list(C.REGISTRY)


@pytest.mark.parametrize("cid", list(C.REGISTRY))
def test_committed_verdict(cid):
    assert verdicts(REPORT.read_text())[cid] == FULL_VERDICTS[cid]
