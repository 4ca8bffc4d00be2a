"""One design evaluation with the FMU: V_s, the spring stretch, stick and energy over
the steady window (the window of `simulation.steady_state`, SPEC section 4).

Stretch: max |eta_i| over the window, read from the FMU every period/samples_per_period
(the maximum of a sampled sinusoid is low by at most 1 - cos(pi/n): 0.5 % at n = 32).
Energy: the FMU's W_actuator (work of the actuators on the internal masses, integrated
exactly by the solver) and W_friction (exact, from the positions at the switches) over
the window; their means are the drive power and the dissipated power, equal in the
periodic steady state.  All in the dimensionless units of eqs. (10)-(13) (SPEC section
2's mapping: N, J and W of the unit system M+m = c = g = L = 1).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..parameters import N_MODULES, Dimensionless
from ..fmu.simulation import DEFAULT_TOLERANCE, driver
from ..rules import CONVERGE_ATOL, CONVERGE_RTOL, averaging_window, window_velocity

STRETCH_SAMPLES = 32
_WINDOW = (["X", "W_actuator", "W_friction"] + [f"module[{i}].time_stuck" for i in range(1, N_MODULES + 1)])
_ETA = [f"eta[{i}]" for i in range(1, N_MODULES)]


@dataclass
class Evaluation:
    V: float
    max_stretch: float              # max over the window and the springs of |eta_i|
    drive_force: float              # amplitude of the drive force per module, eps beta Omega^2 (= m b omega^2)
    P_drive: float                  # mean actuator power over the window
    P_friction: float               # mean friction dissipation over the window
    stuck_fraction: tuple
    converged: bool                 # the two halves of the window agree (rules.window_velocity)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["stuck_fraction"] = list(self.stuck_fraction)
        return d


def evaluate(params: Dimensionless, t_settle: float = 1500.0, periods: int = 20,
             samples_per_period: int = STRETCH_SAMPLES, tolerance: float = DEFAULT_TOLERANCE,
             converge_rtol: float = CONVERGE_RTOL, converge_atol: float = CONVERGE_ATOL, fmu=None) -> Evaluation:
    fmu = fmu or driver()
    t0, tm, t1 = averaging_window(params.period, t_settle, periods)
    fmu.start_dimensional(params.to_dimensional(), tolerance)
    fmu.advance(t0)
    a = fmu.get(_WINDOW)
    n = periods * samples_per_period
    times = t0 + (t1 - t0) * np.arange(1, n + 1) / n
    stretch, X_mid = 0.0, math.nan
    for j, t in enumerate(times):
        fmu.advance(float(t))
        eta = fmu.get(_ETA + ["X"])
        stretch = max(stretch, float(np.abs(eta[:-1]).max()))
        if j + 1 == n // 2:
            X_mid = eta[-1]
    b = fmu.get(_WINDOW)
    span = t1 - t0
    # the shared rule on the window's halves (the early window of steady_state is not
    # sampled here: the design runs keep the cost of one window per point)
    V, _, _, converged = window_velocity((t0, tm, t1), (a[0], X_mid, b[0]), converge_rtol, converge_atol)
    return Evaluation(V=float(V), max_stretch=stretch, drive_force=params.eps * params.beta * params.Omega**2,
                      P_drive=float((b[1] - a[1]) / span), P_friction=float((b[2] - a[2]) / span),
                      stuck_fraction=tuple(float(x) for x in (b[3:] - a[3:]) / span),
                      converged=converged)
