"""The averaging prediction at many points in one vectorised pass (issue 9: a sweep's
averaging cost), with exactly the results of `averaging.solve` at each point.

`solve_points` runs the Newton iteration of averaging._newton on the rows (starts) of all
points at once, and bit for bit: every quantity is computed by the same floating-point
expressions as averaging._core, elementwise. What makes it cheap is not recomputing:
- the residual at the current iterate is the one computed when it was accepted;
- the three forward differences are one evaluation that reuses the terms of the iterate
  that the perturbed coordinate does not change (log a: the trigonometry of theta;
  theta: exp; V: both, and the module velocity amplitudes rho_i, i.e. hypot);
- module 2's rho_2 depends on the phases only (its velocity has no y1 part);
- the parameter-only terms are computed once per point, not per row;
- the filter, deduplication and stability Jacobians of `_finish` are batched, and the
  Jacobians computed only at the distinct roots.
Residual components are kept as separate arrays (np.stack onto a last axis of 3 was the
costliest single step), and the rows go in blocks of points and chunks of rows that stay
in cache. _finish gets its parameters as floats and _newton as arrays, and Python's float
pow and numpy's array power can differ in the last bit (Omega = 1.2082: Omega**3), so the
constants of the filter and the Jacobians are computed with float pow (_Consts).
tests/test_averaging_points.py checks the results against `solve` point by point.
"""
from __future__ import annotations

import numpy as np

from ..parameters import Dimensionless, ParameterError
from .averaging import _GRID, SQ2, A_DIVERGE, _finish, validity

_LAM = np.array([1.0, 0.5, 0.2, 0.05])[:, None]   # the damping steps of averaging._newton
_S3 = 3 * SQ2
_EYE = np.eye(3)
_CHUNK = 2048   # rows per pass: (4, 2048) candidate arrays stay in cache
_BLOCK = 128    # points per Newton run


class _Consts:
    """The parameter-only terms of averaging._core, one entry per point (arrays), by the
    same expressions as velocity_coefficients and _core.

    scalar_pow: Omega**2 and Omega**3 by Python's float pow, as _core computes them when
    it gets the parameters as floats (fbar, jacobian: the filter and the stability of
    _finish); numpy's array power (which _newton sees, its parameters being arrays) can
    differ from it in the last bit."""

    NAMES = ("Om", "c2", "s2", "cmc", "cms", "C1", "S1", "rho1", "k1pi", "bo2", "sig", "p1", "p3", "den")

    def __init__(self, eps, beta, Om, k, p1, p2, p3, cm, scalar_pow=False):
        if scalar_pow:
            Om2, Om3 = (np.array([w ** q for w in Om.tolist()]) for q in (2, 3))
        else:
            Om2, Om3 = Om ** 2, Om ** 3
        W = eps * beta * Om3 / (SQ2 * (Om2 - 3.0))
        self.c2 = W * (np.cos(p1) + np.cos(p3) - 2 * np.cos(p2))
        self.s2 = -W * (np.sin(p1) + np.sin(p3) - 2 * np.sin(p2))
        # module 2's velocity has no y1 part: its rho_2 is a constant (C2 + 0 * c1 in
        # velocity_coefficients only changes the sign of a zero, which hypot ignores)
        C1, S1 = SQ2 * self.c2 / 3, SQ2 * self.s2 / 3
        self.cm = cm
        if cm:   # the forced ripple of V (velocity_coefficients, cm=True)
            A = eps * beta * Om / 3
            self.cmc = A * (np.cos(p1) + np.cos(p2) + np.cos(p3))
            self.cms = A * (np.sin(p1) + np.sin(p2) + np.sin(p3))
            C1, S1 = C1 - self.cmc, S1 + self.cms
        else:
            self.cmc = self.cms = np.zeros_like(Om)
        self.C1, self.S1 = C1, S1
        self.rho1 = np.maximum(np.hypot(C1, S1), 1e-300)
        self.Om = Om
        self.k1pi = (1.0 + k) / np.pi
        self.bo2 = beta * Om2
        self.sig = (Om2 - 1.0) / eps
        self.p1, self.p3 = p1, p3
        self.den = 2 * SQ2 * Om

    def take(self, idx):
        new = _Consts.__new__(_Consts)
        new.cm = self.cm
        for name in self.NAMES:
            setattr(new, name, getattr(self, name)[idx])
        return new


