"""Following a periodic orbit as one parameter changes (issue 9, item 3).

Two methods.

* Pseudo-arclength (`arclength`, on the generic `pseudo_arclength`): the branch of fixed
  points of P^p in (z, lam) is parametrised by its arclength in the norm
  |dz|^2 + (dlam / parameter_scale)^2.  Predictor: the unit tangent, the null vector of
  [dP/dz - I | dP/dlam] (by SVD).  Corrector: Newton on the bordered system
  [P(z, lam) - z = 0; t . (u - u0) = ds], residuals from the FMU map, dP/dz the exact
  monodromy matrix (orbits.LinearFlow), dP/dlam a central difference of the FMU map in
  lam (the exact parameter sensitivity would need the flow's internals).  Step control on
  the corrector's iterations and on the turn of the tangent.  A module the map leaves
  stuck at the sampling instant pins its v_i at 0, as in orbits.shoot; those coordinates
  drop out of the unknowns.  It turns round folds (limit points: the lam-component of
  the tangent changes sign), locates them by regula falsi on that component and labels
  them; a real multiplier through +1 where lam does not turn is a branch point.
* Natural-parameter (`follow`, `continue_orbit`): the predictor extrapolates z linearly
  from the last two points, the corrector is `orbits.shoot` at the next lam; it cannot
  turn round a fold (where the step falls below min_step the branch ends, labelled).

Along the branch every change of the switching pattern is labelled (a module starting
or ceasing to stick, or gaining or losing a reversal: the sliding bifurcations of this
system), grazing, and every Floquet multiplier crossing the unit circle: a real one
through +1 (fold or branch point), through -1 (flip, period doubling) or a complex pair
(Neimark-Sacker).

Parameters that can be followed: Omega, k, phi1, phi2, phi3 (the phases phi_i0).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .orbits import LinearFlow, PeriodicOrbit, StroboscopicMap, shoot
from ..fmu.simulation import driver
from ..parameters import N_MODULES, Dimensionless

PARAMETERS = ("Omega", "k", "phi1", "phi2", "phi3")


def with_parameter(params: Dimensionless, name: str, value: float) -> Dimensionless:
    if name in ("Omega", "k"):
        return params.with_(**{name: float(value)})
    if name in ("phi1", "phi2", "phi3"):
        phi = list(params.phi)
        phi[int(name[-1]) - 1] = float(value)
        return params.with_(phi=tuple(phi))
    raise ValueError(f"cannot continue in {name!r}: choose from {', '.join(PARAMETERS)}")


def signature(orbit: PeriodicOrbit) -> tuple:
    """What a sliding bifurcation changes: switches per module and which modules stick."""
    stuck = tuple(s > 0 for s in orbit.stuck_fraction)
    return tuple(orbit.switches), stuck, orbit.periods


@dataclass
class Branch:
    parameter: str
    values: list = field(default_factory=list)
    orbits: list = field(default_factory=list)
    labels: list = field(default_factory=list)    # (index, value, kind, detail)
    message: str = ""
    method: str = "natural"
    arclength: list = field(default_factory=list)   # pseudo-arclength s of each point (method "arclength")

    @property
    def V(self) -> np.ndarray:
        return np.array([o.V for o in self.orbits])

    @property
    def stable(self) -> np.ndarray:
        return np.array([o.stable for o in self.orbits])

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "message": self.message, "method": self.method,
                "arclength": [float(s) for s in self.arclength],
                "points": [{"value": float(v), **o.to_dict()} for v, o in zip(self.values, self.orbits)],
                "labels": [{"index": i, "value": float(v), "kind": k, "detail": d}
                           for i, v, k, d in self.labels]}


def _crossings(m0: np.ndarray, m1: np.ndarray) -> list[tuple[str, str]]:
    """Multipliers leaving (or entering) the unit circle between two points."""
    out = []
    a0, a1 = np.abs(m0).max(), np.abs(m1).max()
    if (a0 < 1) == (a1 < 1):
        return out
    lead = m1[np.argmax(np.abs(m1))] if a1 >= 1 else m0[np.argmax(np.abs(m0))]
    way = "leaves" if a1 >= 1 else "enters"
    if abs(lead.imag) > 1e-6:
        kind = "Neimark-Sacker"
    elif lead.real > 0:
        kind = "fold"
    else:
        kind = "flip"
    out.append((kind, f"multiplier {lead.real:.4g}{lead.imag:+.4g}j {way} the unit circle"))
    return out


def pattern_labels(o0: PeriodicOrbit, o1: PeriodicOrbit) -> list[tuple[str, str]]:
    """Sliding bifurcations between two orbits: the switching pattern changes, or grazing starts."""
    labels = []
    s0, s1 = signature(o0), signature(o1)
    if s0 != s1:
        labels.append(("pattern", f"switches {list(s0[0])} -> {list(s1[0])}, sticking modules "
                                  f"{[i + 1 for i, s in enumerate(s0[1]) if s]} -> "
                                  f"{[i + 1 for i, s in enumerate(s1[1]) if s]}"))
    if o1.grazing and not o0.grazing:
        labels.append(("grazing", str(o1.grazing[0])))
    return labels


def label_step(o0: PeriodicOrbit, o1: PeriodicOrbit) -> list[tuple[str, str]]:
    labels = pattern_labels(o0, o1)
    return labels[:1] + _crossings(o0.multipliers, o1.multipliers) + labels[1:]


def follow(params: Dimensionless, name: str, values, fmu=None, periods: int = 1,
           first: PeriodicOrbit | None = None) -> Branch:
    """Orbits at the given values of one parameter, each corrected from the secant
    prediction of the last two; a point whose correction fails is shot from the
    default starts (and a failure there is kept, converged = False)."""
    values = [float(v) for v in values]
    br = Branch(name)
    for v in values:
        p = with_parameter(params, name, v)
        guess = None
        if len(br.orbits) >= 2 and br.orbits[-1].converged and br.orbits[-2].converged:
            (v0, o0), (v1, o1) = zip(br.values[-2:], br.orbits[-2:])
            guess = o1.z + (o1.z - o0.z) * ((v - v1) / (v1 - v0) if v1 != v0 else 0.0)
        elif br.orbits and br.orbits[-1].converged:
            guess = br.orbits[-1].z
        elif first is not None and not br.orbits:
            guess = first.z
        o = None
        if guess is not None:
            J0 = br.orbits[-1].monodromy if br.orbits and br.orbits[-1].converged else None
            o = shoot(p, z0=guess, periods=periods, fmu=fmu, settle_starts=(), max_iter=12, J0=J0)
        if o is None or not o.converged:
            o = shoot(p, periods=periods, fmu=fmu)
        if br.orbits:
            for kind, detail in label_step(br.orbits[-1], o):
                br.labels.append((len(br.orbits), v, kind, detail))
        br.values.append(v)
        br.orbits.append(o)
    br.message = f"{sum(o.converged for o in br.orbits)} of {len(values)} points converged"
    return br


def continue_orbit(params: Dimensionless, name: str, stop: float, step: float = 0.02,
                   min_step: float = 1e-4, max_step: float | None = None, fmu=None,
                   periods: int = 1, max_points: int = 2000) -> Branch:
    """Follow the orbit at `params` while `name` goes to `stop`, with step control."""
    start = {"Omega": params.Omega, "k": params.k}.get(name)
    if start is None:
        start = params.phi[int(name[-1]) - 1] if name in ("phi1", "phi2", "phi3") else None
    if start is None:
        raise ValueError(f"cannot continue in {name!r}: choose from {', '.join(PARAMETERS)}")
    direction = np.sign(stop - start) or 1.0
    max_step = max_step or 8 * step
    h = abs(step)
    br = Branch(name)
    o = shoot(params, periods=periods, fmu=fmu)
    if not o.converged:
        br.message = "no orbit at the start"
        return br
    br.values.append(start)
    br.orbits.append(o)
    v = start
    while len(br.orbits) < max_points and (stop - v) * direction > 1e-12:
        nxt = v + direction * min(h, abs(stop - v))
        p = with_parameter(params, name, nxt)
        o1 = br.orbits[-1]
        if len(br.orbits) >= 2:
            v0, o0 = br.values[-2], br.orbits[-2]
            guess = o1.z + (o1.z - o0.z) * (nxt - v) / (v - v0)
        else:
            guess = o1.z
        o = shoot(p, z0=guess, periods=periods, fmu=fmu, settle_starts=(), max_iter=12, J0=o1.monodromy)
        if not o.converged or abs(o.V - o1.V) > 0.2 * max(abs(o1.V), 0.05):
            # failed, or jumped to another branch: smaller step
            h /= 2
            if h < min_step:
                br.labels.append((len(br.orbits) - 1, v, "end",
                                  f"step below {min_step:g} at {name} = {v:.6g}: fold or loss of the orbit"))
                break
            continue
        for kind, detail in label_step(o1, o):
            br.labels.append((len(br.orbits), nxt, kind, detail))
        br.values.append(nxt)
        br.orbits.append(o)
        v = nxt
        h = min(h * 1.5, max_step) if o.iterations <= 3 else (h if o.iterations <= 5 else h / 2)
    br.message = f"{len(br.orbits)} points from {name} = {start:.6g} to {v:.6g}"
    return br


def bifurcation_over_Omega(params: Dimensionless, pieces=((0.5, 0.97), (1.03, 1.70), (1.77, 2.5)),
                           n: int = 60, fmu=None, method: str = "natural", ds: float = 0.05,
                           max_steps: int = 600) -> list[Branch]:
    """V_s of the periodic orbit over Omega, one followed branch per piece between the
    resonances Omega = 1 and sqrt 3 (where the undamped chain has no bounded orbit):
    `n` points per piece (method "natural"), or pseudo-arclength from each piece's lower
    end to its upper one (method "arclength", initial step ds, Omega weighted 10:1
    against the state so that the steps stay short in Omega where the orbit changes slowly)."""
    if method == "natural":
        return [follow(params, "Omega", np.linspace(a, b, n), fmu=fmu) for a, b in pieces]
    if method == "arclength":
        fmu = fmu or driver()
        return [arclength(params.with_(Omega=float(a)), "Omega", (a, b), ds=ds, fmu=fmu, max_steps=max_steps,
                          parameter_scale=0.1) for a, b in pieces]
    raise ValueError(f"method must be natural or arclength, got {method!r}")


# ---------------------------------------------------------------------------
# Pseudo-arclength continuation: turns round folds (limit points)

@dataclass
class ArcPoint:
    """A point of a branch of fixed points of a map z -> P(z, lam)."""
    z: np.ndarray
    lam: float
    s: float                  # arclength from the start (weighted norm)
    tangent: np.ndarray       # unit tangent (dz, dlam) in the weighted norm, oriented along the branch
    J: np.ndarray             # dP/dz at the point
    fixed: tuple              # coordinates the map pins (a stuck module's v_i): not unknowns
    iterations: int           # corrector iterations
    payload: object = None    # what the problem attaches (a PeriodicOrbit for the FMU)

    @property
    def multipliers(self) -> np.ndarray:
        m = np.linalg.eigvals(self.J)
        return m[np.argsort(-np.abs(m))]


@dataclass
class ArcResult:
    points: list = field(default_factory=list)
    labels: list = field(default_factory=list)    # (index, lam, kind, detail)
    message: str = ""


class SmoothMap:
    """A map given by Python functions, for pseudo_arclength (and its tests):
    P(z, lam) -> z', and optionally its Jacobian dP/dz (else central differences)."""

    def __init__(self, P, n: int, jacobian=None, h: float = 1e-6):
        self.P, self.n, self._J, self.h = P, int(n), jacobian, h

    def evaluate(self, z, lam):
        return np.asarray(self.P(np.asarray(z, float), float(lam)), float), ()

    def jacobian(self, z, lam):
        if self._J is not None:
            return np.asarray(self._J(z, lam), float)
        E = np.eye(self.n) * self.h
        return np.column_stack([(self.evaluate(z + e, lam)[0] - self.evaluate(z - e, lam)[0]) / (2 * self.h)
                                for e in E])

    def dlam(self, z, lam):
        return _central_or_one_sided(lambda l: self.evaluate(z, l)[0], lam, self.h)

    def point(self, z, lam):
        return self.jacobian(z, lam), None


