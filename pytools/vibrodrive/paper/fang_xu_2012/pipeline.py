"""Regenerate every figure of the paper's Sects. 4-6 and results/REPORT.md.

    python -m vibrodrive.paper.fang_xu_2012            # full grids (make reproduce, ~75 s on 2 cores)
    python -m vibrodrive.paper.fang_xu_2012 --quick    # coarse grids, short windows (< 1 min)
    python -m vibrodrive.paper.fang_xu_2012 --out DIR  # write DIR/figures, DIR/sweeps, DIR/REPORT.md

Pipeline: (1) one FMU sweep (`vibrodrive.sweep.run_sweep`) holding every V_s point of
Figs. 2, 5, 16 and the k-scans behind Results (1)/(2), split afterwards into one Parquet
file per figure; each V_s is the stable periodic orbit found by shooting where the run
from rest is seen to approach it, settled from rest otherwise (`sweep.steady_point`,
Config.method; the `method` and `fallback` columns say which, per point); (2) the averaging curves along the same lines (`theory.averaging.solve_line`);
(3) sampled steady windows of the FMU for the time-history figures 3, 4, 6-15, 17, 18;
(4) the paper's own method, fixed-step RK4 with h = 0.01 (`rk4.py`), against the FMU;
(5) the figures (`figures`); (6) the claims (`claims`), evaluated from the numbers above,
into REPORT.md (`report`).
The FMU (exact event-driven solution) is the numerical reference throughout.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ...fmu.simulation import sample_window, steady_state
from ...parameters import N_MODULES, PAPER, Dimensionless
from ...rules import averaging_window, correlation
from ...sweep import METHODS, grid, run_sweep, steady_point
from ...theory.averaging import eta_from_averaging, solve, solve_line
from . import claims, figures, report
from .cases import CASES, KSCAN_POINTS, LINES, PHASE_SHIFT_POINTS, PHASE_SHIFTS, PHI30_FAMILY, fminus08, params_of
from .rk4 import steady_state_rk4

TWO_PI = 2 * math.pi


@dataclass(frozen=True)
class Config:
    """Grid sizes and run lengths; FULL and QUICK below."""

    name: str
    n_line: int                 # points along phi in Figs. 2 and 5
    k_family: tuple             # k values of Fig. 16 and of the k-scans
    n_family: int               # points along phi10 in Fig. 16
    n_diag: int                 # points along phi10 = phi30 (Result 2 check)
    t_settle: float             # FMU settling time before the V_s window
    periods: int                # V_s / history window length in periods
    samples_per_period: int     # sampling of the history windows
    rk4_t_settle: float
    rk4_periods: int
    n_rk4_line: int             # RK4 points along the Fig. 2(a) line
    rk4_h_study: tuple          # extra step sizes for the Fig. 17 pair (convergence)
    workers: int | None = None
    # V_s of the sweeps, the Fig. 17 pair and the phase shifts: "shooting" (the orbit where
    # steady_point trusts it) or "settling".  The time histories are from-rest windows
    # and RK4 is compared window to window: both settle whatever this says.
    method: str = "shooting"


FULL = Config("full", n_line=181, k_family=tuple(np.round(np.arange(0.05, 0.951, 0.05), 2)),
              n_family=121, n_diag=61, t_settle=1500.0, periods=20, samples_per_period=128,
              rk4_t_settle=1500.0, rk4_periods=20, n_rk4_line=61, rk4_h_study=(0.02, 0.005))
QUICK = Config("quick", n_line=37, k_family=(0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95),
               n_family=37, n_diag=19, t_settle=1500.0, periods=10, samples_per_period=96,
               rk4_t_settle=800.0, rk4_periods=10, n_rk4_line=13, rk4_h_study=())

WINDOW_OUTPUTS = (["X", "V", "eta[1]", "eta[2]", "W_actuator", "W_friction"]
                  + [f"module[{i}].{f}" for f in ("x", "v", "mode", "F", "time_stuck", "switches")
                     for i in range(1, N_MODULES + 1)])


class Progress:
    """Prints what is being done and how long it took."""

    def __init__(self):
        self.start = time.perf_counter()
        self.times: dict[str, float] = {}

    def step(self, what: str):
        outer = self

        class _Step:
            def __enter__(self):
                self.t = time.perf_counter()
                print(f"[{time.perf_counter() - outer.start:6.1f}s] {what} ...", flush=True)
                return self

            def __exit__(self, *exc):
                dt = time.perf_counter() - self.t
                outer.times[what] = dt
                if exc[0] is None:
                    print(f"[{time.perf_counter() - outer.start:6.1f}s]   done in {dt:.1f}s", flush=True)

        return _Step()

    @property
    def total(self) -> float:
        return time.perf_counter() - self.start


# ---------------------------------------------------------------- (1) FMU sweeps

def sweep_table(cfg: Config) -> pd.DataFrame:
    """Every V_s point of the run in one table, column `set` naming the figure it is for.
    One run_sweep call for all of them: the worker processes start once."""
    common = {"t_settle": cfg.t_settle, "periods": float(cfg.periods)}
    phis = np.linspace(0.0, TWO_PI, cfg.n_line)
    parts = []
    for name, line in LINES.items():
        t = grid({**line["fixed"], "k": line["k"], **common}, {line["vary"]: phis})
        parts.append(t.assign(set=name))
    fam = grid({"phi20": 0.0, "phi30": PHI30_FAMILY, **common},
               {"k": list(cfg.k_family), "phi10": np.linspace(0.0, TWO_PI, cfg.n_family)})
    parts.append(fam.assign(set="fig16"))
    for tag, (p1, p2, p3) in KSCAN_POINTS.items():
        t = grid({"phi10": p1, "phi20": p2, "phi30": p3, **common}, {"k": list(cfg.k_family)})
        parts.append(t.assign(set=f"kscan_{tag}"))
    # phi10 = phi30 = s: where mechanism 1 lives (Result (2) beyond the single Fig. 14/15 point)
    s = np.linspace(0.0, TWO_PI, cfg.n_diag)
    for k in (0.25, 0.75):
        t = grid({"phi20": 0.0, "k": k, **common}, {"phi10": s})
        t["phi30"] = t["phi10"]
        parts.append(t.assign(set=f"diag_k{int(round(k * 100))}"))
    eps8, beta8 = fminus08()
    # Fig. 16 as printed, f- = 0.8 (claim S15), on every other k and half the phases
    fam8 = grid({"phi20": 0.0, "phi30": PHI30_FAMILY, "eps": eps8, "beta": beta8, **common},
                {"k": list(cfg.k_family[::2]), "phi10": np.linspace(0.0, TWO_PI, cfg.n_family // 2 + 1)})
    parts.append(fam8.assign(set="fig16_fminus08"))
    for phi in (CASES["uncontrolled"][1], CASES["optimal"][1]):
        parts.append(grid({"phi10": phi[0], "phi20": phi[1], "phi30": phi[2], "k": 0.25,
                           "eps": eps8, "beta": beta8, **common}, {}).assign(set="fminus08"))
    return pd.concat(parts, ignore_index=True)


def run_sweeps(cfg: Config, sweeps_dir: Path) -> dict[str, pd.DataFrame]:
    table = sweep_table(cfg)
    sets = table.pop("set").to_numpy()
    print(f"    {len(table)} points, {cfg.workers or os.cpu_count()} worker processes", flush=True)
    # A run that is interrupted keeps its finished points here and the next run
    # resumes from them; a run that completes removes it, so a later run never
    # reuses results of older Python code (the cache is keyed by the FMU only).
    resume = sweeps_dir / f".{cfg.name}-sweep-in-progress.parquet"
    res = run_sweep(table, out=resume, executor="processes", workers=cfg.workers, method=cfg.method)
    resume.unlink(missing_ok=True)
    res["set"] = sets
    bad = res["error"].notna().sum()
    if cfg.method == "shooting":
        print(f"    {int((res['method'] == 'shooting').sum())} points by shooting, "
              f"{int(res['fallback'].notna().sum())} settled instead", flush=True)
    if bad:
        print(f"    WARNING: {bad} points failed, e.g. {res.loc[res['error'].notna(), 'error'].iloc[0]}")
    sweeps_dir.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, frame in res.groupby("set", sort=False):
        frame = frame.drop(columns="set").reset_index(drop=True)
        frame.to_parquet(sweeps_dir / f"{name}.parquet")
        out[name] = frame
    return out


# ---------------------------------------------------------------- (2) averaging

@dataclass
class AveragingLine:
    x: np.ndarray                  # the varied phase
    results: list                  # AveragingResult per point

    def branches(self):
        """(x, V, stable) of every solution, flattened, for plotting."""
        rows = [(x, s.V, s.stable) for x, r in zip(self.x, self.results) for s in r.solutions]
        return np.array(rows, dtype=float).reshape(-1, 3)

    def nearest(self, V_ref) -> np.ndarray:
        """Per point: the stable solution's V nearest to V_ref (NaN if none is stable)."""
        best = [r.nearest_stable(v) for r, v in zip(self.results, V_ref)]
        return np.array([np.nan if b is None else b.V for b in best])