def _trig(th, K):
    """cos, sin of theta and the bo2 terms of f_a and a f_theta (they depend on theta only)."""
    d3, d1 = K.p3 - th, K.p1 - th
    return (np.cos(th), np.sin(th), K.bo2 * (np.sin(d3) - np.sin(d1)), K.bo2 * (np.cos(d3) - np.cos(d1)))


def _coef(a, ct, st, K):
    """C_i, S_i of modules 1 and 3 (velocity_coefficients)."""
    aO = a * K.Om
    c3, s3 = 3 * (aO * ct), 3 * (-aO * st)   # 3 c1, 3 s1; (-a) Omega == -(a Omega) exactly
    C0, C2 = -(c3 + K.c2) / _S3, (c3 - K.c2) / _S3
    S0, S2 = -(s3 + K.s2) / _S3, (s3 - K.s2) / _S3
    if K.cm:
        return C0 - K.cmc, S0 + K.cms, C2 - K.cmc, S2 + K.cms
    return C0, S0, C2, S2


def _rho(C, S):
    return np.maximum(np.hypot(C, S), 1e-300)


def _mod(nV, C, S, rho, ct, st, K):
    """<r>, <cos(Omega t+theta) r>, <sin(Omega t+theta) r> of one module (averages); nV = -V."""
    x = np.clip(nV / rho, -1.0, 1.0)
    amp = K.k1pi * np.sqrt(1.0 - x * x) / rho
    return K.k1pi * np.arccos(x) - 1.0, amp * (C * ct - S * st), amp * (S * ct + C * st)


def _r1(nV, K):
    return K.k1pi * np.arccos(np.clip(nV / K.rho1, -1.0, 1.0)) - 1.0


def _residual(nV, C0, S0, C2, S2, rho0, rho2, r1, ct, st, Ta, Tc, asig, K):
    """(f_a, a f_theta, f_V) of _core from the terms above (kept apart: stacking them on a
    last axis of 3 costs more than computing them)."""
    r0, c0, s0 = _mod(nV, C0, S0, rho0, ct, st, K)
    r2, c2m, s2m = _mod(nV, C2, S2, rho2, ct, st, K)
    return (2 * (c0 - c2m) + Ta) / K.den, (-2 * (s0 - s2m) - Tc - asig) / K.den, -(r0 + r1 + r2) / 3.0


def _norm(G):
    """np.linalg.norm(stack(G), axis=-1), which sums in this order."""
    return np.sqrt((G[0] * G[0] + G[1] * G[1]) + G[2] * G[2])


def _eval(a, ct, st, Ta, Tc, V, K, rho=None):
    """Residual (f_a, a f_theta, f_V) from a, V and the theta terms of _trig; rho: the
    last rows of rho_1 and rho_3 when they are known (the V difference)."""
    C0, S0, C2, S2 = _coef(a, ct, st, K)
    if rho is None:
        rho0, rho2 = _rho(C0, S0), _rho(C2, S2)
    else:   # hypot is the costliest step: only the rows that are not known
        n = len(C0) - len(rho[0])
        rho0, rho2 = (np.concatenate([_rho(C[:n], S[:n]), r]) for C, S, r in ((C0, S0, rho[0]), (C2, S2, rho[1])))
    nV = -V
    return _residual(nV, C0, S0, C2, S2, rho0, rho2, _r1(nV, K), ct, st, Ta, Tc, SQ2 * a * K.sig, K)


def _at(a, th, V, K):
    """Residual at (a, theta, V) and the terms kept for the differences: a, the theta
    terms of _trig, rho_1 and rho_3."""
    ct, st, Ta, Tc = _trig(th, K)
    C0, S0, C2, S2 = _coef(a, ct, st, K)
    rho0, rho2 = _rho(C0, S0), _rho(C2, S2)
    nV = -V
    G = _residual(nV, C0, S0, C2, S2, rho0, rho2, _r1(nV, K), ct, st, Ta, Tc, SQ2 * a * K.sig, K)
    return G, (a, ct, st, Ta, Tc, rho0, rho2)


