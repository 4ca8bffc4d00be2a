"""Fixed-step RK4 (h = 0.01) of the dimensionless equations (10)-(13), as the paper ran it.

The paper (Sect. 4) integrates with "the fourth-order Runge-Kutta method ... time step
0.01" and says nothing about how the discontinuous friction r(x') and sticking are
handled.  This module is our reconstruction of the naive fixed-step treatment, so the
project can say how far the paper's numbers may sit from the exact event-driven
solution (the FMU).  It is vectorised over P parameter points of one chain length N:
every state is (P, N) (N = 3 in the paper).

What exactly is done (all choices are the simplest a fixed-step code makes):

* Right-hand side.  F_i = eps beta Omega^2 sin(Omega t + phi_i0) + (spring forces),
  the spring part as x @ K with K the chain's stiffness matrix.  A sliding module has
  x_i'' = F_i - eps r(x_i') with r evaluated *at every RK stage from the sign of that
  stage's velocity*: r = k for v > 0, -1 for v < 0; for v == 0 exactly (only the first
  stage right after a module leaves rest) the direction it is leaving in is used.
  So within a step in which a velocity crosses zero the friction jumps between stages
  and the step is only first-order accurate, as in any fixed-step code.
* Stuck modules have v = 0 and acceleration 0 for the whole step (x_i frozen).
* Sticking.  After a step, a sliding module whose velocity has changed sign (or hit 0)
  is treated as having come to rest *at the end of the step*: if F_i there lies in the
  friction cone -eps <= F_i <= eps k it is stuck, v_i := 0 (x_i keeps the value the
  full step gave, i.e. the overshoot in position is not undone); otherwise it slides on
  in the direction F_i pushes it (direct reversal), keeping the velocity the step gave
  unless that points the other way, in which case v_i := 0.
* Unsticking.  At the start of each step, a stuck module leaves rest forward if
  F_i > eps k, backward if F_i < -eps, evaluated at the step's start only.
* Start: x = v = 0 at t = 0, the mode chosen from F_i(0) by the same rule.
* V_s: the same window as `simulation.steady_state` (t_settle rounded up to a whole
  period, then `periods` periods); X at the window's ends is interpolated inside the
  step as X_n + V_n (t - t_n).

All points are advanced with the same h, so points with different Omega only differ in
where their windows fall; the run lasts until the latest window has closed.
"""
from __future__ import annotations

import numpy as np

from ...parameters import Dimensionless
from ...rules import averaging_window

def chain_stiffness(n: int) -> np.ndarray:
    """Stiffness of the free-free chain of n unit springs: spring forces = x @ K."""
    K = np.zeros((n, n))
    for i in range(n - 1):
        K[i, i] -= 1.0
        K[i + 1, i + 1] -= 1.0
        K[i, i + 1] = K[i + 1, i] = 1.0
    return K


K = chain_stiffness(3)   # the paper's chain


def _arrays(params_list):
    """Per-point parameter arrays; eps, k, amp = eps beta Omega^2 as (P, 1), phi (P, N)."""
    P = len(params_list)
    eps = np.array([p.eps for p in params_list]).reshape(P, 1)
    k = np.array([p.k for p in params_list]).reshape(P, 1)
    Om = np.array([p.Omega for p in params_list]).reshape(P, 1)
    amp = eps * np.array([p.beta for p in params_list]).reshape(P, 1) * Om ** 2
    if len({p.n_modules for p in params_list}) != 1:
        raise ValueError("RK4 integrates points of one chain length together")
    phi = np.array([p.phi for p in params_list], float).reshape(P, params_list[0].n_modules)
    return eps, k, Om, amp, phi