def averaging_lines(n_fine: int) -> dict[str, AveragingLine]:
    """Averaging along the lines of Figs. 2 and 5 (finer than the dots: it is cheap)."""
    x = np.linspace(0.0, TWO_PI, n_fine)
    out = {}
    for name, line in LINES.items():
        phi = np.zeros((n_fine, 3))
        for key, val in line["fixed"].items():
            phi[:, int(key[3]) - 1] = val
        phi[:, int(line["vary"][3]) - 1] = x
        out[name] = AveragingLine(x, solve_line(PAPER.eps, PAPER.beta, PAPER.Omega, line["k"], phi))
    return out


def averaging_at(lines: dict[str, AveragingLine], sweeps: dict[str, pd.DataFrame]) -> dict[str, np.ndarray]:
    """Averaging V at the sweep points of each line: the stable solution nearest the FMU V."""
    out = {}
    for name, line in LINES.items():
        df = sweeps[name]
        phi = np.zeros((len(df), 3))
        for j in range(3):
            phi[:, j] = df[f"phi{j + 1}0"]
        res = AveragingLine(df[line["vary"]].to_numpy(), solve_line(PAPER.eps, PAPER.beta, PAPER.Omega,
                                                                    line["k"], phi))
        out[name] = res.nearest(df["V"].to_numpy())
    return out