def _differences(Xa, T, K, h):
    """The three forward-difference residuals of averaging._newton (X + h_j e_j), as one
    (3, m) evaluation from the kept terms T of X: log a perturbed needs a new a and rho,
    theta perturbed new theta terms and rho, V perturbed neither. Adding h_j * 0 to the
    other coordinates leaves them unchanged (none is -0.0: starts and steps are sums with
    a positive-zero or nonzero term), so this is exact."""
    a, ct, st, Ta, Tc, rho0, rho2 = T
    V = Xa[:, 2]
    t1 = _trig(Xa[:, 1] + h[:, 1], K)
    return _eval(np.stack([np.exp(Xa[:, 0] + h[:, 0]), a, a]),
                 *(np.stack([q, q1, q]) for q, q1 in zip((ct, st, Ta, Tc), t1)),
                 np.stack([V, V, V + h[:, 2]]), K, rho=(rho0[None], rho2[None]))


def _step(rows, X, G, T, nrm, stall, Krows, group):
    """One iteration of averaging._newton on the active rows (whole points), in place.
    Krows: the constants of every row."""
    m = len(rows)
    # all rows active (the costly first iterations): slices, not copies
    sel = slice(rows[0], rows[-1] + 1) if rows[-1] - rows[0] + 1 == m else rows
    ga = group[sel]
    Kr = Krows.take(sel)
    Xa, Gb = X[sel], [g[sel] for g in G]
    h = 1e-7 * np.maximum(1.0, np.abs(Xa))
    J = np.empty((m, 3, 3))
    Gd = _differences(Xa, [t[sel] for t in T], Kr, h)   # component i, perturbation j
    for i in range(3):
        J[:, i, :] = ((Gd[i] - Gb[i]) / h.T).T
    J += 1e-13 * _EYE
    b = np.empty((m, 3, 1))
    for i in range(3):
        b[:, i, 0] = Gb[i]
    try:
        dX = -np.linalg.solve(J, b)[..., 0]
    except np.linalg.LinAlgError:
        dX = np.empty((m, 3))
        for g in np.unique(ga):
            on = ga == g
            try:
                dX[on] = -np.linalg.solve(J[on], b[on])[..., 0]
            except np.linalg.LinAlgError:
                dX[on] = -(np.linalg.pinv(J[on]) @ b[on])[..., 0]
    # nan_to_num then the clip of _newton (an infinity clips to the same bound)
    dX[np.isnan(dX)] = 0.0
    dX[:, :2] = np.clip(dX[:, :2], -1.0, 1.0)
    dX[:, 2] = np.clip(dX[:, 2], -0.5, 0.5)
    Xc = Xa[None] + _LAM[:, :, None] * dX[None]
    Gc, Tc = _at(np.exp(Xc[..., 0]), Xc[..., 1], Xc[..., 2], Kr)
    nc = _norm(Gc)
    best = np.argmin(nc, axis=0)
    idx = np.arange(m)
    nb = nc.min(axis=0)   # nc[best, idx] (norms are never -0.0)
    upd = nb < nrm[sel]
    stall[sel] += ~(nb < 0.7 * nrm[sel])
    ru, fi = rows[upd], (best * m + idx)[upd]   # flat index into the (4, m) candidates
    X[ru] = Xc.reshape(4 * m, 3)[fi]
    for g, gc in zip(G, Gc):
        g[ru] = gc.reshape(-1)[fi]
    for t, tc in zip(T, Tc):
        t[ru] = tc.reshape(-1)[fi]
    nrm[ru] = nb[upd]
    return ga[upd]


def _chunks(ga, size):
    """Split positions 0..len(ga) into runs of about `size` that do not cut a point."""
    first = np.flatnonzero(np.r_[True, ga[1:] != ga[:-1]])
    cut = first[np.minimum(np.searchsorted(first, np.arange(size, len(ga), size)), len(first) - 1)]
    return np.unique(np.r_[0, cut, len(ga)])


def _newton_rows(X, K, group, iters=40, tol=1e-12):
    """averaging._newton for the rows of several points at once (group: the point of each
    row, sorted; K: the constants per point), with its results row by row.

    Only active rows are computed (an inactive row is never updated in _newton either); a
    point whose rows all stop idles (once no row of a point improves, none will: the
    iteration is deterministic in X); the pinv fallback for a singular Jacobian applies per
    point, as _newton applies it to its one point. The rows go in chunks of whole points
    (arrays that stay in cache)."""
    X = X.copy()
    M = len(X)
    npts = group.max() + 1
    Krows = K.take(group)
    G, T = _at(np.exp(X[:, 0]), X[:, 1], X[:, 2], Krows)
    nrm = _norm(G)
    stall = np.zeros(M, int)
    alive = np.ones(M, bool)           # rows of points whose `_newton` loop has not ended
    for _ in range(iters):
        act = alive & (nrm > tol) & (stall < 3) & (np.abs(X[:, 0]) < 25)
        # a point with no active row ends its loop
        alive &= (np.bincount(group[act], minlength=npts) > 0)[group]
        rows = np.nonzero(act)[0]
        if not len(rows):
            break
        ga = group[rows]
        cuts = _chunks(ga, _CHUNK)
        improved = np.zeros(npts, bool)
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            improved[_step(rows[lo:hi], X, G, T, nrm, stall, Krows, group)] = True
        # a point none of whose rows improved ends its loop (`_newton`'s second break)
        seen = np.bincount(ga, minlength=npts) > 0
        alive &= (improved | ~seen)[group]
    return X, nrm