def _central_or_one_sided(f, lam, h):
    """df/dlam by a central difference, one-sided where lam -+ h leaves the domain of f
    (k < 0, Omega <= 0 raise ValueError)."""
    vals = []
    for d in (h, -h):
        try:
            vals.append((d, f(lam + d)))
        except ValueError:
            pass
    if len(vals) == 2:
        return (vals[0][1] - vals[1][1]) / (2 * h)
    if not vals:
        raise ValueError(f"no difference step of {h:g} about {lam:g} stays in the domain")
    d, f1 = vals[0]
    return (f1 - f(lam)) / d


def _tangent(A, b, fixed, w, prev=None, direction=1.0):
    """Unit null vector of [A | b] (A = dP/dz - I) over the free coordinates, in the
    weighted norm |dz|^2 + w dlam^2, oriented along `prev` (or with sign(dlam) = direction)."""
    n = len(b)
    free = [j for j in range(n) if j not in fixed]
    cols = free + [n]
    M = np.column_stack([A[np.ix_(free, free)], b[free]])
    sq = np.ones(len(cols))
    sq[-1] = 1.0 / np.sqrt(w)                 # columns in the scaled unknowns
    _, _, Vt = np.linalg.svd(M * sq)
    t = np.zeros(n + 1)
    t[cols] = Vt[-1] * sq
    W = np.ones(n + 1)
    W[-1] = w
    t /= np.sqrt(t @ (W * t))
    ref = (prev @ (W * t)) if prev is not None else direction * t[-1]
    return -t if ref < 0 else t