# ---------------------------------------------------------------- (3) time histories

@dataclass
class Window:
    """A sampled steady window of the FMU: [t0, t0 + periods T] after settling."""

    name: str
    params: Dimensionless
    t0: float
    periods: int
    frame: pd.DataFrame
    averaging: object = None            # AveragingResult at this point
    metrics: dict = field(default_factory=dict)

    @property
    def T(self) -> float:
        return self.params.period

    def col(self, name) -> np.ndarray:
        return self.frame[name].to_numpy(float)


def history_window(params: Dimensionless, t_settle: float, periods: int, samples_per_period: int,
                   name: str = "") -> Window:
    """The steady window of `steady_state`, sampled `samples_per_period` times a period
    (`fmu.simulation.sample_window`: per-period differences of the FMU's cumulative
    time_stuck and W_actuator are exact)."""
    t0, _, _ = averaging_window(params.period, t_settle, periods)
    frame = sample_window(params, t_settle, periods, samples_per_period, WINDOW_OUTPUTS)
    return Window(name, params, float(t0), periods, frame)


def window_metrics(w: Window) -> dict:
    """Numbers the claims need, from one window (exact where the FMU counts it)."""
    f, T, spp = w.frame, w.T, (len(w.frame) - 1) // w.periods
    span = f["time"].iloc[-1] - f["time"].iloc[0]
    m = {"V_s": float((f["X"].iloc[-1] - f["X"].iloc[0]) / span)}
    V = w.col("V")
    m["V_amp_half_pp"] = float((V.max() - V.min()) / 2)
    m["V_amp_pp"] = float(V.max() - V.min())
    eps, k = w.params.eps, w.params.k
    for i in range(1, N_MODULES + 1):
        ts = w.col(f"module[{i}].time_stuck")
        per = np.diff(ts[::spp]) / T                 # stuck share of each period (exact)
        m[f"stuck_{i}"] = float((ts[-1] - ts[0]) / span)
        m[f"stuck_min_period_{i}"] = float(per.min())
        m[f"switches_{i}"] = int(round(w.col(f"module[{i}].switches")[-1] - w.col(f"module[{i}].switches")[0]))
        v = w.col(f"module[{i}].v")
        m[f"v_min_{i}"], m[f"v_max_{i}"] = float(v.min()), float(v.max())
        F = w.col(f"module[{i}].F")
        m[f"F_amp_{i}"] = float(np.abs(F).max())
        m[f"F_in_cone_{i}"] = float(np.mean((F >= -eps) & (F <= eps * k)))
    e1, e2 = w.col("eta[1]"), w.col("eta[2]")
    m["eta_corr"] = correlation(e1, e2)
    m["eta_amp_1"], m["eta_amp_2"] = float(np.abs(e1 - e1.mean()).max()), float(np.abs(e2 - e2.mean()).max())
    v1, v2, v3 = w.col("module[1].v"), w.col("module[2].v"), w.col("module[3].v")
    m["v13_corr"] = correlation(v1, v3)
    m["v12_corr"], m["v23_corr"] = correlation(v1, v2), correlation(v3, v2)
    m["v_spread"] = float(max(np.abs(w.col(f"module[{i}].v") - w.col("module[2].v")).max() for i in (1, 3)))
    m["P_actuator"] = float((w.col("W_actuator")[-1] - w.col("W_actuator")[0]) / span)
    m["P_friction"] = float((w.col("W_friction")[-1] - w.col("W_friction")[0]) / span)
    # amplitudes of the Omega component (the window is a whole number of periods), for the
    # paper's one-harmonic formulas (56), (61), (62), (64)
    t, Om = w.col("time"), w.params.Omega
    m["fund_eta_1"] = _fundamental(t, e1, Om)
    m["fund_eta21"] = _fundamental(t, e2 - e1, Om)
    for i in (1, 2, 3):
        m[f"fund_v{i}_rel"] = _fundamental(t, w.col(f"module[{i}].v") - V, Om)
    for i in range(1, N_MODULES + 1):
        m[f"fund_F_{i}"] = _fundamental(t, w.col(f"module[{i}].F"), Om)
    return m


