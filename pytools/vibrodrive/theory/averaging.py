"""First-order averaging for the dimensionless three-module system (SPEC §5, paper Sect. 3).

Derivation (own, from eqs (10)-(13)). With eta = Psi y, y_1 = (eta_1+eta_2)/sqrt2:
    y1'' + Omega^2 y1 = eps [ (G1 - F1)/sqrt2 + sigma y1 ],  sigma = (Omega^2-1)/eps        (28)
    G1 = beta Omega^2 (sin phi_3 - sin phi_1),  F1 = r(x3') - r(x1').
Variation of constants y1 = a sin(Omega t+theta), y1' = a Omega cos(Omega t+theta) gives
(35), and its slow part gives SPEC's f_a, f_theta, f_V (checked term by term; the paper's
situation-I result (43) has the wrong sign on the beta term of f_theta).
Ansatz velocities, y20' = W (Pc cos Omega t - Ps sin Omega t) with
    W  = eps beta Omega^3 / (sqrt2 (Omega^2-3))          (note Omega^3, not Omega^2)
    Pc = cos phi10 + cos phi30 - 2 cos phi20,  Ps = sin phi10 + sin phi30 - 2 sin phi20,
    c1 = a Omega cos theta, s1 = -a Omega sin theta, c2 = W Pc, s2 = -W Ps:
    x1' - V = -(3 y1' + y20')/(3 sqrt2):  C1 = -(3c1+c2)/(3 sqrt2), S1 = -(3s1+s2)/(3 sqrt2)
    x2' - V = sqrt2 y20'/3:               C2 = sqrt2 c2/3,          S2 = sqrt2 s2/3
    x3' - V = (3 y1' - y20')/(3 sqrt2):   C3 = (3c1-c2)/(3 sqrt2),  S3 = (3s1-s2)/(3 sqrt2)
    rho_i = hypot(C_i, S_i),  psi_i = atan2(S_i, C_i),  so x_i' = V + rho_i cos(Omega t - psi_i).
Stick is neglected: r = k where x_i' > 0, -1 where x_i' < 0.
Option cm_oscillation (default False = SPEC/paper): V is not constant; (32) forces
V~ = -(eps beta Omega/3) sum_i cos(Omega t + phi_i0), the same order as rho_2 = O(eps).
With the option it is added to every module: C_i -= A sum cos phi_i0, S_i += A sum sin phi_i0,
A = eps beta Omega/3 (the friction-driven O(eps) ripple of V is still neglected).
Eigenvalues are those of d(f_a, f_theta, f_V)/d(a, theta, V) (the slow flow is eps times
this; same signs).  In to_dict() they are [re, im] pairs of floats.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..parameters import Dimensionless, ParameterError

SQ2 = np.sqrt(2.0)
# Validity thresholds for conditions (21): eps << 1, beta Omega^2 = O(1), y1 = O(1).
EPS_MAX = 0.1                 # an O(eps) correction stays below ~10 %
BO2_RANGE = (0.1, 10.0)       # one decade either side of 1 (paper: 6.98)
Y10_RANGE = (0.1, 10.0)       # paper scales L so that |y10|max = 1
# Divergence: a = O(1) is the premise; a > 100 (10x the validity bound, eps*a ~ 2 at the
# paper's eps) means the amplitude ~ |y10|max ~ 1/|Omega^2-1| has run away (no damping).
A_DIVERGE = 100.0


def _as_params(p) -> Dimensionless:
    """The parameter set of the three-module chain: a Dimensionless, a mapping with eps,
    beta, Omega, k, phi, or a sequence (eps, beta, Omega, k, phi)."""
    if isinstance(p, Mapping):
        p = Dimensionless(eps=float(p["eps"]), beta=float(p["beta"]), Omega=float(p["Omega"]), k=float(p["k"]),
                          phi=tuple(float(x) for x in p["phi"]))
    elif not isinstance(p, Dimensionless):
        p = Dimensionless(eps=float(p[0]), beta=float(p[1]), Omega=float(p[2]), k=float(p[3]),
                          phi=tuple(float(x) for x in p[4]))
    if p.n_modules != 3:
        raise ParameterError(f"phi must be 3 phases: the averaging of Sect. 3 is for the three-module chain, "
                             f"got {p.n_modules}")
    return p


def _params_dict(p: Dimensionless, cm_oscillation: bool) -> dict:
    return {"eps": p.eps, "beta": p.beta, "Omega": p.Omega, "k": p.k, "phi": list(p.phi),
            "cm_oscillation": cm_oscillation}


def velocity_coefficients(a, theta, eps, beta, Omega, phi, cm=False):
    """C_i, S_i (arrays (..., 3)) with x_i' = V + C_i cos(Omega t) + S_i sin(Omega t)."""
    p1, p2, p3 = phi   # three phases, each scalar or broadcastable array
    W = eps * beta * Omega ** 3 / (SQ2 * (Omega ** 2 - 3.0))
    c2 = W * (np.cos(p1) + np.cos(p3) - 2 * np.cos(p2))
    s2 = -W * (np.sin(p1) + np.sin(p3) - 2 * np.sin(p2))
    c1, s1 = a * Omega * np.cos(theta), -a * Omega * np.sin(theta)
    C = np.stack(np.broadcast_arrays(-(3 * c1 + c2) / (3 * SQ2), SQ2 * c2 / 3 + 0 * c1,
                                     (3 * c1 - c2) / (3 * SQ2)), axis=-1)
    S = np.stack(np.broadcast_arrays(-(3 * s1 + s2) / (3 * SQ2), SQ2 * s2 / 3 + 0 * s1,
                                     (3 * s1 - s2) / (3 * SQ2)), axis=-1)
    if cm:   # forced oscillation of the centre-of-mass velocity, see module docstring
        A = eps * beta * Omega / 3
        C = C - np.asarray(A * (np.cos(p1) + np.cos(p2) + np.cos(p3)))[..., None]
        S = S + np.asarray(A * (np.sin(p1) + np.sin(p2) + np.sin(p3)))[..., None]
    return C, S