def _correct(problem, z, lam, c, target, A, b, tol, max_iter, recompute=0.3):
    """Newton on [P(z, lam) - z = 0 over the free coordinates; c . (z, lam) = target].

    A = dP/dz - I and b = dP/dlam start as given (the last point's: a chord step) and
    are recomputed exactly where a step cuts the residual by less than `recompute`.
    Coordinates the map pins (a module it leaves stuck) are set to 0 and drop out.
    Returns (z, lam, fixed, iterations) or None."""
    n = len(z)
    z = np.array(z, float)
    lam = float(lam)
    try:
        Pz, fixed = problem.evaluate(z, lam)
    except (ValueError, RuntimeError):     # outside the parameter's domain, or the FMU failed
        return None
    need = A is None
    for it in range(max_iter + 1):
        r = Pz - z
        g = c[:n] @ z + c[n] * lam - target
        merit = max(np.abs(r).max(), abs(g))
        if np.abs(r).max() <= tol and abs(g) <= tol and all(z[j] == 0.0 for j in fixed):
            return z, lam, tuple(fixed), it
        if it == max_iter:
            return None
        if need:
            try:
                A = problem.jacobian(z, lam) - np.eye(n)
                b = problem.dlam(z, lam)
            except (ValueError, RuntimeError):
                return None
        free = [j for j in range(n) if j not in fixed]
        du = np.zeros(n + 1)
        fx = list(fixed)
        du[fx] = -z[fx]
        K = np.zeros((len(free) + 1, len(free) + 1))
        K[:-1, :-1] = A[np.ix_(free, free)]
        K[:-1, -1] = b[free]
        K[-1, :-1] = c[free]
        K[-1, -1] = c[n]
        rhs = np.concatenate([-r[free] - A[np.ix_(free, fx)] @ du[fx], [-g - c[fx] @ du[fx]]])
        try:
            x = np.linalg.solve(K, rhs)
        except np.linalg.LinAlgError:
            x = np.linalg.lstsq(K, rhs, rcond=None)[0]
        du[free] = x[:-1]
        du[n] = x[-1]
        step, ok = 1.0, False
        for _ in range(6):                    # backtracking on the map's residual
            zn, ln = z + step * du[:n], lam + step * du[n]
            zn[fx] = 0.0
            try:
                Pn, fn = problem.evaluate(zn, ln)
            except (ValueError, RuntimeError):  # outside the parameter's domain
                step *= 0.5
                continue
            mn = max(np.abs(Pn - zn).max(), abs(c[:n] @ zn + c[n] * ln - target))
            if mn < merit:
                ok = True
                break
            step *= 0.5
        if not ok:
            return None
        need = mn > recompute * merit
        z, lam, Pz, fixed = zn, ln, Pn, fn
    return None


