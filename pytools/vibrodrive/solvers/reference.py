"""Independent event-driven reference solver for the dimensionless equations (10)-(13)
of Fang & Xu (2012), three vibration-driven modules with non-symmetric Coulomb friction.

Each module is a stick/slip automaton (SPEC section 3), mode -1 backward, 0 stuck,
+1 forward.  Between mode switches the equations are smooth and are integrated by
scipy's DOP853; every switching surface of the current mode combination is a terminal
``solve_ivp`` event, and the integration restarts after every switch.  Only scipy and
the SPEC are used for the dynamics, nothing is shared with the FMU or the Modelica
model, so they can check each other; the paper's parameters and the steady-state
window and its convergence test are the shared ones (`parameters`, `rules`).
"""
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..parameters import PAPER as _PAPER
from ..parameters import Dimensional
from ..rules import CONVERGE_ATOL, CONVERGE_RTOL, averaging_window, early_window, window_velocity

TWO_PI = 2.0 * math.pi


def paper_parameters(g=10.0):
    """eps, beta, Omega of the paper's examples (48)-(51) with L from (25); g = 10 (SPEC 1)."""
    p = _PAPER if g == 10.0 else Dimensional(g=g).to_dimensionless()
    return dict(eps=p.eps, Omega=p.Omega, beta=p.beta)


PAPER = paper_parameters()  # eps = 0.021273, beta = 5.76923, Omega = 1.1


@dataclass
class ReferenceResult:
    times: np.ndarray          # output times (t_eval, or every solver step and event)
    x: np.ndarray              # (n, 3) positions
    v: np.ndarray              # (n, 3) velocities
    modes: np.ndarray          # (n, 3) mode of each module during the step that produced the row
    events: list = field(default_factory=list)  # (time, module, old mode, new mode)
    initial_modes: tuple = (0, 0, 0)


class _System:
    def __init__(self, eps, beta, Omega, k, phi, tol_v, tol_F):
        self.eps, self.Omega, self.k = float(eps), float(Omega), float(k)
        self.A = eps * beta * Omega**2          # amplitude of the internal-mass force
        self.phi = tuple(float(p) for p in phi)
        self.tol_v, self.tol_F, self.tau_guard = tol_v, tol_F, 1e-6

    def forces(self, ph, x):
        """F_i (13): all forces except friction; ph = Omega*t reduced modulo 2*pi."""
        s1, s2 = x[1] - x[0], x[2] - x[1]
        A, p = self.A, self.phi
        return (A * math.sin(ph + p[0]) + s1, A * math.sin(ph + p[1]) + s2 - s1,
                A * math.sin(ph + p[2]) - s2)

    def force_rates(self, ph, v):
        """dF_i/dt, used to tell whether a force touching a threshold is crossing it."""
        d1, d2 = v[1] - v[0], v[2] - v[1]
        B, p = self.A * self.Omega, self.phi
        return (B * math.cos(ph + p[0]) + d1, B * math.cos(ph + p[1]) + d2 - d1,
                B * math.cos(ph + p[2]) - d2)

    def friction(self, mode, F):
        """eps*r of (10)-(12); a stuck module's friction balances F exactly."""
        return self.eps * self.k if mode > 0 else (-self.eps if mode < 0 else F)

    def rest_mode(self, F, dF, came_from=0):
        """Mode of a module at rest (v == 0): SPEC 3's rule, with a tolerance so a force
        sitting on a threshold and moving across it leaves now instead of re-triggering
        an event at zero distance.  A module just arriving from direction came_from
        leaves in that same direction only if F is strictly past the threshold."""
        up, lo = F - self.eps * self.k, F + self.eps
        if up > 0 or (up > -self.tol_F and dF > 0 and came_from <= 0):
            return 1
        if lo < 0 or (lo < self.tol_F and dF < 0 and came_from >= 0):
            return -1
        return 0

    def segment(self, modes, ph0, y0):
        """RHS and terminal event functions for one fixed mode combination, starting from
        state y0.  Time tau counts from the last event and ph0 = Omega*t_event mod 2*pi, so
        nearby events stay resolvable however large t grows (SPEC 3, progress notes)."""
        Om, eps, k, fr = self.Omega, self.eps, self.k, self.friction

        def rhs(tau, y):
            F = self.forces(ph0 + Om * tau, y)
            # stuck: x fixed, v == 0 kept exactly because its derivative is exactly 0
            return [y[3] if modes[0] else 0.0, y[4] if modes[1] else 0.0,
                    y[5] if modes[2] else 0.0] + [
                (F[i] - fr(modes[i], F[i])) if modes[i] else 0.0 for i in range(3)]

        F = lambda tau, y, i: self.forces(ph0 + Om * tau, y)[i]
        dF = lambda tau, y, i: self.force_rates(ph0 + Om * tau, y[3:])[i]
        ind = []  # (indicator, direction, module)
        for i, m in enumerate(modes):
            if m == 0:  # stuck: leave when F crosses eps*k upward or -eps downward
                ind += [(lambda t, y, i=i: F(t, y, i) - eps * k, 1, i),
                        (lambda t, y, i=i: F(t, y, i) + eps, -1, i),
                        # solve_ivp only compares signs at step ends, so a grazing dip of
                        # F across a threshold inside one step is missed.  Stopping also at
                        # every extremum of F keeps F monotone within a segment.
                        (lambda t, y, i=i: dF(t, y, i), 1, i),
                        (lambda t, y, i=i: dF(t, y, i), -1, i)]
            else:  # sliding: v reaches 0 from its sliding side; also stop where m*v has
                # a minimum (acceleration changes sign) for the same reason as above
                ind += [(lambda t, y, i=i: y[3 + i], -m, i),
                        (lambda t, y, i=i, m=m: F(t, y, i) - fr(m, 0.0), m, i)]
        events = []
        for g, d, i in ind:
            # An indicator that starts this segment at (numerically) zero is the one that
            # just fired, or a simultaneous one.  scipy reads g(0) == 0 followed by motion
            # in `direction` as a crossing at tau = 0, which would repeat forever.  A small
            # bias, gone after tau_guard, starts it on the already-crossed side instead.
            if abs(g(0.0, y0)) <= self.tol_F:
                g = (lambda t, y, g=g, b=d * self.tol_F * 10:
                     g(t, y) + b * max(0.0, 1.0 - t / self.tau_guard))
            g.terminal, g.direction = True, d
            events.append(g)
        return rhs, events

    def switch(self, ph, y, modes):
        """Apply every switch due at this instant, not only the one that was located."""
        x, v = y[:3], y[3:]
        F, dF = self.forces(ph, x), self.force_rates(ph, v)
        new = list(modes)
        for i, m in enumerate(modes):
            if m != 0:
                acc = F[i] - self.friction(m, F[i])
                # arriving at rest: on or past v = 0, or within tol_v and still decelerating
                if m * v[i] <= 0 or (m * v[i] <= self.tol_v and m * acc < 0):
                    y[3 + i] = 0.0
                    new[i] = self.rest_mode(F[i], dF[i], came_from=m)
            else:
                new[i] = self.rest_mode(F[i], dF[i])
        return new


