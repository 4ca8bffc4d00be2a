"""Maps of V_s over (phi10, phi30) with phi20 = 0: the FMU through the sweep machinery
(resumable Parquet), the averaging prediction (the sweep's V_averaging), and where
conditions (21) fail.

The phase axes are periodic, so the grid is numpy.linspace(0, 2 pi, n, endpoint=False):
no column is computed twice.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..rules import STICK_MIN
from ..theory.averaging import validity
from ..sweep import PARAMETERS, grid, run_sweep



def phase_axis(n: int) -> np.ndarray:
    return np.linspace(0.0, 2 * math.pi, int(n), endpoint=False)


def map_table(ks, n: int, t_settle: float = PARAMETERS["t_settle"],
              periods: int = int(PARAMETERS["periods"])) -> pd.DataFrame:
    """Points of the maps: k slowest, then phi10, then phi30."""
    phis = phase_axis(n)
    return grid({"phi20": 0.0, "t_settle": t_settle, "periods": periods},
                {"k": np.asarray(ks, float), "phi10": phis, "phi30": phis})


def conditions_21(frame: pd.DataFrame) -> np.ndarray:
    """Boolean per row: the averaging's validity conditions (21) hold."""
    cols = frame[["eps", "beta", "Omega", "k", "phi10", "phi20", "phi30"]].to_numpy(float)
    return np.array([validity((e, b, O, k, (p1, p2, p3)))["conditions_21"]
                     for e, b, O, k, p1, p2, p3 in cols])


def phase_maps(ks=(0.25, 0.75), n: int = 128, out=None, workers: int | None = None,
               executor: str = "processes", quiet: bool = False, **window) -> pd.DataFrame:
    """The sweep's table for every point, plus `conditions_21` and `sticks` (which
    modules stick, as a string like "13" or "")."""
    frame = run_sweep(map_table(ks, n, **window), out=out, executor=executor, workers=workers, quiet=quiet)
    attrs = dict(frame.attrs)
    frame["conditions_21"] = conditions_21(frame)
    stuck = frame[[f"stuck_fraction_{i}" for i in (1, 2, 3)]].to_numpy(float) > STICK_MIN
    frame["sticks"] = ["".join(str(i + 1) for i in np.flatnonzero(row)) for row in stuck]
    frame.attrs.update(attrs)
    return frame


def as_grid(frame: pd.DataFrame, k: float, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi10 axis, phi30 axis and column[i10, i30] at one k."""
    sub = frame[np.isclose(frame["k"], k)]
    p10, p30 = np.unique(sub["phi10"]), np.unique(sub["phi30"])
    table = sub.pivot_table(index="phi10", columns="phi30", values=column, aggfunc="first", dropna=False)
    return p10, p30, table.reindex(index=p10, columns=p30).to_numpy(float)