def _counts(mu, margin=1e-7):
    """Real multipliers beyond +1, beyond -1, and all multipliers outside the circle."""
    real = np.abs(mu.imag) <= 1e-9 * np.maximum(1.0, np.abs(mu))
    out = np.abs(mu) > 1 + margin
    return int((real & out & (mu.real > 0)).sum()), int((real & out & (mu.real < 0)).sum()), int(out.sum())


def multiplier_labels(mu0, mu1, turned: bool) -> list[tuple[str, str]]:
    """Bifurcations between two points of a branch from their Floquet multipliers:
    a real multiplier through +1 (a fold when the parameter turned, else a branch point),
    through -1 (flip) or a complex pair through the circle (Neimark-Sacker)."""
    (p0, m0, o0), (p1, m1, o1) = _counts(mu0), _counts(mu1)
    out = []

    def near(mu, target):
        return mu[np.argmin(np.abs(mu - target))]

    if (p0 - p1) % 2:
        mu = near(mu1, 1.0)
        out.append(("fold" if turned else "branch point",
                    f"real multiplier through +1 (nearest {mu.real:.6g}{mu.imag:+.2g}j)"))
    if (m0 - m1) % 2:
        mu = near(mu1, -1.0)
        out.append(("flip", f"real multiplier through -1 (nearest {mu.real:.6g}{mu.imag:+.2g}j)"))
    c0, c1 = o0 - p0 - m0, o1 - p1 - m1
    if c0 != c1 and (o1 - o0) == (c1 - c0):
        cplx = mu1[np.abs(mu1.imag) > 1e-9]
        mu = cplx[np.argmin(np.abs(np.abs(cplx) - 1))] if len(cplx) else mu1[0]
        out.append(("Neimark-Sacker", f"complex pair {mu.real:.4g}{abs(mu.imag):+.4g}j "
                                      f"{'leaves' if c1 > c0 else 'enters'} the unit circle"))
    return out


