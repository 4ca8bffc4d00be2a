"""The averaging prediction at many points in one vectorised pass (issue 9: a sweep's
averaging cost), with exactly the results of `averaging.solve` at each point.

`solve_points` batches the Newton rows of all points (the same iteration, row by row,
as averaging._newton) and the stability Jacobians; `_G_rows` evaluates the averaged
equations with the parameter-only terms computed once, by the same expressions, so the
results agree bit for bit (tests/test_averaging_points.py).
"""
from __future__ import annotations

import numpy as np

from ..parameters import Dimensionless
from .averaging import _G, _GRID, _P, SQ2, A_DIVERGE, _core, _finish, _starts, jacobian, validity
class _Rows:
    """Per-row constants of `_G` (they depend on the parameters only), computed by the
    same expressions as velocity_coefficients/_core so that `_G_rows` reproduces `_G`
    bit for bit; cm_oscillation is not supported here."""

    def __init__(self, P):
        eps, beta, Om, k, p1, p2, p3 = P
        self.P = P
        W = eps * beta * Om ** 3 / (SQ2 * (Om ** 2 - 3.0))
        self.c2 = W * (np.cos(p1) + np.cos(p3) - 2 * np.cos(p2))
        self.s2 = -W * (np.sin(p1) + np.sin(p3) - 2 * np.sin(p2))
        self.Om = Om
        self.k1pi = (1.0 + k) / np.pi
        self.bo2 = beta * Om ** 2
        self.sig = (Om ** 2 - 1.0) / eps
        self.p1, self.p3 = p1, p3
        self.den = 2 * SQ2 * Om

    def take(self, rows):
        new = _Rows.__new__(_Rows)
        for name, v in self.__dict__.items():
            new.__dict__[name] = tuple(q[rows] for q in v) if name == "P" else v[rows]
        return new

    def tile(self, n):
        new = _Rows.__new__(_Rows)
        for name, v in self.__dict__.items():
            new.__dict__[name] = tuple(np.tile(q, n) for q in v) if name == "P" else np.tile(v, n)
        return new


def _G_rows(X, R: _Rows):
    """`_G(X, R.P, False)` without recomputing the parameter-only terms."""
    a, th, V = np.exp(X[:, 0]), X[:, 1], X[:, 2]
    ct, st = np.cos(th), np.sin(th)
    c1, s1 = a * R.Om * ct, -a * R.Om * st
    c2, s2 = R.c2, R.s2
    C0, C1, C2 = -(3 * c1 + c2) / (3 * SQ2), SQ2 * c2 / 3 + 0 * c1, (3 * c1 - c2) / (3 * SQ2)
    S0, S1, S2 = -(3 * s1 + s2) / (3 * SQ2), SQ2 * s2 / 3 + 0 * s1, (3 * s1 - s2) / (3 * SQ2)

    def one(C, S):
        rho = np.maximum(np.hypot(C, S), 1e-300)
        x = np.clip(-V / rho, -1.0, 1.0)
        amp = R.k1pi * np.sqrt(1.0 - x * x) / rho
        return R.k1pi * np.arccos(x) - 1.0, amp * (C * ct - S * st), amp * (S * ct + C * st)

    r0, c0, s0 = one(C0, S0)
    r1, _, _ = one(C1, S1)
    r2, c2m, s2m = one(C2, S2)
    fa = (2 * (c0 - c2m) + R.bo2 * (np.sin(R.p3 - th) - np.sin(R.p1 - th))) / R.den
    afth = (-2 * (s0 - s2m) - R.bo2 * (np.cos(R.p3 - th) - np.cos(R.p1 - th))
            - SQ2 * a * R.sig) / R.den
    return np.stack([fa, afth, -(r0 + r1 + r2) / 3.0], axis=-1)