def averages(a, theta, V, eps, beta, Omega, k, phi, cm=False):
    """Closed-form <r_i>, <cos(Omega t+theta) r_i>, <sin(Omega t+theta) r_i>, each (..., 3).

    Forward (r=k) on the arc |Omega t - psi_i| < alpha_i, alpha_i = arccos(-V/rho_i) clipped
    to [0, pi]; this covers V >= rho_i (alpha=pi, <r>=k) and V <= -rho_i (alpha=0, <r>=-1).
    Uses cos(psi+theta) = (C cos theta - S sin theta)/rho, sin(psi+theta) = (S cos theta +
    C sin theta)/rho, i.e. psi = atan2(S, C) without evaluating it.
    """
    C, S = velocity_coefficients(a, theta, eps, beta, Omega, phi, cm)
    rho = np.maximum(np.hypot(C, S), 1e-300)
    V3, th3, k3 = (np.asarray(x, float)[..., None] for x in (V, theta, k))
    x = np.clip(-V3 / rho, -1.0, 1.0)
    ct, st = np.cos(th3), np.sin(th3)
    amp = (1.0 + k3) / np.pi * np.sqrt(1.0 - x * x) / rho
    return ((1.0 + k3) / np.pi * np.arccos(x) - 1.0, amp * (C * ct - S * st),
            amp * (S * ct + C * st))


def _core(a, th, V, eps, beta, Om, k, phi, cm=False):
    """(f_a, a*f_theta, f_V); phi is a 3-sequence of broadcastable arrays."""
    mr, mc, ms = averages(a, th, V, eps, beta, Om, k, phi, cm)
    bo2 = beta * Om ** 2
    sig = (Om ** 2 - 1.0) / eps
    d31 = phi[2] - th, phi[0] - th
    fa = (2 * (mc[..., 0] - mc[..., 2]) + bo2 * (np.sin(d31[0]) - np.sin(d31[1]))) \
        / (2 * SQ2 * Om)
    afth = (-2 * (ms[..., 0] - ms[..., 2]) - bo2 * (np.cos(d31[0]) - np.cos(d31[1]))
            - SQ2 * a * sig) / (2 * SQ2 * Om)
    return fa, afth, -(mr[..., 0] + mr[..., 1] + mr[..., 2]) / 3.0


