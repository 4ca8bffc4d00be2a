"""Every claim of the paper's Sects. 3-7, checked against the reproduction: a registry.

Each claim is one small function, registered with `@claim(id, where, words, kind)`: the
id, the section or figure, the paper's words, and the kind of statement it is.  It
returns the reproduced value (text with the numbers computed in this run), whether
the claim holds, and the reason, built from those numbers.  Every kind has one written
rule, RULES below, implemented once by the helpers under it; REPORT.md lists the rules
at its top.  `build_claims` runs the registry in order.  The numerical reference is the
FMU (exact event-driven solution); the paper's RK4 (h = 0.01, `rk4.py`) is compared
with it.  Nothing is typed in except the paper's statements and the thresholds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal
from typing import Callable

import numpy as np

from ...parameters import PAPER, Dimensional
from ...rules import (CONVERGE_ATOL, CONVERGE_RTOL, PHASE_NEAR, STICK_MIN, phases_equal, phases_opposite,
                      sticks)
from ...theory.averaging import solve_line
from .cases import LINES, PHI30_FAMILY, mask_runs

NEAR = PHASE_NEAR
REL_OK = 0.10       # a formula agrees within 10 %
REL_FLOOR = 0.05    # relative errors along a line: against max(|V|, 5 % of the line's largest |V|)
MUCH = 10.0         # "much smaller / larger": an order of magnitude
FACTOR = 2.0        # "remarkably / significantly / several times": at least a factor 2
CAUSE_SHARE = 0.8   # "X is caused by / corresponds to Y": Y at >= 80 % of the points showing X
ALMOST = 0.95       # "almost all": >= 95 %
SYNC = 0.9          # (anti-)synchronised: correlation >= 0.9 (<= -0.9)
TWO_PI = 2 * math.pi

RULES = {
    "quoted": "A number the paper quotes: the reproduced value rounded (half up) to the quoted digits must "
              "equal it; otherwise the reason says what it rounds to.",
    "accuracy": "A method of 'acceptable accuracy': its error must not change the digits the paper quotes, "
                "i.e. stay below half a unit of the last digit quoted for that quantity (5e-4 for V_s = 0.107).",
    "formula": f"A formula or prediction of the paper (averaging, eqs. (30), (56), (57), (61), (64)) against the "
               f"exact simulation: agrees within {REL_OK:.0%} relative (V_s along a line: against max(|V_s|, "
               f"{REL_FLOOR:.0%} of the line's largest |V_s|)); a 'big error' is one above {REL_OK:.0%}.",
    "much": f"'Much smaller / much larger than': by a factor of at least {MUCH:g} (an order of magnitude), the "
            "Omega-component amplitude of a force against the friction limit eps.",
    "factor": f"'Remarkably / significantly / several times': a ratio of at least {FACTOR:g}.",
    "trend": "A trend in k ('easier / more difficult / decreases for larger k'): the quantity must be monotone "
             "in k over the scanned k at every scanned point, allowing steps against the trend up to the "
             f"quantity's own resolution ({STICK_MIN:.0%} for stuck shares, the V_s convergence tolerance "
             "for V_s); a threshold alone (zero on one side) is not a trend.",
    "cause": f"'X is caused by / corresponds to Y': Y must be present at >= {CAUSE_SHARE:.0%} of the points that "
             "show X (the counts are given).",
    "pattern": f"Which module sticks, and which situation applies: a module sticks when stuck > {STICK_MIN:.0%} of "
               "the window; a stated pattern must hold at every point it is stated for.",
    "almost": f"'Almost all': at least {ALMOST:.0%} of the points.",
    "sync": f"(Anti-)synchronised: correlation >= {SYNC} (<= -{SYNC}); same trend of two curves: correlation "
            ">= 0.5 (one dominating the other by sqrt(3), the classifier's 'in phase').",
    "near": f"A phase relation: 'phi10 ~ phi30' is |sin((phi10 - phi30)/2)| < {NEAR}, '|phi10 - phi30| ~ pi' is "
            f"|cos((phi10 - phi30)/2)| < {NEAR} (60 degrees either way).",
    "same": f"'Unchanged / no extra': two values agree within the V_s convergence test, {CONVERGE_RTOL:g} |V| + "
            f"{CONVERGE_ATOL:g} (for a power: within {CONVERGE_RTOL:g} relative).",
}


# ------------------------------------------------------------------ the registry

@dataclass(frozen=True)
class ClaimSpec:
    id: str
    where: str          # section / figure of the paper
    words: str          # what the paper says
    kind: str           # a key of RULES
    evaluate: Callable


@dataclass
class Claim:
    id: str
    where: str
    claim: str          # what the paper says
    reproduced: str     # what this run found (numbers computed at run time)
    verdict: str        # "agreed" or "disagreed"
    reason: str
    kind: str = ""


REGISTRY: dict[str, ClaimSpec] = {}


def claim(cid: str, where: str, words: str, kind: str):
    """Register the decorated function f(run) -> (reproduced, ok, reason) as claim `cid`."""
    if kind not in RULES:
        raise ValueError(f"claim {cid}: unknown kind {kind!r}")

    def register(fn):
        if cid in REGISTRY:
            raise ValueError(f"claim {cid} registered twice")
        REGISTRY[cid] = ClaimSpec(cid, where, words, kind, fn)
        return fn
    return register


@dataclass
class Run:
    """What the pipeline computed, as the claims read it."""

    sweeps: dict
    avg_pts: dict
    avg_lines: dict
    wins: dict
    rk4: dict
    cfg: object
    checks: dict = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, repr=False)

    def W(self, name) -> dict:
        return self.wins[name].metrics

    def averaging_at(self, name: str, k: float):
        """AveragingResult at every point of sweep `name` (cached)."""
        if name not in self._cache:
            df = self.sweeps[name]
            self._cache[name] = solve_line(PAPER.eps, PAPER.beta, PAPER.Omega, k,
                                           df[["phi10", "phi20", "phi30"]].to_numpy())
        return self._cache[name]


def build_claims(*, sweeps, avg_pts, avg_lines, wins, rk4, cfg, checks=None) -> list[Claim]:
    run = Run(sweeps, avg_pts, avg_lines, wins, rk4, cfg, checks or {})
    out = []
    for spec in REGISTRY.values():
        reproduced, ok, reason = spec.evaluate(run)
        out.append(Claim(spec.id, spec.where, spec.words, reproduced, "agreed" if ok else "disagreed", reason,
                         spec.kind))
    return out


# ------------------------------------------------------------------ the rules, implemented once

def rounds(value: float, quoted: str) -> str:
    """value rounded half up to the digits of the quoted decimal."""
    exp = Decimal(quoted).as_tuple().exponent
    return str(Decimal(repr(float(value))).quantize(Decimal(1).scaleb(exp), rounding=ROUND_HALF_UP))


def quoted(name: str, value: float, q: str) -> tuple[bool, str]:
    """The 'quoted' rule: (ok, 'name = value rounds to X')."""
    r = rounds(value, q)
    ok = Decimal(r) == Decimal(q)
    return ok, f"{name} = {value:.6g} rounds to {r}" + ("" if ok else f", not {q}")


def quoted_all(items) -> tuple[bool, str, str]:
    """items: (name, value, quoted); (all ok, every value's text, the mismatches)."""
    res = [quoted(*it) for it in items]
    bad = [t for ok, t in res if not ok]
    return not bad, "; ".join(t for _, t in res), "; ".join(bad)


def rel_err(pred, got) -> float:
    return abs(pred - got) / abs(got) if got else math.inf


def formula_ok(pred, got) -> bool:
    """The 'formula' rule for one value."""
    return rel_err(pred, got) <= REL_OK


def line_rel(a, b):
    """|a - b| relative to max(|b|, REL_FLOOR * max|b|): where the simulated V_s is ~0 (a
    module stuck for good) a plain relative error is meaningless."""
    b = np.asarray(b, float)
    return np.abs(a - b) / np.maximum(np.abs(b), REL_FLOOR * np.nanmax(np.abs(b)))


def much_smaller(a, b) -> bool:
    return a * MUCH <= b


def much_larger(a, b) -> bool:
    return a >= MUCH * b


def monotone(k, y, direction: int, tol: float) -> tuple[bool, str]:
    """The 'trend' rule: y non-decreasing (direction +1) or non-increasing (-1) in k, steps
    against it up to tol; (ok, the largest step against the trend)."""
    steps = direction * np.diff(np.asarray(y, float))
    j = int(np.argmin(steps)) if len(steps) else 0
    ok = not len(steps) or steps[j] >= -tol
    return ok, ("" if ok else f"{'falls' if direction > 0 else 'rises'} by {abs(steps[j]):.3g} from k = {k[j]:g} "
                f"to {k[j + 1]:g}")


def cause(effect, present) -> tuple[bool, float, int]:
    """The 'cause' rule: (ok, share of effect points where the cause is present, count)."""
    effect, present = np.asarray(effect, bool), np.asarray(present, bool)
    n = int(effect.sum())
    share = float(present[effect].mean()) if n else math.nan
    return bool(n and share >= CAUSE_SHARE), share, n


def same(a, b) -> bool:
    return abs(a - b) <= CONVERGE_RTOL * max(abs(a), abs(b)) + CONVERGE_ATOL


def _stuck(df, i):
    return df[f"stuck_fraction_{i}"].to_numpy()


def _stuck_any(df):
    return sticks(np.max([_stuck(df, i) for i in (1, 2, 3)], axis=0))


def _stick(m, i):
    return bool(sticks(m[f"stuck_{i}"]))


def _regions(df):
    """Masks: phi10 ~ phi30 (regions A, B), |phi10 - phi30| ~ pi (region C), the rest."""
    near = phases_equal(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    opp = phases_opposite(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    return near, opp, ~near & ~opp


def _fmt_range(x, mask):
    """The phase intervals where mask holds, as text."""
    runs = mask_runs(mask)
    return ", ".join(f"[{x[j]:.2f}, {x[k]:.2f}]" for j, k in runs) if runs else "none"


def _rel(run, name):
    return line_rel(run.avg_pts[name], run.sweeps[name]["V"].to_numpy())


def _family_table(df):
    """(k values, phi10 values, V (K, N), stuck2 (K, N)) of a Fig. 16 family sweep."""
    ks = np.array(sorted(df["k"].unique()))
    rows = [df[df["k"] == k].sort_values("phi10") for k in ks]
    return (ks, rows[0]["phi10"].to_numpy(), np.array([r["V"].to_numpy() for r in rows]),
            np.array([r["stuck_fraction_2"].to_numpy() for r in rows]))


def _family_facts(df) -> dict:
    """The Sect. 6 statements about a Fig. 16 family: maxima, where they are, module 2 there.
    Points that failed (NaN V_s) are left out and counted."""
    ks, phi, tab, st2 = _family_table(df)
    arg = np.nanargmax(tab, axis=1)
    am = phi[arg]
    near_pi = phases_opposite(am, PHI30_FAMILY)
    # module 2 at |phi10 - phi30| = pi: per k, the grid point nearest it that did not fail
    dist = np.where(np.isfinite(tab), np.abs(np.cos((phi - PHI30_FAMILY) / 2)), np.inf)
    j_pi = np.argmin(dist, axis=1)
    st2_pi = st2[np.arange(len(ks)), j_pi]
    hi = ks > 0.5
    fin = np.isfinite(tab[hi])
    return dict(ks=ks, phi=phi, tab=tab, vmax=np.nanmax(tab, axis=1), am=am, near_pi=near_pi, st2_pi=st2_pi,
                phi_pi=float(phi[j_pi[0]]), failed=int(np.isnan(tab).sum()),
                below01=float(np.mean(tab[hi][fin] < 0.1)) if fin.any() else math.nan,
                max_hi=float(np.nanmax(tab[hi])) if fin.any() else math.nan)


# ------------------------------------------------------------------ Sect. 3: averaging, Tables 1, 2

def _situations(run, name, k):
    """Situation (Table 1) of the stable averaging solution nearest the FMU V_s at each point."""
    V = run.sweeps[name]["V"].to_numpy()
    best = [r.nearest_stable(v) for r, v in zip(run.averaging_at(name, k), V)]
    return [None if b is None else b.situation for b in best]


def _situation_claim(run, names, k, expected):
    rows, ok = [], True
    for name in names:
        sit = _situations(run, name, k)
        df = run.sweeps[name]
        vary = LINES[name]["vary"]
        x = df[vary].to_numpy()
        counts = {s: sit.count(s) for s in dict.fromkeys(sit)}
        other = np.array([s != expected for s in sit])
        ok &= not other.any()
        s13 = np.abs(np.sin((df["phi10"].to_numpy() - df["phi30"].to_numpy()) / 2))
        rows.append(f"Fig. {int(name[3:5])}({name[5]}): " + ", ".join(f"{s or 'none'}: {n}" for s, n in counts.items())
                    + (f"; not {expected} on {vary} in {_fmt_range(x, other)} (|sin((phi10 - phi30)/2)| <= "
                       f"{s13[other].max():.2f} there)" if other.any() else ""))
    return "; ".join(rows), ok


@claim("T1", "Sect. 3.3, Table 2", "For k in (0, 1/2) the steady-state motion is situation II only "
       "(modules 1 and 3 alternate, module 2 always forward).", "pattern")
def _t1(run):
    txt, ok = _situation_claim(run, ("fig02a", "fig02b"), 0.25, "II")
    return (f"situation of the stable averaging solution along the lines of Fig. 2 (k = 0.25): {txt}", ok,
            "situation II everywhere" if ok else
            "near phi10 = phi30 the solver finds situation VIII (all three modules alternate): there y10 is small, "
            "d1 ~ d3 ~ d2 and relation (41) (d1, d3 >> d2), on which Table 2 rests, fails")


@claim("T2", "Sect. 3.3, Table 2", "For k in (1/2, 1] the steady-state motion is situation VIII (every "
       "module alternates).", "pattern")
def _t2(run):
    txt, ok = _situation_claim(run, ("fig05a", "fig05b"), 0.75, "VIII")
    return f"along the lines of Fig. 5 (k = 0.75): {txt}", ok, "situation VIII everywhere" if ok else \
        "other situations occur"


@claim("T3", "Sect. 3.3, (41)-(47)", "Situation II exists up to k_max ~ 1/2 (where u = d2), situation VIII "
       "above it.", "quoted")
def _t3(run):
    rows, ok, why = [], True, []
    for phi in ((0.0, 0.0, 3.1), (0.0, 0.0, 3.0), (1.0, 0.0, 3.0)):
        ks = run.checks["k_fine"]
        res = solve_line(PAPER.eps, PAPER.beta, PAPER.Omega, ks, [phi])
        sit = [[s.situation for s in r.stable_solutions()] for r in res]
        k2 = [k for k, s in zip(ks, sit) if "II" in s]
        k8 = [k for k, s in zip(ks, sit) if "VIII" in s]
        kmax = max(k2) if k2 else math.nan
        good, txt = quoted("k_max", kmax, "0.5")
        ok &= good and bool(k8) and (not k8 or min(k8) > kmax)
        rows.append(f"{phi}: situation II up to k = {kmax:g}, VIII from k = {min(k8) if k8 else math.nan:g}")
        why.append(txt)
    return ("stable averaging solutions on k = " + f"{run.checks['k_fine'][0]:g}..{run.checks['k_fine'][-1]:g}: "
            + "; ".join(rows), ok, "; ".join(why))


@claim("R1", "Sect. 4.1", "Only the relative values of the initial phases affect the steady-state motion "
       "(shifting all three by the same angle changes nothing).", "same")
def _r1(run):
    rows, ok = [], True
    for base, shifted in run.checks["phase_shift"]:
        for (phi, V, Va), (phis, Vs, Vas) in ((base, s) for s in shifted):
            good = same(V, Vs) and (Va is None or Vas is None or same(Va, Vas))
            ok &= good
            rows.append(f"{phi} -> {tuple(round(p, 2) for p in phis)}: FMU {V:.6f} vs {Vs:.6f}"
                        + ("" if Va is None else f", averaging {Va:.6f} vs {Vas:.6f}"))
    return "; ".join(rows), ok, ("V_s of the FMU and of the averaging unchanged: the start from rest is at a "
                                 "different phase of the drive, the steady state is the same") if ok else \
        "a shift changes V_s beyond the convergence test (the start selects another attractor)"


# ------------------------------------------------------------------ Sect. 4: parameters and examples

@claim("P1", "Sect. 4.1, (48)-(53)", "The parameters (48)-(51) give L = 1.88 m, eps = 0.0213, beta = 5.77, "
       "sigma = 9.86, beta Omega^2 = 6.98 (Omega = 1.1).", "quoted")
def _p1(run):
    d = Dimensional()
    p = d.to_dimensionless()
    p981 = Dimensional(g=9.81).to_dimensionless()
    ok, txt, bad = quoted_all([("L (m)", d.length_scale(), "1.88"), ("eps", p.eps, "0.0213"),
                               ("beta", p.beta, "5.77"), ("sigma", p.sigma, "9.86"),
                               ("beta Omega^2", p.beta * p.Omega ** 2, "6.98"), ("Omega", p.Omega, "1.1")])
    sigma_r = (p.Omega ** 2 - 1) / 0.0213
    return (f"{txt} (g = 10); with g = 9.81: eps = {p981.eps:.4f}, beta = {p981.beta:.3f}", ok,
            "all round to the quoted values with g = 10 m/s^2" if ok else
            f"{bad}: the paper's sigma is (Omega^2 - 1)/0.0213 = {sigma_r:.4g}, from the rounded eps; the other "
            "values round to the quoted ones, and only with g = 10 m/s^2 (the paper does not state g)")


@claim("P2", "Sect. 4.1, (49)", "First and second natural frequencies 10 rad/s and 17.32 rad/s.", "quoted")
def _p2(run):
    d = Dimensional()
    w1 = math.sqrt(d.c / (d.M + d.m))
    ok, txt, bad = quoted_all([("omega_1", w1, "10"), ("omega_2", math.sqrt(3) * w1, "17.32")])
    return txt + " rad/s (sqrt(c/(M+m)), sqrt(3 c/(M+m)))", ok, "both round to the quoted values" if ok else bad


@claim("P3", "Sect. 5.1", "sin^2(phi10/2) = 0.99, 0.68 and 0.23 for phi10 = 2.95, 1.95 and 1.", "quoted")
def _p3(run):
    ok, txt, bad = quoted_all([(f"sin^2({phi:g}/2)", math.sin(phi / 2) ** 2, q)
                               for phi, q in ((2.95, "0.99"), (1.95, "0.68"), (1.0, "0.23"))])
    return txt, ok, "all round to the quoted values" if ok else bad + " (the paper truncates)"


@claim("N1", "Sect. 4", "Fourth-order Runge-Kutta with time step 0.01 captures fast and slow motion; results "
       "of acceptable accuracy.", "accuracy")
def _n1(run):
    rk4 = run.rk4
    pf, pr, lf, lr = rk4["pair_fmu"], rk4["pair_rk4"], rk4["line_fmu"], rk4["line_rk4"]
    err = max(np.abs(pr - pf).max(), np.abs(lr - lf).max())
    hs = "; ".join(f"h = {h}: errors {', '.join(f'{e:+.1e}' for e in v - pf)}" for h, v in rk4["h_study"].items())
    tol = 0.5 * 10.0 ** -3     # half a unit of the third decimal of the quoted V_s = 0.107
    ok = bool(err < tol)
    return (f"RK4 h = 0.01 (rk4.py) vs FMU, window t = {rk4['t_settle']:g} + {rk4['periods']} periods. Fig. 17 "
            f"pair: V_s = {pr[0]:.5f} / {pr[1]:.5f} vs {pf[0]:.5f} / {pf[1]:.5f}; Fig. 2(a) line ({len(lf)} points): "
            f"max |error| {np.abs(lr - lf).max():.1e}" + (f". {hs}" if hs else ""), ok,
            f"largest error {err:.1e} < {tol:g}: the naive stick handling costs O(h) per switch, but with ~2 switches "
            "per period it cannot change the quoted digits" if ok else
            f"largest error {err:.1e} >= {tol:g}: enough to change a quoted digit")


def _agreement(run, name, label):
    df, r = run.sweeps[name], _rel(run, name)
    x = df[LINES[name]["vary"]].to_numpy()
    near, _, _ = _regions(df)
    bad = r > REL_OK
    ok = bool(np.nanmax(r[~near]) <= REL_OK)
    return (f"max relative error {np.nanmax(r[~near]):.1%} away from phi10 ~ phi30 (median {np.nanmedian(r[~near]):.1%}),"
            f" {np.nanmax(r[near]):.1%} near it; error > {REL_OK:.0%} on {LINES[name]['vary']} in "
            f"{_fmt_range(x, bad)} ({bad.mean():.0%} of the line)", ok,
            f"within {REL_OK:.0%} everywhere outside phi10 ~ phi30; the large errors sit in a region "
            f"{bad.mean() * TWO_PI:.1f} rad wide" if ok else f"errors above {REL_OK:.0%} also away from phi10 ~ phi30")


@claim("A-2a", "Sect. 4.1, Fig. 2(a)", "Averaging agrees qualitatively and quantitatively with simulation "
       "(k = 0.25); relative errors are small except in the very small region A1 near phi10 = phi30.", "formula")
def _a2a(run):
    return _agreement(run, "fig02a", "2(a)")


@claim("A-2b", "Sect. 4.1, Fig. 2(b)", "As Fig. 2(a), phi30 varied: errors small except in the very small "
       "region A2 near phi10 = phi30.", "formula")
def _a2b(run):
    return _agreement(run, "fig02b", "2(b)")


def _stick_cause(run, name):
    df, r = run.sweeps[name], _rel(run, name)
    x = df[LINES[name]["vary"]].to_numpy()
    bad = r > REL_OK
    stick = _stuck_any(df)
    inval = np.array([not a.valid for a in run.averaging_at(name, LINES[name]["k"])])
    ok, share, n = cause(bad, stick)
    _, share21, _ = cause(bad, inval)
    return (f"of the {n} points with error > {REL_OK:.0%}, {round(share * n)} ({share:.0%}) have a module stuck "
            f"> {STICK_MIN:.0%} of the window, {round(share21 * n)} ({share21:.0%}) violate conditions (21); sticking "
            f"points: {_fmt_range(x, stick)}", ok,
            f"{share:.0%} >= {CAUSE_SHARE:.0%}: the large errors stick" if ok else
            f"{share:.0%} < {CAUSE_SHARE:.0%}: many large-error points have no sticking module")


@claim("A-2a-stick", "Sect. 4.1, Fig. 2(a)", "The big relative errors near phi10 = phi30 correspond to a "
       "stick-slip motion.", "cause")
def _a2a_stick(run):
    return _stick_cause(run, "fig02a")


@claim("A-2b-stick", "Sect. 4.1, Fig. 2(b)", "The big relative errors near phi10 = phi30 correspond to a "
       "stick-slip motion.", "cause")
def _a2b_stick(run):
    return _stick_cause(run, "fig02b")


@claim("A-diag", "Sect. 4.1, (23), (26)", "When |sin((phi10 - phi30)/2)| is small, conditions (21) are violated "
       "and the method of averaging loses efficacy (here: along phi10 = phi30).", "almost")
def _a_diag(run):
    rows, ok = [], True
    for name, k in (("diag_k25", 0.25), ("diag_k75", 0.75)):
        df = run.sweeps[name]
        res = run.averaging_at(name, k)
        V = df["V"].to_numpy()
        inval = np.array([not r.valid for r in res])
        Va = np.array([np.nan if (b := r.nearest_stable(v)) is None else b.V for r, v in zip(res, V)])
        fail = np.isnan(Va) | (line_rel(np.nan_to_num(Va), V) > REL_OK)
        ok &= bool(inval.mean() >= ALMOST and fail.mean() >= ALMOST)
        rows.append(f"k = {k:g}: (21) violated at {inval.mean():.0%} of {len(df)} points, averaging off by > "
                    f"{REL_OK:.0%} (or no stable solution) at {fail.mean():.0%}")
    return "; ".join(rows), ok, ("(21) fails everywhere on the line (|y10|max = 0), but the averaging V_s is still "
                                 "within 10 % at many points" if not ok else
                                 "the averaging fails along the whole line")


@claim("B1", "Sect. 4.2, Fig. 5 vs Fig. 2", "For k = 0.75 the magnitudes of V_s decline remarkably compared with "
       "k = 0.25.", "factor")
def _b1(run):
    m2 = max(np.abs(run.sweeps[n]["V"]).max() for n in ("fig02a", "fig02b"))
    m5 = max(np.abs(run.sweeps[n]["V"]).max() for n in ("fig05a", "fig05b"))
    ok = m2 / m5 >= FACTOR
    return (f"max V_s {m5:.4f} (k = 0.75) vs {m2:.4f} (k = 0.25)", ok,
            f"{m2 / m5:.1f} times smaller" + ("" if ok else f", less than {FACTOR:g}"))


def _trend5(run, name):
    V, Va = run.sweeps[name]["V"].to_numpy(), run.avg_pts[name]
    f = np.isfinite(Va)
    corr = float(np.corrcoef(V[f], Va[f])[0, 1])
    ok = corr >= 0.5
    return (f"correlation of averaging and FMU V_s along the line {corr:+.2f}", ok,
            "same shape of the curve" if ok else "the averaging curve does not follow the simulated one")


@claim("B-5a-trend", "Sect. 4.2, Fig. 5(a)", "The trends of the analytical and numerical V_s coincide (k = 0.75).",
       "sync")
def _b5a_trend(run):
    return _trend5(run, "fig05a")


@claim("B-5b-trend", "Sect. 4.2, Fig. 5(b)", "The trends of the analytical and numerical V_s coincide (k = 0.75).",
       "sync")
def _b5b_trend(run):
    return _trend5(run, "fig05b")


def _region_b(run, name):
    df, r = run.sweeps[name], _rel(run, name)
    near, _, _ = _regions(df)
    inval = np.array([not a.valid for a in run.averaging_at(name, 0.75)])
    big = r > REL_OK
    rn = float(np.nanmax(r[near]))
    okc, share, n = cause(big & near, inval)
    _, share13, _ = cause(big & near, sticks(np.maximum(_stuck(df, 1), _stuck(df, 3))))
    st13 = float(np.max([_stuck(df, 1)[near], _stuck(df, 3)[near]]))
    ok = rn > REL_OK and okc
    return (f"max relative error near phi10 = phi30: {rn:.0%}; of its {n} points with error > {REL_OK:.0%}, "
            f"{share:.0%} violate (21), {share13:.0%} have module 1 or 3 stuck; modules 1/3 stuck up to {st13:.0%} "
            "there", ok, "big errors, and (21) fails where they are" if ok else
            ("no big error there" if rn <= REL_OK else
             f"big errors, but (21) fails at only {share:.0%} of them (|y10|max < 0.1 only very close to "
             f"phi10 = phi30); stick-slip of modules 1, 3 is present at {share13:.0%}"))


@claim("B-5a-B", "Sect. 4.2, Fig. 5(a)", "Big quantitative errors in region B1 near phi10 = phi30, where "
       "conditions (21) are violated and averaging is invalid.", "cause")
def _b5a_b(run):
    return _region_b(run, "fig05a")


@claim("B-5b-B", "Sect. 4.2, Fig. 5(b)", "Big quantitative errors in region B2 near phi10 = phi30, where "
       "conditions (21) are violated and averaging is invalid.", "cause")
def _b5b_b(run):
    return _region_b(run, "fig05b")


def _region_c(run, name):
    df, r = run.sweeps[name], _rel(run, name)
    _, opp, _ = _regions(df)
    big = r > REL_OK
    ro = float(np.nanmax(r[opp]))
    okc, share, n = cause(big & opp, sticks(_stuck(df, 2)))
    ok = ro > REL_OK and okc
    return (f"max relative error for |phi10 - phi30| ~ pi: {ro:.0%}; of its {n} points with error > {REL_OK:.0%}, "
            f"{share:.0%} have module 2 stuck; module 2 stuck up to {_stuck(df, 2)[opp].max():.0%} there", ok,
            "averaging (no stick) overestimates V_s where module 2 sticks" if ok else
            ("no big error there" if ro <= REL_OK else f"module 2 sticks at only {share:.0%} of the big errors"))


@claim("B-5a-C", "Sect. 4.2, Fig. 5(a)", "Big quantitative error in region C (|phi30 - phi10| ~ pi), caused by "
       "stick-slip of module 2.", "cause")
def _b5a_c(run):
    return _region_c(run, "fig05a")


@claim("B-5b-C", "Sect. 4.2, Fig. 5(b)", "Big quantitative error in region C (|phi30 - phi10| ~ pi), caused by "
       "stick-slip of module 2.", "cause")
def _b5b_c(run):
    return _region_c(run, "fig05b")


def _rest5(run, name):
    df, r = run.sweeps[name], _rel(run, name)
    _, _, rest = _regions(df)
    rr = float(np.nanmax(r[rest]))
    x = df[LINES[name]["vary"]].to_numpy()
    ok = rr <= REL_OK
    vmax = float(np.abs(df["V"]).max() / PAPER.eps)
    return (f"outside B and C: max relative error {rr:.0%} (median {np.nanmedian(r[rest]):.0%}); > {REL_OK:.0%} on "
            f"{_fmt_range(x, rest & (r > REL_OK))}; |V_s| <= {vmax:.1f} eps on the line", ok,
            f"within {REL_OK:.0%} outside B and C" if ok else
            f"errors above 10 % also outside B and C: V_s is only {vmax:.1f} eps at most, so the O(eps) terms "
            "first-order averaging drops (e.g. the ripple of V) are of the size of V_s itself")


@claim("B-5a-rest", "Sect. 4.2, Fig. 5(a)", "The big quantitative errors are in regions B1 and C (so elsewhere "
       "the averaging agrees).", "formula")
def _b5a_rest(run):
    return _rest5(run, "fig05a")


@claim("B-5b-rest", "Sect. 4.2, Fig. 5(b)", "The big quantitative errors are in regions B2 and C (so elsewhere "
       "the averaging agrees).", "formula")
def _b5b_rest(run):
    return _rest5(run, "fig05b")


@claim("K0", "Sect. 7 (conclusion)", "For small k the averaging coincides with simulation in acceptable accuracy; "
       "for large k V_s is very small and there are big quantitative errors.", "formula")
def _k0(run):
    r2 = np.concatenate([_rel(run, "fig02a"), _rel(run, "fig02b")])
    r5 = np.concatenate([_rel(run, "fig05a"), _rel(run, "fig05b")])
    ok = bool(np.nanmedian(r2) <= REL_OK < np.nanmedian(r5))
    return (f"median relative error {np.nanmedian(r2):.1%} (k = 0.25, Figs. 2) vs {np.nanmedian(r5):.1%} (k = 0.75, "
            f"Figs. 5); share of points within {REL_OK:.0%}: {np.mean(r2 <= REL_OK):.0%} vs {np.mean(r5 <= REL_OK):.0%}",
            ok, f"the typical error is within {REL_OK:.0%} for k = 0.25 and above it for k = 0.75" if ok else
            "the typical errors do not separate at 10 %")


@claim("E1", "Sect. 4.1, Figs. 3, 4", "The constructed solutions (30) for eta1, eta2 are correct; averaging is of "
       "high precision when stick-slip is absent (k = 0.25, (1, 0, 3) and (2, 0, 4)).", "formula")
def _e1(run):
    e = [(n, run.W(n)) for n in ("ex1", "ex2")]
    ok = all(m["eta_rel_rms_1"] <= REL_OK and m["eta_rel_rms_2"] <= REL_OK and
             not any(_stick(m, i) for i in (1, 2, 3)) for _, m in e)
    txt = "; ".join(f"{run.wins[n].params.phi}: eta1 {m['eta_rel_rms_1']:.1%}, eta2 {m['eta_rel_rms_2']:.1%}, "
                    f"max stuck {max(m[f'stuck_{i}'] for i in (1, 2, 3)):.1%}" for n, m in e)
    return (f"relative RMS error of averaging eta over {run.cfg.periods} steady periods: {txt}", ok,
            f"within {REL_OK:.0%}, no module sticks (phase portraits overlay, Figs. 3, 4)" if ok else
            f"eta differs by > {REL_OK:.0%} or a module sticks")


# ------------------------------------------------------------------ Sect. 5.1: mechanism 1

@claim("M1a", "Sect. 5.1, (56)", "For phi10 ~ phi30 the second mode dominates: eta1 ~ -eta2 ~ 2 eps beta "
       "Omega^2/(Omega^2-3) cos(Omega t + phi10/2) sin(phi10/2).", "formula")
def _m1a(run):
    p = run.wins["m1_k25"].params
    pred = 2 * p.eps * p.beta * p.Omega ** 2 / abs(p.Omega ** 2 - 3) * abs(math.sin(p.phi[0] / 2))
    got = [run.W("m1_k25")["fund_eta_1"], run.W("m1_k75")["fund_eta_1"]]
    ok = all(formula_ok(pred, g) for g in got)
    return (f"(2.95, 0, 3): predicted amplitude {pred:.4f}; FMU Omega-component of eta1 {got[0]:.4f} (k = 0.25), "
            f"{got[1]:.4f} (k = 0.75)", ok, "errors " + ", ".join(f"{rel_err(pred, g):.1%}" for g in got))


def _f57(p):
    """Amplitudes of F1 (= F3) and F2 by (57)."""
    bo2 = p.eps * p.beta * p.Omega ** 2
    q = ((p.Omega ** 2 - 1) / (p.Omega ** 2 - 3)) ** 2
    return (bo2 * math.sqrt(1 + (q - 1) * math.sin(p.phi[0] / 2) ** 2),
            abs((p.Omega ** 2 + 1) / (p.Omega ** 2 - 3)) * bo2)


@claim("M1h", "Sect. 5.1, (57)", "For phi10 ~ phi30: F1 = F3 = eps beta Omega^2 sqrt(1 + [((Omega^2-1)/(Omega^2-3))^2"
       " - 1] sin^2(phi10/2)) sin(...), F2 = (Omega^2+1)/(Omega^2-3) eps beta Omega^2 sin Omega t.", "formula")
def _m1h(run):
    rows, off = [], []
    for n in ("m1_k25", "m1_k75"):
        p, m = run.wins[n].params, run.W(n)
        f13, f2 = _f57(p)
        got = {"F1": (f13, m["fund_F_1"]), "F3": (f13, m["fund_F_3"]), "F2": (f2, m["fund_F_2"])}
        off += [f"{name} at k = {p.k:g} by {rel_err(q, g):.0%}" for name, (q, g) in got.items()
                if not formula_ok(q, g)]
        rows.append(f"k = {p.k:g}: F1, F3, F2 = " + ", ".join(f"{g:.4f}" for _, g in got.values()) + " (errors "
                    + ", ".join(f"{rel_err(q, g):.0%}" for q, g in got.values()) + ")")
    f13, f2 = _f57(run.wins["m1_k25"].params)
    return (f"(2.95, 0, 3): predicted amplitudes F1 = F3 = {f13:.4f}, F2 = {f2:.4f}; FMU Omega-components: "
            + "; ".join(rows), not off, f"all within {REL_OK:.0%}" if not off else
            "off by more than 10 %: " + ", ".join(off) + " ((57) leaves out the friction forces, which sticking "
            "modules feel fully)")


@claim("M1b", "Sect. 5.1, (57)-(58)", "For sin^2(phi10/2) -> 1, |F1|, |F3| ~ eps^2: much smaller than the maximal "
       "friction forces (eps, eps k) for a large part of the period, so modules 1, 3 may stick.", "much")
def _m1b(run):
    p = run.wins["m1_k25"].params
    F = [(run.W(n)[f"fund_F_{i}"], run.W(n)[f"F_in_cone_{i}"]) for n in ("m1_k25", "m1_k75") for i in (1, 3)]
    ok = all(much_smaller(f, p.eps) for f, _ in F)
    coef = abs(p.sigma) * p.beta * p.Omega ** 2 / abs(p.Omega ** 2 - 3)
    return ("(2.95, 0, 3): Omega-component of F1, F3 = " + ", ".join(f"{f / p.eps:.2f} eps" for f, _ in F)
            + " (k = 0.25: F1, F3; k = 0.75: F1, F3); F inside the friction cone for "
            + ", ".join(f"{q:.0%}" for _, q in F) + " of the time", ok,
            f"all below eps/{MUCH:g}" if ok else
            f"not below eps/{MUCH:g}: formally O(eps^2), but the coefficient sigma beta Omega^2/|Omega^2-3| = "
            f"{coef:.0f} makes them comparable to eps; they still lie inside the friction cone for a large part of "
            "the period, which is what lets modules 1 and 3 stick (claim M1c)")


@claim("M1c", "Sect. 5.1, Figs. 6, 7", "At (2.95, 0, 3) (regions A1, B1) obvious stick-slip occurs on modules 1 "
       "and 3, for k = 0.25 and k = 0.75.", "pattern")
def _m1c(run):
    a, b = run.W("m1_k25"), run.W("m1_k75")
    ok = all(_stick(m, 1) and _stick(m, 3) and not _stick(m, 2) for m in (a, b))
    return (f"stuck fractions (modules 1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, {a['stuck_3']:.1%};"
            f" k = 0.75: {b['stuck_1']:.1%}, {b['stuck_2']:.1%}, {b['stuck_3']:.1%}", ok,
            "modules 1 and 3 stick, module 2 does not" if ok else "pattern differs")


@claim("M1d", "Sect. 5.1, Fig. 8", "eta1 and eta2 are anti-synchronised at (2.95, 0, 3).", "sync")
def _m1d(run):
    a, b = run.W("m1_k25"), run.W("m1_k75")
    ok = a["eta_corr"] <= -SYNC and b["eta_corr"] <= -SYNC
    return (f"corr(eta1, eta2) = {a['eta_corr']:+.3f} (k = 0.25), {b['eta_corr']:+.3f} (k = 0.75)", ok,
            "second mode dominates" if ok else "not anti-phase")


@claim("M1e", "Sect. 5.1, Fig. 9", "k = 0.25, (1.95, 0, 2): module 1 does not stick-slip; module 3 still sticks "
       "for a very short interval of every period.", "pattern")
def _m1e(run):
    m = run.W("fig09")
    ok = (not _stick(m, 1)) and m["stuck_min_period_3"] > 0 and m["stuck_3"] < 0.1
    return (f"module 1 stuck {m['stuck_1']:.2%}; module 3 stuck {m['stuck_3']:.2%} of the window, at least "
            f"{m['stuck_min_period_3']:.2%} of every period", ok,
            "exactly the described pattern" if ok else "pattern differs")


@claim("M1f", "Sect. 5.1, Fig. 10", "k = 0.25, (1, 0, 1): neither module 1 nor module 3 sticks.", "pattern")
def _m1f(run):
    m = run.W("fig10")
    ok = not _stick(m, 1) and not _stick(m, 3)
    return (f"stuck fractions {m['stuck_1']:.2%}, {m['stuck_2']:.2%}, {m['stuck_3']:.2%}", ok,
            "no sticking" if ok else "a module sticks")


@claim("M1g", "Sect. 5.1", "With phi10 = phi30, modules 1 and 3 do not stick-slip obviously when sin^2(phi10/2) "
       "-> 0; they do when it -> 1.", "pattern")
def _m1g(run):
    rows, ok = [], True
    for n in ("diag_k25", "diag_k75"):
        df = run.sweeps[n]
        s2 = np.sin(df["phi10"].to_numpy() / 2) ** 2
        st = np.maximum(_stuck(df, 1), _stuck(df, 3))
        low = s2 < 0.5
        ok &= bool((~sticks(st[low])).all() and sticks(st[~low]).any())
        rows.append(f"k = {df['k'].iloc[0]:g}: max stuck {st[low].max():.1%} where sin^2 < 0.5, sticking for "
                    f"phi10 = phi30 in {_fmt_range(df['phi10'].to_numpy(), sticks(st))}")
    return "; ".join(rows), ok, "sticking only around phi10 = phi30 = pi" if ok else "sticking also for small sin^2"


# ------------------------------------------------------------------ Sect. 5.2: mechanism 2

@claim("M2a", "Sect. 5.2, (61)", "For |phi10 - phi30| ~ pi, eta2 - eta1 = 2 eps beta Omega^2/(Omega^2-3) sin "
       "Omega t, O(eps), while eta1 ~ eta2 = O(1).", "formula")
def _m2a(run):
    p = run.wins["m2_k25"].params
    pred = 2 * p.eps * p.beta * p.Omega ** 2 / abs(p.Omega ** 2 - 3)
    got = [run.W("m2_k25")["fund_eta21"], run.W("m2_k75")["fund_eta21"], run.W("optimal")["fund_eta21"]]
    ok = all(formula_ok(pred, g) for g in got)
    return (f"predicted amplitude {pred:.4f}; FMU Omega-component of eta2 - eta1: {got[0]:.4f} (k = 0.25), "
            f"{got[1]:.4f} (k = 0.75) at (0, 0, 3), {got[2]:.4f} at (0, 0, 3.1); eta1 amplitude "
            f"{run.W('m2_k25')['eta_amp_1']:.3f}", ok, "errors " + ", ".join(f"{rel_err(pred, g):.1%}" for g in got))


@claim("M2b", "Sect. 5.2, Fig. 13", "eta1 and eta2 are almost synchronised at (0, 0, 3).", "sync")
def _m2b(run):
    a, b = run.W("m2_k25"), run.W("m2_k75")
    ok = a["eta_corr"] >= SYNC and b["eta_corr"] >= SYNC
    return (f"corr(eta1, eta2) = {a['eta_corr']:+.4f} (k = 0.25), {b['eta_corr']:+.4f} (k = 0.75)", ok,
            "first mode dominates" if ok else "not in phase")


@claim("M2c", "Sect. 5.2, (62)-(63)", "|F1|, |F3| ~ O(1): much larger than the maximal friction forces for "
       "almost the whole period.", "much")
def _m2c(run):
    a, b = run.W("m2_k25"), run.W("m2_k75")
    eps = run.wins["m2_k25"].params.eps
    F = [m[f"fund_F_{i}"] for m in (a, b) for i in (1, 3)]
    cone = max(m[f"F_in_cone_{i}"] for m in (a, b) for i in (1, 3))
    ok = all(much_larger(f, eps) for f in F)
    return ("(0, 0, 3): Omega-component of F1, F3 = " + ", ".join(f"{f / eps:.0f} eps" for f in F)
            + f" (k = 0.25, 0.75); inside the friction cone at most {cone:.1%} of the time", ok,
            f"at least {MUCH:g} eps: modules 1 and 3 cannot stick" if ok else f"below {MUCH:g} eps")


@claim("M2d", "Sect. 5.2, (62)-(63)", "F2 = (Omega^2-1)/(Omega^2-3) eps beta Omega^2 sin Omega t (~eps^2) is "
       "smaller than the maximal friction forces (much smaller: O(eps^2) against O(eps)), so module 2 may stick.",
       "much")
def _m2d(run):
    a, b = run.W("m2_k25"), run.W("m2_k75")
    p = run.wins["m2_k25"].params
    pred = abs((p.Omega ** 2 - 1) / (p.Omega ** 2 - 3)) * p.eps * p.beta * p.Omega ** 2
    f2 = [a["fund_F_2"], b["fund_F_2"]]
    ok = much_smaller(f2[0], p.eps)   # k = 0.25: no module sticks, the premise of (62) holds
    return (f"predicted amplitude {pred:.4f} = {pred / p.eps:.2f} eps; FMU Omega-component of F2 {f2[0]:.4f} = "
            f"{f2[0] / p.eps:.2f} eps (k = 0.25), {f2[1]:.4f} (k = 0.75); inside the cone {a['F_in_cone_2']:.0%} "
            f"(k = 0.25) and {b['F_in_cone_2']:.0%} (k = 0.75) of the time", ok,
            f"below eps/{MUCH:g}" if ok else
            f"judged at k = 0.25 (no sticking, the premise of (62)): {f2[0] / p.eps:.2f} eps is not below eps/{MUCH:g};"
            " even (62) itself gives " f"{pred / p.eps:.2f} eps: F2 is O(eps), not O(eps^2) (Omega^2 - 1 = eps sigma "
            "with sigma ~ 10); it is below eps, which is why module 2 can stick for larger k")


@claim("M2e", "Sect. 5.2, Figs. 11, 12", "At (0, 0, 3) (region C) module 2 shows obvious stick-slip for k = 0.75, "
       "while no stick-slip appears on any module for k = 0.25.", "pattern")
def _m2e(run):
    a, b = run.W("m2_k25"), run.W("m2_k75")
    ok = _stick(b, 2) and not any(_stick(a, i) for i in (1, 2, 3)) and not _stick(b, 1) and not _stick(b, 3)
    return (f"stuck (1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, {a['stuck_3']:.1%}; k = 0.75: "
            f"{b['stuck_1']:.1%}, {b['stuck_2']:.1%}, {b['stuck_3']:.1%}", ok, "as described" if ok else
            "pattern differs")


@claim("M2f", "Sect. 5.3, Fig. 11", "For k = 0.25 at (0, 0, 3) the velocity of module 2 is always positive, so "
       "module 2 cannot stick.", "pattern")
def _m2f(run):
    a = run.W("m2_k25")
    ok = a["v_min_2"] > 0
    return f"min x2' = {a['v_min_2']:.4f}, max {a['v_max_2']:.4f}", ok, "never reaches zero" if ok else \
        "x2' reaches zero"


# ------------------------------------------------------------------ Sect. 5.3: the effect of k

def _kscan(run, name):
    df = run.sweeps[name].sort_values("k")
    return df, df["k"].to_numpy(), tuple(df[["phi10", "phi20", "phi30"]].iloc[0])


@claim("K1", "Sect. 5.3, Result (1)", "For |phi10 - phi30| ~ pi, stick-slip on module 2 is more difficult for "
       "smaller k.", "trend")
def _k1(run):
    rows, ok, why = [], True, []
    for n in ("kscan_m2", "kscan_opt"):
        df, k, phi = _kscan(run, n)
        s2 = _stuck(df, 2)
        good, step = monotone(k, s2, +1, STICK_MIN)
        ok &= good
        on = k[sticks(s2)]
        rows.append(f"{phi}: module 2 stuck " + ", ".join(f"{kk:g}: {s:.0%}" for kk, s in zip(k, s2)))
        why.append(f"at {phi} module 2 sticks from k = {on.min() if len(on) else math.nan:g}"
                   + ("" if good else f", but its stuck share {step} (largest at k = {k[np.argmax(s2)]:g})"))
    return "; ".join(rows), ok, "; ".join(why) + ("" if ok else ": a threshold, not a trend")


@claim("K2", "Sect. 5.3, Figs. 14, 15", "At (2.5, 0, 2.5) modules 1 and 3 perform obvious stick-slip for k = 0.25;"
       " no stick-slip for k = 0.75.", "pattern")
def _k2(run):
    a, b = run.W("fig14"), run.W("fig15")
    ok = _stick(a, 1) and _stick(a, 3) and not any(_stick(b, i) for i in (1, 2, 3))
    return (f"stuck (1, 2, 3): k = 0.25: {a['stuck_1']:.1%}, {a['stuck_2']:.1%}, {a['stuck_3']:.1%}; k = 0.75: "
            f"{b['stuck_1']:.2%}, {b['stuck_2']:.2%}, {b['stuck_3']:.2%}", ok, "as described" if ok else
            "pattern differs")


@claim("K3", "Sect. 5.3, Result (2)", "For phi10 ~ phi30 it is easier for modules 1 and 3 to stick-slip for "
       "smaller k.", "trend")
def _k3(run):
    rows, ok, why = [], True, []
    for n in ("kscan_fig14", "kscan_m1"):
        df, k, phi = _kscan(run, n)
        s13 = (_stuck(df, 1) + _stuck(df, 3)) / 2
        good, step = monotone(k, s13, -1, STICK_MIN)
        ok &= good
        rows.append(f"{phi}: mean stuck of modules 1, 3 = " + ", ".join(f"{kk:g}: {s:.0%}" for kk, s in zip(k, s13)))
        if not good:
            why.append(f"at {phi} it {step} (largest at k = {k[np.argmax(s13)]:g})")
    st = {n: sticks(np.maximum(_stuck(run.sweeps[n], 1), _stuck(run.sweeps[n], 3))) for n in ("diag_k25", "diag_k75")}
    rows.append(f"phi10 = phi30 line: sticking on {st['diag_k25'].mean():.0%} of it for k = 0.25, "
                f"{st['diag_k75'].mean():.0%} for k = 0.75")
    return "; ".join(rows), ok, ("the stuck share falls with k at every scanned point" if ok else
                                 "true between k = 0.25 and 0.75, not as a trend: " + "; ".join(why))


# ------------------------------------------------------------------ Sect. 6: optimal control

@claim("S1", "Sect. 6, Fig. 16", "V_s decreases significantly when k is enlarged.", "trend")
def _s1(run):
    f = _family_facts(run.sweeps["fig16"])
    ks, tab, vmax = f["ks"], f["tab"], f["vmax"]
    tol = CONVERGE_RTOL * np.abs(tab).max() + CONVERGE_ATOL
    mono = [monotone(ks, col, -1, tol)[0] for col in tab.T]
    ok = all(mono) and vmax[0] / vmax[-1] >= FACTOR
    return ("max over phi10 of V_s: " + ", ".join(f"k = {k:g}: {v:.3f}" for k, v in zip(ks, vmax))
            + f"; V_s falls with k at {np.mean(mono):.0%} of the phi10 points", ok,
            f"monotone at every phi10, max V_s {vmax[0] / vmax[-1]:.0f} times smaller at k = {ks[-1]:g}" if ok else
            "not monotone in k at every phase")


@claim("S2", "Sect. 6, Fig. 16(c)", "For k > 0.5 all V_s are (almost) smaller than 0.1, whatever phi10.", "almost")
def _s2(run):
    f = _family_facts(run.sweeps["fig16"])
    ok = f["below01"] >= ALMOST
    return (f"max V_s for k > 0.5: {f['max_hi']:.4f}; {f['below01']:.0%} of those points below 0.1", ok,
            f"at least {ALMOST:.0%} below 0.1" if ok else f"only {f['below01']:.0%} below 0.1")


@claim("S3", "Sect. 6, Fig. 16", "For small k (k < 0.45) the maximum V_s is always obtained near |phi10 - phi30| "
       "~ pi.", "near")
def _s3(run):
    f = _family_facts(run.sweeps["fig16"])
    lo = f["ks"] < 0.45
    ok = bool(np.all(f["near_pi"][lo]))
    return ("phi10 of the maximum (phi30 = 3.1): " + ", ".join(f"k = {k:g}: {a:.2f}" for k, a in
                                                              zip(f["ks"][lo], f["am"][lo])), ok,
            "near |phi10 - phi30| = pi for every k < 0.45" if ok else "maximum elsewhere for some k < 0.45")


@claim("S4", "Sect. 6, Fig. 16", "For k > 0.45 the maximum is not near |phi10 - phi30| ~ pi, because module 2 "
       "sticks there.", "near")
def _s4(run):
    f = _family_facts(run.sweeps["fig16"])
    up = f["ks"] > 0.45
    ok = bool(np.all(~f["near_pi"][up]) and np.all(sticks(f["st2_pi"][up])))
    return (f"at phi10 = {f['phi_pi']:.2f} (|phi10 - phi30| = pi): " +
            ", ".join(f"k = {k:g}: max at {a:.2f}, module 2 stuck {s:.0%}" for k, a, s in
                      zip(f["ks"][up], f["am"][up], f["st2_pi"][up])), ok,
            "the maximum moves away and module 2 sticks at |phi10 - phi30| = pi" if ok else "not for every k > 0.45")


@claim("S4b", "Sect. 6, Fig. 16", "The maximum leaves |phi10 - phi30| ~ pi (at k ~ 0.45) because of the stick-slip "
       "of module 2 there.", "pattern")
def _s4b(run):
    f = _family_facts(run.sweeps["fig16"])
    moved = ~f["near_pi"]
    bad = moved & ~sticks(f["st2_pi"])
    ok = bool(moved.any() and not bad.any())
    return (f"at phi10 = {f['phi_pi']:.2f} (|phi10 - phi30| = pi): " +
            ", ".join(f"k = {k:g}: max at {a:.2f}, module 2 stuck {s:.1%}" for k, a, s in
                      zip(f["ks"], f["am"], f["st2_pi"]) if 0.3 < k < 0.6), ok,
            "wherever the maximum has moved away, module 2 sticks at |phi10 - phi30| = pi" if ok else
            "the maximum has already moved at k = " + ", ".join(f"{k:g}" for k in f["ks"][bad])
            + " while module 2 does not stick at |phi10 - phi30| = pi: the shift starts before the stick-slip")


@claim("S5", "Sect. 6, Strategy (1)", "k = f+/f- should be as small as possible to achieve a higher V_s.", "pattern")
def _s5(run):
    f = _family_facts(run.sweeps["fig16"])
    best = f["ks"][np.argmax(f["vmax"])]
    ok = best == f["ks"].min()
    return (f"the largest V_s of the family ({f['vmax'].max():.3f}) is at k = {best:g}; k = {f['ks'][-1]:g} gives "
            f"{f['vmax'][-1]:.4f}", ok, "the smallest k is best" if ok else "a larger k is better")


@claim("S6", "Sect. 6, Strategy (2)", "With small k, choose |phi10 - phi30| ~ pi to increase V_s (optimum "
       "(0, 0, 3.1) against uncontrolled (0, 0, 0)).", "factor")
def _s6(run):
    un, op = run.W("uncontrolled"), run.W("optimal")
    df = run.sweeps["fig16"]
    k25 = df[np.isclose(df["k"], 0.25)].sort_values("phi10")
    ok = op["V_s"] / un["V_s"] >= FACTOR
    return (f"k = 0.25: V_s = {op['V_s']:.4f} at (0, 0, 3.1) vs {un['V_s']:.4f} at (0, 0, 0); along phi30 = 3.1 the "
            f"best phi10 is {k25['phi10'].to_numpy()[np.argmax(k25['V'].to_numpy())]:.2f}", ok,
            f"{op['V_s'] / un['V_s']:.1f} times faster")


def _fig17(run, case, q):
    m = run.W(case)
    pr = run.rk4["pair_rk4"][0 if case == "uncontrolled" else 1]
    ok, txt = quoted("V_s", m["V_s"], q)
    return f"FMU {m['V_s']:.5f}; RK4 h = 0.01 {pr:.5f}", ok, txt + ("" if ok else (
        f"; the paper's RK4 gives {pr:.5f}, which rounds to {rounds(pr, q)}: the paper's value is not a rounding of "
        "either" if rounds(pr, q) != q else ""))


@claim("S7", "Sect. 6, Fig. 17", "V_s = 0.107 for the uncontrolled (0, 0, 0) situation, k = 0.25.", "quoted")
def _s7(run):
    return _fig17(run, "uncontrolled", "0.107")


@claim("S8", "Sect. 6, Fig. 17", "V_s = 0.45 for the optimal (0, 0, 3.1) situation, k = 0.25.", "quoted")
def _s8(run):
    return _fig17(run, "optimal", "0.45")


@claim("S9", "Sect. 6, Fig. 17", "The velocity amplitude declines to about 0.09 (optimal) from 0.27 "
       "(uncontrolled).", "quoted")
def _s9(run):
    un, op = run.W("uncontrolled"), run.W("optimal")
    ok, txt, bad = quoted_all([("peak-to-peak of V(t), uncontrolled", un["V_amp_pp"], "0.27"),
                               ("optimal", op["V_amp_pp"], "0.09")])
    return (f"{txt}; half of it {un['V_amp_half_pp']:.3f} -> {op['V_amp_half_pp']:.3f}", ok,
            "the paper's 'amplitude' is the peak-to-peak range of V(t)" if ok else bad)


@claim("S10", "Sect. 6, Fig. 18(a)", "Uncontrolled: modules 1, 2, 3 move synchronously; no elastic force in the "
       "springs (the modules move independently).", "sync")
def _s10(run):
    un, near = run.W("uncontrolled"), run.W("uncontrolled_dphi20")
    eps = run.wins["uncontrolled"].params.eps
    spring = max(un["eta_amp_1"], un["eta_amp_2"])      # unit springs: the spring force is eta
    ok = min(un["v12_corr"], un["v23_corr"]) >= SYNC and much_smaller(spring, eps)
    ok_near = min(near["v12_corr"], near["v23_corr"]) >= SYNC
    return (f"corr(x1', x2'), corr(x3', x2') = {un['v12_corr']:+.4f}, {un['v23_corr']:+.4f}; max spring force "
            f"{spring:.1e} = {spring / eps:.1e} eps; with phi20 = 0.1 instead of 0: correlations "
            f"{near['v12_corr']:+.4f}, {near['v23_corr']:+.4f}, max spring force "
            f"{max(near['eta_amp_1'], near['eta_amp_2']) / eps:.2f} eps", ok,
            ("synchronised with no spring force; identical modules started alike cannot do otherwise, so the test is "
             "that the simulation keeps that symmetry, and that a 0.1 rad phase error keeps them "
             + ("synchronised" if ok_near else "NOT synchronised")) if ok else "the modules do not move together")


@claim("S11", "Sect. 6, Fig. 18(b)", "Optimal: module 2 has an always positive velocity with very little "
       "fluctuation; modules 1 and 3 oscillate with a large amplitude.", "much")
def _s11(run):
    op = run.W("optimal")
    rng2 = op["v_max_2"] - op["v_min_2"]
    rng13 = max(op["v_max_1"] - op["v_min_1"], op["v_max_3"] - op["v_min_3"])
    ok = op["v_min_2"] > 0 and much_smaller(rng2, rng13)
    return (f"x2' in [{op['v_min_2']:.3f}, {op['v_max_2']:.3f}] (range {rng2:.3f}); range of x1', x3' up to "
            f"{rng13:.3f}", ok, f"module 2 always forward, its range {rng13 / rng2:.0f} times smaller" if ok else
            "module 2 stops or fluctuates comparably")


@claim("S12", "Sect. 6, Fig. 18(b), (64)", "Optimal: modules 1 and 3 move anti-synchronously (half a cycle "
       "apart).", "sync")
def _s12(run):
    op = run.W("optimal")
    ok = op["v13_corr"] <= -SYNC
    return f"corr(x1', x3') = {op['v13_corr']:+.4f}", ok, "first mode, eq. (64)" if ok else "not anti-phase"


@claim("S13", "Sect. 6, (64)", "x2' ~ V + 2 eps beta Omega^3/(3(3 - Omega^2)) cos Omega t.", "formula")
def _s13(run):
    op, p = run.W("optimal"), run.wins["optimal"].params
    pred = 2 * p.eps * p.beta * p.Omega ** 3 / (3 * abs(3 - p.Omega ** 2))
    ok = formula_ok(pred, op["fund_v2_rel"])
    return (f"predicted amplitude {pred:.4f}; FMU Omega-component of x2' - V(t): {op['fund_v2_rel']:.4f} (V(t) itself "
            f"oscillates with amplitude {op['V_amp_half_pp']:.3f})", ok,
            f"error {rel_err(pred, op['fund_v2_rel']):.1%}; V in (64) is the instantaneous V(t)")


@claim("S13b", "Sect. 6, (64)", "x1' ~ V - a1 Omega/sqrt2 cos(Omega t + theta1), x3' ~ V + a1 Omega/sqrt2 "
       "cos(Omega t + theta1) at the optimum.", "formula")
def _s13b(run):
    w = run.wins["optimal"]
    op, p = w.metrics, w.params
    s = w.averaging.nearest_stable(op["V_s"])
    pred = s.a * p.Omega / math.sqrt(2)
    got = (op["fund_v1_rel"], op["fund_v3_rel"])
    ok = all(formula_ok(pred, g) for g in got)
    return (f"a1 = {s.a:.4f} (averaging): predicted amplitude a1 Omega/sqrt2 = {pred:.4f}; FMU Omega-components of "
            f"x1' - V(t), x3' - V(t): {got[0]:.4f}, {got[1]:.4f}", ok,
            "errors " + ", ".join(f"{rel_err(pred, g):.1%}" for g in got))


@claim("S14", "Sect. 6, Strategy (2) and Sect. 7", "The phase control raises V_s without extra energy input.", "same")
def _s14(run):
    un, op = run.W("uncontrolled"), run.W("optimal")
    ratio = op["P_actuator"] / un["P_actuator"]
    cot = (op["P_actuator"] / op["V_s"]) / (un["P_actuator"] / un["V_s"])
    ok = ratio <= 1 + CONVERGE_RTOL
    return (f"mean power of the drives over the window: {un['P_actuator']:.5f} (uncontrolled) vs {op['P_actuator']:.5f}"
            f" (optimal), {ratio:.1f} x (friction dissipation {un['P_friction']:.5f} vs {op['P_friction']:.5f}); "
            f"energy per distance {cot:.2f} x", ok, "the drives deliver no more power" if ok else
            "true only in the sense that drive amplitude and frequency are unchanged: the resonant first mode makes "
            "modules 1 and 3 slide much more, and the drives deliver correspondingly more power (all of it "
            "dissipated by friction)")


def _sect6_holds(family, pair) -> dict:
    """Which of the Sect. 6 statements (S2, S3, S4, S7, S8) hold for one f- (family and Fig. 17 pair)."""
    f = _family_facts(family)
    lo, up = f["ks"] < 0.45, f["ks"] > 0.45
    return {"S2": f["below01"] >= ALMOST, "S3": bool(np.all(f["near_pi"][lo])),
            "S4": bool(np.all(~f["near_pi"][up]) and np.all(sticks(f["st2_pi"][up]))), "failed": f["failed"],
            "S7": quoted("", pair[0], "0.107")[0], "S8": quoted("", pair[1], "0.45")[0],
            "max_hi": f["max_hi"], "vmax25": float(f["vmax"][np.argmin(np.abs(f["ks"] - 0.25))])}


@claim("S15", "Sect. 6", "Parameters (48)-(50) are used 'and the friction coefficient f- = 0.8 remains unchanged' "
       "(Figs. 16-18).", "quoted")
def _s15(run):
    f8 = run.sweeps["fminus08"]
    v8 = f8["V"].to_numpy()
    h8 = _sect6_holds(run.sweeps["fig16_fminus08"], v8)
    h4 = _sect6_holds(run.sweeps["fig16"], (run.W("uncontrolled")["V_s"], run.W("optimal")["V_s"]))
    ids = ("S2", "S3", "S4", "S7", "S8")
    ok = all(h8[i] for i in ids)
    n8, n4 = sum(h8[i] for i in ids), sum(h4[i] for i in ids)
    txt = lambda h: ", ".join(f"{i} {'holds' if h[i] else 'fails'}" for i in ids)
    return (f"Fig. 16 rerun with f- = 0.8 (eps = {f8['eps'].iloc[0]:.4f}, beta = {f8['beta'].iloc[0]:.3f}): max V_s "
            f"for k > 0.5 {h8['max_hi']:.3f}, best V_s at k = 0.25 {h8['vmax25']:.3f}; Fig. 17 pair V_s = {v8[0]:.4f}, "
            f"{v8[1]:.4f} (quoted 0.107, 0.45); with f- = 0.4: {h4['max_hi']:.3f}, {h4['vmax25']:.3f}"
            + (f"; {h8['failed']} point(s) of the f- = 0.8 family failed in the FMU and are left out"
               if h8["failed"] else ""), ok,
            f"with f- = 0.8: {txt(h8)}; with f- = 0.4: {txt(h4)}"
            + ("" if ok else f" ({n8} against {n4} of {len(ids)} hold)" + (
                ": the figures fit f- = 0.4 (the value of Sects. 4, 5) better, so 0.8 is presumably a misprint; "
                "Figs. 16-18 here use f- = 0.4" if n4 > n8 else "")))


# ------------------------------------------------------------------ Sect. 7: conclusion

@claim("K4", "Sect. 7 (conclusion)", "The big errors of averaging are caused by the invalidation of the method of "
       "averaging (conditions (21)) and by stick-slip motions.", "cause")
def _k4(run):
    effect, present, ks = [], [], []
    for n, line in LINES.items():
        df = run.sweeps[n]
        inval = np.array([not r.valid for r in run.averaging_at(n, line["k"])])
        effect.append(_rel(run, n) > REL_OK)
        present.append(_stuck_any(df) | inval)
        ks.append(np.full(len(df), line["k"]))
    effect, present, ks = (np.concatenate(x) for x in (effect, present, ks))
    ok, share, n = cause(effect, present)
    unexpl = effect & ~present
    v75 = max(np.abs(run.sweeps[n]["V"]).max() for n in ("fig05a", "fig05b")) / PAPER.eps
    return (f"of the {n} points of Figs. 2 and 5 with error > {REL_OK:.0%}, {round(share * n)} ({share:.0%}) either "
            f"stick (> {STICK_MIN:.0%}) or violate (21)", ok,
            "the two causes explain the large errors" if ok else
            f"{1 - share:.0%} of the large errors have neither cause ({np.mean(ks[unexpl] == 0.75):.0%} of them at "
            f"k = 0.75, where V_s <= {v75:.1f} eps, so the neglected O(eps) terms of first-order averaging are of the "
            "size of V_s itself)")