def _newton_rows(X, P, cm, group, iters=40, tol=1e-12):
    """`_newton` for rows belonging to several points at once (group: point of each row).

    Row by row the same iteration as `_newton`: every operation is elementwise per row,
    only active rows are computed (an inactive row is never updated there either), a
    point whose rows all stop just idles (once no row of a point improves, none will:
    the iteration is deterministic in X), and the pinv fallback for a singular
    Jacobian applies per point, as `_newton` applies it to its one point."""
    X = X.copy()
    M = len(X)
    lam = np.array([1.0, 0.5, 0.2, 0.05])[:, None, None]
    R = None if cm else _Rows(P)

    def G_of(Xr, rows, reps):
        if R is None:
            Pr = tuple(np.tile(q[rows], reps) for q in P)
            return _G(Xr, Pr, cm)
        return _G_rows(Xr, R.take(rows).tile(reps) if reps > 1 else R.take(rows))

    G = G_of(X, np.arange(M), 1)
    nrm = np.linalg.norm(G, axis=1)
    stall = np.zeros(M, int)
    alive = np.ones(M, bool)           # rows of points whose `_newton` loop has not ended
    eye = np.eye(3)
    for _ in range(iters):
        act = alive & (nrm > tol) & (stall < 3) & (np.abs(X[:, 0]) < 25)
        # a point with no active row ends its loop
        has_act = np.bincount(group, weights=act, minlength=group.max() + 1) > 0
        alive &= has_act[group]
        rows = np.nonzero(act)[0]
        if not len(rows):
            break
        m = len(rows)
        Xa = X[rows]
        h = 1e-7 * np.maximum(1.0, np.abs(Xa))
        Xs = np.concatenate([Xa] + [Xa + h[:, j, None] * eye[j] for j in range(3)])
        Gs = G_of(Xs, rows, 4)
        J = ((Gs[m:].reshape(3, m, 3) - Gs[:m]) / h.T[:, :, None]).transpose(1, 2, 0)
        J += 1e-13 * eye
        b = Gs[:m, :, None]
        try:
            dX = -np.linalg.solve(J, b)[..., 0]
        except np.linalg.LinAlgError:
            dX = np.empty((m, 3))
            ga = group[rows]
            for g in np.unique(ga):
                sel = ga == g
                try:
                    dX[sel] = -np.linalg.solve(J[sel], b[sel])[..., 0]
                except np.linalg.LinAlgError:
                    dX[sel] = -(np.linalg.pinv(J[sel]) @ b[sel])[..., 0]
        dX = np.nan_to_num(dX)
        dX[:, :2] = np.clip(dX[:, :2], -1.0, 1.0)
        dX[:, 2] = np.clip(dX[:, 2], -0.5, 0.5)
        Xc = (Xa[None] + lam * dX[None]).reshape(4 * m, 3)
        Gc = G_of(Xc, rows, 4).reshape(4, m, 3)
        nc = np.linalg.norm(Gc, axis=2)
        best = np.argmin(nc, axis=0)
        idx = np.arange(m)
        nb = nc[best, idx]
        upd = nb < nrm[rows]
        stall[rows] += ~(nb < 0.7 * nrm[rows])
        X[rows[upd]] = Xc.reshape(4, m, 3)[best, idx][upd]
        nrm[rows[upd]] = nb[upd]
        # a point none of whose rows improved ends its loop (`_newton`'s second break)
        improved = np.bincount(group[rows], weights=upd, minlength=group.max() + 1) > 0
        alive &= improved[group] | ~np.isin(group, group[rows])
    return X, nrm


def _jacobians(a, th, V, plist, cm, h=1e-6):
    """`jacobian` at many (a, theta, V), each with its own parameters, in one pass."""
    x = np.column_stack([a, th, V]).astype(float)
    n = len(x)
    P = np.array([[p.eps, p.beta, p.Omega, p.k, *p.phi] for p in plist]).reshape(n, 7)
    J = np.empty((n, 3, 3))
    for j in range(3):
        d = np.zeros((n, 3))
        d[:, j] = h * np.maximum(1.0, np.abs(x[:, j]))
        xp, xm = x + d, x - d
        args = [P[:, q] for q in range(4)]
        phi = (P[:, 4], P[:, 5], P[:, 6])
        fp = _core(xp[:, 0], xp[:, 1], xp[:, 2], *args, phi, cm)
        fm = _core(xm[:, 0], xm[:, 1], xm[:, 2], *args, phi, cm)
        fp = np.stack([fp[0], fp[1] / xp[:, 0], fp[2]], axis=-1)
        fm = np.stack([fm[0], fm[1] / xm[:, 0], fm[2]], axis=-1)
        J[:, :, j] = (fp - fm) / (2 * d[:, j, None])
    return J