def fbar(a, theta, V, params, cm_oscillation: bool = False) -> np.ndarray:
    """(f_a, f_theta, f_V) of SPEC §5, stacked on the last axis."""
    p = _as_params(params)
    fa, afth, fv = _core(np.asarray(a, float), np.asarray(theta, float), np.asarray(V, float),
                         p.eps, p.beta, p.Omega, p.k, p.phi, cm_oscillation)
    return np.stack(np.broadcast_arrays(fa, afth / a, fv), axis=-1)


def _G(X, P, cm):
    """Root function on X = (log a, theta, V): (f_a, a f_theta, f_V), shape (M, 3)."""
    eps, beta, Om, k, p1, p2, p3 = P
    return np.stack(_core(np.exp(X[:, 0]), X[:, 1], X[:, 2], eps, beta, Om, k,
                          (p1, p2, p3), cm), axis=-1)


def _newton(X, P, cm=False, iters=40, tol=1e-12):
    """Damped Newton, vectorised over rows of X; FD Jacobian; returns X, |G|."""
    M = len(X)
    P4 = tuple(np.tile(q, 4) for q in P)
    lam = np.array([1.0, 0.5, 0.2, 0.05])[:, None, None]
    G = _G(X, P, cm)
    nrm = np.linalg.norm(G, axis=1)
    stall = np.zeros(M, int)
    for _ in range(iters):
        # drop starts that converged, stalled (3 steps with < 30 % gain) or ran off to
        # a -> 0 / a -> infinity, where no root of interest lies
        act = (nrm > tol) & (stall < 3) & (np.abs(X[:, 0]) < 25)
        if not act.any():
            break
        h = 1e-7 * np.maximum(1.0, np.abs(X))
        Xs = np.concatenate([X] + [X + h[:, j, None] * np.eye(3)[j] for j in range(3)])
        Gs = _G(Xs, P4, cm)
        J = ((Gs[M:].reshape(3, M, 3) - Gs[:M]) / h.T[:, :, None]).transpose(1, 2, 0)
        J += 1e-13 * np.eye(3)
        try:
            dX = -np.linalg.solve(J, Gs[:M, :, None])[..., 0]
        except np.linalg.LinAlgError:
            dX = -(np.linalg.pinv(J) @ Gs[:M, :, None])[..., 0]
        dX = np.nan_to_num(dX)
        dX[:, :2] = np.clip(dX[:, :2], -1.0, 1.0)
        dX[:, 2] = np.clip(dX[:, 2], -0.5, 0.5)
        Xc = (X[None] + lam * dX[None]).reshape(4 * M, 3)
        Gc = _G(Xc, P4, cm).reshape(4, M, 3)
        nc = np.linalg.norm(Gc, axis=2)
        best = np.argmin(nc, axis=0)
        idx = np.arange(M)
        upd = act & (nc[best, idx] < nrm)
        stall += act & ~(nc[best, idx] < 0.7 * nrm)
        X[upd] = Xc.reshape(4, M, 3)[best, idx][upd]
        nrm[upd] = nc[best, idx][upd]
        if not upd.any():
            break
    return X, nrm


