"""Coexisting attractors: where runs from a grid of initial states end (issue 9, item 4).

Each initial state (spring stretches eta_1, eta_2 and module velocities) is run by the
FMU for t_settle time units, and the periodic orbit it has approached is then found
exactly by shooting from the state reached (orbits.shoot).  Orbits are the same
attractor when their V_s agree to `v_tol` and their switching counts and period
multiplicity are equal.  The from-rest steady state of the paper is the run from
eta = 0, v = 0.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .orbits import StroboscopicMap, positions, relative_state, shoot, STATE_OUTPUTS
from ..parameters import N_MODULES, Dimensionless


@dataclass
class Attractor:
    V: float
    switches: tuple
    periods: int
    stable: bool
    count: int = 0
    pattern: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"V": self.V, "switches": list(self.switches), "periods": self.periods,
                "stable": self.stable, "count": self.count, "pattern": self.pattern}


@dataclass
class Basins:
    params: Dimensionless
    eta1: np.ndarray
    eta2: np.ndarray
    velocities: tuple
    label: np.ndarray              # (len(eta2), len(eta1)) attractor index, -1: no orbit found
    attractors: list
    from_rest: int                 # attractor index of the paper's start (all at rest)

    def to_dict(self) -> dict:
        return {"params": {"k": self.params.k, "phi": list(self.params.phi), "Omega": self.params.Omega,
                           "eps": self.params.eps, "beta": self.params.beta},
                "eta1": self.eta1.tolist(), "eta2": self.eta2.tolist(), "velocities": list(self.velocities),
                "label": self.label.tolist(), "attractors": [a.to_dict() for a in self.attractors],
                "from_rest": self.from_rest}


def settle_from(pmap: StroboscopicMap, z0, t_settle: float) -> np.ndarray:
    """The relative state after t_settle (whole periods) from the relative state z0."""
    vals = dict(pmap.values)
    for i, (x, v) in enumerate(zip(positions(z0), z0[2:5]), start=1):
        vals[f"module[{i}].x"] = x
        vals[f"module[{i}].v"] = float(v)
    n = max(1, round(t_settle / pmap.params.period))
    pmap.fmu.start(vals)
    pmap.fmu.advance(n * pmap.params.period)
    g = pmap.fmu.get(STATE_OUTPUTS)
    return relative_state(g[1:1 + N_MODULES], g[1 + N_MODULES:1 + 2 * N_MODULES])


def _classify(attractors: list, orbit, v_tol: float) -> int:
    for i, a in enumerate(attractors):
        if abs(a.V - orbit.V) <= v_tol and a.switches == tuple(orbit.switches) and a.periods == orbit.periods:
            a.count += 1
            return i
    attractors.append(Attractor(orbit.V, tuple(orbit.switches), orbit.periods, orbit.stable, 1, orbit.pattern))
    return len(attractors) - 1


def basins(params: Dimensionless, eta_max: float = 1.5, n: int = 15, velocities=(0.0, 0.0, 0.0),
           t_settle: float = 600.0, v_tol: float = 1e-6, fmu=None) -> Basins:
    """Attractor reached from each (eta_1, eta_2) of an n x n grid on [-eta_max, eta_max]^2,
    the modules starting with the given velocities."""
    pmap = StroboscopicMap(params, 1, 1e-8, fmu)
    eta = np.linspace(-eta_max, eta_max, n)
    label = np.full((n, n), -1, int)
    attractors: list = []

    def run(z0):
        z = settle_from(pmap, z0, t_settle)
        for p in (1, 2):
            o = shoot(params, z0=z, periods=p, fmu=pmap.fmu, settle_starts=(), max_iter=12)
            if o.converged:
                return _classify(attractors, o, v_tol)
        return -1

    rest = run(np.zeros(5))
    for r, e2 in enumerate(eta):
        for c, e1 in enumerate(eta):
            label[r, c] = run(np.array([e1, e2, *velocities], float))
    return Basins(params, eta, eta.copy(), tuple(velocities), label, attractors, rest)