def pseudo_arclength(problem, z0, lam0: float, bounds, ds: float = 0.02, ds_min: float = 1e-5,
                     ds_max: float | None = None, max_steps: int = 400, direction: float = 1.0,
                     parameter_scale: float = 1.0, tol: float = 1e-9, max_iter: int = 8,
                     max_angle: float = 0.3, locate_folds: bool = True, locate_changes: bool = True,
                     change_tol: float = 1e-4, jumps=(1e-3, 1e-2)) -> ArcResult:
    """Pseudo-arclength continuation of fixed points of z -> P(z, lam) from (z0, lam0).

    Predictor: the unit tangent, the null vector of [dP/dz - I | dP/dlam].  Corrector:
    Newton on the bordered system [P(z, lam) - z; t . W (u - u0) - ds] (u = (z, lam),
    W = diag(1, ..., 1, 1/parameter_scale^2): a parameter change of parameter_scale
    weighs like a unit change of the state).  The step ds grows by 1.5 after a
    correction in at most 3 iterations, shrinks after a slow one, and is halved after a
    failed correction or a tangent that turned by more than max_angle (radians), down
    to ds_min.  Ends at a bound of lam (landing on it exactly), after max_steps points,
    or when the corrector fails at ds_min.  Where it fails at ds_min while the branch
    moves in lam (not at a fold), the corrector is tried at lam + jump * parameter_scale
    for each of `jumps` (natural-parameter steps across a non-smooth point such as a
    grazing bifurcation, where the stick duration grows like a square root); a jump is
    labelled "gap".

    A fold (limit point) is where the lam-component of the tangent changes sign; it is
    located by regula falsi on that component along the arclength and inserted as a
    point.  `problem` has evaluate(z, lam) -> (P(z), pinned coordinates), jacobian,
    dlam (dP/dlam) and point(z, lam) -> (dP/dz, payload); if it also has
    signature(payload) (the switching pattern), a step across which the signature changes
    is bisected along the arclength down to change_tol * ds and the first point past each
    change is inserted (so a sliding bifurcation lies between two points that close)."""
    lo, hi = (float(x) for x in bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"bounds must be finite with lower < upper, got ({lo}, {hi})")
    if not (np.isfinite(ds) and ds > 0):
        raise ValueError(f"the step ds must be > 0, got {ds}")
    if not lo <= lam0 <= hi:
        raise ValueError(f"the start {lam0:g} lies outside the bounds ({lo:g}, {hi:g})")
    if not parameter_scale > 0:
        raise ValueError(f"parameter_scale must be > 0, got {parameter_scale}")
    ds_min = min(ds_min, ds)
    ds_max = ds_max or 10 * ds
    w = 1.0 / parameter_scale ** 2
    n = len(z0)
    Wt = np.ones(n + 1)
    Wt[-1] = w
    res = ArcResult()
    got = _correct(problem, z0, lam0, np.eye(n + 1)[n], lam0, None, None, tol, 2 * max_iter)
    if got is None:
        res.message = f"no fixed point at the start lam = {lam0:g}"
        return res
    z, lam, fixed, it = got

    def make_point(z, lam, fixed, it, s, prev):
        J, payload = problem.point(z, lam)
        b = problem.dlam(z, lam)
        A = J - np.eye(n)
        t = _tangent(A, b, fixed, w, prev, direction)
        return ArcPoint(z, lam, s, t, J, fixed, it, payload), A, b

    pt, A, b = make_point(z, lam, fixed, it, 0.0, None)
    res.points.append(pt)
    h = float(ds)
    end = None
    while len(res.points) < max_steps:
        p0 = res.points[-1]
        u0 = np.append(p0.z, p0.lam)
        c = Wt * p0.tangent
        up = u0 + h * p0.tangent
        got = None
        if lo <= up[n] <= hi:
            got = _correct(problem, up[:n], up[n], c, c @ u0 + h, A, b, tol, max_iter)
        far = up if got is None and not lo <= up[n] <= hi else None
        if got is not None and not lo <= got[1] <= hi:
            far = np.append(got[0], got[1])
        if far is not None:
            # beyond a bound: land on it, from where the step crosses it
            bound = hi if far[n] > hi else lo
            ub = u0 + (bound - p0.lam) / (far[n] - p0.lam) * (far - u0)
            gb = _correct(problem, ub[:n], bound, np.eye(n + 1)[n], bound, A, b, tol, max_iter)
            if gb is not None:
                du = np.append(gb[0], gb[1]) - u0
                try:
                    pt, A, b = make_point(*gb, p0.s + np.sqrt(du @ (Wt * du)), p0.tangent)
                except (RuntimeError, ValueError):
                    pt = None
                if pt is not None:
                    _step_labels(res, p0, pt)
                    res.points.append(pt)
                    end = f"reached the bound {bound:g}"
                    break
            got = None
        pt = None
        if got is not None:
            try:
                pt, A1, b1 = make_point(*got, p0.s + h, p0.tangent)
            except (RuntimeError, ValueError):   # no orbit confirmed at the corrected point
                pt = None
        if pt is None:
            h *= 0.5
            if h < ds_min:
                pj = _jump(problem, p0, lo, hi, n, w, parameter_scale, jumps, A, b, tol, max_iter,
                           make_point) if jumps else None
                if pj is None:
                    end = f"corrector failed with a step below {ds_min:g} at lam = {p0.lam:.6g}"
                    break
                _step_labels(res, p0, pj)
                res.labels.append((len(res.points), pj.lam, "gap",
                                   f"the corrector stalled at lam = {p0.lam:.8g} (a non-smooth point, "
                                   f"e.g. grazing); natural-parameter step to {pj.lam:.8g}"))
                res.points.append(pj)
                A, b = pj.J - np.eye(n), problem.dlam(pj.z, pj.lam)
                h = float(ds)
            continue
        if pt.tangent @ (Wt * p0.tangent) < np.cos(max_angle) and h > 2 * ds_min:
            h *= 0.5                      # turned too sharply: a shorter step
            continue
        fp = None
        if locate_folds and p0.tangent[n] * pt.tangent[n] < 0:
            fp = _locate_fold(problem, p0, pt, h, c, A, b, tol, max_iter, make_point)
        if fp is not None:
            _step_labels(res, p0, fp, located_fold=True)
            res.points.append(fp)
            _step_labels(res, fp, pt, near_fold=True)
        else:
            sig = getattr(problem, "signature", None)
            prev = p0
            if locate_changes and sig is not None and sig(p0.payload) != sig(pt.payload):
                for q in _locate_changes(problem, p0, pt, h, c, A, b, tol, max_iter, make_point, sig,
                                         change_tol * ds):
                    _step_labels(res, prev, q)
                    res.points.append(q)
                    prev = q
            _step_labels(res, prev, pt)
        res.points.append(pt)
        A, b = A1, b1
        h = min(1.5 * h, ds_max) if pt.iterations <= 3 else (h if pt.iterations <= 5 else 0.5 * h)
        h = max(h, ds_min)
    else:
        end = f"{max_steps} points"
    last = res.points[-1]
    res.labels.append((len(res.points) - 1, last.lam, "end", end))
    res.message = (f"{len(res.points)} points, arclength {last.s:.4g}, lam from {res.points[0].lam:.6g} "
                   f"to {last.lam:.6g}: {end}")
    return res