def jacobian(a, theta, V, params, h=1e-6, cm_oscillation: bool = False) -> np.ndarray:
    """Central-difference Jacobian of (f_a, f_theta, f_V) w.r.t. (a, theta, V)."""
    x = np.array([a, theta, V], float)
    J = np.empty((3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (fbar(*(x + d), params, cm_oscillation) - fbar(*(x - d), params, cm_oscillation)) / (2 * d[j])
    return J


# Table 1 of the paper: with u = V/(sqrt2/6) > 0, module i always moves forward when
# u > d_i (V >= rho_i here) and alternates otherwise; (module 1, 2, 3 forward?) -> situation.
SITUATIONS = {(True, True, True): "I", (False, True, False): "II", (True, False, True): "III",
              (True, False, False): "IV", (False, False, True): "V", (True, True, False): "VI",
              (False, True, True): "VII", (False, False, False): "VIII"}


def situation(V: float, modules) -> str | None:
    """The situation I-VIII of the paper's Table 1 of a solution with V > 0 and per-module
    regimes "forward"/"alternating"; None for V <= 0 (outside the table)."""
    if not V > 0 or "backward" in modules:
        return None
    return SITUATIONS[tuple(m == "forward" for m in modules)]


@dataclass
class Solution:
    V: float
    a: float
    theta: float
    eigenvalues: np.ndarray
    stable: bool
    rho: tuple = ()
    modules: tuple = ()   # per module: "forward", "backward" or "alternating" (Table 1)

    @property
    def V_s(self) -> float:
        return self.V

    @property
    def situation(self) -> str | None:
        """Situation I-VIII of the paper's Table 1 (None when V <= 0)."""
        return situation(self.V, self.modules)

    def to_dict(self) -> dict:
        return {"V": self.V, "a": self.a, "theta": self.theta, "stable": self.stable,
                "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
                "rho": list(self.rho), "modules": list(self.modules), "situation": self.situation}


@dataclass
class AveragingResult:
    params: Dimensionless
    solutions: list = field(default_factory=list)
    valid: bool = False
    validity: dict = field(default_factory=dict)
    diverged: bool = False
    message: str = ""
    cm_oscillation: bool = False

    def stable_solutions(self) -> list:
        return [s for s in self.solutions if s.stable]

    def nearest_stable(self, V: float):
        """The stable solution to compare a simulation with: the one whose V is nearest the
        simulated V (a run from rest settles on one attractor when several exist); None
        when no solution is stable or the amplitude diverges."""
        stable = self.stable_solutions()
        if self.diverged or not stable or not np.isfinite(V):
            return None
        return min(stable, key=lambda s: abs(s.V - V))

    def to_dict(self) -> dict:
        return {"params": _params_dict(self.params, self.cm_oscillation),
                "solutions": [s.to_dict() for s in self.solutions],
                "valid": self.valid, "validity": self.validity, "diverged": self.diverged,
                "message": self.message}


def validity(params) -> dict:
    """Conditions (21) with the thresholds above; |y10|max from eq. (23)."""
    p = _as_params(params)
    # Measured against the larger friction coefficient, max(1, k) eps: the mirror x -> -x
    # maps (eps, beta, k) to (eps k, beta/k, 1/k) and the same motion must be judged alike.
    f = max(1.0, p.k)
    bo2 = p.beta * p.Omega ** 2 / f
    s = abs(np.sin((p.phi[0] - p.phi[2]) / 2))
    den = abs(p.Omega ** 2 - 1.0)
    y10 = SQ2 * p.eps * f * bo2 * s / den if den > 0 else (np.inf if s > 0 else 0.0)
    c = {"eps_small": bool(p.eps * f < EPS_MAX),
         "beta_Omega2_O1": bool(BO2_RANGE[0] <= bo2 <= BO2_RANGE[1]),
         "y10_O1": bool(Y10_RANGE[0] <= y10 <= Y10_RANGE[1])}
    return {"eps": p.eps * f, "beta_Omega2": float(bo2), "y10_max": float(y10),
            "sigma": float(p.sigma), **c,
            "conditions_21": all(c.values()),
            "thresholds": {"eps_max": EPS_MAX, "beta_Omega2": list(BO2_RANGE),
                           "y10_max": list(Y10_RANGE), "a_diverge": A_DIVERGE}}


def _starts(p: Dimensionless, y10, n_theta, a_fac, q_fac):
    a_ref = min(max(y10, 0.05), A_DIVERGE)
    th, af, q = np.meshgrid(np.arange(n_theta) * 2 * np.pi / n_theta, a_fac, q_fac, indexing="ij")
    a = a_ref * af.ravel()
    return np.column_stack([np.log(a), th.ravel(), q.ravel() * a * p.Omega / SQ2])


def _unique(X):
    """Rows (log a, theta, V) with duplicates (theta mod 2 pi, 1e-7) removed."""
    key = np.round(np.column_stack([np.exp(X[:, 0]), np.cos(X[:, 1]), np.sin(X[:, 1]),
                                    X[:, 2]]) * 1e7)
    return X[np.sort(np.unique(key, axis=0, return_index=True)[1])]


def _finish(p: Dimensionless, X, nrm, val, cm: bool, eigenvalues=None, filtered=None,
            rho=None) -> AveragingResult:
    """Filter converged roots, deduplicate, classify; build the result.
    eigenvalues, rho: optional functions (a, theta, V) -> the eigenvalues of the stability
    Jacobian, -> rho_i (the amplitudes of velocity_coefficients); filtered: the rows of X
    that pass the filter below (averaging_batch.solve_points computes all three for many
    points at once)."""
    res = AveragingResult(p, [], False, val, cm_oscillation=cm)
    sols = []
    if filtered is not None:
        c = filtered
    else:
        c = X[nrm < 1e-9]
        c = c[np.abs(fbar(np.exp(c[:, 0]), c[:, 1], c[:, 2], p, cm)).max(axis=-1) <= 1e-7]
    for x in c:
        a, th, V = float(np.exp(x[0])), float(x[1] % (2 * np.pi)), float(x[2])
        if any(abs(a - s[0]) < 1e-6 * (1 + a) and abs(V - s[2]) < 1e-6 and
               abs((th - s[1] + np.pi) % (2 * np.pi) - np.pi) < 1e-6 for s in sols):
            continue
        sols.append((a, th, V))
    big = [s for s in sols if s[0] > A_DIVERGE]
    res.diverged = bool(big) or not np.isfinite(val["y10_max"]) or val["y10_max"] > A_DIVERGE
    for a, th, V in sorted(s for s in sols if s[0] <= A_DIVERGE):
        ev = eigenvalues(a, th, V) if eigenvalues else np.linalg.eigvals(jacobian(a, th, V, p, cm_oscillation=cm))
        r_i = rho(a, th, V) if rho else np.hypot(*velocity_coefficients(a, th, p.eps, p.beta, p.Omega, p.phi, cm))
        mod = tuple("forward" if V >= r else "backward" if V <= -r else "alternating" for r in r_i)
        # asymptotic stability; a centre (Re = 0, e.g. modules 1 and 3 never reversing, so
        # f_a, f_theta see no friction) is reported as not stable
        stable = bool(ev.real.max() < -1e-7 * max(1.0, np.abs(ev).max()))
        res.solutions.append(Solution(V, a, th, ev, stable,
                                      tuple(float(r) for r in r_i), mod))
    res.valid = bool(val["conditions_21"] and not res.diverged)
    if res.diverged:
        res.solutions = []
        res.message = (f"primary resonance: amplitude diverges (|Omega^2-1| = "
                       f"{abs(p.Omega**2-1):.3g}, |y10|max = {val['y10_max']:.3g}, "
                       f"bound a <= {A_DIVERGE:g}); no finite steady state")
    elif not res.solutions:
        res.message = "no steady-state solution (a > 0) of the averaged equations"
    else:
        ns = sum(s.stable for s in res.solutions)
        res.message = f"{len(res.solutions)} solution(s), {ns} stable"
    if not val["conditions_21"]:
        bad = [c for c in ("eps_small", "beta_Omega2_O1", "y10_O1") if not val[c]]
        res.message += "; conditions (21) violated: " + ", ".join(bad)
    return res


_GRID = dict(n_theta=8, a_fac=(0.4, 1.0, 1.6), q_fac=(-0.5, 0.0, 0.5))
_COARSE = dict(n_theta=4, a_fac=(0.5, 1.2), q_fac=(-0.3, 0.4))


def _P(plist, n):
    arr = np.array([[p.eps, p.beta, p.Omega, p.k, *p.phi] for p in plist])
    return tuple(np.repeat(arr[:, j], n) for j in range(7))


def solve(eps, beta, Omega, k, phi, *, cm_oscillation=False, extra_starts=None,
          grid=None) -> AveragingResult:
    """All solutions (a > 0, theta mod 2 pi, V) of f_a = f_theta = f_V = 0 (SPEC §5).

    extra_starts: optional (n, 3) array of (a, theta, V) guesses (e.g. continuation).
    cm_oscillation: include the forced ripple of V in the module velocities (not in SPEC).
    """
    p = _as_params((eps, beta, Omega, k, phi))
    cm = bool(cm_oscillation)
    val = validity(p)
    if not np.isfinite(val["y10_max"]) or val["y10_max"] > A_DIVERGE:
        return _finish(p, np.zeros((0, 3)), np.zeros(0), val, cm)
    X = _starts(p, val["y10_max"], **(grid or _GRID))
    if extra_starts is not None and len(extra_starts):
        e = np.asarray(extra_starts, float).reshape(-1, 3)
        X = np.vstack([X, np.column_stack([np.log(e[:, 0]), e[:, 1:]])])
    X, nrm = _newton(X, _P([p], len(X)), cm)
    return _finish(p, X, nrm, val, cm)


def solve_line(eps, beta, Omega, k, phi, *, cm_oscillation=False, grid=None, sweeps=3) -> list:
    """Solve at many points at once. Scalars or arrays broadcast to P points; phi (P, 3).

    A coarse global start grid for all points is solved in one vectorised Newton run; then
    each point is re-solved from its neighbours' roots (continuation, both directions,
    repeated `sweeps` times or until nothing changes). With the default grid, a point that
    continuation leaves without a root then gets the full search of `solve` (its default
    start grid), and continuation goes on from what that finds: the coarse grid misses
    small solutions (V ~ 1e-4) along whole stretches of a line, and Newton with its
    finite-difference Jacobian can stall from a neighbour's root beside a kink of the
    averaged equations (where a module's motion changes kind) short of a root that other
    starts reach.  A given `grid` is used alone.  Returns a list of AveragingResult.
    """
    phi = np.atleast_2d(np.asarray(phi, float))
    e, b, O, kk, _ = np.broadcast_arrays(*(np.asarray(x, float) for x in (eps, beta, Omega, k)),
                                         phi[:, 0])
    plist = [_as_params((e[i], b[i], O[i], kk[i], phi[i % len(phi)])) for i in range(e.size)]
    vals = [validity(p) for p in plist]
    ok = [i for i, v in enumerate(vals) if np.isfinite(v["y10_max"]) and v["y10_max"] <= A_DIVERGE]
    roots = {i: np.zeros((0, 3)) for i in range(len(plist))}

    def run(X0, owner):
        X, nrm = _newton(X0, _P([plist[i] for i in owner], 1), bool(cm_oscillation))
        changed = False
        for i in set(owner.tolist()):
            new = np.vstack([roots[i], X[(owner == i) & (nrm < 1e-9)]])
            new = _unique(new)
            changed |= len(new) > len(roots[i])
            roots[i] = new
        return changed

    def continuation():
        for _ in range(sweeps):   # seed every point with its neighbours' roots
            pairs = [(i, nb) for j, i in enumerate(ok) for nb in ok[max(j - 1, 0):j + 2] if nb != i]
            seeds = [roots[nb] for i, nb in pairs if len(roots[nb])]
            if not seeds or not run(np.vstack(seeds), np.array(
                    [i for i, nb in pairs for _ in range(len(roots[nb]))])):
                break

    if ok:   # coarse global search, all points in one vectorised Newton run
        X0 = [_starts(plist[i], vals[i]["y10_max"], **(grid or _COARSE)) for i in ok]
        run(np.vstack(X0), np.repeat(ok, len(X0[0])))
    continuation()
    full = [i for i in ok if not len(roots[i])] if grid is None else []
    if full:   # solve's search where continuation left no root, and continuation from there
        X0 = [_starts(plist[i], vals[i]["y10_max"], **_GRID) for i in full]
        if run(np.vstack(X0), np.repeat(full, len(X0[0]))):
            continuation()
    return [_finish(p, roots[i], np.zeros(len(roots[i])), vals[i], bool(cm_oscillation))
            for i, p in enumerate(plist)]


def eta_from_averaging(solution, params, t):
    """eta_1(t), eta_2(t) by eq. (30): eta = Psi (a sin(Omega t + theta), y20(t))."""
    p = _as_params(params)
    a, th = (solution.a, solution.theta) if hasattr(solution, "a") else (solution["a"], solution["theta"])
    t = np.asarray(t, float)
    ph = [p.Omega * t + f for f in p.phi]
    y1 = a * np.sin(p.Omega * t + th)
    y20 = p.eps * p.beta * p.Omega ** 2 * (np.sin(ph[0]) + np.sin(ph[2]) - 2 * np.sin(ph[1])) \
        / (SQ2 * (p.Omega ** 2 - 3.0))
    return (y1 + y20) / SQ2, (y1 - y20) / SQ2