def _fbar(a, th, V, K):
    """fbar (f_a, f_theta, f_V) at (a, theta, V) rows, (n, 3)."""
    G = _at(a, th, V, K)[0]
    return np.stack([G[0], G[1] / a, G[2]], axis=-1)


def _jacobians(x, K, h=1e-6):
    """averaging.jacobian at the rows x = (a, theta, V) (n, 3), in one pass."""
    J = np.empty((len(x), 3, 3))
    for j in range(3):
        d = h * np.maximum(1.0, np.abs(x[:, j]))
        xp, xm = x.copy(), x.copy()
        xp[:, j] += d
        xm[:, j] -= d
        J[:, :, j] = (_fbar(*xp.T, K) - _fbar(*xm.T, K)) / (2 * d)[:, None]
    return J


def _points(eps, beta, Omega, k, phi):
    """Broadcast the inputs to P points; phi (P, 3) or one (3,) for all."""
    phi = np.asarray(phi, float)
    if phi.ndim not in (1, 2) or phi.shape[-1] != 3:
        raise ParameterError(f"phi must be 3 phases per point, shape (3,) or (P, 3), got shape {phi.shape}: "
                             "the averaging of Sect. 3 is for the three-module chain")
    phi = np.atleast_2d(phi)
    try:
        cols = np.broadcast_arrays(*(np.asarray(q, float) for q in (eps, beta, Omega, k)), phi[:, 0])
    except ValueError:
        raise ParameterError("eps, beta, Omega, k must be scalars or have one value per point (as many as "
                             f"rows of phi, {len(phi)})") from None
    if cols[0].ndim > 1:
        raise ParameterError(f"eps, beta, Omega, k must be scalars or 1-D, got shape {cols[0].shape}")
    n = cols[0].size
    return [c.ravel() for c in cols[:4]], np.broadcast_to(phi, (n, 3))


def _all_starts(y10, Omega, n_theta, a_fac, q_fac):
    """averaging._starts of every point (y10, Omega: arrays over the points), stacked."""
    a_ref = np.minimum(np.maximum(y10, 0.05), A_DIVERGE)
    th, af, q = (g.ravel() for g in np.meshgrid(np.arange(n_theta) * 2 * np.pi / n_theta, a_fac, q_fac,
                                                 indexing="ij"))
    a = a_ref[:, None] * af
    X = np.stack([np.log(a), np.broadcast_to(th, a.shape), q * a * Omega[:, None] / SQ2], axis=-1)
    return X.reshape(-1, 3), len(th)


def _first_distinct(x, group):
    """The rows of x = (a, theta mod 2 pi, V) that _finish keeps: in order, a row is kept
    unless it matches one kept before it of its point (same tolerances as _finish);
    group sorted. Rounds: each keeps the first row of every point matched by no kept row."""
    covered = np.zeros(len(x), bool)
    kept = np.zeros(len(x), bool)
    a, th, V = x.T
    while True:
        free = np.flatnonzero(~covered)
        if not len(free):
            return kept
        g, first = np.unique(group[free], return_index=True)
        new = free[first]
        kept[new] = True
        rows = np.flatnonzero(np.isin(group, g) & ~covered)
        s = new[np.searchsorted(g, group[rows])]    # the new kept row of each row's point
        covered[rows] |= ((np.abs(a[rows] - a[s]) < 1e-6 * (1 + a[rows])) & (np.abs(V[rows] - V[s]) < 1e-6)
                          & (np.abs((th[rows] - th[s] + np.pi) % (2 * np.pi) - np.pi) < 1e-6))