def _step_labels(res: ArcResult, p0: ArcPoint, p1: ArcPoint, located_fold: bool = False,
                 near_fold: bool = False) -> None:
    """Labels of the step p0 -> p1 (p1 about to be appended).  A fold is labelled from the
    tangent (its parameter component changes sign), so a real multiplier through +1
    labels a branch point only where the parameter does not turn."""
    n = len(p1.z)
    i = len(res.points)
    turned = p0.tangent[n] * p1.tangent[n] < 0
    if located_fold:
        mu = p1.multipliers
        near = mu[np.argmin(np.abs(mu - 1.0))]
        res.labels.append((i, p1.lam, "fold", f"limit point (tangent dlam = {p1.tangent[n]:.1e}); "
                                              f"multiplier nearest +1: {near.real:.6g}{near.imag:+.2g}j"))
    elif turned and not near_fold:
        res.labels.append((i, p1.lam, "fold", "the parameter turns within this step (not located)"))
    for kind, detail in multiplier_labels(p0.multipliers, p1.multipliers, turned or located_fold or near_fold):
        if kind != "fold":
            res.labels.append((i, p1.lam, kind, detail))


def _jump(problem, p0, lo, hi, n, w, parameter_scale, jumps, A, b, tol, max_iter, make_point):
    """A natural-parameter step from p0 over a point where the arclength corrector stalls;
    only where the tangent moves in lam (at a fold a jump would leave the branch)."""
    move = p0.tangent[n] * np.sqrt(w)            # share of the step in lam, weighted norm
    if abs(move) < 0.05:
        return None
    for jump in jumps:
        lam = p0.lam + np.sign(move) * jump * parameter_scale
        if not lo <= lam <= hi:
            return None
        zp = p0.z + p0.tangent[:n] * (lam - p0.lam) / p0.tangent[n]
        for z0 in (zp, p0.z):
            got = _correct(problem, z0, lam, np.eye(n + 1)[n], lam, A, b, tol, 2 * max_iter)
            if got is None:
                continue
            du = np.append(got[0], got[1]) - np.append(p0.z, p0.lam)
            try:
                return make_point(*got, p0.s + np.sqrt(du[:n] @ du[:n] + w * du[n] ** 2), p0.tangent)[0]
            except (RuntimeError, ValueError):
                continue
    return None


