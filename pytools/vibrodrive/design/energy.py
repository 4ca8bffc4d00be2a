"""Energy per distance (issue 10, item 3): mean drive power, cost of transport, and the
speed-power Pareto front, in the paper's dimensional units.

Evaluations (design.evaluate) are in the units of eqs. (10)-(13): force c L, length L,
time sqrt((M+m)/c), hence power c L^2 sqrt(c/(M+m)).  The dimensional system is the
paper's (M = 1, m = 0.3, c = 130, b = 1, omega = 11, f- = 0.4, g = 10), with L fixed by
eq. (25) at omega = 11 (L = 1.88 m): with eps and beta held, a different Omega is a
different omega of the same robot.

Mean drive power is the net mechanical power of the actuators (W_actuator over the
window; negative work counted as recovered), equal in the steady state to the power
dissipated by friction.  Cost of transport = P / (total weight * V_s), total weight
3 (M+m) g; energy per metre = P / V_s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import N_MODULES, Dimensional


@dataclass(frozen=True)
class Units:
    force: float        # N per dimensionless force
    length: float       # m
    time: float         # s
    weight: float       # N, of the whole chain

    @property
    def velocity(self) -> float:
        return self.length / self.time

    @property
    def power(self) -> float:
        return self.force * self.velocity


def paper_units(dim: Dimensional | None = None) -> Units:
    d = dim or Dimensional()
    L = d.length_scale()
    return Units(force=d.c * L, length=L, time=d.time_scale, weight=N_MODULES * (d.M + d.m) * d.g)


def energy(e: dict, units: Units | None = None) -> dict:
    """Dimensional speed, power, energy per metre and cost of transport of one evaluation."""
    u = units or paper_units()
    V, P = e["V"] * u.velocity, e["P_drive"] * u.power
    per_metre = P / abs(V) if V != 0 else math.inf
    return {"V_mps": V, "P_drive_W": P, "P_friction_W": e["P_friction"] * u.power,
            "energy_per_metre_J": per_metre, "cost_of_transport": per_metre / u.weight,
            "drive_force_N": e["drive_force"] * u.force}


def pareto_front(V, P) -> np.ndarray:
    """Indices of the points no other point beats in both speed (higher V) and power
    (lower P), ordered by increasing P."""
    V, P = np.asarray(V, float), np.asarray(P, float)
    ok = np.flatnonzero(np.isfinite(V) & np.isfinite(P))
    order = ok[np.lexsort((-V[ok], P[ok]))]   # by P, ties: faster first
    front, best = [], -math.inf
    for i in order:
        if V[i] > best:
            front.append(i)
            best = V[i]
    return np.array(front, int)