def _fundamental(t, y, Om) -> float:
    """Amplitude of the cos/sin(Omega t) component of y over whole periods."""
    t, y = t[:-1], y[:-1]          # the last sample repeats the first phase
    return float(abs(2 * np.mean((y - y.mean()) * np.exp(-1j * Om * t))))


def eta_error(w: Window) -> dict:
    """Averaging eta_1, eta_2 (eq. (30)) against the FMU over the window: RMS error / RMS."""
    s = w.averaging.nearest_stable(w.metrics["V_s"]) if w.averaging else None
    if s is None:
        return {"eta_rel_rms_1": float("nan"), "eta_rel_rms_2": float("nan")}
    t = w.col("time")
    a1, a2 = eta_from_averaging(s, w.averaging.params, t)
    out = {"V_averaging": s.V}
    for j, a in ((1, a1), (2, a2)):
        e = w.col(f"eta[{j}]")
        out[f"eta_rel_rms_{j}"] = float(np.sqrt(np.mean((e - a) ** 2) / np.mean((e - e.mean()) ** 2)))
    return out


def histories(cfg: Config) -> dict[str, Window]:
    out = {}
    for name, (k, phi) in CASES.items():
        p = params_of(k, phi)
        w = history_window(p, cfg.t_settle, cfg.periods, cfg.samples_per_period, name)
        w.averaging = solve(p.eps, p.beta, p.Omega, p.k, p.phi)
        w.metrics = window_metrics(w)
        w.metrics.update(eta_error(w))
        out[name] = w
    return out


def checks(cfg: Config) -> dict:
    """Extra numbers some claims need: a fine k scan for the averaging's situations
    (T3), and V_s with every phase shifted by the same angles (R1)."""
    out = {"k_fine": np.round(np.arange(0.01, 1.0001, 0.01 if cfg.name == "full" else 0.03), 2)}
    rows = []
    for k, phi in PHASE_SHIFT_POINTS:
        def one(ph):
            p = params_of(k, ph)
            V = steady_point(p, cfg.t_settle, cfg.periods, cfg.method).V
            best = solve(p.eps, p.beta, p.Omega, p.k, p.phi).nearest_stable(V)
            return tuple(ph), V, None if best is None else best.V
        shifted = [tuple((x + d) % TWO_PI for x in phi) for d in PHASE_SHIFTS]
        rows.append((one(phi), [one(ph) for ph in shifted]))
    out["phase_shift"] = rows
    return out


# ---------------------------------------------------------------- (4) RK4, the paper's method