def _locate_changes(problem, p0, p1, h, c, A, b, tol, max_iter, make_point, sig, s_tol, most: int = 4):
    """Points either side of each change of sig(payload) between p0 and p1 (at arclength
    0 < s <= h from p0 along p0's tangent), by bisection down to s_tol: the last point
    before and the first past each change; at most `most` changes."""
    n = len(p0.z)
    u0 = np.append(p0.z, p0.lam)
    target = sig(p1.payload)
    out, s_cur, cur = [], 0.0, sig(p0.payload)
    for _ in range(most):
        if cur == target:
            break
        sa, sb, before, after = s_cur, h, None, None
        while sb - sa > s_tol:
            sm = 0.5 * (sa + sb)
            up = u0 + sm * p0.tangent
            got = _correct(problem, up[:n], up[n], c, c @ u0 + sm, A, b, tol, max_iter)
            if got is None:
                break
            try:
                _, payload = problem.point(got[0], got[1])
            except (RuntimeError, ValueError):
                break
            if sig(payload) == cur:
                sa, before = sm, got
            else:
                sb, after = sm, got
        if after is None:
            break                  # p1 itself is the first point past the change
        try:
            pair = ([make_point(*before, p0.s + sa, p0.tangent)[0]] if before is not None else [])
            q = make_point(*after, p0.s + sb, p0.tangent)[0]
        except (RuntimeError, ValueError):
            break
        out += pair + [q]
        s_cur, cur = sb, sig(q.payload)
    return out


def _locate_fold(problem, p0, p1, h, c, A, b, tol, max_iter, make_point, iters: int = 6):
    """The point between p0 and p1 (arclength 0 < s < h from p0 along p0's tangent)
    where the lam-component of the tangent vanishes: regula falsi (Illinois)."""
    n = len(p0.z)
    u0 = np.append(p0.z, p0.lam)
    sa, fa, sb, fb = 0.0, p0.tangent[n], h, p1.tangent[n]
    best, side = None, 0
    scale = max(abs(fa), abs(fb))
    for _ in range(iters):
        s = (sa * fb - sb * fa) / (fb - fa)
        up = u0 + s * p0.tangent
        got = _correct(problem, up[:n], up[n], c, c @ u0 + s, A, b, tol, max_iter)
        if got is None:
            break
        try:
            pt, _, _ = make_point(*got, p0.s + s, p0.tangent)
        except (RuntimeError, ValueError):
            break
        best = pt
        f = pt.tangent[n]
        if abs(f) <= 1e-6 * scale:
            break
        if f * fa > 0:
            sa, fa = s, f
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            sb, fb = s, f
            if side == 1:
                fa *= 0.5
            side = 1
    return best


