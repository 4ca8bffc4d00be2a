"""The design study of issue 10 ("Beyond the paper") into results/BEYOND.md.

    python -m vibrodrive.design.report            # full: 2 x 128 x 128 maps, optimisations (make design)
    python -m vibrodrive.design.report --quick    # tiny grids and budgets (a test runs it)
    python -m vibrodrive.design.report --out DIR  # DIR/BEYOND.md, DIR/figures, DIR/sweeps, DIR/design

Every number in BEYOND.md is computed in the run that writes it.  The expensive parts are
resumable: the maps are a sweep with Parquet output (vibrodrive.sweep), and every design
evaluation is cached in DIR/design/evaluations.jsonl; a rerun computes only what is missing.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..parameters import PAPER, Dimensionless
from ..theory.averaging import solve
from . import figures
from .chain import Chain, averaging_V, chain_fmu, normal_modes
from .energy import energy, paper_units, pareto_front
from .maps import STICK_MIN, as_grid, phase_axis, phase_maps
from .optimize import Constraints, Evaluator, describe, optimize, parse_free, with_values

TWO_PI = 2 * math.pi


@dataclass(frozen=True)
class Config:
    name: str
    n_map: int
    ks: tuple
    t_settle: float
    periods: int
    opt: dict                 # differential evolution budget of the main optimisations
    omega_opt: dict           # ... of each point of the Omega study
    omegas: tuple
    n_pareto: int
    max_stretch: float        # the stretch bound of the Omega study
    chain_validate: tuple = (2, 4, 5)   # chain lengths checked against the averaging theory
    chain_line: int = 32                # points along phi_N0 of that check
    chain_opt_ns: tuple = (2, 3, 4, 5, 6)
    chain_opt: dict = None
    workers: int | None = None


FULL = Config("full", n_map=128, ks=(0.25, 0.75), t_settle=1500.0, periods=20,
              opt=dict(popsize=12, maxiter=30, polish_evaluations=60),
              omega_opt=dict(popsize=8, maxiter=12, polish_evaluations=30),
              omegas=(0.90, 0.93, 0.96, 1.04, 1.06, 1.08, 1.10, 1.13, 1.16, 1.20, 1.25, 1.30),
              n_pareto=32, max_stretch=0.8,
              chain_opt=dict(popsize=8, maxiter=20, polish_evaluations=60))
QUICK = Config("quick", n_map=4, ks=(0.25, 0.75), t_settle=600.0, periods=4,
               opt=dict(popsize=3, maxiter=2, polish_evaluations=4),
               omega_opt=dict(popsize=3, maxiter=1, polish_evaluations=0),
               omegas=(1.08,), n_pareto=3, max_stretch=0.8,
               chain_validate=(2,), chain_line=3, chain_opt_ns=(2,),
               chain_opt=dict(popsize=3, maxiter=1, polish_evaluations=0))


def _f(x, fmt=".4f") -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def _phi(p) -> str:
    return "(" + ", ".join(f"{x % TWO_PI:.3f}" for x in p) + ")"


def _averaging_V(p: Dimensionless) -> float:
    stable = [s.V for s in solve(p.eps, p.beta, p.Omega, p.k, p.phi).solutions if s.stable]
    return max(stable) if stable else math.nan


def sticking_text(frame, cfg) -> list:
    """Where on the maps the modules stick and (21) fails, in terms of |phi10 - phi30|."""
    out = []
    d = np.abs((frame["phi10"] - frame["phi30"] + math.pi) % TWO_PI - math.pi).to_numpy()

    def span(mask):
        return f"at |phi10 − phi30| from {d[mask].min():.2f} to {d[mask].max():.2f} rad" if mask.any() else "nowhere"
    for k in cfg.ks:
        at = np.isclose(frame["k"].to_numpy(), k)
        s13 = at & ((frame["stuck_fraction_1"] > STICK_MIN) | (frame["stuck_fraction_3"] > STICK_MIN)).to_numpy()
        s2 = at & (frame["stuck_fraction_2"] > STICK_MIN).to_numpy()
        bad = at & ~frame["conditions_21"].to_numpy()
        out.append(f"- k = {k:g}: modules 1 or 3 stick {span(s13)} ({s13.sum()} points); module 2 sticks "
                   f"{span(s2)} ({s2.sum()} points); conditions (21) fail {span(bad)} ({bad.sum()} points).")
    out.append("")
    return out


def map_section(frame, cfg, marks) -> tuple[list, dict]:
    out, facts = [], {}
    out.append(f"Maps of V_s over (phi10, phi30) with phi20 = 0 (Omega = {PAPER.Omega:g}), {cfg.n_map} x {cfg.n_map} "
               f"FMU runs per k (t_settle = {cfg.t_settle:g}, {cfg.periods} periods), beside the averaging "
               "prediction (the stable solution of largest V) as contours:\n")
    out.append("| k | max V_s (FMU) | at (phi10, phi30) | min V_s | any module sticks | module 2 sticks | "
               "1 or 3 stick | (21) fail | median abs(V_avg - V) where (21) hold and no stick | not converged | failed |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for k in cfg.ks:
        sub = frame[np.isclose(frame["k"], k)]
        i = sub["V"].idxmax()
        s = sub[[f"stuck_fraction_{j}" for j in (1, 2, 3)]].to_numpy(float) > STICK_MIN
        clean = sub["conditions_21"].to_numpy() & ~s.any(axis=1)
        err = np.abs(sub["V_averaging"] - sub["V"]).to_numpy()[clean]
        facts[k] = dict(V_max=float(sub.loc[i, "V"]), at=(float(sub.loc[i, "phi10"]), float(sub.loc[i, "phi30"])))
        out.append(f"| {k:g} | {sub.loc[i, 'V']:.4f} | ({sub.loc[i, 'phi10']:.3f}, {sub.loc[i, 'phi30']:.3f}) | "
                   f"{sub['V'].min():.4f} | {s.any(axis=1).mean():.1%} | {s[:, 1].mean():.1%} | "
                   f"{(s[:, 0] | s[:, 2]).mean():.1%} | {(~sub['conditions_21']).mean():.1%} | "
                   f"{_f(float(np.nanmedian(err)) if err.size else math.nan)} | "
                   f"{int((sub['converged'] == False).sum())} | {int(sub['error'].notna().sum())} |")  # noqa: E712
    out.append("")
    for k in cfg.ks:
        out.append(f"![V_s map, k = {k:g}](figures/design_map_k{k:g}.png)")
    out.append("")
    return out, facts


def _wrap(x: float) -> float:
    return (x + math.pi) % TWO_PI - math.pi


def chain_section(cfg: Config, design: Path, figs: Path, window: dict, workers: int) -> tuple[list, int]:
    out, computed = ["## 5. Chains of N modules\n"], 0
    out.append("The averaging theory generalised to N modules through the chain's normal modes "
               "(omega_j = 2 sin(j pi / 2N); first-order averaging of every mode with friction's mean and first "
               "harmonic in closed form, `vibrodrive.design.chain`; for N = 3 it is the paper's averaging with "
               "the centre-of-mass ripple and the non-resonant mode's friction kept) against N-module FMUs "
               "(`fmu_build/build.py --modules N`), at the paper's per-module parameters (eps, beta, "
               "Omega = 1.1, k = 0.25), along phi_N0 with every other phase 0:\n")
    out.append("| N | elastic modes omega_j | points | max abs(V_avg − V) | median abs(V_avg − V) | "
               "max relative error | points where a module sticks |")
    out.append("|---|---|---|---|---|---|---|")
    xs = phase_axis(cfg.chain_line)
    lines_data = {}
    for N in sorted(set(cfg.chain_validate) | {3}):
        with Evaluator(cache=design / f"chain_N{N}.jsonl", workers=workers, fmu_path=chain_fmu(N),
                       **window) as ev:
            pts = [Chain(phi=(0.0,) * (N - 1) + (x,)) for x in xs]
            evs = ev(pts)
            computed += ev.computed
        V = np.array([e.get("V", math.nan) for e in evs])
        Va = np.array([averaging_V(p) for p in pts])
        sticks = sum(max(e.get("stuck_fraction", [0])) > STICK_MIN for e in evs)
        err = np.abs(Va - V)
        lines_data[N] = (xs, V, Va)
        w, _ = normal_modes(N)
        out.append(f"| {N} | {', '.join(f'{x:.3f}' for x in w[1:])} | {len(xs)} | {_f(float(np.nanmax(err)))} | "
                   f"{_f(float(np.nanmedian(err)))} | {_f(float(np.nanmax(err / np.abs(V))), '.1%')} | {sticks} |")
    out.append("")
    figures.chain_lines(figs / "design_chain_lines.png", lines_data)
    out.append("![chains: FMU against averaging](figures/design_chain_lines.png)\n")
    out.append("Fastest phases per chain length (phi10 = 0; differential evolution over the other N − 1 phases), "
               "beside the fastest travelling wave phi_i0 = (i − 1) Delta (one parameter) and the uncontrolled "
               "gait (all phases equal):\n")
    out.append("| N | V_s optimum | phases of the optimum | successive differences phi_(i+1) − phi_i | "
               "V_s best travelling wave | Delta | V_s uncontrolled | averaging V_s at the optimum | "
               "elastic mode nearest Omega | simulations |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    chain_rows = []
    for N in cfg.chain_opt_ns:
        with Evaluator(cache=design / f"chain_N{N}.jsonl", workers=workers, fmu_path=chain_fmu(N),
                       **window) as ev:
            base = Chain(phi=(0.0,) * N)
            free = [(f"phi{i}0", 0.0, TWO_PI) for i in range(2, N + 1)]
            r = optimize(base, free, evaluator=ev, **cfg.chain_opt)
            computed += r.computed
            wave = optimize(base, [("phi20", 0.0, TWO_PI)], evaluator=_WaveEvaluator(ev, N),
                            **dict(cfg.chain_opt, popsize=max(5, cfg.chain_opt["popsize"])))
            computed += ev.computed
            unc = ev([base])[0]
        diffs = [_wrap(b - a) for a, b in zip(r.params.phi, r.params.phi[1:])]
        w = normal_modes(N)[0][1:]
        nearest = float(w[np.argmin(np.abs(w - PAPER.Omega))])
        chain_rows.append((N, r.V, wave.V))
        out.append(f"| {N} | {r.V:.4f} | {_phi(r.params.phi)} | {', '.join(f'{d:+.3f}' for d in diffs)} | "
                   f"{wave.V:.4f} | {wave.params.phi[1] % TWO_PI:.3f} | {unc['V']:.4f} | "
                   f"{_f(averaging_V(r.params))} | {nearest:.3f} (Omega − omega_j = {PAPER.Omega - nearest:+.3f}) | "
                   f"{r.evaluations + wave.evaluations} |")
    out.append("")
    out.append("Against the best travelling wave, the optimum is faster by " + ", ".join(
        f"{v / w - 1:+.1%} (N = {n})" for n, v, w in chain_rows) + ": within 1 % the optimum is a travelling "
        "wave for N = " + (", ".join(str(n) for n, v, w in chain_rows if v / w - 1 < 0.01) or "none") + ".\n")
    if len(chain_rows) > 1:
        Ns, Vs, _ = np.array(chain_rows).T
        out.append("V_s of the optimum against N: " + ", ".join(f"N = {int(n)}: {v:.4f}" for n, v, _ in chain_rows)
                   + f"; the ratio to N = {int(Ns[0])} is " + ", ".join(f"{v / Vs[0]:.2f}" for v in Vs) + ". "
                   "V_s does not grow with N as such: it is large where an elastic mode of the chain lies "
                   "near the drive frequency (last column of the table) and the phases can excite it.\n")
    return out, computed


class _WaveEvaluator:
    """An evaluator of travelling waves phi_i0 = (i - 1) Delta: optimize() sees a chain whose
    only free 'phase' is Delta = phi20, and each point is mapped to its wave before the FMU."""

    def __init__(self, ev, N):
        self.ev, self.N = ev, N

    def __call__(self, points):
        return self.ev([replace(p, phi=tuple(i * p.phi[1] for i in range(self.N))) for p in points])

    def reset_counts(self):
        self.ev.reset_counts()

    def __getattr__(self, name):
        return getattr(self.ev, name)


def run(cfg: Config, out_dir: Path, quiet: bool = False) -> Path:
    t_start = time.time()
    out_dir = Path(out_dir)
    figs, sweeps, design = out_dir / "figures", out_dir / "sweeps", out_dir / "design"
    for d in (figs, sweeps, design):
        d.mkdir(parents=True, exist_ok=True)
    window = dict(t_settle=cfg.t_settle, periods=cfg.periods)
    workers = cfg.workers or os.cpu_count() or 1
    log = (lambda *a: None) if quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))
    units = paper_units()
    lines = ["# Beyond the paper", "",
             f"Generated by `python -m vibrodrive.design.report{' --quick' if cfg.name == 'quick' else ''}` "
             "(`make design`); every number below was computed in that run (FMU evaluations reused from its "
             "resumable caches count as computed: they are the same simulations).", ""]

    # ---- 1. maps
    log("design: phase maps")
    frame = phase_maps(cfg.ks, cfg.n_map, out=sweeps / "design_phase_maps.parquet", workers=workers,
                       quiet=quiet, **window)
    n_map_computed = frame.attrs.get("computed", 0)

    evaluator = Evaluator(cache=design / "evaluations.jsonl", workers=workers, **window)
    total_computed = 0
    base = Dimensionless(k=0.25)
    with evaluator:
        # ---- 2. optimum over the phases at the paper's k = 0.25, Omega = 1.1 (and k = 0.75)
        log("design: optimum over the phases")
        opt, ref = {}, {}
        for k in cfg.ks:
            opt[k] = optimize(Dimensionless(k=k), parse_free("phi10,phi30"), evaluator=evaluator, **cfg.opt)
            total_computed += opt[k].computed
        gaits = {"uncontrolled (0, 0, 0)": (0.0, 0.0, 0.0), "paper's optimum (0, 0, 3.1)": (0.0, 0.0, 3.1)}
        ref_eval = evaluator([base.with_(phi=phi) for phi in gaits.values()])
        ref = dict(zip(gaits, ref_eval))
        o = opt[0.25]
        paper = ref["paper's optimum (0, 0, 3.1)"]
        gain = o.V - paper["V"]
        facts_map_marks = [(0.0, 3.1, "paper (0, 0, 3.1)"), (o.params.phi[0], o.params.phi[2], "optimum")]

        # ---- 3. Omega: phase-optimal V_s against Omega, without and with the stretch bound
        log("design: Omega study")
        bound = Constraints(max_stretch=cfg.max_stretch)
        omega_rows = []
        for Om in cfg.omegas:
            b = base.with_(Omega=Om)
            r_free = optimize(b, parse_free("phi10,phi30"), evaluator=evaluator, **cfg.omega_opt)
            r_bound = optimize(b, parse_free("phi10,phi30"), bound, evaluator=evaluator, **cfg.omega_opt)
            total_computed += r_free.computed + r_bound.computed
            omega_rows.append({"Omega": Om, "free": r_free.to_dict(), "bounded": r_bound.to_dict(),
                               "V_averaging": _averaging_V(r_free.params)})
        force_bound = PAPER.eps * PAPER.beta * PAPER.Omega**2
        glob = optimize(base, parse_free("phi10,phi30,Omega=0.9:1.3"),
                        Constraints(max_stretch=cfg.max_stretch, max_drive_force=force_bound),
                        evaluator=evaluator, **cfg.opt)
        total_computed += glob.computed
        glob_S = optimize(base, parse_free("phi10,phi30,Omega=0.9:1.3"), bound, evaluator=evaluator, **cfg.opt)
        total_computed += glob_S.computed
        # the surface or the feet chosen too: k = f+/f- free
        glob_k = optimize(base, parse_free("phi10,phi30,k=0.05:0.95"), bound, evaluator=evaluator, **cfg.opt)
        total_computed += glob_k.computed

        # ---- 4. energy over a phase grid, Pareto front
        log("design: energy")
        phis = phase_axis(cfg.n_pareto)
        grid_points = [base.with_(phi=(a, 0.0, c)) for a in phis for c in phis]
        before = evaluator.computed
        evaluator.reset_counts()
        grid_eval = evaluator(grid_points)
        total_computed += evaluator.computed
        del before

    # ---- report: maps
    lines.append("## 1. Phase maps\n")
    sec, map_facts = map_section(frame, cfg, facts_map_marks)
    lines += sec
    lines += sticking_text(frame, cfg)
    for k in cfg.ks:
        figures.phase_map(figs / f"design_map_k{k:g}.png", frame, k, marks=facts_map_marks if k == 0.25 else
                          [(opt[k].params.phi[0], opt[k].params.phi[2], "optimum")])

    # ---- report: optimum
    lines.append("## 2. The fastest phases (k = 0.25, Omega = 1.1)\n")
    lines.append(f"`vibrodrive optimize --k 0.25 --free phi10,phi30` (differential evolution, popsize "
                 f"{cfg.opt['popsize']}, {cfg.opt['maxiter']} generations, Nelder-Mead polish; phi20 = 0 is no "
                 "restriction, since a common phase shift leaves V_s unchanged):\n")
    lines.append("| gait | phi = (phi10, phi20, phi30) | V_s | max abs(eta) | stuck fractions |")
    lines.append("|---|---|---|---|---|")
    for name, phi in gaits.items():
        e = ref[name]
        lines.append(f"| {name} | {_phi(phi)} | {e['V']:.4f} | {e['max_stretch']:.3f} | "
                     f"{', '.join(f'{x:.3f}' for x in e['stuck_fraction'])} |")
    for k in cfg.ks:
        r = opt[k]
        lines.append(f"| optimum, k = {k:g} | {_phi(r.params.phi)} | {r.V:.4f} | "
                     f"{r.evaluation['max_stretch']:.3f} | {', '.join(f'{x:.3f}' for x in r.evaluation['stuck_fraction'])} |")
    lines.append("")
    d13 = (o.params.phi[2] - o.params.phi[0]) % TWO_PI
    mid = ((o.params.phi[0] + o.params.phi[2]) / 2 - o.params.phi[1]) % math.pi
    verdict = "is" if gain <= 1e-4 else "is not"
    quadrature = min(mid, math.pi - mid) < 0.3 and abs(d13 - math.pi) < 0.3
    text = (f"**(0, 0, 3.1) {verdict} the best phase combination.** The optimum at k = 0.25 is phi = "
            f"{_phi(o.params.phi)} with V_s = {o.V:.4f} against {paper['V']:.4f} at (0, 0, 3.1): "
            f"{gain:+.4f} ({gain / paper['V']:+.1%}), found with {o.evaluations} simulations. "
            f"Its phi30 − phi10 = {d13:.3f}, and phi20 sits {min(mid, math.pi - mid):.3f} rad from the "
            "midpoint of phi10 and phi30 (mod pi)")
    if quadrature:
        text += (": the middle module is driven halfway between the end modules, in quadrature with both "
                 "(a travelling wave of pi/2 per module), where the paper's (0, 0, 3.1) drives it in phase "
                 "with module 1")
    text += (f". The best point of the {cfg.n_map} x {cfg.n_map} map: V_s = {map_facts[0.25]['V_max']:.4f} at "
             f"(phi10, phi30) = ({map_facts[0.25]['at'][0]:.3f}, {map_facts[0.25]['at'][1]:.3f}).\n")
    lines.append(text)
    r75 = opt.get(0.75)
    if r75 is not None:
        lines.append(f"At k = 0.75 the best phases are {_phi(r75.params.phi)} with V_s = {r75.V:.4f} "
                     f"({r75.evaluations} simulations).\n")

    # ---- report: Omega
    lines.append("## 3. Drive frequency under a stretch bound\n")
    lines.append(f"For each Omega the phases are optimised (phi20 = 0) without a bound and with max|eta_i| ≤ "
                 f"{cfg.max_stretch:g} (about the stretch of the paper's optimum, {paper['max_stretch']:.3f}). "
                 "eps and beta are held, so a different Omega is a different omega of the same robot "
                 f"(drive force eps beta Omega^2 = {PAPER.eps * PAPER.beta:.4f} Omega^2, 36.3 N at Omega = 1.1). "
                 "The averaging column is its stable V_s at the unbounded optimum's phases.\n")
    lines.append("| Omega | V_s, phases free | max abs(eta) | phi | averaging V_s | V_s, stretch bounded | "
                 "max abs(eta) | phi | bound active |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for r in omega_rows:
        fr, bd = r["free"], r["bounded"]
        active = bd["feasible"] and fr["constraints"]["max_stretch"]["value"] > cfg.max_stretch
        lines.append(f"| {r['Omega']:.2f} | {_f(fr['V']) if fr['feasible'] else 'not converged'} | "
                     f"{_f(fr['constraints']['max_stretch']['value'], '.3f')} | {_phi(fr['params']['phi'])} | "
                     f"{_f(r['V_averaging'])} | {_f(bd['V']) if bd['feasible'] else 'none feasible'} | "
                     f"{_f(bd['constraints']['max_stretch']['value'], '.3f')} | {_phi(bd['params']['phi'])} | "
                     f"{'yes' if active else 'no'} |")
    lines.append("")
    figures.omega_study(figs / "design_omega.png", omega_rows, cfg.max_stretch)
    lines.append("![V_s against Omega](figures/design_omega.png)\n")
    for name, g, extra in (("stretch bound only", glob_S, ""),
                           ("stretch bound and drive force ≤ the paper's", glob,
                            f" (drive force {glob.constraints['drive_force']['value']:.4f}, bound {force_bound:.4f})")):
        lines.append(f"Omega free in [0.9, 1.3] with phases, {name}: V_s = {_f(g.V)} at Omega = "
                     f"{g.params.Omega:.4f}, phi = {_phi(g.params.phi)}, max|eta| = "
                     f"{_f(g.constraints['max_stretch']['value'], '.3f')}{extra}; feasible: "
                     f"{'yes' if g.feasible else 'NO'}; {g.evaluations} simulations.\n")
    lines.append(f"Friction ratio free as well (k in [0.05, 0.95], phases free, Omega = 1.1, max|eta| ≤ "
                 f"{cfg.max_stretch:g}): V_s = {_f(glob_k.V)} at k = {glob_k.params.k:.4f}, phi = "
                 f"{_phi(glob_k.params.phi)}, max|eta| = {_f(glob_k.constraints['max_stretch']['value'], '.3f')}; "
                 f"feasible: {'yes' if glob_k.feasible else 'NO'}; {glob_k.evaluations} simulations.\n")
    on_bound = glob_S.feasible and glob_S.constraints["max_stretch"]["value"] >= 0.98 * cfg.max_stretch
    lines.append("Near the primary resonance (Omega → 1) V_s and the stretch grow together (friction is the only "
                 "damping), and the steady state takes longer to settle: runs whose two half-windows disagree "
                 "are counted infeasible. With Omega free, the optimum "
                 + ("uses the whole stretch allowance (max|eta| within 2 % of the bound)."
                    if on_bound else "does not reach the stretch bound.") + "\n")

    # ---- report: energy
    lines.append("## 4. Energy per distance\n")
    V = np.array([e.get("V", math.nan) for e in grid_eval])
    P = np.array([e.get("P_drive", math.nan) for e in grid_eval])
    front = pareto_front(V, P)
    en = {name: energy(e, units) for name, e in ref.items()}
    en["optimum (k = 0.25)"] = energy(o.evaluation, units)
    lines.append(f"Mean drive power from the FMU's W_actuator (net mechanical work of the three actuators on "
                 f"the internal masses; in the steady state equal to the friction dissipation W_friction), in the "
                 f"paper's robot (M = 1 kg, m = 0.3 kg, c = 130 N/m, b = 1 m, omega = 11 rad/s, f− = 0.4, g = 10: "
                 f"L = {units.length:.4f} m, 1 unit of V = {units.velocity:.3f} m/s, of power = "
                 f"{units.power:.1f} W). Cost of transport = P / (3 (M+m) g V_s), weight {units.weight:g} N.\n")
    lines.append("| gait (k = 0.25) | V_s | V (m/s) | drive power (W) | friction power (W) | energy per metre (J/m) "
                 "| cost of transport |")
    lines.append("|---|---|---|---|---|---|---|")
    for name, e in (list(ref.items()) + [("optimum (k = 0.25)", o.evaluation)]):
        x = en[name]
        lines.append(f"| {name} | {e['V']:.4f} | {x['V_mps']:.3f} | {x['P_drive_W']:.2f} | {x['P_friction_W']:.2f} | "
                     f"{x['energy_per_metre_J']:.3f} | {x['cost_of_transport']:.4f} |")
    lines.append("")
    un, pa, op = en["uncontrolled (0, 0, 0)"], en["paper's optimum (0, 0, 3.1)"], en["optimum (k = 0.25)"]
    lines.append(f"The paper's phase shift makes the robot {pa['V_mps'] / un['V_mps']:.2f} times faster for "
                 f"{pa['P_drive_W'] / un['P_drive_W']:.2f} times the power: each metre costs "
                 f"{pa['energy_per_metre_J']:.3f} J against {un['energy_per_metre_J']:.3f} J uncontrolled "
                 f"({pa['energy_per_metre_J'] / un['energy_per_metre_J'] - 1:+.0%}); the optimum found here costs "
                 f"{op['energy_per_metre_J']:.3f} J/m ({op['energy_per_metre_J'] / un['energy_per_metre_J'] - 1:+.0%}).\n")
    lines.append(f"Pareto front of speed against drive power over a {cfg.n_pareto} x {cfg.n_pareto} phase grid "
                 f"(phi20 = 0, {len(grid_points)} FMU runs; {len(front)} non-dominated points, from the "
                 "slowest/cheapest to the fastest):\n")
    lines.append("| phi10 | phi30 | V_s | V (m/s) | drive power (W) | J/m | cost of transport |")
    lines.append("|---|---|---|---|---|---|---|")
    picks = front if len(front) <= 12 else front[np.unique(np.linspace(0, len(front) - 1, 12).round().astype(int))]
    for i in picks:
        p = grid_points[i]
        x = energy(grid_eval[i], units)
        lines.append(f"| {p.phi[0]:.3f} | {p.phi[2]:.3f} | {V[i]:.4f} | {x['V_mps']:.3f} | {x['P_drive_W']:.2f} | "
                     f"{_f(x['energy_per_metre_J'], '.3f')} | {_f(x['cost_of_transport'])} |")
    lines.append("")
    pos = np.isfinite(V) & (V > 0.01)
    cot = P[pos] / V[pos]
    j = np.flatnonzero(pos)[np.argmin(cot)]
    xj = energy(grid_eval[j], units)
    lines.append(f"Cheapest per metre on the grid (V_s > 0.01): phi = {_phi(grid_points[j].phi)}, V_s = {V[j]:.4f}, "
                 f"{xj['energy_per_metre_J']:.3f} J/m (cost of transport {xj['cost_of_transport']:.4f}).\n")
    figures.pareto(figs / "design_pareto.png", V * units.velocity, P * units.power, front,
                   marks=[(en[n]["V_mps"], en[n]["P_drive_W"], n) for n in en])
    lines.append("![speed against power](figures/design_pareto.png)\n")

    # ---- chains of N modules
    log("design: chains of N modules")
    chain_lines, chain_computed = chain_section(cfg, design, figs, window, workers)
    total_computed += chain_computed
    lines += chain_lines

    lines.append("## How this was computed\n")
    lines.append(f"FMU (exact event-driven co-simulation, tolerance 1e-8), t_settle = {cfg.t_settle:g}, V_s over "
                 f"{cfg.periods} periods, stretch sampled 32 times per period. This run: "
                 f"{n_map_computed} map points and {total_computed} design evaluations computed (the rest "
                 f"reused from earlier runs' caches), {time.time() - t_start:.0f} s on {workers} worker(s).\n")
    (design / "results.json").write_text(json.dumps(
        {"optimum": {str(k): r.to_dict() for k, r in opt.items()}, "reference": ref, "omega": omega_rows,
         "omega_free": glob_S.to_dict(), "omega_free_force_bound": glob.to_dict(),
         "k_free": glob_k.to_dict()}, indent=1, default=float))
    path = out_dir / "BEYOND.md"
    path.write_text("\n".join(lines) + "\n")
    log(f"design: wrote {path}")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vibrodrive.design.report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="tiny grids and budgets")
    ap.add_argument("--out", default="results", help="output directory (default results)")
    ap.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    if args.workers:
        cfg = replace(cfg, workers=args.workers)
    run(cfg, Path(args.out), quiet=args.quiet)
    return 0


if __name__ == "__main__":
    sys.exit(main())
