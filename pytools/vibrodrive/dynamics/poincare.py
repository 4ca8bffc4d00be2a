"""Stroboscopic Poincare sections (issue 9, item 5).

The relative state sampled once per excitation period, z_n = P^n(z_0), from rest and
from a few other starts, beside the fixed point that shooting finds: the section
shows how the transient approaches the periodic orbit (a focus for a complex pair of
Floquet multipliers, a node for real ones).
"""
from __future__ import annotations

import numpy as np

from .orbits import StroboscopicMap, shoot
from ..parameters import Dimensionless
from ..fmu.simulation import sample

SECTION_OUTPUTS = ["eta[1]", "eta[2]", "module[1].v", "module[2].v", "module[3].v"]


def section_from_rest(params: Dimensionless, n_periods: int = 400, fmu=None) -> np.ndarray:
    """z_n for n = 0..n_periods from the paper's start (all at rest): (n_periods + 1, 5)."""
    times = np.arange(n_periods + 1) * params.period
    return sample(params, times, SECTION_OUTPUTS, fmu=fmu)[SECTION_OUTPUTS].to_numpy()


def section_from(params: Dimensionless, z0, n_periods: int = 400, fmu=None) -> np.ndarray:
    pmap = StroboscopicMap(params, 1, 1e-8, fmu)
    out = [np.asarray(z0, float)]
    for _ in range(n_periods):
        out.append(pmap(out[-1]).z)
    return np.array(out)