def solve_points(eps, beta, Omega, k, phi, *, cm_oscillation=False, grid=None) -> list:
    """`solve` at many points in one vectorised pass: the same AveragingResult for each
    point as `solve(eps[i], beta[i], Omega[i], k[i], phi[i])`, bit for bit (scalars
    broadcast; phi (P, 3) or (3,)).

    This is what makes a line or a map of averaging predictions cheap: the Newton rows
    of all points advance together, and the filter, deduplication and stability
    Jacobians of _finish are batched; _finish then builds each result from its few
    distinct roots."""
    (e, b, O, kk), phi = _points(eps, beta, Omega, k, phi)
    n = e.size
    cm = bool(cm_oscillation)
    plist = [Dimensionless(eps=float(e[i]), beta=float(b[i]), Omega=float(O[i]), k=float(kk[i]),
                           phi=tuple(float(x) for x in phi[i])) for i in range(n)]
    vals = [validity(p) for p in plist]
    ok = [i for i, v in enumerate(vals) if np.isfinite(v["y10_max"]) and v["y10_max"] <= A_DIVERGE]
    P = np.array([[p.eps, p.beta, p.Omega, p.k, *p.phi] for p in plist]).reshape(n, 7)
    roots = {}
    if ok:
        X0, ns = _all_starts(np.array([vals[i]["y10_max"] for i in ok]), P[ok, 2], **(grid or _GRID))
        group = np.repeat(np.arange(len(ok)), ns)
        K = _Consts(*(P[ok, j] for j in range(7)), cm)
        X, nrm = np.empty_like(X0), np.empty(len(X0))
        for lo in range(0, len(ok), _BLOCK):   # blocks of points: the state stays in cache
            r = slice(lo * ns, min(lo + _BLOCK, len(ok)) * ns)
            X[r], nrm[r] = _newton_rows(X0[r], K.take(slice(lo, lo + _BLOCK)), group[r] - lo)
        # the filter of _finish (fbar with the parameters as floats, as _finish has them)
        Ks = _Consts(*(P[ok, j] for j in range(7)), cm, scalar_pow=True)
        rows = np.nonzero(nrm < 1e-9)[0]
        c = X[rows]
        f = _fbar(np.exp(c[:, 0]), c[:, 1], c[:, 2], Ks.take(group[rows]))
        keep = np.abs(f).max(axis=-1) <= 1e-7
        rows, c = rows[keep], c[keep]
        # its roots (a, theta mod 2 pi, V), deduplicated; at the distinct ones the
        # eigenvalues of the stability Jacobian and rho_i (velocity_coefficients)
        x = np.column_stack([np.exp(c[:, 0]), c[:, 1] % (2 * np.pi), c[:, 2]])
        d = _first_distinct(x, group[rows])
        rows, c, x = rows[d], c[d], x[d]
        Kd = Ks.take(group[rows])
        ev = np.linalg.eigvals(_jacobians(x, Kd)) if len(rows) else np.zeros((0, 3))
        C0, S0, C2, S2 = _coef(x[:, 0], np.cos(x[:, 1]), np.sin(x[:, 1]), Kd)
        rho = np.column_stack([np.hypot(C0, S0), np.hypot(Kd.C1, Kd.S1), np.hypot(C2, S2)])
        bounds = np.searchsorted(group[rows], np.arange(len(ok) + 1))
        for g, i in enumerate(ok):
            q = slice(bounds[g], bounds[g + 1])
            # keyed by (a, theta, V) as _finish computes them from the filtered rows
            keys = [(float(np.exp(r[0])), float(r[1] % (2 * np.pi)), float(r[2])) for r in c[q]]
            roots[i] = (c[q], dict(zip(keys, ev[q])), dict(zip(keys, rho[q].tolist())))
    out = []
    for i, p in enumerate(plist):
        c, ev, rho = roots.get(i, (np.zeros((0, 3)), {}, {}))
        out.append(_finish(p, None, None, vals[i], cm, filtered=c,
                           eigenvalues=lambda a, th, V, ev=ev: _as_for_one_matrix(ev[(a, th, V)]),
                           rho=lambda a, th, V, rho=rho: rho[(a, th, V)]))
    return out


def _as_for_one_matrix(e: np.ndarray) -> np.ndarray:
    """Eigenvalues of a stacked eigvals as np.linalg.eigvals gives them for one matrix:
    real when none is complex."""
    e = e.copy()
    return e.real.copy() if not e.imag.any() else e