class RK4:
    """State of P chains integrated together with fixed step h."""

    def __init__(self, params_list, h: float = 0.01):
        self.params = list(params_list)
        self.h = float(h)
        self.eps, self.k, self.Om, self.amp, self.phi = _arrays(self.params)
        P = len(self.params)
        n = self.phi.shape[1]
        self.K = chain_stiffness(n)
        self.x = np.zeros((P, n))
        self.v = np.zeros((P, n))
        self.n = 0                          # steps taken; t = n h (no accumulated rounding)
        self.crossed = np.zeros((P, n), bool)
        self.mode = np.zeros((P, n))        # -1 backward, 0 stuck, +1 forward
        self._update_modes(self.force(0.0, self.x))

    @property
    def t(self) -> float:
        return self.n * self.h

    def force(self, t, x):
        """F_i: everything but friction, eq. (13)."""
        return self.amp * np.sin(self.Om * t + self.phi) + x @ self.K

    def _update_modes(self, F):
        """Mode changes at a step boundary, from F at that instant (see module docstring)."""
        lo, hi = -self.eps, self.eps * self.k
        cone = (F >= lo) & (F <= hi)
        # sliding modules that reached zero velocity during the last step
        c = self.crossed
        if c.any():
            stick = c & cone
            new = np.where(F > hi, 1.0, -1.0)          # direction F pushes an unstuck module
            self.mode = np.where(stick, 0.0, np.where(c, new, self.mode))
            self.v[stick | (c & (self.v * self.mode < 0))] = 0.0
        stuck = self.mode == 0
        self.mode = np.where(stuck & (F > hi), 1.0, np.where(stuck & (F < lo), -1.0, self.mode))

    def _acc(self, t, x, v, r_tie, free):
        F = self.amp * np.sin(self.Om * t + self.phi) + x @ self.K
        r = np.where(v > 0, self.k, np.where(v < 0, -1.0, r_tie))
        return (F - self.eps * r) * free

    def step(self):
        h, t = self.h, self.t
        F0 = self.force(t, self.x)
        self._update_modes(F0)
        free = (self.mode != 0).astype(float)
        r_tie = np.where(self.mode > 0, self.k, -1.0)
        x, v = self.x, self.v
        # classic RK4 on (x, v); stage 1 reuses F0
        r = np.where(v > 0, self.k, np.where(v < 0, -1.0, r_tie))
        a1 = (F0 - self.eps * r) * free
        v1 = v
        v2 = v + 0.5 * h * a1
        a2 = self._acc(t + 0.5 * h, x + 0.5 * h * v1, v2, r_tie, free)
        v3 = v + 0.5 * h * a2
        a3 = self._acc(t + 0.5 * h, x + 0.5 * h * v2, v3, r_tie, free)
        v4 = v + h * a3
        a4 = self._acc(t + h, x + h * v3, v4, r_tie, free)
        self.x = x + (h / 6.0) * (v1 + 2 * v2 + 2 * v3 + v4)
        self.v = v + (h / 6.0) * (a1 + 2 * a2 + 2 * a3 + a4)
        self.crossed = (self.mode != 0) & (self.v * self.mode <= 0)
        self.n += 1

    def run_to(self, t_end, record=None):
        """Step until t >= t_end; record(t, self) is called after every step if given."""
        n_end = int(np.ceil(t_end / self.h - 1e-9))
        while self.n < n_end:
            self.step()
            if record is not None:
                record(self)


def steady_state_rk4(params_list, t_settle: float = 1500.0, periods: int = 20,
                     h: float = 0.01) -> np.ndarray:
    """V_s of each parameter point by fixed-step RK4 (the paper's method), shape (P,).

    params_list: sequence of `Dimensionless`.  The window is that of
    `simulation.steady_state` with the same t_settle and periods, so the two are
    directly comparable."""
    params_list = [p if isinstance(p, Dimensionless) else Dimensionless(**p) for p in params_list]
    P = len(params_list)
    if P == 0:
        return np.zeros(0)
    windows = np.array([averaging_window(p.period, t_settle, periods) for p in params_list])
    t0, t1 = windows[:, 0], windows[:, 2]
    # step index n at which each window end is read: the step interval [n h, (n+1) h)
    # containing it; X(t) = X_n + V_n (t - n h)
    sim = RK4(params_list, h)
    marks: dict[int, list] = {}
    for i in range(P):
        for slot, t in ((0, t0[i]), (1, t1[i])):
            marks.setdefault(int(np.floor(t / h + 1e-9)), []).append((i, slot, t))
    X = np.empty((P, 2))

    def read(s):
        for i, slot, t in marks.get(s.n, ()):
            X[i, slot] = s.x[i].mean() + s.v[i].mean() * (t - s.n * h)

    read(sim)
    sim.run_to(max(marks) * h + 0.5 * h, record=read)
    return (X[:, 1] - X[:, 0]) / (t1 - t0)


def simulate_rk4(params: Dimensionless, t_end: float, h: float = 0.01, every: int = 5):
    """Time history of one point (t, x (n,3), v (n,3)) sampled every `every` steps."""
    sim = RK4([params], h)
    ts, xs, vs = [0.0], [sim.x[0].copy()], [sim.v[0].copy()]

    def rec(s):
        if s.n % every == 0:
            ts.append(s.t)
            xs.append(s.x[0].copy())
            vs.append(s.v[0].copy())

    sim.run_to(t_end, record=rec)
    return np.array(ts), np.array(xs), np.array(vs)
