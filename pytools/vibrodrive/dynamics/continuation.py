"""Following a periodic orbit as one parameter changes (issue 9, item 3).

Natural-parameter predictor-corrector: the predictor extrapolates the orbit's state z
linearly from the last two points (secant), the corrector is `orbits.shoot` started
there; the step grows after an easy correction and is halved after a hard or failed
one.  Along the branch every change of the switching pattern is labelled (a module
starting or ceasing to stick, or gaining or losing a reversal: the sliding
bifurcations of this system), and so is every Floquet multiplier crossing the unit
circle: a real one through +1 (fold), a real one through -1 (flip, period doubling)
or a complex pair (Neimark-Sacker).  A natural-parameter continuation cannot turn
round a fold: where the step falls below min_step the branch ends and the end is
labelled.

Parameters that can be followed: Omega, k, phi1, phi2, phi3 (the phases phi_i0).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .orbits import LinearFlow, PeriodicOrbit, shoot
from ..parameters import Dimensionless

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

    @property
    def V(self) -> np.ndarray:
        return np.array([o.V for o in self.orbits])

    @property
    def stable(self) -> np.ndarray:
        return np.array([o.stable for o in self.orbits])

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "message": self.message,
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


def label_step(o0: PeriodicOrbit, o1: PeriodicOrbit) -> list[tuple[str, str]]:
    labels = []
    s0, s1 = signature(o0), signature(o1)
    if s0 != s1:
        labels.append(("pattern", f"switches {list(s0[0])} -> {list(s1[0])}, sticking modules "
                                  f"{[i + 1 for i, s in enumerate(s0[1]) if s]} -> "
                                  f"{[i + 1 for i, s in enumerate(s1[1]) if s]}"))
    labels += _crossings(o0.multipliers, o1.multipliers)
    if o1.grazing and not o0.grazing:
        labels.append(("grazing", str(o1.grazing[0])))
    return labels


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
                           n: int = 60, fmu=None) -> list[Branch]:
    """V_s of the periodic orbit over Omega, one followed branch per piece between the
    resonances Omega = 1 and sqrt 3 (where the undamped chain has no bounded orbit)."""
    return [follow(params, "Omega", np.linspace(a, b, n), fmu=fmu) for a, b in pieces]
