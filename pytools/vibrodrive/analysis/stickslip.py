"""Stick-slip analysis of a simulated steady orbit (SPEC §6, paper Sect. 5).

The pure functions work on a DataFrame as `simulate` returns it, with the columns
time, eta[1], eta[2] and per module i `module[i].mode`, `.time_stuck`, `.switches`
(and `.x` for one corner case).  Samples alone cannot say where inside a sampling
interval a module came to rest; the FMU's cumulative `time_stuck` (exact) and
`switches` (exact count) can: an interval with one switch into Stuck ends stuck for
exactly its increase of time_stuck, so every boundary is located exactly whenever
a sampling interval holds at most one switch.  Intervals with several switches
are resolved approximately and reported (`exact = False`).

Thresholds (chosen here; SPEC leaves them open): STICK_MIN and PHASE_NEAR are the
shared rules of `vibrodrive.rules` (a module sticks when stuck > 1 % of the window;
"phi10 ~ phi30" is |sin((phi10 - phi30)/2)| < 0.5, "|phi10 - phi30| ~ pi" the same with
cos), and here
- eta_1 and eta_2 are *in phase* when their correlation over the window is
  >= IN_PHASE = 0.5 and *anti-phase* when <= ANTI_PHASE = -0.5.  corr(eta1, eta2) =
  (|y1|^2 - |y20|^2) / (|y1|^2 + |y20|^2) for sinusoidal modes, so +-0.5 means one
  mode's amplitude is sqrt(3) times the other's: a clear dominance of the first
  mode (mechanism 2, eq. (60)) or of the second (mechanism 1, eq. (56)); a flat eta
  (no spring deflection, e.g. equal phases) has no correlation (NaN, "mixed").
The functions follow the chain length of the frame; the mechanisms (and the averaging)
are the paper's, defined for three modules.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..fmu.simulation import sample_window
from ..parameters import Dimensionless
from ..rules import PHASE_NEAR, STICK_MIN, averaging_window, correlation, phases_equal, phases_opposite, sticks
from ..theory.averaging import solve

IN_PHASE, ANTI_PHASE = 0.5, -0.5
LETTER = {-1: "B", 0: "S", 1: "F"}
LABELS = ("none", "mechanism 1", "mechanism 2", "averaging invalid", "other stick-slip")


def window_outputs(n_modules: int = 3) -> list[str]:
    """FMU outputs the analysis needs."""
    cols = ["X", "V"] + [f"eta[{j}]" for j in range(1, n_modules)]
    for f in ("x", "v", "mode", "time_stuck", "switches"):
        cols += [f"module[{i}].{f}" for i in range(1, n_modules + 1)]
    return cols


def _cols(frame: pd.DataFrame, i: int):
    t = frame["time"].to_numpy(float)
    mode = frame[f"module[{i}].mode"].to_numpy().astype(int)
    ts = frame[f"module[{i}].time_stuck"].to_numpy(float)
    sw = np.rint(frame[f"module[{i}].switches"].to_numpy(float)).astype(int)
    return t, mode, ts, sw


def stick_intervals(frame: pd.DataFrame, module: int) -> tuple[list[tuple[float, float]], bool]:
    """Sticking intervals (start, end) of module (1-based) over the frame's time span,
    clipped to it, and whether every boundary was located exactly."""
    t, mode, ts, sw = _cols(frame, module)
    out, exact = [], True
    start = t[0] if mode[0] == 0 else None
    for j in range(len(t) - 1):
        ta, tb, ma, mb, n = t[j], t[j + 1], mode[j], mode[j + 1], sw[j + 1] - sw[j]
        ds = min(max(ts[j + 1] - ts[j], 0.0), tb - ta)
        if n == 0:
            continue
        if n > 1:
            exact = False
        if ma == 0 and mb == 0:          # left and came back (n >= 2): gap placed mid-interval
            out.append((start, ta + ds / 2))
            start = tb - ds / 2
        elif ma == 0:                    # left rest: stuck for the first ds of the interval
            out.append((start, ta + ds))
            start = None
        elif mb == 0:                    # came to rest: stuck for the last ds
            start = tb - ds
        elif ds > 0:                     # a whole stick episode inside one interval
            mid = (ta + tb) / 2
            out.append((mid - ds / 2, mid + ds / 2))
    if start is not None:
        out.append((start, t[-1]))
    return [(float(a), float(b)) for a, b in out if b > a], exact


def stuck_fraction_per_period(frame: pd.DataFrame, module: int, t0: float, period: float,
                              periods: int) -> np.ndarray:
    """Share of each period [t0 + j T, t0 + (j+1) T) that the module spent stuck (exact:
    differences of the cumulative time_stuck, interpolated only if a boundary is no sample)."""
    t, _, ts, _ = _cols(frame, module)
    edges = t0 + period * np.arange(periods + 1)
    return np.diff(np.interp(edges, t, ts)) / period


def _segment_modes(t, mode, ts, sw, x, j) -> list[int]:
    """Modes entered during sampling interval j (after mode[j]), in order."""
    ma, mb, n = mode[j], mode[j + 1], sw[j + 1] - sw[j]
    if n == 0:
        return []
    if n == 1:
        return [mb]
    if n == 2 and ma != mb:              # the one mode in between is the third one
        return [({-1, 0, 1} - {ma, mb}).pop(), mb]
    if n == 2:                           # out and back: stuck if time was spent stuck,
        if ma != 0:                      # else a direct reversal; from rest, the direction
            return [0 if ts[j + 1] > ts[j] else -ma, mb]   # of the slide is that of dx
        return [1 if x[j + 1] > x[j] else -1, mb]
    return [99, mb]                      # unresolvable (3+ switches): shown as '?'


def switching_pattern(frame: pd.DataFrame, module: int, t_start: float, t_end: float) -> str:
    """Modes visited by the module in [t_start, t_end], e.g. "F S F B", with repeats
    merged and, as the orbit is periodic, a last mode equal to the first dropped."""
    t, mode, ts, sw = _cols(frame, module)
    x = frame[f"module[{module}].x"].to_numpy(float) if f"module[{module}].x" in frame else t * 0
    j0 = int(np.searchsorted(t, t_start - 1e-9 * max(1.0, abs(t_start))))
    j1 = int(np.searchsorted(t, t_end + 1e-9 * max(1.0, abs(t_end)), side="right")) - 1
    seq = [mode[j0]]
    for j in range(j0, j1):
        for m in _segment_modes(t, mode, ts, sw, x, j):
            if m != seq[-1]:
                seq.append(m)
    if len(seq) > 1 and seq[-1] == seq[0]:
        seq.pop()
    return " ".join(LETTER.get(m, "?") for m in seq)


def eta_correlation(frame: pd.DataFrame) -> float:
    """Pearson correlation of eta_1 and eta_2 over the frame: +1 in phase, -1 anti-phase,
    NaN when either is flat."""
    return correlation(frame["eta[1]"].to_numpy(float), frame["eta[2]"].to_numpy(float))


def phase_relation(corr: float) -> str:
    """in-phase / anti-phase / mixed (also for no correlation, NaN)."""
    return "in-phase" if corr >= IN_PHASE else "anti-phase" if corr <= ANTI_PHASE else "mixed"


def classify(stuck_fraction, eta_corr: float, phi, averaging=None) -> tuple[str, str]:
    """Which mechanism explains an averaging/simulation discrepancy: (label, reason).

    Order: no averaging solution -> "averaging invalid"; sticking with the signature of
    mechanism 1 (only modules 1/3 stick, eta anti-phase, phi10 ~ phi30) or 2 (only
    module 2 sticks, eta in phase, |phi10 - phi30| ~ pi) -> that mechanism, even where
    conditions (21) fail too (the stick is what the averaging cannot represent); other
    sticking -> "other stick-slip"; no sticking -> "averaging invalid" if (21) fails,
    else "none".  eta_corr may be None when nothing sticks (it is not needed then)."""
    stuck = [i + 1 for i, s in enumerate(stuck_fraction) if sticks(s)]
    if averaging is not None and (averaging.diverged or not averaging.stable_solutions()):
        return "averaging invalid", averaging.message or "no stable averaging solution"
    if stuck:
        rel = "unknown" if eta_corr is None else phase_relation(eta_corr)
        what = f"modules {stuck} stick, eta {rel}" + ("" if eta_corr is None else f" (corr {eta_corr:+.2f})")
        if set(stuck) <= {1, 3} and rel == "anti-phase" and phases_equal(phi[0], phi[2]):
            return "mechanism 1", what + ", phi10 ~ phi30"
        if stuck == [2] and rel == "in-phase" and phases_opposite(phi[0], phi[2]):
            return "mechanism 2", what + ", |phi10 - phi30| ~ pi"
        return "other stick-slip", what
    if averaging is not None and not averaging.valid:
        return "averaging invalid", averaging.message
    return "none", "no module sticks and conditions (21) hold"


@dataclass
class StickSlipReport:
    """What the modules did over the steady window [t0, t1] of `periods` periods."""

    params: Dimensionless
    t0: float
    t1: float
    periods: int
    V: float                      # drift of X over the window
    intervals: tuple              # per module: list of (start, end)
    stuck_fraction: tuple         # per module, whole window
    stuck_per_period: tuple       # per module: array over the periods
    patterns: tuple               # per module: pattern of the last period, "F S F B"
    pattern_repeats: tuple        # per module: the same pattern in every period
    eta_corr: float
    exact: bool                   # every stick boundary located exactly
    mechanism: str = "none"
    reason: str = ""
    frame: pd.DataFrame | None = field(default=None, repr=False)

    @property
    def sticking(self) -> tuple:
        """1-based numbers of the modules stuck more than STICK_MIN of the window."""
        return tuple(i + 1 for i, s in enumerate(self.stuck_fraction) if sticks(s))

    @property
    def eta_relation(self) -> str:
        return phase_relation(self.eta_corr)

    def to_dict(self) -> dict:
        return {"params": {"eps": self.params.eps, "beta": self.params.beta,
                           "Omega": self.params.Omega, "k": self.params.k,
                           "phi": list(self.params.phi)},
                "t0": self.t0, "t1": self.t1, "periods": self.periods, "V": self.V,
                "intervals": [[list(iv) for iv in m] for m in self.intervals],
                "stuck_fraction": list(self.stuck_fraction),
                "stuck_per_period": [a.tolist() for a in self.stuck_per_period],
                "patterns": list(self.patterns), "pattern_repeats": list(self.pattern_repeats),
                "sticking": list(self.sticking), "eta_corr": self.eta_corr,
                "eta_relation": self.eta_relation, "exact": self.exact,
                "mechanism": self.mechanism, "reason": self.reason}


def analyse_frame(frame: pd.DataFrame, params: Dimensionless, t0: float, periods: int,
                  averaging=None) -> StickSlipReport:
    """The report for a frame covering [t0, t0 + periods * period] (samples at the
    period boundaries make the per-period fractions exact)."""
    T = params.period
    t1 = t0 + periods * T
    w = frame[(frame["time"] >= t0 - 1e-9 * t1) & (frame["time"] <= t1 + 1e-9 * t1)]
    ivs, pers, pats, reps, exact = [], [], [], [], True
    for i in range(1, params.n_modules + 1):
        iv, ex = stick_intervals(w, i)
        ivs.append(iv)
        exact &= ex
        pers.append(stuck_fraction_per_period(w, i, t0, T, periods))
        per_pat = [switching_pattern(w, i, t0 + j * T, t0 + (j + 1) * T) for j in range(periods)]
        pats.append(per_pat[-1])
        reps.append(len(set(per_pat)) == 1)
    stuck = tuple(float(p.mean()) for p in pers)
    X = np.interp([t0, t1], w["time"], w["X"])
    # eta[2] exists from three modules on (and only the three-module mechanisms need corr)
    corr = eta_correlation(w) if params.n_modules >= 3 else math.nan
    if params.n_modules == 3:
        label, reason = classify(stuck, corr, params.phi, averaging)
    else:
        label, reason = "none", "the mechanisms of Sect. 5 are defined for the three-module chain"
    return StickSlipReport(params, t0, t1, periods, float((X[1] - X[0]) / (t1 - t0)), tuple(ivs),
                           stuck, tuple(pers), tuple(pats), tuple(reps), corr, exact, label, reason, w)


def analyse(params: Dimensionless, t_settle: float = 1500.0, periods: int = 20, fmu=None,
            samples_per_period: int = 128, averaging=None, tolerance: float = 1e-8) -> StickSlipReport:
    """Simulate the steady window (the same window as `steady_state`) at
    samples_per_period samples a period and analyse it.  averaging: an
    AveragingResult for the classifier; solved here (a few ms) when None (three
    modules only)."""
    t0, _, _ = averaging_window(params.period, t_settle, periods)
    frame = sample_window(params, t_settle, periods, samples_per_period, window_outputs(params.n_modules),
                          tolerance, fmu)
    if averaging is None and params.n_modules == 3:
        averaging = solve(params.eps, params.beta, params.Omega, params.k, params.phi)
    return analyse_frame(frame, params, t0, periods, averaging)