class OrbitMap:
    """The FMU's stroboscopic map P^p as a function of (z, lam) for pseudo_arclength.

    Residuals from the FMU (orbits.StroboscopicMap); dP/dz from the FMU's sensitivities
    (orbits.LinearFlow, exact, for an FMU without them);
    dP/dlam by a central difference of the FMU map in lam with step h (relative to
    max(1, |lam|); one-sided at the edge of the parameter's domain, e.g. k = 0).  The FMU
    map is smooth in lam to about 1e-8 at h = 1e-6 and its tolerance 1e-10.  A module the
    map leaves stuck at the sampling instant pins its v_i at 0."""

    def __init__(self, params: Dimensionless, name: str, periods: int = 1, fmu=None,
                 tolerance: float = 1e-10, tol: float = 1e-9, h: float = 1e-5, sensitivities: bool = True):
        with_parameter(params, name, parameter_value(params, name))     # checks the name
        self.params, self.name, self.periods = params, name, int(periods)
        self.fmu = fmu or driver()
        self.tolerance, self.tol, self.h = tolerance, tol, h
        self.sensitivities = bool(sensitivities)
        self.n = N_MODULES + 2
        self._flows: dict = {}
        self._last = None     # (lam, z, J) of the last evaluation: its monodromy matrix

    def _at(self, lam):
        got = self._flows.get(lam)
        if got is None:
            p = with_parameter(self.params, self.name, lam)
            got = (p, StroboscopicMap(p, self.periods, self.tolerance, self.fmu,
                                      sensitivities=self.sensitivities), None)
            if len(self._flows) > 8:
                self._flows.clear()
            self._flows[lam] = got
        return got

    def _flow(self, lam):
        p, pmap, flow = self._at(lam)
        if flow is None:
            flow = LinearFlow(p)
            self._flows[lam] = (p, pmap, flow)
        return flow

    def evaluate(self, z, lam):
        _, pmap, _ = self._at(float(lam))
        val = pmap(z)
        # the FMU's own monodromy matrix (sensitivities) comes with the evaluation: keep it
        # for a jacobian() asked at the same point
        self._last = (float(lam), np.array(z, float), val.J)
        return val.z, tuple(2 + i for i, m in enumerate(val.modes) if m == 0)

    def jacobian(self, z, lam):
        """dP/dz: the FMU's sensitivities where it has them, else the exact LinearFlow."""
        last = self._last
        if last is not None and last[0] == float(lam) and last[2] is not None and np.array_equal(last[1], z):
            return last[2]
        _, pmap, _ = self._at(float(lam))
        if pmap.sensitivities:
            return pmap(z).J
        return self._flow(float(lam)).propagate(z, pmap.duration).J

    def dlam(self, z, lam):
        return _central_or_one_sided(lambda l: self.evaluate(z, l)[0], lam, self.h * max(1.0, abs(lam)))

    @staticmethod
    def signature(orbit):
        return signature(orbit)

    def point(self, z, lam):
        """The PeriodicOrbit at a corrected point (shoot from it: it is a fixed point
        already, so this costs one map evaluation and the exact monodromy matrix)."""
        p, _, _ = self._at(float(lam))
        o = shoot(p, z0=z, periods=self.periods, tol=self.tol, tolerance=self.tolerance, settle_starts=(),
                  fmu=self.fmu, flow=self._flow(float(lam)), max_iter=4)
        if not o.converged:
            raise RuntimeError(f"no orbit at {self.name} = {lam:g} from the corrected point")
        return o.monodromy, o


def parameter_value(params: Dimensionless, name: str) -> float:
    if name in ("Omega", "k"):
        return float(getattr(params, name))
    if name in ("phi1", "phi2", "phi3"):
        return float(params.phi[int(name[-1]) - 1])
    raise ValueError(f"cannot continue in {name!r}: choose from {', '.join(PARAMETERS)}")


def arclength(params: Dimensionless, name: str, bounds, ds: float = 0.02, direction: float = 1.0,
              fmu=None, periods: int = 1, max_steps: int = 400, ds_min: float = 1e-5,
              ds_max: float | None = None, parameter_scale: float = 1.0, first: PeriodicOrbit | None = None,
              max_angle: float = 0.3, sensitivities: bool = True) -> Branch:
    """Pseudo-arclength continuation of the periodic orbit at `params` in `name` within
    `bounds`, starting in the direction sign(direction) of the parameter; turns round
    folds and labels them (see pseudo_arclength), and labels changes of the switching
    pattern and grazing as `follow` does.  The start is shot from the default starts
    (or `first`).  sensitivities=False takes dP/dz from the exact LinearFlow instead of
    the FMU's solver."""
    if name not in PARAMETERS:
        raise ValueError(f"cannot continue in {name!r}: choose from {', '.join(PARAMETERS)}")
    lam0 = parameter_value(params, name)
    lo, hi = (float(x) for x in bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"bounds must be finite with lower < upper, got ({lo}, {hi})")
    if not lo <= lam0 <= hi:
        raise ValueError(f"the start {name} = {lam0:g} lies outside the bounds ({lo:g}, {hi:g})")
    if not (np.isfinite(ds) and ds > 0):
        raise ValueError(f"the step ds must be > 0, got {ds}")
    problem = OrbitMap(params, name, periods, fmu, sensitivities=sensitivities)
    br = Branch(name, method="arclength")
    o = first if first is not None else shoot(params, periods=periods, fmu=problem.fmu)
    if not o.converged:
        br.message = f"no orbit at the start {name} = {lam0:g}"
        return br
    res = pseudo_arclength(problem, o.z, lam0, (lo, hi), ds=ds, ds_min=ds_min, ds_max=ds_max,
                           max_steps=max_steps, direction=direction, parameter_scale=parameter_scale,
                           tol=problem.tol, max_angle=max_angle)
    for i, pt in enumerate(res.points):
        br.values.append(pt.lam)
        br.orbits.append(pt.payload)
        br.arclength.append(pt.s)
        if i:
            prev = res.points[i - 1].payload
            for kind, detail in pattern_labels(prev, pt.payload):
                br.labels.append((i, pt.lam, kind, detail))
    br.labels += res.labels
    br.labels.sort(key=lambda l: l[0])
    br.message = res.message.replace("lam", name)
    return br
