"""The paper's parameter points: the lines of Figs. 2 and 5, the time-history cases,
the k-scans and the Fig. 16 family (Fang & Xu 2012, Sects. 4-6)."""
from __future__ import annotations

import numpy as np

from ...parameters import PAPER, Dimensional, Dimensionless

# The paper's parameter points.  Lines: (name, k, which phase varies, the fixed phases).
LINES = {
    "fig02a": dict(k=0.25, vary="phi10", fixed={"phi20": 0.0, "phi30": 3.0}),
    "fig02b": dict(k=0.25, vary="phi30", fixed={"phi10": 2.0, "phi20": 0.0}),
    "fig05a": dict(k=0.75, vary="phi10", fixed={"phi20": 0.0, "phi30": 3.0}),
    "fig05b": dict(k=0.75, vary="phi30", fixed={"phi10": 2.0, "phi20": 0.0}),
}
# Time-history cases: name -> (k, (phi10, phi20, phi30)); the figures that show them.
CASES = {
    "ex1": (0.25, (1.0, 0.0, 3.0)),        # Fig. 3
    "ex2": (0.25, (2.0, 0.0, 4.0)),        # Fig. 4
    "m1_k25": (0.25, (2.95, 0.0, 3.0)),    # Figs. 6, 8(a)
    "m1_k75": (0.75, (2.95, 0.0, 3.0)),    # Figs. 7, 8(b)
    "fig09": (0.25, (1.95, 0.0, 2.0)),
    "fig10": (0.25, (1.0, 0.0, 1.0)),
    "m2_k25": (0.25, (0.0, 0.0, 3.0)),     # Figs. 11, 13(a)
    "m2_k75": (0.75, (0.0, 0.0, 3.0)),     # Figs. 12, 13(b)
    "fig14": (0.25, (2.5, 0.0, 2.5)),
    "fig15": (0.75, (2.5, 0.0, 2.5)),
    "uncontrolled": (0.25, (0.0, 0.0, 0.0)),   # Figs. 17(a), 18(a)
    "optimal": (0.25, (0.0, 0.0, 3.1)),        # Figs. 17(b), 18(b)
    "uncontrolled_dphi20": (0.25, (0.0, 0.1, 0.0)),   # Fig. 18(a) with a small phase error (claim S10)
}
# Points whose V_s is rerun with all three phases shifted by the same angles (claim R1).
PHASE_SHIFT_POINTS = ((0.25, (0.0, 0.0, 3.1)), (0.75, (0.0, 0.0, 3.0)), (0.25, (1.0, 0.0, 3.0)))
PHASE_SHIFTS = (0.7, 2.0)
# k-scans at fixed phases (Results (1), (2)).
KSCAN_POINTS = {"m2": (0.0, 0.0, 3.0), "opt": (0.0, 0.0, 3.1), "m1": (2.95, 0.0, 3.0), "fig14": (2.5, 0.0, 2.5)}
PHI30_FAMILY = 3.1


def params_of(k, phi, eps=PAPER.eps, beta=PAPER.beta, Omega=PAPER.Omega) -> Dimensionless:
    return Dimensionless(eps=eps, beta=beta, Omega=Omega, k=k, phi=tuple(float(p) for p in phi))


def fminus08() -> tuple[float, float]:
    """eps, beta if f- = 0.8 as Sect. 6 says (k = 0.25 kept: f+ = 0.2), L by eq. (25), g = 10."""
    d = Dimensional(f_minus=0.8, f_plus=0.2).to_dimensionless()
    return d.eps, d.beta


def mask_runs(mask) -> list[tuple[int, int]]:
    """(first, last) index of every run of True in mask (where a claim or a figure
    marks a region along a line)."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask, bool).astype(int), [0]]))
    return [(int(j), int(k) - 1) for j, k in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))]