def solve_points(eps, beta, Omega, k, phi, *, cm_oscillation=False, grid=None) -> list:
    """`solve` at many points in one vectorised pass: the same AveragingResult for each
    point as `solve(eps[i], beta[i], Omega[i], k[i], phi[i])` (scalars broadcast; phi (P, 3)).

    This is what makes a line or a map of averaging predictions cheap: the Newton rows
    of all points advance together, and the stability Jacobians are batched."""
    phi = np.atleast_2d(np.asarray(phi, float))
    e, b, O, kk, _ = np.broadcast_arrays(*(np.asarray(x, float) for x in (eps, beta, Omega, k)),
                                         phi[:, 0])
    n = e.size
    phi = np.broadcast_to(phi, (n, 3))
    cm = bool(cm_oscillation)
    plist = [Dimensionless(eps=float(e.flat[i]), beta=float(b.flat[i]), Omega=float(O.flat[i]), k=float(kk.flat[i]),
                           phi=tuple(float(x) for x in phi[i])) for i in range(n)]
    vals = [validity(p) for p in plist]
    ok = [i for i, v in enumerate(vals) if np.isfinite(v["y10_max"]) and v["y10_max"] <= A_DIVERGE]
    X = {i: np.zeros((0, 3)) for i in range(n)}
    nrm = {i: np.zeros(0) for i in range(n)}
    if ok:
        starts = [_starts(plist[i], vals[i]["y10_max"], **(grid or _GRID)) for i in ok]
        group = np.repeat(np.arange(len(ok)), [len(s) for s in starts])
        Xall, nall = _newton_rows(np.vstack(starts), _P([plist[i] for i in ok], len(starts[0])),
                                  bool(cm_oscillation), group)
        for g, i in enumerate(ok):
            X[i], nrm[i] = Xall[group == g], nall[group == g]
    # the filter of _finish and the stability Jacobians of all candidate roots at once
    cand, filtered = [], {}
    conv = [(i, X[i][nrm[i] < 1e-9]) for i in ok]
    rows = np.vstack([c for _, c in conv]) if conv else np.zeros((0, 3))
    if len(rows):
        owner = np.concatenate([[i] * len(c) for i, c in conv]).astype(int)
        Pm = np.array([[plist[i].eps, plist[i].beta, plist[i].Omega, plist[i].k, *plist[i].phi]
                       for i in owner])
        a_ = np.exp(rows[:, 0])
        f = _core(a_, rows[:, 1], rows[:, 2], Pm[:, 0], Pm[:, 1], Pm[:, 2], Pm[:, 3],
                  (Pm[:, 4], Pm[:, 5], Pm[:, 6]), bool(cm_oscillation))
        f = np.stack(np.broadcast_arrays(f[0], f[1] / a_, f[2]), axis=-1)
        keep = np.abs(f).max(axis=-1) <= 1e-7
    for i, c in conv:
        sel = keep[owner == i] if len(rows) else np.zeros(0, bool)
        filtered[i] = c[sel]
        for x in filtered[i]:
            cand.append((i, float(np.exp(x[0])), float(x[1] % (2 * np.pi)), float(x[2])))
    eig = {}
    if cand:
        Js = _jacobians([c[1] for c in cand], [c[2] for c in cand], [c[3] for c in cand],
                        [plist[c[0]] for c in cand], cm)
        for c, ev in zip(cand, np.linalg.eigvals(Js)):
            eig[c] = ev
    out = []
    for i, p in enumerate(plist):
        if i not in ok:
            out.append(_finish(p, np.zeros((0, 3)), np.zeros(0), vals[i], cm))
            continue
        out.append(_finish(p, X[i], nrm[i], vals[i], cm, filtered=filtered[i],
                           eigenvalues=lambda a, th, V, i=i, p=p: eig.get((i, a, th, V))
                           if (i, a, th, V) in eig else np.linalg.eigvals(jacobian(a, th, V, p, cm_oscillation=cm))))
    return out