def simulate_reference(eps, beta, Omega, k, phi, t_end, rtol=1e-10, atol=1e-12, t_eval=None,
                       max_step=None, tol_v=1e-12, tol_F=1e-12, max_events_per_instant=50):
    """Integrate (10)-(13) from rest at t = 0 to t_end; see ReferenceResult.

    With t_eval (sorted; times beyond t_end are dropped) the output is at those times,
    from the dense output; otherwise at every solver step plus both sides of every event.
    max_step defaults to 1/16 of the excitation period, a second line of defence (after
    the extremum events in _System.segment) against crossings hidden inside one step.
    tol_v, tol_F: how close to a switching surface a module counts as on it when another
    module's event is handled (simultaneous switches)."""
    sysm = _System(eps, beta, Omega, k, phi, tol_v, tol_F)
    if max_step is None:
        max_step = TWO_PI / Omega / 16.0
    t_eval = None if t_eval is None else np.asarray(t_eval, dtype=float)
    y = np.zeros(6)
    F0 = sysm.forces(0.0, y[:3])
    modes = [sysm.rest_mode(F0[i], sysm.force_rates(0.0, y[3:])[i]) for i in range(3)]
    res = ReferenceResult(times=[], x=[], v=[], modes=[], initial_modes=tuple(modes))
    out_t, out_y, out_m = [], [], []
    if t_eval is None:
        out_t.append(0.0), out_y.append(y.copy()), out_m.append(tuple(modes))
    j = 0                      # next t_eval index to fill
    t0, ph0, same_instant = 0.0, 0.0, 0
    if sysm.A == 0.0:
        # No drive (beta = 0): from rest every F_i stays 0, inside the stick band, so
        # the exact solution is rest.  Integrating it would not end: the extremum
        # indicators dF_i are then identically 0, and solve_ivp reports a zero that
        # stays zero as a crossing at every step, one segment per step.
        t0 = t_end
        if t_eval is not None:
            j = int(np.searchsorted(t_eval, t_end, side="right"))
            out_t.extend(t_eval[:j]), out_y.extend([y.copy()] * j), out_m.extend([tuple(modes)] * j)
        else:
            out_t.append(float(t_end)), out_y.append(y.copy()), out_m.append(tuple(modes))
    while t0 < t_end:
        rhs, events = sysm.segment(tuple(modes), ph0, y)
        sol = solve_ivp(rhs, (0.0, t_end - t0), y, method="DOP853", rtol=rtol, atol=atol,
                        events=events, dense_output=t_eval is not None, max_step=max_step)
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t = {t0}: {sol.message}")
        tau = sol.t[-1]
        t1 = t0 + tau if sol.status == 1 else t_end
        if t_eval is None:
            out_t.extend(t0 + sol.t[1:]), out_y.extend(sol.y[:, 1:].T)
            out_m.extend([tuple(modes)] * (len(sol.t) - 1))
        else:
            while j < len(t_eval) and t_eval[j] <= t1:
                yj = sol.sol(min(max(t_eval[j] - t0, 0.0), tau))
                out_t.append(t_eval[j]), out_y.append(yj), out_m.append(tuple(modes))
                j += 1
        y = sol.y[:, -1].copy()
        if sol.status != 1:
            break
        t0, ph0 = t1, (ph0 + Omega * tau) % TWO_PI
        new = sysm.switch(ph0, y, modes)
        for i in range(3):
            if new[i] != modes[i]:
                res.events.append((float(t0), i, modes[i], new[i]))
        modes = new
        if t_eval is None:
            out_t.append(t0), out_y.append(y.copy()), out_m.append(tuple(modes))
        # progress guard (SPEC 3): a run of events at one instant means a zeno/grazing
        # situation or a bug; report it instead of looping forever.
        same_instant = same_instant + 1 if tau <= 1e-13 else 0
        if same_instant > max_events_per_instant:
            raise RuntimeError(f"more than {max_events_per_instant} events at t = {t0}, "
                               f"modes {modes}, y = {y}")
    Y = np.array(out_y).reshape(-1, 6)
    res.times, res.x, res.v = np.array(out_t), Y[:, :3], Y[:, 3:]
    res.modes = np.array(out_m, dtype=int).reshape(-1, 3)
    return res


