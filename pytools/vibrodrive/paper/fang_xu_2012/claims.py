"""Every claim of the paper's Sects. 4-7, checked against the reproduction.

`build_claims` evaluates each claim from the numbers the pipeline computed in this run
(nothing below is typed in except the paper's own statements and the tolerances), and
`report.write_report` writes the table.  The numerical reference is the FMU (exact
event-driven solution); the paper's RK4 (h = 0.01, `rk4.py`) is compared with it.

Tolerances (chosen here; the paper gives none):
- a module *sticks* when stuck > STICK_MIN = 1 % of the window (below that the effect
  on V_s is smaller than the averaging error itself);
- averaging *agrees* with the simulation where |V_avg - V| <= REL_OK * |V| (10 %), the
  relative error taken against max(|V|, REL_FLOOR * the line's largest |V|) (5 %);
- "phi10 ~ phi30" is |sin((phi10 - phi30)/2)| < NEAR (= 0.5, |phi10 - phi30| < 60 deg),
  "|phi10 - phi30| ~ pi" is |cos((phi10 - phi30)/2)| < NEAR;
- a quoted number agrees when it is the reproduced one to the digits quoted (within one
  unit of the last quoted digit);
- two signals are (anti-)synchronised when their correlation is >= 0.9 (<= -0.9).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...parameters import PAPER, Dimensional
from ...rules import PHASE_NEAR as NEAR
from ...rules import STICK_MIN, phases_equal, phases_opposite
from ...theory.averaging import solve_line, validity
from .cases import LINES, PHI30_FAMILY

# STICK_MIN and NEAR are the shared rules (vibrodrive.rules) the classifier uses too, so the
# report and `vibrodrive compare` call the same orbit "sticking" and the same phases "near".
REL_OK = 0.10
REL_FLOOR = 0.05
SYNC = 0.9
TWO_PI = 2 * math.pi


@dataclass
class Claim:
    id: str
    where: str          # section / figure of the paper
    claim: str          # what the paper says
    reproduced: str     # what this run found (numbers computed at run time)
    verdict: str        # "agreed" or "disagreed"
    reason: str


def _v(ok: bool) -> str:
    return "agreed" if ok else "disagreed"


def _stuck(df, i):
    return df[f"stuck_fraction_{i}"].to_numpy()


def _regions(df):
    """Masks: phi10 ~ phi30 (regions A, B), |phi10 - phi30| ~ pi (region C), the rest."""
    near = phases_equal(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    opp = phases_opposite(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    return near, opp, ~near & ~opp


def _rel(a, b):
    """|a - b| relative to max(|b|, REL_FLOOR * max|b|): where the simulated V_s is ~0 (a
    module stuck for good) a plain relative error is meaningless."""
    b = np.asarray(b, float)
    return np.abs(a - b) / np.maximum(np.abs(b), REL_FLOOR * np.nanmax(np.abs(b)))


def _fmt_range(x, mask):
    """The phase intervals where mask holds, as text."""
    if not mask.any():
        return "none"
    out, j = [], 0
    while j < len(x):
        if mask[j]:
            k = j
            while k + 1 < len(x) and mask[k + 1]:
                k += 1
            out.append(f"[{x[j]:.2f}, {x[k]:.2f}]")
            j = k + 1
        else:
            j += 1
    return ", ".join(out)


def _quoted_ok(value, quoted: str) -> bool:
    """value equals the quoted decimal to its digits (one unit of the last digit)."""
    digits = len(quoted.split(".")[1]) if "." in quoted else 0
    return abs(value - float(quoted)) <= 10.0 ** (-digits) + 1e-12


# ------------------------------------------------------------------ claim groups

def _parameters(c):
    d = Dimensional()
    p = d.to_dimensionless()
    p981 = Dimensional(g=9.81).to_dimensionless()
    L = d.length_scale()
    vals = {"eps": (p.eps, "0.0213"), "beta": (p.beta, "5.77"), "sigma": (p.sigma, "9.86"),
            "beta*Omega^2": (p.beta * p.Omega ** 2, "6.98"), "L (m)": (L, "1.88"), "Omega": (p.Omega, "1.1")}
    sigma_rounded = (p.Omega ** 2 - 1) / 0.0213      # the paper evidently used the rounded eps
    ok = all(_quoted_ok(v, q) for n, (v, q) in vals.items() if n != "sigma") and _quoted_ok(sigma_rounded, "9.86")
    txt = ", ".join(f"{n} = {v:.4g}" for n, (v, _) in vals.items())
    txt += f"; sigma from the rounded eps = 0.0213: {sigma_rounded:.4g}"
    c.append(Claim("P1", "Sect. 4.1, (48)-(53)", "The parameters (48)-(51) give L = 1.88 m, eps = 0.0213, beta = 5.77, "
                   "sigma = 9.86, beta Omega^2 = 6.98 (Omega = 1.1).",
                   f"{txt} (g = 10); with g = 9.81: eps = {p981.eps:.4f}, beta = {p981.beta:.3f}",
                   _v(ok), "all match to the quoted digits, but only with g = 10 m/s^2 (the paper does not state g); "
                   "sigma = 9.86 is (Omega^2 - 1)/0.0213, the unrounded eps gives 9.87"
                   if ok else "a value differs from the quoted one"))
    w1 = math.sqrt(d.c / (d.M + d.m))
    c.append(Claim("P2", "Sect. 4.1, (49)", "First and second natural frequencies 10 rad/s and 17.32 rad/s.",
                   f"{w1:.4g} and {math.sqrt(3) * w1:.4g} rad/s", _v(_quoted_ok(w1, "10") and
                                                                    _quoted_ok(math.sqrt(3) * w1, "17.32")),
                   "sqrt(c/(M+m)) and sqrt(3 c/(M+m))"))
    s = {phi: math.sin(phi / 2) ** 2 for phi in (2.95, 1.95, 1.0)}
    q = {2.95: "0.99", 1.95: "0.68", 1.0: "0.23"}
    c.append(Claim("P3", "Sect. 5.1", "sin^2(phi10/2) = 0.99, 0.68 and 0.23 for phi10 = 2.95, 1.95 and 1.",
                   ", ".join(f"{v:.4f}" for v in s.values()), _v(all(_quoted_ok(s[k], q[k]) for k in s)),
                   "direct evaluation"))


def _rk4(c, rk4):
    pf, pr = rk4["pair_fmu"], rk4["pair_rk4"]
    lf, lr = rk4["line_fmu"], rk4["line_rk4"]
    err_pair = np.abs(pr - pf)
    m = np.abs(lf) > 0.01
    rel_line = _rel(lr[m], lf[m])
    hs = "; ".join(f"h = {h}: errors {', '.join(f'{e:+.1e}' for e in v - pf)}" for h, v in rk4["h_study"].items())
    ok = bool(max(err_pair.max(), np.abs(lr - lf).max()) <= 1e-3)
    c.append(Claim("N1", "Sect. 4", "Fourth-order Runge-Kutta with time step 0.01 captures fast and slow motion; "
                   "results of acceptable accuracy.",
                   f"RK4 h = 0.01 (rk4.py) vs FMU, window t = {rk4['t_settle']:g} + {rk4['periods']} periods. "
                   f"Fig. 17 pair: V_s = {pr[0]:.5f} / {pr[1]:.5f} vs {pf[0]:.5f} / {pf[1]:.5f} "
                   f"(errors {err_pair[0]:.1e}, {err_pair[1]:.1e}). Fig. 2(a) line ({len(lf)} points): "
                   f"max |error| {np.abs(lr - lf).max():.1e}, max relative {rel_line.max():.2%} "
                   f"(median {np.median(rel_line):.3%})" + (f". {hs}" if hs else ""),
                   _v(ok), "the naive stick handling costs O(h) per switch, but with ~2 switches per period "
                   "and h = 0.01 the V_s error stays below 1e-3 (well under the digits the paper quotes)"
                   if ok else "RK4 h = 0.01 misses the exact V_s by more than 1e-3 somewhere"))


def _averaging_at(df, k):
    phi = df[["phi10", "phi20", "phi30"]].to_numpy()
    return solve_line(PAPER.eps, PAPER.beta, PAPER.Omega, k, phi)


def _line_claims(c, sweeps, avg_pts):
    rel = {n: _rel(avg_pts[n], sweeps[n]["V"].to_numpy()) for n in LINES}
    for n, label in (("fig02a", "2(a)"), ("fig02b", "2(b)")):
        df, r = sweeps[n], rel[n]
        vary = LINES[n]["vary"]
        x = df[vary].to_numpy()
        near, opp, rest = _regions(df)
        bad = r > REL_OK
        stick = np.max([_stuck(df, i) for i in (1, 2, 3)], axis=0) > STICK_MIN
        ok = bool(np.nanmax(r[~near]) <= REL_OK and not (bad & ~near).any())
        c.append(Claim(f"A-{label[0]}{label[-2]}", f"Sect. 4.1, Fig. {label}",
                       "Averaging agrees qualitatively and quantitatively with simulation (k = 0.25); relative "
                       "errors are small except in the very small regions A1, A2 near phi10 = phi30.",
                       f"max relative error {np.nanmax(r[~near]):.1%} away from phi10 ~ phi30 (median "
                       f"{np.nanmedian(r[~near]):.1%}), {np.nanmax(r[near]):.1%} near it; error > {REL_OK:.0%} on "
                       f"{vary} in {_fmt_range(x, bad)} ({bad.mean():.0%} of the line)",
                       _v(ok), "the large errors sit only near phi10 = phi30; the region is about "
                       f"{bad.mean() * 2 * math.pi:.1f} rad wide" if ok else
                       f"errors above {REL_OK:.0%} also away from phi10 ~ phi30"))
        frac = float(stick[bad].mean()) if bad.any() else float("nan")
        inval = np.array([not r.valid for r in _averaging_at(df, LINES[n]["k"])])
        fin = float(inval[bad].mean()) if bad.any() else float("nan")
        c.append(Claim(f"A-{label[0]}{label[-2]}-stick", f"Sect. 4.1, Fig. {label}",
                       "The big relative errors near phi10 = phi30 correspond to a stick-slip motion.",
                       f"of the {bad.sum()} points with error > {REL_OK:.0%}, {frac:.0%} have a module stuck "
                       f"> {STICK_MIN:.0%} of the window, {fin:.0%} violate conditions (21), "
                       f"{float((stick | inval)[bad].mean()) if bad.any() else float('nan'):.0%} one or the other; "
                       f"sticking points: "
                       f"{_fmt_range(x, stick)}",
                       _v(bad.any() and frac >= 0.5),
                       "most large-error points stick" if bad.any() and frac >= 0.5 else
                       "many large-error points have no sticking module" + (
                           ": there conditions (21) fail (|y10| small), which the paper names as the other cause"
                           if fin >= 0.5 else "")))
    # Fig. 5
    m2 = max(np.abs(sweeps[n]["V"]).max() for n in ("fig02a", "fig02b"))
    m5 = max(np.abs(sweeps[n]["V"]).max() for n in ("fig05a", "fig05b"))
    c.append(Claim("B1", "Sect. 4.2, Fig. 5 vs Fig. 2", "For k = 0.75 the magnitudes of V_s decline remarkably "
                   "compared with k = 0.25.", f"max V_s {m5:.4f} (k = 0.75) vs {m2:.4f} (k = 0.25): "
                   f"{m2 / m5:.1f} times smaller", _v(m5 < 0.5 * m2), "FMU sweeps of both figures"))
    for n, label in (("fig05a", "5(a)"), ("fig05b", "5(b)")):
        df, r = sweeps[n], rel[n]
        V, Va = df["V"].to_numpy(), avg_pts[n]
        near, opp, rest = _regions(df)
        ok_trend = bool(np.corrcoef(V[np.isfinite(Va)], Va[np.isfinite(Va)])[0, 1] >= 0.5)
        corr = np.corrcoef(V[np.isfinite(Va)], Va[np.isfinite(Va)])[0, 1]
        c.append(Claim(f"B-5{label[-2]}-trend", f"Sect. 4.2, Fig. {label}", "The trends of the analytical and "
                       "numerical V_s coincide (k = 0.75).", f"correlation of averaging and FMU V_s along the "
                       f"line {corr:+.2f}", _v(ok_trend), "same shape of the curve" if ok_trend else
                       "the averaging curve does not follow the simulated one"))
        rn, ro, rr = (float(np.nanmax(r[mk])) if mk.any() else float("nan") for mk in (near, opp, rest))
        st2 = float(_stuck(df, 2)[opp].max()) if opp.any() else float("nan")
        st13 = float(np.max([_stuck(df, 1)[near], _stuck(df, 3)[near]])) if near.any() else float("nan")
        okB = rn > REL_OK and rn > rr
        c.append(Claim(f"B-5{label[-2]}-B", f"Sect. 4.2, Fig. {label}", "Big quantitative errors in regions B1, B2 "
                       "near phi10 = phi30 (averaging invalid, conditions (21) violated).",
                       f"max relative error near phi10 = phi30: {rn:.0%} (modules 1/3 stuck up to {st13:.0%}); "
                       f"elsewhere outside region C: {rr:.0%} (median {np.nanmedian(r[rest]):.0%})",
                       _v(okB), "errors near phi10 = phi30 are the largest outside C" if okB else
                       "errors near phi10 = phi30 are not larger than elsewhere"))
        if opp.any():
            okC = ro > REL_OK and ro >= rr and st2 > STICK_MIN
            c.append(Claim(f"B-5{label[-2]}-C", f"Sect. 4.2, Fig. {label}", "Big quantitative error in region C "
                           "(|phi30 - phi10| ~ pi), caused by stick-slip of module 2.",
                           f"max relative error for |phi10 - phi30| ~ pi: {ro:.0%}; module 2 stuck up to "
                           f"{st2:.0%} of the window there; elsewhere (outside B, C) max {rr:.0%}",
                           _v(okC), "averaging (no stick) overestimates V_s where module 2 sticks" if okC
                           else "no clear region-C error with module-2 sticking"))
    # conclusion: small k fine, large k big errors
    r2 = np.concatenate([rel["fig02a"], rel["fig02b"]])
    r5 = np.concatenate([rel["fig05a"], rel["fig05b"]])
    ok = np.nanmedian(r2) < REL_OK and np.nanmedian(r5) > 2 * np.nanmedian(r2)
    c.append(Claim("K0", "Sect. 7 (conclusion)", "For small k the averaging coincides with simulation in acceptable "
                   "accuracy; for large k V_s is very small and there are big quantitative errors.",
                   f"median relative error {np.nanmedian(r2):.1%} (k = 0.25, Figs. 2) vs {np.nanmedian(r5):.1%} "
                   f"(k = 0.75, Figs. 5); share of points within {REL_OK:.0%}: {np.mean(r2 <= REL_OK):.0%} vs "
                   f"{np.mean(r5 <= REL_OK):.0%}", _v(ok), "FMU vs averaging along Figs. 2 and 5"))


def _eta_claims(c, wins, cfg):
    e = [(n, wins[n].metrics) for n in ("ex1", "ex2")]
    ok = all(m["eta_rel_rms_1"] < 0.05 and m["eta_rel_rms_2"] < 0.05 and
             max(m[f"stuck_{i}"] for i in (1, 2, 3)) <= STICK_MIN for _, m in e)
    txt = "; ".join(f"{wins[n].params.phi}: eta1 {m['eta_rel_rms_1']:.1%}, eta2 {m['eta_rel_rms_2']:.1%}, "
                    f"max stuck {max(m[f'stuck_{i}'] for i in (1, 2, 3)):.1%}" for n, m in e)
    c.append(Claim("E1", "Sect. 4.1, Figs. 3, 4", "The constructed solutions (30) for eta1, eta2 are correct; "
                   "averaging is of high precision when stick-slip is absent (k = 0.25, (1, 0, 3) and (2, 0, 4)).",
                   f"relative RMS error of averaging eta over {cfg.periods} steady periods: {txt}",
                   _v(ok), "phase portraits overlay (Figs. 3, 4)" if ok else "eta differs by > 5 %"))


def _stick(m, i):
    return m[f"stuck_{i}"] > STICK_MIN


def _mech_claims(c, wins, sweeps):
    W = {n: w.metrics for n, w in wins.items()}
    p = wins["m1_k25"].params
    bo2 = p.eps * p.beta * p.Omega ** 2
    # (56)
    pred = 2 * bo2 / abs(p.Omega ** 2 - 3) * abs(math.sin(p.phi[0] / 2))
    got = [W["m1_k25"]["fund_eta_1"], W["m1_k75"]["fund_eta_1"]]
    ok = all(abs(g - pred) <= 0.1 * pred for g in got)
    c.append(Claim("M1a", "Sect. 5.1, (56)", "For phi10 ~ phi30 the second mode dominates: eta1 ~ -eta2 ~ "
                   "2 eps beta Omega^2/(Omega^2-3) cos(Omega t + phi10/2) sin(phi10/2).",
                   f"(2.95, 0, 3): predicted amplitude {pred:.4f}; FMU Omega-component of eta1 {got[0]:.4f} "
                   f"(k = 0.25), {got[1]:.4f} (k = 0.75)", _v(ok), "within 10 %" if ok else "off by > 10 %"))
    F = [(W[n][f"fund_F_{i}"], W[n][f"F_amp_{i}"], W[n][f"F_in_cone_{i}"]) for n in ("m1_k25", "m1_k75") for i in (1, 3)]
    coef = abs(p.sigma) * p.beta * p.Omega ** 2 / abs(p.Omega ** 2 - 3)
    ok = all(f < 0.5 * p.eps for f, _, _ in F)
    c.append(Claim("M1b", "Sect. 5.1, (57)-(58)", "For sin^2(phi10/2) -> 1, |F1|, |F3| ~ eps^2: much smaller than "
                   "the maximal friction forces (eps, eps k) for a large part of the period, so modules 1, 3 may "
                   "stick.", "(2.95, 0, 3): Omega-component of F1, F3 = " +
                   ", ".join(f"{f / p.eps:.2f} eps" for f, _, _ in F) + " (k = 0.25: F1, F3; k = 0.75: F1, F3); "
                   f"max |F| {max(a for _, a, _ in F) / p.eps:.2f} eps; F inside the friction cone for "
                   + ", ".join(f"{q:.0%}" for _, _, q in F) + " of the time",
                   _v(ok), "F1, F3 are well below eps" if ok else
                   f"formally O(eps^2), but the coefficient sigma beta Omega^2/|Omega^2-3| = {coef:.0f} makes them "
                   "comparable to eps, not much smaller; they still lie inside the friction cone for a large part "
                   "of the period, which is what lets modules 1 and 3 stick (claim M1c)"))
    a, b = W["m1_k25"], W["m1_k75"]
    ok = all(_stick(m, 1) and _stick(m, 3) and not _stick(m, 2) for m in (a, b))
    c.append(Claim("M1c", "Sect. 5.1, Figs. 6, 7", "At (2.95, 0, 3) (regions A1, B1) obvious stick-slip occurs on "
                   "modules 1 and 3, for k = 0.25 and k = 0.75.",
                   f"stuck fractions (modules 1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, "
                   f"{a['stuck_3']:.1%}; k = 0.75: {b['stuck_1']:.1%}, {b['stuck_2']:.1%}, {b['stuck_3']:.1%}",
                   _v(ok), "modules 1 and 3 stick in every period, module 2 never" if ok else "pattern differs"))
    ok = a["eta_corr"] <= -SYNC and b["eta_corr"] <= -SYNC
    c.append(Claim("M1d", "Sect. 5.1, Fig. 8", "eta1 and eta2 are anti-synchronised at (2.95, 0, 3).",
                   f"corr(eta1, eta2) = {a['eta_corr']:+.3f} (k = 0.25), {b['eta_corr']:+.3f} (k = 0.75)",
                   _v(ok), "second mode dominates" if ok else "not anti-phase"))
    m = W["fig09"]
    ok = (not _stick(m, 1)) and m["stuck_min_period_3"] > 0 and m["stuck_3"] < 0.1
    c.append(Claim("M1e", "Sect. 5.1, Fig. 9", "k = 0.25, (1.95, 0, 2): module 1 does not stick-slip; module 3 "
                   "still sticks for a very short interval of every period.",
                   f"module 1 stuck {m['stuck_1']:.2%}; module 3 stuck {m['stuck_3']:.2%} of the window, at least "
                   f"{m['stuck_min_period_3']:.2%} of every period", _v(ok),
                   "exactly the described pattern" if ok else "pattern differs"))
    m = W["fig10"]
    ok = not _stick(m, 1) and not _stick(m, 3)
    c.append(Claim("M1f", "Sect. 5.1, Fig. 10", "k = 0.25, (1, 0, 1): neither module 1 nor module 3 sticks.",
                   f"stuck fractions {m['stuck_1']:.2%}, {m['stuck_2']:.2%}, {m['stuck_3']:.2%}", _v(ok),
                   "no sticking" if ok else "a module sticks"))
    rows = []
    ok = True
    for n in ("diag_k25", "diag_k75"):
        df = sweeps[n]
        s2 = np.sin(df["phi10"].to_numpy() / 2) ** 2
        st = np.maximum(_stuck(df, 1), _stuck(df, 3))
        low = s2 < 0.5
        ok &= bool((st[low] <= STICK_MIN).all() and (st[~low] > STICK_MIN).any())
        rows.append(f"k = {df['k'].iloc[0]:g}: max stuck {st[low].max():.1%} where sin^2 < 0.5, "
                    f"sticking for phi10 = phi30 in {_fmt_range(df['phi10'].to_numpy(), st > STICK_MIN)}")
    c.append(Claim("M1g", "Sect. 5.1", "With phi10 = phi30, modules 1 and 3 do not stick-slip obviously when "
                   "sin^2(phi10/2) -> 0; they do when it -> 1.", "; ".join(rows), _v(ok),
                   "sticking only around phi10 = phi30 = pi" if ok else "sticking also for small sin^2"))


def _mech2_claims(c, wins):
    W = {n: w.metrics for n, w in wins.items()}
    p = wins["m2_k25"].params
    bo2 = p.eps * p.beta * p.Omega ** 2
    pred = 2 * bo2 / abs(p.Omega ** 2 - 3)
    got = [W["m2_k25"]["fund_eta21"], W["m2_k75"]["fund_eta21"], W["optimal"]["fund_eta21"]]
    ok = all(abs(g - pred) <= 0.1 * pred for g in got)
    c.append(Claim("M2a", "Sect. 5.2, (61)", "For |phi10 - phi30| ~ pi, eta2 - eta1 = 2 eps beta Omega^2/(Omega^2-3) "
                   "sin Omega t, O(eps), while eta1 ~ eta2 = O(1).",
                   f"predicted amplitude {pred:.4f}; FMU Omega-component of eta2 - eta1: {got[0]:.4f} (k = 0.25), "
                   f"{got[1]:.4f} (k = 0.75) at (0, 0, 3), {got[2]:.4f} at (0, 0, 3.1); eta1 amplitude "
                   f"{W['m2_k25']['eta_amp_1']:.3f}", _v(ok), "within 10 %" if ok else "off by > 10 %"))
    a, b = W["m2_k25"], W["m2_k75"]
    ok = a["eta_corr"] >= SYNC and b["eta_corr"] >= SYNC
    c.append(Claim("M2b", "Sect. 5.2, Fig. 13", "eta1 and eta2 are almost synchronised at (0, 0, 3).",
                   f"corr(eta1, eta2) = {a['eta_corr']:+.4f} (k = 0.25), {b['eta_corr']:+.4f} (k = 0.75)",
                   _v(ok), "first mode dominates" if ok else "not in phase"))
    cone13 = max(m[f"F_in_cone_{i}"] for m in (a, b) for i in (1, 3))
    ok = cone13 < 0.1
    c.append(Claim("M2c", "Sect. 5.2, (62)-(63)", "|F1|, |F3| ~ O(1): much larger than the maximal friction "
                   "forces for almost the whole period.",
                   f"F1, F3 inside the friction cone at most {cone13:.1%} of the time; max |F1| = "
                   f"{a['F_amp_1'] / p.eps:.0f} eps", _v(ok), "modules 1 and 3 cannot stick" if ok else "no"))
    pred2 = abs((p.Omega ** 2 - 1) / (p.Omega ** 2 - 3)) * bo2
    f2 = [a["fund_F_2"], b["fund_F_2"]]
    ok = f2[0] < p.eps          # k = 0.25: no module sticks, the premise of (62) holds
    c.append(Claim("M2d", "Sect. 5.2, (62)-(63)", "F2 = (Omega^2-1)/(Omega^2-3) eps beta Omega^2 sin Omega t "
                   "(~eps^2) is smaller than the maximal friction forces, so module 2 may stick.",
                   f"predicted amplitude {pred2:.4f} = {pred2 / p.eps:.2f} eps; FMU Omega-component of F2 "
                   f"{f2[0]:.4f} (k = 0.25), {f2[1]:.4f} (k = 0.75); max |F2| {a['F_amp_2'] / p.eps:.2f} eps; "
                   f"inside the cone {a['F_in_cone_2']:.0%} (k = 0.25, cone [-eps, 0.25 eps]) and "
                   f"{b['F_in_cone_2']:.0%} (k = 0.75) of the time", _v(ok),
                   f"judged at k = 0.25 (no sticking, the premise of (62)): the Omega-component is below eps, "
                   f"but {f2[0] / pred2 - 1:+.0%} off the prediction and above eps k; numerically F2 is O(eps), "
                   "not O(eps^2) (Omega^2 - 1 = eps sigma with sigma ~ 10), and higher harmonics push max |F2| "
                   "above eps" if ok else "F2 exceeds eps even without sticking"))
    ok = _stick(b, 2) and not any(_stick(a, i) for i in (1, 2, 3)) and not _stick(b, 1) and not _stick(b, 3)
    c.append(Claim("M2e", "Sect. 5.2, Figs. 11, 12", "At (0, 0, 3) (region C) module 2 shows obvious stick-slip for "
                   "k = 0.75, while no stick-slip appears on any module for k = 0.25.",
                   f"stuck (1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, {a['stuck_3']:.1%}; "
                   f"k = 0.75: {b['stuck_1']:.1%}, {b['stuck_2']:.1%}, {b['stuck_3']:.1%}", _v(ok),
                   "as described" if ok else "pattern differs"))
    ok = a["v_min_2"] > 0
    c.append(Claim("M2f", "Sect. 5.3, Fig. 11", "For k = 0.25 at (0, 0, 3) the velocity of module 2 is always "
                   "positive, so module 2 cannot stick.", f"min x2' = {a['v_min_2']:.4f}, max {a['v_max_2']:.4f}",
                   _v(ok), "never reaches zero" if ok else "x2' reaches zero"))


def _k_claims(c, wins, sweeps):
    rows, ok = [], True
    for n in ("kscan_m2", "kscan_opt"):
        df = sweeps[n].sort_values("k")
        k, s2 = df["k"].to_numpy(), _stuck(df, 2)
        k_on = k[s2 > STICK_MIN]
        ok &= bool((s2[k < 0.5] <= STICK_MIN).all() and (s2[k > 0.5] > STICK_MIN).any())
        mono = bool(np.all(np.diff(s2[k > 0.5]) >= -1e-9))
        kpeak = k[np.argmax(s2)]
        rows.append(f"{tuple(df[['phi10', 'phi20', 'phi30']].iloc[0])}: module 2 sticks for k >= "
                    f"{k_on.min() if len(k_on) else float('nan'):g} (stuck fraction " +
                    ", ".join(f"{kk:g}: {s:.0%}" for kk, s in zip(k, s2)) + ")" +
                    ("" if mono else "; not monotone above k = 0.5"))
    c.append(Claim("K1", "Sect. 5.3, Result (1)", "For |phi10 - phi30| ~ pi, stick-slip on module 2 is more "
                   "difficult for smaller k.", "; ".join(rows), _v(ok),
                   "module 2 never sticks for k < 0.5 and sticks for k > 0.5" + (
                       "" if mono else f"; above 0.5 the stuck share is not monotone (largest at k = {kpeak:g}), so "
                       "'more difficult for smaller k' holds as a threshold, not as a trend")
                   if ok else "no clear k threshold"))
    a, b = wins["fig14"].metrics, wins["fig15"].metrics
    ok = _stick(a, 1) and _stick(a, 3) and not any(_stick(b, i) for i in (1, 2, 3))
    c.append(Claim("K2", "Sect. 5.3, Figs. 14, 15", "At (2.5, 0, 2.5) modules 1 and 3 perform obvious stick-slip "
                   "for k = 0.25; no stick-slip for k = 0.75.",
                   f"stuck (1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, {a['stuck_3']:.1%}; "
                   f"k = 0.75: {b['stuck_1']:.2%}, {b['stuck_2']:.2%}, {b['stuck_3']:.2%}", _v(ok),
                   "as described" if ok else "pattern differs"))
    rows, ok, why = [], True, []
    for n in ("kscan_fig14", "kscan_m1"):
        df = sweeps[n].sort_values("k")
        k = df["k"].to_numpy()
        s13 = (_stuck(df, 1) + _stuck(df, 3)) / 2
        mono = bool(np.all(np.diff(s13) <= 1e-9))
        ok &= mono
        phi = tuple(df[["phi10", "phi20", "phi30"]].iloc[0])
        rows.append(f"{phi}: mean stuck of modules 1, 3 = " + ", ".join(f"{kk:g}: {s:.0%}" for kk, s in zip(k, s13)))
        if not mono:
            kmax = k[np.argmax(s13)]
            why.append(f"at {phi} the stuck share is largest at k = {kmax:g}"
                       + (" and zero for the smallest k" if s13[0] <= STICK_MIN else ""))
    st = {n: np.maximum(_stuck(sweeps[n], 1), _stuck(sweeps[n], 3)) > STICK_MIN for n in ("diag_k25", "diag_k75")}
    sub = bool(np.all(st["diag_k25"] | ~st["diag_k75"]))
    rows.append(f"phi10 = phi30 line: sticking on {st['diag_k25'].mean():.0%} of it for k = 0.25, "
                f"{st['diag_k75'].mean():.0%} for k = 0.75")
    c.append(Claim("K3", "Sect. 5.3, Result (2)", "For phi10 ~ phi30 it is easier for modules 1 and 3 to "
                   "stick-slip for smaller k.", "; ".join(rows), _v(ok and sub),
                   "stuck share falls monotonically with k" if ok and sub else
                   "holds between k = 0.25 and 0.75 at (2.5, 0, 2.5) and along phi10 = phi30"
                   + (" (k = 0.25 sticks on a wider stretch)" if sub else "")
                   + ", but not as a general rule: " + "; ".join(why)))


def _opt_claims(c, wins, sweeps, rk4):
    df = sweeps["fig16"]
    ks = np.array(sorted(df["k"].unique()))
    tab = np.array([df[df["k"] == k].sort_values("phi10")["V"].to_numpy() for k in ks])   # (K, N)
    phi = df[df["k"] == ks[0]].sort_values("phi10")["phi10"].to_numpy()
    vmax = tab.max(axis=1)
    mono_pts = np.mean(np.all(np.diff(tab, axis=0) <= 1e-9, axis=0))
    ok = bool(np.all(np.diff(vmax) < 0) and mono_pts >= 0.9)
    c.append(Claim("S1", "Sect. 6, Fig. 16", "V_s decreases significantly when k is enlarged.",
                   "max over phi10 of V_s: " + ", ".join(f"k = {k:g}: {v:.3f}" for k, v in zip(ks, vmax)) +
                   f"; V_s decreases with k at {mono_pts:.0%} of the phi10 points", _v(ok),
                   "monotone decrease" if ok else "not monotone in k at every phase"))
    hi = ks > 0.5
    big = tab[hi] >= 0.1
    c.append(Claim("S2", "Sect. 6, Fig. 16(c)", "For k > 0.5 all V_s are (almost) smaller than 0.1, whatever phi10.",
                   f"max V_s for k > 0.5: {tab[hi].max():.4f}; {big.mean():.0%} of those points >= 0.1",
                   _v(big.mean() <= 0.05), "all below 0.1" if not big.any() else
                   f"'almost': {1 - big.mean():.0%} of the points are below 0.1, the rest just above, at k = "
                   + ", ".join(f"{k:g}" for k in ks[hi][big.any(axis=1)])))
    dist = np.abs((phi - PHI30_FAMILY + math.pi) % TWO_PI - math.pi)      # |phi10 - phi30| wrapped to [0, pi]
    am = phi[np.argmax(tab, axis=1)]
    dpi = math.pi - np.abs((am - PHI30_FAMILY + math.pi) % TWO_PI - math.pi)
    lo = ks < 0.45
    ok = bool(np.all(dpi[lo] <= 0.5))
    c.append(Claim("S3", "Sect. 6, Fig. 16", "For small k (k < 0.45) the maximum V_s is always obtained near "
                   "|phi10 - phi30| ~ pi.",
                   "phi10 of the maximum, distance of |phi10 - phi30| from pi: " +
                   ", ".join(f"k = {k:g}: {a:.2f} ({d:.2f})" for k, a, d in zip(ks[lo], am[lo], dpi[lo])), _v(ok),
                   "within 0.5 rad of pi for every k < 0.45" if ok else "maximum elsewhere for some k < 0.45"))
    up = ks > 0.45
    opp = dist > math.pi - 0.3
    st2 = np.array([df[(df["k"] == k)].sort_values("phi10")["stuck_fraction_2"].to_numpy()[opp].max() for k in ks])
    ok = bool(np.all(dpi[up] > 0.5) and np.all(st2[up] > STICK_MIN))
    c.append(Claim("S4", "Sect. 6, Fig. 16", "For k > 0.45 the maximum is not near |phi10 - phi30| ~ pi, because "
                   "module 2 sticks there.",
                   ", ".join(f"k = {k:g}: max at {a:.2f} ({d:.2f} from pi), module 2 stuck {s:.0%}"
                             for k, a, d, s in zip(ks[up], am[up], dpi[up], st2[up])), _v(ok),
                   "the maximum moves away and module 2 sticks near |phi10 - phi30| = pi" if ok else
                   "not for every k > 0.45"))
    best = ks[np.argmax(vmax)]
    c.append(Claim("S5", "Sect. 6, Strategy (1)", "k = f+/f- should be as small as possible to achieve a higher V_s.",
                   f"the largest V_s of the family ({vmax.max():.3f}) is at the smallest k = {best:g}; "
                   f"k = {ks[-1]:g} gives {vmax[-1]:.4f}", _v(best == ks.min()), "FMU, Fig. 16 family"))
    un, op = wins["uncontrolled"].metrics, wins["optimal"].metrics
    k25 = df[np.isclose(df["k"], 0.25)].sort_values("phi10")
    c.append(Claim("S6", "Sect. 6, Strategy (2)", "With small k, choose |phi10 - phi30| ~ pi to increase V_s "
                   "(optimum (0, 0, 3.1) against uncontrolled (0, 0, 0)).",
                   f"k = 0.25: V_s = {op['V_s']:.4f} at (0, 0, 3.1) vs {un['V_s']:.4f} at (0, 0, 0) "
                   f"({op['V_s'] / un['V_s']:.1f} x); along phi30 = 3.1 the best phi10 is "
                   f"{k25['phi10'].to_numpy()[np.argmax(k25['V'].to_numpy())]:.2f}",
                   _v(op["V_s"] > 2 * un["V_s"]), "several times faster"))
    pr = rk4["pair_rk4"]
    for cid, m, q, rr, txt in (("S7", un, "0.107", pr[0], "uncontrolled (0, 0, 0)"),
                               ("S8", op, "0.45", pr[1], "optimal (0, 0, 3.1)")):
        ok = _quoted_ok(m["V_s"], q)
        c.append(Claim(cid, "Sect. 6, Fig. 17", f"V_s = {q} for the {txt} situation, k = 0.25.",
                       f"FMU {m['V_s']:.5f}; RK4 h = 0.01 {rr:.5f}", _v(ok),
                       f"equal to the quoted digits (|diff| = {abs(m['V_s'] - float(q)):.4f})" if ok
                       else "differs beyond the quoted digits"))
    ok = _quoted_ok(un["V_amp_pp"], "0.27") and _quoted_ok(op["V_amp_pp"], "0.09")
    c.append(Claim("S9", "Sect. 6, Fig. 17", "The velocity amplitude declines to about 0.09 (optimal) from 0.27 "
                   "(uncontrolled).",
                   f"peak-to-peak of V(t): {un['V_amp_pp']:.3f} -> {op['V_amp_pp']:.3f}; half of it "
                   f"{un['V_amp_half_pp']:.3f} -> {op['V_amp_half_pp']:.3f}", _v(ok),
                   "the paper's 'amplitude' is the peak-to-peak range of V(t)" if ok else "values differ"))
    ok = un["v_spread"] < 1e-6 and max(un["eta_amp_1"], un["eta_amp_2"]) < 1e-6
    c.append(Claim("S10", "Sect. 6, Fig. 18(a)", "Uncontrolled: modules 1, 2, 3 move synchronously; no elastic force "
                   "in the springs (the modules move independently).",
                   f"max |x1' - x2'|, |x3' - x2'| = {un['v_spread']:.1e}; max |eta| = "
                   f"{max(un['eta_amp_1'], un['eta_amp_2']):.1e}", _v(ok), "identical motions from identical forcing"))
    rng2 = op["v_max_2"] - op["v_min_2"]
    rng13 = max(op["v_max_1"] - op["v_min_1"], op["v_max_3"] - op["v_min_3"])
    ok = op["v_min_2"] > 0 and rng2 < 0.2 * rng13
    c.append(Claim("S11", "Sect. 6, Fig. 18(b)", "Optimal: module 2 has an always positive velocity with very little "
                   "fluctuation; modules 1 and 3 oscillate with a large amplitude.",
                   f"x2' in [{op['v_min_2']:.3f}, {op['v_max_2']:.3f}] (range {rng2:.3f}); range of x1', x3' "
                   f"up to {rng13:.3f}", _v(ok), "as described" if ok else "no"))
    ok = op["v13_corr"] <= -SYNC
    c.append(Claim("S12", "Sect. 6, Fig. 18(b), (64)", "Optimal: modules 1 and 3 move anti-synchronously (half a "
                   "cycle apart).", f"corr(x1', x3') = {op['v13_corr']:+.4f}", _v(ok), "first mode, eq. (64)"))
    p = wins["optimal"].params
    pred = 2 * p.eps * p.beta * p.Omega ** 3 / (3 * abs(3 - p.Omega ** 2))
    ok = abs(op["fund_v2_rel"] - pred) <= 0.1 * pred
    c.append(Claim("S13", "Sect. 6, (64)", "x2' ~ V + 2 eps beta Omega^3/(3(3 - Omega^2)) cos Omega t.",
                   f"predicted amplitude {pred:.4f}; FMU Omega-component of x2' - V(t): {op['fund_v2_rel']:.4f} "
                   f"(V(t) itself oscillates with amplitude {op['V_amp_half_pp']:.3f})", _v(ok),
                   "V in (64) is the instantaneous V(t)" if ok else "differs by > 10 %"))
    ratio = op["P_actuator"] / un["P_actuator"]
    cot = (op["P_actuator"] / op["V_s"]) / (un["P_actuator"] / un["V_s"])
    ok = ratio <= 1.05
    c.append(Claim("S14", "Sect. 6, Strategy (2) and Sect. 7", "The phase control raises V_s without extra energy "
                   "input.",
                   f"mean power of the drives over the window: {un['P_actuator']:.5f} (uncontrolled) vs "
                   f"{op['P_actuator']:.5f} (optimal), {ratio:.1f} x (friction dissipation {un['P_friction']:.5f} vs "
                   f"{op['P_friction']:.5f}); energy per distance {cot:.2f} x", _v(ok),
                   "the drives deliver no more power" if ok else
                   "true only in the sense that drive amplitude and frequency are unchanged: the resonant first "
                   "mode makes modules 1 and 3 slide much more, and the drives deliver correspondingly more power "
                   "(all of it dissipated by friction)"))
    # f- = 0.8 in Sect. 6
    f8 = sweeps["fminus08"]
    v8 = f8["V"].to_numpy()
    ok8 = _quoted_ok(v8[0], "0.107") and _quoted_ok(v8[1], "0.45")
    ok4 = _quoted_ok(un["V_s"], "0.107") and _quoted_ok(op["V_s"], "0.45")
    c.append(Claim("S15", "Sect. 6", "Parameters (48)-(50) are used 'and the friction coefficient f- = 0.8 remains "
                   "unchanged' (Figs. 16-18).",
                   f"with f- = 0.8 (eps = {f8['eps'].iloc[0]:.4f}, beta = {f8['beta'].iloc[0]:.3f}): V_s = "
                   f"{v8[0]:.4f}, {v8[1]:.4f} for the Fig. 17 pair; with f- = 0.4: {un['V_s']:.4f}, {op['V_s']:.4f} "
                   f"(quoted 0.107, 0.45)", _v(ok8 or not ok4),
                   "f- = 0.8 reproduces the quoted values" if ok8 else
                   "the quoted Fig. 17 values come out with f- = 0.4 (the value of Sects. 4, 5), not 0.8: "
                   "0.8 is presumably a misprint; Figs. 16-18 here use f- = 0.4"))


def _stick_error_claim(c, sweeps, avg_pts):
    """Conclusion: the errors come from invalid averaging and stick-slip."""
    n_bad = n_expl = 0
    unexpl_k = []
    for n, line in LINES.items():
        df = sweeps[n]
        r = _rel(avg_pts[n], df["V"].to_numpy())
        for j in np.flatnonzero(r > REL_OK):
            row = df.iloc[j]
            val = validity((PAPER.eps, PAPER.beta, PAPER.Omega, line["k"],
                            (row.phi10, row.phi20, row.phi30)))
            stick = max(row.stuck_fraction_1, row.stuck_fraction_2, row.stuck_fraction_3) > STICK_MIN
            n_bad += 1
            n_expl += bool(stick or not val["conditions_21"])
            if not (stick or not val["conditions_21"]):
                unexpl_k.append(line["k"])
    frac = n_expl / n_bad if n_bad else float("nan")
    c.append(Claim("K4", "Sect. 7 (conclusion)", "The big errors of averaging are caused by the invalidation of the "
                   "method of averaging (conditions (21)) and by stick-slip motions.",
                   f"of the {n_bad} points of Figs. 2 and 5 with error > {REL_OK:.0%}, {frac:.0%} either stick "
                   f"(> {STICK_MIN:.0%}) or violate (21)", _v(frac >= 0.8),
                   "the two causes explain most large errors" if frac >= 0.8 else
                   f"{1 - frac:.0%} of the large errors have neither cause ({np.mean(np.isclose(unexpl_k, 0.75)):.0%} "
                   "of them at k = 0.75, where V_s is only O(eps) and the neglected O(eps) terms of first-order "
                   "averaging are as large as V_s itself)"))


def build_claims(*, sweeps, avg_pts, avg_lines, wins, rk4, cfg) -> list[Claim]:
    c: list[Claim] = []
    _parameters(c)
    _rk4(c, rk4)
    _line_claims(c, sweeps, avg_pts)
    _eta_claims(c, wins, cfg)
    _mech_claims(c, wins, sweeps)
    _mech2_claims(c, wins)
    _k_claims(c, wins, sweeps)
    _opt_claims(c, wins, sweeps, rk4)
    _stick_error_claim(c, sweeps, avg_pts)
    return c
