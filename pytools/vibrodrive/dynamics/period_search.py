"""Search for periodic steady states of period p T, p >= 2 (issue 9: "the period
multiplicity"), and the reason none is found.

Why there is none.  For two solutions of eqs. (10)-(13) with the same parameters, the
difference d = (dx, dv) has the energy E(d) = |dv|^2 / 2 + (d eta_1^2 + d eta_2^2) / 2,
and dE/dt = -eps dv . (r(v) - r(v')) <= 0 because Coulomb friction is a monotone law
(r = k > 0 forward, -1 backward, anything in [-1, k] while stuck: r is the
subdifferential of k v+ + v-, for every k >= -1).  The drive cancels in d.  In the
dimensionless units E is half the squared Euclidean norm of z, so the stroboscopic map is
nonexpansive in that norm, ||P(z) - P(w)|| <= ||z - w||, and the monodromy matrix of
every orbit has spectral norm <= 1 (no multiplier outside the unit circle: no flip, no
fold with an unstable side).  For a nonexpansive map in a strictly convex norm the
fixed points of P^p form a convex set, P acts on it as an affine isometry, and the
midpoint of z and P(z) for P^2(z) = z is a fixed point of P.  Whenever a bounded orbit
exists P has a fixed point (the asymptotic centre of that orbit), so a period-p point
z != P(z) always lies on a segment of period-p points through a period-1 one: it is never
isolated, so never asymptotically stable.  Period-pT states exist only as neutral
families (example: k = 0, all modules sliding forward, Omega = 2, the first spring mode
free with period 2 T).

What the search does (`main`): at each parameter point it (1) shoots the period-1 orbit
(`orbits.shoot`, stable_only) and records its multipliers and the largest singular value
of its monodromy matrix, (2) settles from rest, sampling z once a period, and classifies
the settled state by the smallest p with z_n = z_{n-p} (`multiplicity`), (3) measures the
map's expansion ratio ||P(z) - P(w)|| / ||z - w|| on random pairs near the settled state,
and (4) where no stable period-1 orbit was found or settling looks periodic with p >= 2,
shoots p = 2, 3, 4 from the settled state.  Results: results/period_search.md.

    python -m vibrodrive.dynamics.period_search [--random 600] [--quick]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..fmu.simulation import driver
from ..parameters import Dimensionless
from .continuation import arclength
from .orbits import STATE_OUTPUTS, StroboscopicMap, relative_state, shoot

SUBHARMONIC = (2.0, 2.0 * math.sqrt(3.0))   # twice the spring eigenfrequencies 1 and sqrt(3)
SETTLED = 1e-9      # |z_n - z_{n-p}| (relative to max(1, |z|)) below this: period p
MOVING = 1e-5       # and |z_n - z_{n-1}| above this: not period 1
# the grids about each resonance: relative offsets of Omega, beta, k, phases
GRID_OFFSETS = (-0.03, -0.01, 0.0, 0.01, 0.03)
GRID_BETAS = (3.0, 10.0, 30.0, 100.0, 300.0)
GRID_KS = (0.0, 0.25, 0.75, 1.0)
GRID_PHIS = ((0.0, 0.0, 3.1), (0.0, 2.1, 4.2))
BRANCH_BETAS = (10.0, 30.0, 100.0)
BRANCH_KS = (0.1, 0.25, 0.75)
BRANCH_PHIS = ((0.0, 0.0, 3.1), (0.0, 2.1, 4.2))
BRANCH_BOUNDS = ((1.8, 2.2), (3.3, 3.65))


@dataclass
class Settling:
    """z sampled at t = n T after settling from rest."""
    z: np.ndarray            # the last samples, oldest first (at least 5)
    periods: int             # periods run from rest
    multiplicity: int | None  # smallest p <= 4 with z_n = z_{n-p}, None: not settled
    distances: tuple         # max |z_n - z_{n-p}| / max(1, |z_n|), p = 1..4
    to_orbit: tuple = ()     # with a reference orbit q: (||z_1 - q||, ||z_n - q||, largest rise of ||z_n - q||)


def multiplicity(zs, settled: float = SETTLED, moving: float = MOVING) -> tuple[int | None, tuple]:
    """(p, distances) of a sequence of stroboscopic samples (oldest first, at least 5):
    p is the smallest of 1..4 whose |z_n - z_{n-p}| is below `settled` (relative to
    max(1, |z_n|)) while, for p >= 2, |z_n - z_{n-1}| is above `moving`.  A slowly
    decaying oscillation with a multiplier near -1 has |z_n - z_{n-2}| far below
    |z_n - z_{n-1}| for a long time, but not below `settled` while it still moves."""
    zs = np.asarray(zs, float)
    if len(zs) < 5:
        raise ValueError("multiplicity needs at least 5 samples")
    scale = max(1.0, float(np.abs(zs[-1]).max()))
    d = tuple(float(np.abs(zs[-1] - zs[-1 - q]).max()) / scale for q in (1, 2, 3, 4))
    if d[0] <= settled:
        return 1, d
    for p in (2, 3, 4):
        # every sample of the last p must repeat, not only the newest one
        if all(np.abs(zs[-1 - j] - zs[-1 - j - p]).max() / scale <= settled for j in range(min(p, len(zs) - p)))\
                and d[0] > moving:
            return p, d
    return None, d


def settle(params: Dimensionless, fmu=None, max_periods: int = 3000, check_every: int = 100,
           tolerance: float = 1e-10, orbit=None) -> Settling:
    """Settle from rest, sampling z once a period, until `multiplicity` finds a period
    (checked every `check_every` periods) or `max_periods` have run.  orbit: z of a
    period-1 orbit; the Euclidean distance to it is followed (nonexpansive map: it can
    only fall)."""
    fmu = fmu or driver()
    values = params.to_dimensional().fmu_values()
    values["tolerance"] = tolerance
    read = fmu.reader(STATE_OUTPUTS)
    fmu.start(values)
    T = params.period
    keep = []
    p, d = None, (math.inf,) * 4
    n = 0
    q = None if orbit is None else np.asarray(orbit, float)
    first = last = None
    rise = 0.0
    for n in range(1, max_periods + 1):
        fmu.advance(n * T)
        g = read()
        keep.append(relative_state(g[1:4], g[4:7]))
        if q is not None:
            dist = float(np.linalg.norm(keep[-1] - q))
            if last is None:
                first = dist
            else:
                rise = max(rise, dist - last)
            last = dist
        if len(keep) > 9:
            keep.pop(0)
        if n >= 9 and (n % check_every == 0 or n == max_periods):
            p, d = multiplicity(keep)
            if p is not None:
                break
    return Settling(np.array(keep), n, p, d, () if q is None else (first, last, rise))


def expansion_ratio(pmap: StroboscopicMap, z, rng, pairs: int = 3, spread: float = 0.5) -> float:
    """max ||P(a) - P(b)|| / ||a - b|| over random pairs a, b near z (each coordinate
    perturbed by up to `spread` times max(1, |z|)); <= 1 for a nonexpansive map."""
    z = np.asarray(z, float)
    s = spread * max(1.0, float(np.abs(z).max()))
    worst = 0.0
    for _ in range(pairs):
        a = z + s * rng.uniform(-1, 1, 5) * rng.uniform(0.001, 1)
        b = z + s * rng.uniform(-1, 1, 5) * rng.uniform(0.001, 1)
        worst = max(worst, float(np.linalg.norm(pmap(a).z - pmap(b).z) / np.linalg.norm(a - b)))
    return worst


def search_point(params: Dimensionless, fmu, rng, max_periods: int = 3000) -> dict:
    """Everything the search records at one parameter point (see the module's docstring)."""
    row = {"eps": params.eps, "beta": params.beta, "Omega": params.Omega, "k": params.k,
           "phi": list(params.phi)}
    try:
        o1 = shoot(params, periods=1, fmu=fmu, stable_only=True)
        # stable only if converged: `stable` of a failed Newton is that of its last iterate
        row.update(p1_converged=o1.converged, p1_stable=bool(o1.converged and o1.stable), p1_V=o1.V,
                   p1_max_mu=float(np.abs(o1.multipliers).max()),
                   p1_max_sv=float(np.linalg.svd(o1.monodromy, compute_uv=False).max()))
    except (RuntimeError, np.linalg.LinAlgError) as e:
        o1 = None
        row.update(p1_converged=False, p1_stable=False, p1_error=str(e))
    st = settle(params, fmu, max_periods, orbit=o1.z if o1 is not None and o1.converged else None)
    row.update(settle_periods=st.periods, settle_multiplicity=st.multiplicity,
               settle_distances=list(st.distances))
    if st.to_orbit:
        row["to_p1"] = list(st.to_orbit)
    if o1 is not None and o1.converged:
        row["settled_minus_p1"] = float(np.abs(st.z[-1] - o1.z).max())
    pmap = StroboscopicMap(params, fmu=fmu)
    row["expansion_ratio"] = expansion_ratio(pmap, st.z[-1], rng)
    row["higher"] = []
    if not row["p1_stable"] or (st.multiplicity or 1) > 1:
        for p in (2, 3, 4):
            try:
                o = shoot(params, z0=st.z[-1], periods=p, fmu=fmu, stable_only=True)
            except (RuntimeError, np.linalg.LinAlgError) as e:
                row["higher"].append({"p": p, "error": str(e)})
                continue
            # the orbit's own period: P(z) against z (a period-1 orbit is also a fixed point of P^p)
            moved = float(np.abs(pmap(o.z).z - o.z).max()) if o.converged else None
            row["higher"].append({"p": p, "converged": o.converged, "stable": o.stable,
                                  "max_mu": float(np.abs(o.multipliers).max()),
                                  "P_z_minus_z": moved, "V": o.V})
    return row


def cases(n_random: int, seed: int = 0, quick: bool = False):
    """(group, params) of the search: random points over the whole space, and grids at
    the subharmonic resonances Omega = 2, 2 sqrt(3) and the primary ones 1, sqrt(3).

    eps only scales lengths (x = eps y removes it from eqs. (10)-(13)), so beta, Omega,
    k and the phase differences are what matter; eps is sampled anyway."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_random):
        out.append(("random", Dimensionless(
            eps=float(10 ** rng.uniform(-2.7, -0.7)), beta=float(10 ** rng.uniform(-0.3, 2.7)),
            Omega=float(10 ** rng.uniform(math.log10(0.3), math.log10(5.0))), k=float(rng.uniform(0, 1)),
            phi=(0.0, float(rng.uniform(0, 2 * math.pi)), float(rng.uniform(0, 2 * math.pi))))))
    offsets = GRID_OFFSETS if not quick else (-0.02, 0.0, 0.02)
    betas = GRID_BETAS if not quick else (10.0, 100.0)
    ks = GRID_KS if not quick else (0.25, 0.75)
    phis = GRID_PHIS if not quick else ((0.0, 0.0, 3.1),)
    for centre in SUBHARMONIC + (1.0, math.sqrt(3.0)):
        for dO in offsets:
            for beta in betas:
                for k in ks:
                    for phi in phis:
                        out.append((f"Omega near {centre:.4g}", Dimensionless(
                            Omega=centre * (1 + dO), beta=beta, k=k, phi=phi)))
    return out


def branch_cases(quick: bool = False):
    """(params, bounds) of pseudo-arclength branches over Omega through the subharmonic
    resonances, where a flip would be born (a multiplier near -1)."""
    out = []
    for lo, hi in BRANCH_BOUNDS:
        for beta in ((30.0,) if quick else BRANCH_BETAS):
            for k in ((0.25,) if quick else BRANCH_KS):
                for phi in (((0.0, 0.0, 3.1),) if quick else BRANCH_PHIS):
                    out.append((Dimensionless(Omega=lo, beta=beta, k=k, phi=phi), (lo, hi)))
    return out


def _summary(rows: list, branches: list, seconds: float, command: str) -> str:
    n = len(rows)
    groups = {}
    for r in rows:
        groups.setdefault(r["group"], []).append(r)
    p1 = [r for r in rows if r["p1_stable"]]
    sv = [r["p1_max_sv"] for r in rows if "p1_max_sv" in r]
    mu = [r["p1_max_mu"] for r in rows if "p1_max_mu" in r]
    ratio = [r["expansion_ratio"] for r in rows]
    mult = {}
    for r in rows:
        mult[r["settle_multiplicity"]] = mult.get(r["settle_multiplicity"], 0) + 1
    near2 = [r for r in rows if r["settle_multiplicity"] is None
             and r["settle_distances"][1] < 1e-2 * r["settle_distances"][0]]
    higher = [h for r in rows for h in r["higher"]]
    stable_higher = [h for h in higher if h.get("converged") and h.get("stable")]
    genuine = [h for h in stable_higher if h["P_z_minus_z"] is not None and h["P_z_minus_z"] > 1e-6]
    outside = sum(m > 1 + 1e-9 for m in mu) + sum(b["max_abs_multiplier"] > 1 + 1e-9 for b in branches
                                                   if b["points"])
    tracked = [r for r in rows if r.get("to_p1")] or [{"to_p1": [1.0, 1.0, float("nan")]}]
    unsettled_tracked = [r for r in rows if r.get("to_p1") and r["settle_multiplicity"] is None and r["to_p1"][0] > 0]
    unsettled = [r for r in rows if r["settle_multiplicity"] is None]
    is_slow = [r for r in unsettled if r["p1_stable"] and r.get("to_p1") and r["to_p1"][1] < r["to_p1"][0]]
    slow = len(is_slow)
    k0 = sum(1 for r in unsettled if r not in is_slow and r["k"] == 0)
    at_res = [r for r in unsettled if r not in is_slow and r["k"] > 0
              and min(abs(r["Omega"] - 1), abs(r["Omega"] - math.sqrt(3))) < 1e-12]
    res = len(at_res)
    others = [r for r in unsettled if r not in is_slow and r["k"] > 0 and r not in at_res]
    other = len(others)
    neutral = sum(1 for r in rows if r["p1_converged"] and r.get("p1_max_mu", 0) >= 1 - 1e-9)
    rest = sum(1 for r in rows if r["p1_converged"] and r.get("p1_max_mu", 0) >= 1 - 1e-9 and r["p1_V"] == 0)
    fall = float(np.exp(np.mean([np.log(r["to_p1"][0] / max(r["to_p1"][1], 1e-300)) for r in unsettled_tracked]))
                 if unsettled_tracked else math.nan)
    far = [r for r in rows if r["p1_stable"] and r["settle_multiplicity"] == 1 and r.get("settled_minus_p1", 0) > 1e-6]
    lines = [
        "# Search for stable periodic orbits of period 2T, 3T, 4T (issue 9)", "",
        f"Command: `{command}` ({seconds / 60:.0f} min). Data: results/period_search.json.", "",
        "## Result", "",
        (f"No stable periodic orbit of period pT with p >= 2 at any of the {n} parameter points"
         + (", and no Floquet multiplier outside the unit circle on any orbit or branch." if not outside else
            f"; {outside} orbits have a multiplier outside the unit circle (see below).")
         + " This is not a gap in the search: such an orbit cannot exist (next section). "
           "The numbers below check that argument." if not genuine else
         f"FOUND {len(genuine)} stable orbits with p >= 2 and P(z) != z: see results/period_search.json."), "",
        "## Why none exists", "",
        "Take two solutions with the same parameters. The difference d = (dx, dv) has energy",
        "E(d) = |dv|^2/2 + (d eta_1^2 + d eta_2^2)/2 (unit masses and springs in the",
        "dimensionless units), and dE/dt = -eps dv . (r(v) - r(v')) <= 0. This holds because",
        "Coulomb friction is monotone: r = k forward, -1 backward, anything in [-1, k] while stuck,",
        "for every k >= -1. The drive is the same for both solutions, so it cancels in d. So the",
        "stroboscopic map is nonexpansive in the plain Euclidean norm of",
        "z = (eta_1, eta_2, v_1, v_2, v_3): ||P(z) - P(w)|| <= ||z - w||. The monodromy matrix",
        "of every orbit therefore has all singular values <= 1, and no multiplier can leave the",
        "unit circle. That rules out flips, folds with an unstable side and Neimark-Sacker points.",
        "For a nonexpansive map in a strictly convex norm, the fixed points of P^p form a convex",
        "set on which P acts as an affine isometry. If P^2(z) = z, the midpoint of z and P(z)",
        "is a fixed point of P. Any bounded orbit gives P a fixed point (the orbit's asymptotic",
        "centre). So a period-p point with P(z) != z always lies on a segment of period-p points",
        "through a period-1 orbit. It is never isolated, so it is never asymptotically stable.",
        "The same argument shows that a strictly stable period-1 orbit attracts every start, and",
        "that two isolated period-1 orbits cannot coexist. Period-p states exist only as neutral",
        "families: for example k = 0, all modules sliding forward and Omega = 2, where the first",
        "spring mode runs free with period 2T (tests/test_period_multiplicity.py).", "",
        "## What was searched", "",
        "| group | points |", "|---|---|",
        *[f"| {g} | {len(v)} |" for g, v in groups.items()], "",
        "Random points: eps log-uniform in [0.002, 0.2]; beta log-uniform in [0.5, 500];",
        "Omega log-uniform in [0.3, 5]; k uniform in [0, 1]; phi = (0, U(0, 2 pi), U(0, 2 pi)).",
        "A common phase only shifts time. eps only scales lengths (x = eps y removes it), so",
        "beta, Omega, k and the phase differences are what matter. The grids use the paper's",
        "eps, with Omega = centre x (1 + offset) about the centres 2, 2 sqrt(3), 1 and sqrt(3).",
        f"Full run: offsets {GRID_OFFSETS}, beta {GRID_BETAS}, k {GRID_KS}, phi {GRID_PHIS}.", "",
        "At each point:",
        "1. The period-1 orbit is shot (`shoot`, stable_only). Its multipliers are recorded,",
        "   and so is the largest singular value of its monodromy matrix (the FMU's",
        "   sensitivities).",
        "2. The chain settles from rest with z sampled once a period, up to 3000 periods,",
        "   checked every 100. The settled state's period is the smallest p <= 4 with",
        f"   |z_n - z_(n-p)| <= {SETTLED:g} (relative), and for p >= 2 also |z_n - z_(n-1)| > {MOVING:g}.",
        "3. The map's expansion ratio ||P(a) - P(b)|| / ||a - b|| is measured on 3 random pairs",
        "   near the settled state.",
        "4. If no stable period-1 orbit was found, or settling looked like period p >= 2,",
        "   shoot(periods=2, 3, 4) starts from the settled state, and P(z) - z is measured at",
        "   any orbit it finds.", "",
        "## Numbers", "",
        f"- Period-1 orbit converged and stable: {len(p1)} of {n}. Converged but not stable: "
        f"{sum(1 for r in rows if r['p1_converged'] and not r['p1_stable'])}. Not converged: "
        f"{sum(1 for r in rows if not r['p1_converged'])}.",
        f"- Largest multiplier modulus over all shot orbits: {max(mu):.12f}. Largest singular value "
        f"of a monodromy matrix: {max(sv):.12f}. Points with |mu| > 1 + 1e-9: "
        f"{sum(m > 1 + 1e-9 for m in mu)}.",
        f"- Largest expansion ratio of the map: {max(ratio):.12f} (bound 1). Median: {np.median(ratio):.4f}.",
        "- Settled multiplicity (points): " + ", ".join(
            f"{'not settled in 3000 periods' if k is None else f'p = {k}'}: {v}"
            for k, v in sorted(mult.items(), key=lambda kv: (kv[0] is None, kv[0] or 0))) + ".",
        f"- Unsettled points that look like period 2 (|z_n - z_(n-2)| < 1e-2 |z_n - z_(n-1)|): {len(near2)}.",
        "  These are slowly decaying oscillations with a multiplier near -1, not period-2 orbits.",
        "  Each of them has a stable period-1 orbit: "
        f"{sum(1 for r in near2 if r['p1_stable'])} of {len(near2)}.",
        f"- Settled to period 1 away from the shot period-1 orbit (> 1e-6): {len(far)}"
        + ("." if not far else
           f", {sum(1 for r in far if abs(r['p1_V']) < 1e-9 and r['settle_distances'][0] == 0)} of them at rest"
           " (settled z = 0, V_s = 0). There the fixed points of P form a segment of stuck states with small"
           " stretches, as the convexity says. The shot orbit is its end, where modules slip for a"
           " moment, and its multipliers (below 1) are one-sided."),
        "- Not settled, by kind:",
        f"  - a stable period-1 orbit q, and the distance to q fell (slow convergence, |mu| near 1): {slow};",
        f"  - k = 0, where sliding forward is frictionless and orbits come in neutral families: {k0};",
        f"  - Omega exactly at a resonance 1 or sqrt(3), where the relative motion grows without bound: {res};",
        f"  - other: {other}. Of these, {sum(1 for r in others if r['k'] <= 0.12)} have k <= 0.12 (forward sliding"
        f" nearly frictionless) and {sum(1 for r in others if r['k'] > 0.12 and r['beta'] >= 100)} have beta >= 100",
        "    near a resonance (Newton failed for p = 1 on a large orbit, and the state is still spinning up);",
        f"    {sum(1 for r in others if r['k'] > 0.12 and r['beta'] < 100)} are neither. The multiplier modulus at their last",
        f"    Newton iterate is at least {min(r.get('p1_max_mu', 1) for r in others) if others else float('nan'):.4f}.",
        f"- Neutral period-1 orbits (converged, max |mu| >= 1 - 1e-9): {neutral}. These include the state",
        "  at rest below the stick threshold (z = 0): any small stretch stays, so the stretches have",
        f"  multiplier 1 ({rest} points with V_s = 0).",
        f"- Distance ||z_n - q|| to the shot period-1 orbit q along the settling runs ({len(tracked)} runs):",
        f"  its largest rise over one period anywhere is {max(r['to_p1'][2] for r in tracked):.1e}. A",
        "  nonexpansive map allows none; the rise is the FMU's error. In the runs that did not settle",
        "  it fell on average by a factor",
        f"  {fall:.3g}"
        f" ({len(unsettled_tracked)} runs). These runs converge slowly to q.",
        f"- shoot(periods=p >= 2) attempts: {len(higher)}. Converged and stable: {len(stable_higher)}. "
        f"Stable with P(z) != z (> 1e-6): {len(genuine)}.",
    ]
    if stable_higher:
        lines.append("  Every converged stable one is the period-1 orbit, found again as a fixed point of P^p "
                     f"(largest |P(z) - z| {max(h['P_z_minus_z'] for h in stable_higher):.1e}).")
    if branches:
        nb = len(branches)
        lines += ["", "## Continuation through the subharmonic resonances", "",
                  f"{nb} pseudo-arclength branches over Omega in {BRANCH_BOUNDS} (full run: beta {BRANCH_BETAS}, "
                  f"k {BRANCH_KS}, phi {BRANCH_PHIS}), {sum(b['points'] for b in branches)} orbits:",
                  f"- largest |mu| {max(b['max_abs_multiplier'] for b in branches if b['points']):.12f}, "
                  "closest approach of a multiplier to -1: "
                  f"{min(b['min_distance_to_minus_1'] for b in branches if b['points']):.3g};",
                  f"- flips labelled: {sum(b['flips'] for b in branches)}; folds: {sum(b['folds'] for b in branches)}; "
                  f"branches that reached their far end: {sum(b['complete'] for b in branches)} of {nb}."]
    lines += ["", "## Consequence for the code", "",
              "`steady_state_shooting` tries p = 2, 3, 4 only after p = 1 gave no stable orbit. A stable",
              "orbit it then finds can only be the period-1 orbit, found again as a fixed point of P^p.",
              "It used to report that orbit as \"period pT\". Example: Omega = 2.06, beta = 300, k = 0.25,",
              "phi = (0, 2.1, 4.2). There Newton for p = 1 fails from all its starts, and p = 2 converges",
              "from 12 time units of settling. It now shoots again with each divisor of p from the orbit's z",
              "(`orbits.smallest_period`) and reports period 1T, V_s = 24.3803033. Long settling",
              "(t_settle = 1e5) gives 24.3803035 (`tests/test_period_multiplicity.py`). So the p >= 2 loop",
              "only helps when Newton fails for p = 1."]
    return "\n".join(lines) + "\n"


def _rounded(x):
    """Floats to 10 significant digits (the JSON's size), recursively."""
    if isinstance(x, float):
        return float(f"{x:.10g}")
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_rounded(v) for v in x]
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="search for stable periodic orbits of period 2T, 3T, 4T")
    ap.add_argument("--random", type=int, default=600, help="random points over the whole parameter space")
    ap.add_argument("--quick", action="store_true", help="smaller grids and branches")
    ap.add_argument("--max-periods", type=int, default=3000)
    ap.add_argument("--no-branches", action="store_true")
    ap.add_argument("--out", type=Path, default=Path("results/period_search.md"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--summary-only", action="store_true", help="rewrite the .md from the .json beside it")
    args = ap.parse_args(argv)
    if args.summary_only:
        data = json.loads(args.out.with_suffix(".json").read_text())
        args.out.write_text(_summary(data["points"], data["branches"], data.get("seconds", 0.0),
                                     data.get("command", "")))
        return 0
    command = "python -m vibrodrive.dynamics.period_search " + " ".join(argv if argv is not None else sys.argv[1:])
    t0 = time.time()
    fmu = driver()
    rng = np.random.default_rng(args.seed + 1)
    rows = []
    for group, p in tqdm(cases(args.random, args.seed, args.quick), desc="points", unit="pt"):
        row = search_point(p, fmu, rng, args.max_periods)
        row["group"] = group
        rows.append(row)
    branches = []
    if not args.no_branches:
        for p, bounds in tqdm(branch_cases(args.quick), desc="branches", unit="br"):
            br = arclength(p, "Omega", bounds, ds=0.02, fmu=fmu, max_steps=300, parameter_scale=0.1)
            mus = [o.multipliers for o in br.orbits]
            kinds = [k for _, _, k, _ in br.labels]
            branches.append({"beta": p.beta, "k": p.k, "phi": list(p.phi), "bounds": list(bounds),
                             "points": len(br.values), "message": br.message,
                             "max_abs_multiplier": max((float(np.abs(m).max()) for m in mus), default=None),
                             "min_distance_to_minus_1": min((float(np.abs(m + 1).min()) for m in mus), default=None),
                             "flips": kinds.count("flip"), "folds": kinds.count("fold"),
                             "end": br.values[-1] if br.values else None,
                             "complete": bool(br.values) and br.values[-1] >= bounds[1] - 1e-6})
    seconds = time.time() - t0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(_summary(rows, branches, seconds, command))
    data = _rounded({"command": command, "seconds": seconds, "points": rows, "branches": branches})
    args.out.with_suffix(".json").write_text(json.dumps(data, separators=(",", ":"), default=float))
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