def rk4_study(cfg: Config, progress: Progress) -> dict:
    """V_s by RK4 h = 0.01 against the FMU (same window) for the Fig. 17 pair and a
    Fig. 2(a) line; for the pair also other h, to show the error's order."""
    pair = [params_of(*CASES["uncontrolled"]), params_of(*CASES["optimal"])]
    x = np.linspace(0.0, TWO_PI, cfg.n_rk4_line)
    line = [params_of(0.25, (p, 0.0, 3.0)) for p in x]
    pts = pair + line
    V_rk4 = steady_state_rk4(pts, cfg.rk4_t_settle, cfg.rk4_periods, h=0.01)
    V_fmu = np.array([steady_state(p, cfg.rk4_t_settle, cfg.rk4_periods).V for p in pts])
    out = {"pair_names": ["uncontrolled", "optimal"], "pair_rk4": V_rk4[:2], "pair_fmu": V_fmu[:2],
           "line_x": x, "line_rk4": V_rk4[2:], "line_fmu": V_fmu[2:], "h_study": {},
           "t_settle": cfg.rk4_t_settle, "periods": cfg.rk4_periods}
    for h in cfg.rk4_h_study:
        with progress.step(f"RK4 h = {h} for the Fig. 17 pair"):
            out["h_study"][h] = steady_state_rk4(pair, cfg.rk4_t_settle, cfg.rk4_periods, h=h)
    return out


# ---------------------------------------------------------------- driver

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vibrodrive.paper.fang_xu_2012", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarse grids and short windows (< 1 min)")
    ap.add_argument("--out", type=Path, default=Path("results"), help="output directory (default results/)")
    ap.add_argument("--workers", type=int, default=None, help="sweep worker processes (default: all cores)")
    ap.add_argument("--method", choices=METHODS, default="shooting",
                    help="V_s of the sweeps: shooting (the periodic orbit where the run from rest is seen to "
                         "approach it, else settling; default) or settling (from rest, as before)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    cfg = Config(**{**cfg.__dict__, "method": args.method, **({"workers": args.workers} if args.workers else {})})
    out = args.out
    fig_dir, sweeps_dir = out / "figures", out / "sweeps"
    fig_dir.mkdir(parents=True, exist_ok=True)

    prog = Progress()
    print(f"vibrodrive.paper.fang_xu_2012 ({cfg.name}) -> {out}/", flush=True)
    with prog.step("FMU sweeps (Figs. 2, 5, 16, k-scans)"):
        sweeps = run_sweeps(cfg, sweeps_dir)
    with prog.step("averaging along the lines of Figs. 2 and 5"):
        avg_lines = averaging_lines(4 * cfg.n_line)
        avg_pts = averaging_at(avg_lines, sweeps)
    with prog.step(f"FMU steady windows of {len(CASES)} cases (Figs. 3, 4, 6-15, 17, 18)"):
        wins = histories(cfg)
    for name, paper in (("uncontrolled", 0.107), ("optimal", 0.45)):
        k, phi = CASES[name]
        r = steady_point(params_of(k, phi), cfg.t_settle, cfg.periods, cfg.method)
        print(f"    Fig. 17 {name}: k = {k}, phi = {phi}: V_s = {r.V:.5f} by {r.method} (paper {paper})", flush=True)
    with prog.step("RK4 h = 0.01 (the paper's method) vs FMU"):
        rk4 = rk4_study(cfg, prog)
    with prog.step("averaging k scan, shifted phases"):
        extra = checks(cfg)
    figs = figures.FIGURES
    made = []
    for fname, (func, what) in figs.items():
        with prog.step(f"{fname}: {what}"):
            func(fig_dir / f"{fname}.png", sweeps=sweeps, avg_lines=avg_lines, wins=wins, rk4=rk4, cfg=cfg,
                 avg_pts=avg_pts)
            made.append(fname)
    with prog.step("claims -> REPORT.md"):
        found = claims.build_claims(sweeps=sweeps, avg_pts=avg_pts, avg_lines=avg_lines, wins=wins,
                                    rk4=rk4, cfg=cfg, checks=extra)
        report.write_report(out / "REPORT.md", found, cfg=cfg, figures=made, timings=prog.times,
                            total=prog.total, fig_dir=fig_dir, wins=wins, sweeps=sweeps)
    n_agree = sum(c.verdict == "agreed" for c in found)
    print(f"{len(made)} figures in {fig_dir}/, {len(found)} claims ({n_agree} agreed, "
          f"{len(found) - n_agree} disagreed) in {out / 'REPORT.md'}; total {prog.total:.1f}s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