def stuck_time(result, t0, t1):
    """Exact time each module spends stuck in [t0, t1], from the event times."""
    def overlap(a, b):
        return max(0.0, min(b, t1) - max(a, t0))
    stuck = np.zeros(3)
    for i in range(3):
        mode, since = result.initial_modes[i], 0.0
        for t, j, old, new in result.events:
            if j == i:
                stuck[i] += overlap(since, t) if mode == 0 else 0.0
                mode, since = new, t
        stuck[i] += overlap(since, math.inf) if mode == 0 else 0.0
    return stuck


def steady_state_reference(eps, beta, Omega, k, phi, t_settle=1500.0, periods=20, rtol=1e-10,
                           atol=1e-12, converge_rtol=CONVERGE_RTOL, converge_atol=CONVERGE_ATOL):
    """Average steady-state velocity V_s (SPEC 4) over the window of `steady_state`:
    `periods` whole periods from t_settle rounded up to a whole period.

    converged: V over the first periods//2 periods and over the rest agree, and so does
    V over a window as long after t_settle/2 (the shared rule, `rules.window_velocity`).  stuck_fraction is exact (from event times);
    switches counts mode changes of all modules in the window."""
    window = averaging_window(TWO_PI / Omega, t_settle, periods)
    t0, tm, t1 = window
    e0, e1 = early_window(TWO_PI / Omega, t_settle, periods)
    times = sorted({e0, e1, t0, tm, t1})
    r = simulate_reference(eps, beta, Omega, k, phi, t1, rtol=rtol, atol=atol, t_eval=times)
    X = dict(zip(times, r.x.mean(axis=1)))
    V, V_a, V_b, converged = window_velocity(window, (X[t0], X[tm], X[t1]), converge_rtol, converge_atol,
                                             early=((e0, e1), (X[e0], X[e1])))
    return dict(V=float(V), V_first=float(V_a), V_second=float(V_b), converged=converged,
                stuck_fraction=tuple(float(s) for s in stuck_time(r, t0, t1) / (t1 - t0)),
                switches=sum(1 for e in r.events if t0 <= e[0] <= t1),
                n_events=len(r.events), t0=t0, t1=t1)
