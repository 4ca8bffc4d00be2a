"""Periodic steady states by shooting on the stroboscopic map (SPEC section 9).

The state sampled at t = n T, T = 2 pi / Omega, is the relative state
z = (eta_1, eta_2, v_1, v_2, v_3) with the modes; positions enter only through the
spring stretches, so z_{n+1} = P(z_n) and a fixed point of P^p is a periodic steady
state of period p T whose centre drifts at V_s = (X(pT) - X(0)) / (pT).

* P itself is evaluated by the FMU's own numerics: one co-simulation run of p periods
  from start values module[i].x (chosen so that X(0) = 0) and module[i].v; the FMU picks
  each module's initial mode from the sign of v_i, and from F_i(0) when v_i = 0.
* Its Jacobian (the monodromy matrix) is exact, and comes with every evaluation of P:
  the FMU's co-simulation solver, with its parameter sensitivities = 1, carries
  S = d(x, v)(t) / d(x, v)(0) beside the state: within one mode combination the flow is
  linear with a constant matrix A, so S advances by exp(A tau), and each switch
  multiplies it by the saltation matrix of SPEC section 9 (I for stuck -> sliding,
  I - e e^T for sliding -> stuck, I + (a+/a- - 1) e e^T for a direct reversal).  The map's
  Jacobian in z is L S R (R: z -> positions with X = 0, L: positions -> stretches), so
  Newton is a true Newton iteration at the cost of one FMU run per step.
* Far from the orbit Newton is inexact on purpose: the settling start and the
  evaluations whose residual will still be large run the FMU at a looser tolerance
  (up to LOOSE_TOLERANCE, `_evaluation_tolerance`), which costs fewer steps; Newton ends
  only on an evaluation at the map's own tolerance, so V_s, the residual and the
  multipliers of the orbit are measured there.
* `LinearFlow` is the independent exact construction in Python: it propagates the state
  and its sensitivity with matrix exponentials of an augmented system (state,
  sin Omega t, cos Omega t, 1), locates every switch on that exact solution and
  multiplies the same saltation matrices.  It serves the switching pattern and the
  switch events of an orbit (computed only when asked), the Jacobian of an FMU without
  sensitivities, and the tests' cross-check (with finite differences of P).
* A module stuck at the sampling instant has v_i = 0 whatever the perturbation: its row
  and column of the monodromy matrix vanish (a zero Floquet multiplier) and its v_i is
  not a coordinate of the map.  Newton therefore works on the sliding coordinates only:
  v_i of every module that the last evaluation of P left stuck at the end of the period
  is set to 0 and removed from the unknowns, and the remaining square system
  (J - I)[U, U] dz_U = -r_U is solved (least squares if it is singular).
* Grazing (a module arriving at rest with zero deceleration, or the force touching a
  stick threshold tangentially, grad h . f -> 0) is detected and labelled; no saltation
  is divided through it.  The FMU counts its grazing switches (grazing_switches), and an
  orbit with one is not called stable; LinearFlow labels them with their times, and also
  the indicators that touch zero without crossing (near-grazing).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..fmu.simulation import SteadyState, driver, steady_state
from ..parameters import N_MODULES, Dimensional, Dimensionless
from ..theory.averaging import _COARSE, eta_from_averaging, solve, velocity_coefficients

N_Z = 5            # eta_1, eta_2, v_1, v_2, v_3
N_AUG = 9          # + X, sin(Omega t), cos(Omega t), 1
IX, IS, IC, I1 = 5, 6, 7, 8
V_INDEX = (2, 3, 4)
MODE_NAME = {1: "F", 0: "S", -1: "B"}
GRID = 32          # root-search cells per excitation period
TAYLOR = 18        # terms of the indicator series in a cell, |M h| < 0.5
RECOMPUTE_J = 0.3  # exact Jacobian again when a Newton step reduced the residual less than this
REUSE_J = 1e-7     # the last exact Jacobian serves the multipliers if computed this close to z
FORCING = 0.01     # inexact Newton: an evaluation's FMU tolerance up to FORCING |r|^2 (_evaluation_tolerance)
LOOSE_TOLERANCE = 1e-5   # shoot's default loosest FMU tolerance, for evaluations far from the orbit
NEUTRAL = 1e-9     # |mu| within this of 1 is neutral, not stable
HERMITE_DIPS = True   # dips screened by a cubic Hermite estimate (True) or the slope bound
_EYE = np.eye(N_Z)


_S = np.linspace(0.0, 1.0, 9)[:, None]
_HERMITE = (2 * _S**3 - 3 * _S**2 + 1, _S**3 - 2 * _S**2 + _S, -2 * _S**3 + 3 * _S**2, _S**3 - _S**2)
_CELL = np.linspace(0.0, 1.0, 17)
_ORDERS = np.arange(TAYLOR + 1, dtype=float)
_FACTORIAL = np.array([math.factorial(i) for i in range(TAYLOR + 1)], float)
_VANDER = _CELL[:, None] ** _ORDERS


def _expm_small(M: np.ndarray, d: float) -> np.ndarray:
    """exp(M d) by its Taylor series in Horner form; used only for |M d| well below 1,
    with as many terms as bring the remainder below 1e-17."""
    A = M * d
    x = float(np.abs(A).sum(axis=1).max())
    n, term = 1, x
    while term > 1e-17 and n < 30:
        n += 1
        term *= x / n
    E = np.eye(M.shape[0])
    I = E
    for j in range(n, 0, -1):
        E = I + (A @ E) / j
    return E


@dataclass
class Event:
    """Mode changes of one or more modules at the same instant."""
    t: float                  # time since the start of the propagation
    modules: tuple            # module indices 0..2
    before: tuple             # modes before
    after: tuple              # modes after
    rate: tuple               # grad h . f_- (+ dh/dt) of each switching indicator
    grazing: bool = False


@dataclass
class Propagation:
    """Exact piecewise-linear solution over one propagation and its sensitivity."""
    z: np.ndarray             # state at the end
    modes: tuple              # modes at the end
    X: float                  # centre-of-mass drift over the propagation
    J: np.ndarray             # d z_end / d z_start (5 x 5)
    events: list
    stuck_time: np.ndarray    # per module
    near_grazing: list = field(default_factory=list)   # (t, module, min |h|) of indicators touching 0


@dataclass
class ModeData:
    M: np.ndarray
    powers: np.ndarray        # exp(M k h), k = 0..grid
    C: np.ndarray             # indicator rows
    CP: np.ndarray            # [C; C M] exp(M k h), stacked for all k
    CS: np.ndarray            # C M^i / i!
    owner: np.ndarray         # module of each indicator
    n_ind: int
    ser: np.ndarray           # M^i / i!, i = 0..TAYLOR: exp(M d) = sum ser[i] d^i for d <= h


class LinearFlow:
    """Mode-wise linear flow of the dimensionless equations (10)-(13), exact.

    Augmented state Y = (eta_1, eta_2, v_1, v_2, v_3, X, sin Omega t, cos Omega t, 1),
    Y' = M(modes) Y, so Y(t0 + tau) = exp(M tau) Y(t0) in each mode combination."""

    def __init__(self, params: Dimensionless, grid: int = GRID, graze_tol: float = 1e-7):
        self.p = params
        self.D = params.eps * params.beta * params.Omega ** 2
        self.T = params.period
        # cells no longer than 0.25 time units: |M h| stays below about 0.8, where the
        # TAYLOR-term series of exp(M h) is exact to round-off
        self.grid = max(int(grid), int(math.ceil(self.T / 0.25)))
        self.h = self.T / self.grid
        # grazing: |grad h . f| below graze_tol times the friction scale eps
        self.graze = graze_tol * params.eps
        self._cache: dict = {}
        phi = params.phi
        # F_i as a row on Y: springs + drive D sin(Omega t + phi_i)
        self.Frow = np.zeros((N_MODULES, N_AUG))
        self.Frow[0, 0] = 1.0
        self.Frow[1, 0], self.Frow[1, 1] = -1.0, 1.0
        self.Frow[2, 1] = -1.0
        for i in range(N_MODULES):
            self.Frow[i, IS] = self.D * math.cos(phi[i])
            self.Frow[i, IC] = self.D * math.sin(phi[i])

    def friction(self, mode: int) -> float:
        """eps r of a sliding module (SPEC section 2)."""
        return self.p.eps * (self.p.k if mode > 0 else -1.0)

    def matrix(self, modes) -> np.ndarray:
        M = np.zeros((N_AUG, N_AUG))
        M[0, 3], M[0, 2] = 1.0, -1.0
        M[1, 4], M[1, 3] = 1.0, -1.0
        for i, m in enumerate(modes):
            if m != 0:
                M[2 + i] = self.Frow[i]
                M[2 + i, I1] -= self.friction(m)
        M[IX, 2:5] = 1.0 / N_MODULES
        for i, m in enumerate(modes):
            if m == 0:
                M[:, 2 + i] = 0.0    # a stuck module's v_i is pinned at 0: it drives nothing
        M[IS, IC] = self.p.Omega
        M[IC, IS] = -self.p.Omega
        return M

    def _mode_data(self, modes):
        """M, exp(M k h) for k = 0..grid and the indicator rows (oriented: > 0 inside the
        mode), projected on the grid and on the series of exp(M tau)."""
        key = tuple(modes)
        got = self._cache.get(key)
        if got is not None:
            return got
        M = self.matrix(modes)
        # series of each indicator about a cell start: c M^i / i!; the powers M^i by
        # doubling, [L, 2L) = M^L @ [0, L)
        ser = np.empty((TAYLOR + 1, N_AUG, N_AUG))
        ser[0] = np.eye(N_AUG)
        ser[1] = M
        L = 2
        while L <= TAYLOR:
            n = min(L, TAYLOR + 1 - L)
            ser[L:L + n] = (ser[L - 1] @ M) @ ser[:n]
            L += n
        ser /= _FACTORIAL[:, None, None]
        # one grid step from the series (|M h| < 0.5: TAYLOR terms are exact to round-off)
        step = (self.h ** _ORDERS @ ser.reshape(TAYLOR + 1, -1)).reshape(N_AUG, N_AUG)
        # exp(M k h) for k = 0..grid by doubling: [L+1, 2L] = exp(M L h) @ [1, L]
        powers = np.empty((self.grid + 1, N_AUG, N_AUG))
        powers[0] = np.eye(N_AUG)
        powers[1] = step
        L = 1
        while L < self.grid:
            n = min(L, self.grid - L)
            powers[L + 1:L + 1 + n] = powers[L] @ powers[1:1 + n]
            L += n
        rows, owner = [], []
        for i, m in enumerate(modes):
            if m == 0:
                up = -self.Frow[i].copy()
                up[I1] += self.p.eps * self.p.k      # eps k - F_i > 0 while stuck
                down = self.Frow[i].copy()
                down[I1] += self.p.eps               # F_i + eps > 0 while stuck
                rows += [up, down]
                owner += [i, i]
            else:
                r = np.zeros(N_AUG)
                r[2 + i] = float(m)                  # m v_i > 0 while sliding
                rows.append(r)
                owner.append(i)
        C = np.array(rows)
        n_ind = len(C)
        # indicator values and slopes on the grid: one matrix-vector product per segment
        CP = (np.vstack([C, C @ M]) @ powers).reshape(-1, N_AUG)
        CS = np.swapaxes(C @ ser, 0, 1)
        got = ModeData(M, powers, C, CP, CS, np.array(owner), n_ind, ser.reshape(TAYLOR + 1, -1))
        self._cache[key] = got
        return got

    def initial_modes(self, z, t0: float = 0.0) -> tuple:
        """The FMU's rule: the sign of v_i, and the rest rule on F_i(t0) when v_i = 0."""
        Y = self.augment(z, t0)
        F = self.Frow @ Y
        modes = []
        for i in range(N_MODULES):
            v = z[2 + i]
            modes.append(1 if v > 0 else -1 if v < 0 else self.rest_mode(F[i]))
        return tuple(modes)

    def rest_mode(self, F: float) -> int:
        if F > self.p.eps * self.p.k:
            return 1
        if F < -self.p.eps:
            return -1
        return 0

    def augment(self, z, t0: float) -> np.ndarray:
        Y = np.zeros(N_AUG)
        Y[:N_Z] = z
        Y[IS], Y[IC], Y[I1] = math.sin(self.p.Omega * t0), math.cos(self.p.Omega * t0), 1.0
        return Y

    def propagate(self, z0, duration: float, modes=None, t0: float = 0.0,
                  max_events: int = 10_000) -> Propagation:
        """Exact solution from z0 at time t0 over `duration`, with d z / d z0."""
        z0 = np.asarray(z0, float)
        modes = tuple(modes) if modes is not None else self.initial_modes(z0, t0)
        Y = self.augment(z0, t0)
        # a module stuck at the start keeps v_i = 0 under any small perturbation of v_i
        # (it slides a moment and sticks again): those directions die at once
        J = np.eye(N_Z)
        for i, m in enumerate(modes):
            if m == 0:
                J[2 + i, 2 + i] = 0.0
        t = 0.0
        events, near = [], []
        stuck = np.zeros(N_MODULES)
        for _ in range(max_events):
            md = self._mode_data(modes)
            rest = duration - t
            if rest <= 0:
                break
            # at least one cell: a remainder below 1e-12 h (a switch just before the end)
            # still needs its indicators checked, and an empty grid has no first cell
            n = max(1, min(int(math.ceil(rest / self.h - 1e-12)), self.grid))
            hit = self._first_root(Y, md, rest, n, near, t)
            tau = min(rest, n * self.h) if hit is None else hit[0]
            E = self._expm(md, tau)
            Y = E @ Y
            J = E[:N_Z, :N_Z] @ J
            for i, m in enumerate(modes):
                if m == 0:
                    stuck[i] += tau
            t += tau
            if hit is not None:
                modes, S, ev = self._switch(Y, md, modes, t, int(md.owner[hit[1]]))
                J = S @ J
                events.append(ev)
        else:
            raise RuntimeError(f"more than {max_events} switches in one propagation")
        return Propagation(Y[:N_Z].copy(), modes, float(Y[IX]), J, events, stuck, near)

    def _expm(self, md, tau):
        """exp(M tau) from the cached grid powers and a short series."""
        j = min(int(tau / self.h), self.grid)
        d = tau - j * self.h
        if d < 0:
            j -= 1
            d = tau - j * self.h
        if d <= 0:
            return md.powers[j]
        if d <= self.h:
            E = (d ** _ORDERS @ md.ser).reshape(N_AUG, N_AUG)
        else:
            E = _expm_small(md.M, d)
        return E @ md.powers[j]

    def _first_root(self, Y, md, rest, n, near, t_seg):
        """(tau, indicator) of the first indicator root in (0, rest], or None.

        Each grid cell carries the values and exact slopes at both ends: a change from
        > 0 to <= 0 is a root; an interior minimum (slopes - then +) whose cubic Hermite
        estimate comes near zero may hide a root pair, and is searched on the exact
        series; a minimum inside the grazing band without a root is recorded."""
        ni = md.n_ind
        HD = (md.CP[:(n + 1) * 2 * ni] @ Y).reshape(n + 1, 2 * ni)
        H, dH = HD[:, :ni], HD[:, ni:]
        pos = H > 0
        pos[0] |= H[0] == 0          # an indicator reset to 0 by the switch starts inside
        cross = pos[:-1] & ~pos[1:]
        dip = (dH[:-1] < 0) & (dH[1:] > 0) & pos[:-1] & pos[1:]
        dip[0] &= np.abs(H[0]) > self.graze_band()   # just reset by the switch: not a dip
        if dip.any():
            jj, mm = np.nonzero(dip)
            if HERMITE_DIPS:
                w = self.h
                cub = (_HERMITE[0] * H[jj, mm] + _HERMITE[1] * (w * dH[jj, mm])
                       + _HERMITE[2] * H[jj + 1, mm] + _HERMITE[3] * (w * dH[jj + 1, mm]))
                scale = np.abs(H).max(axis=0) + 1e-300
                dip[jj, mm] = cub.min(axis=0) < 0.05 * scale[mm]
            else:
                # a minimum inside a cell lies at most half a cell of the steeper end
                # slope below the lower end value: only dips that may reach zero are searched
                reach = (0.5 * self.h) * np.maximum(-dH[jj, mm], dH[jj + 1, mm])
                dip[jj, mm] = np.minimum(H[jj, mm], H[jj + 1, mm]) < reach + self.graze_band()
        cand = cross | dip
        cells = np.nonzero(cand.any(axis=1))[0]
        for j in cells:
            best = None
            Yj = md.powers[j] @ Y
            for m in np.nonzero(cand[j])[0]:
                r = self._refine(md.CS[m] @ Yj, j, rest, bool(cross[j, m]), near, t_seg, m)
                if r is not None and (best is None or r < best[0]):
                    best = (r, m)
            if best is not None:
                return best
        return None

    def _refine(self, q, j, rest, crossing, near, t_seg, m):
        """Root in cell j of the indicator with series coefficients q about the cell start."""
        hi = min(self.h, rest - j * self.h)
        if hi <= 0:
            return None
        qr = q[::-1]
        s = _CELL * hi
        vals = _VANDER @ (q * hi ** _ORDERS)
        if j == 0 and vals[0] == 0.0:
            vals[0] = 1e-300
        down = np.nonzero((vals[1:] <= 0) & (vals[:-1] > 0))[0]
        first = int(down[0]) if len(down) else None
        dq = q[1:] * _ORDERS[1:]
        dqr = dq[::-1]
        ql, dql = qr.tolist(), dqr.tolist()

        def horner(cs, x):
            r = 0.0
            for c in cs:
                r = r * x + c
            return r

        if first is None:
            if not crossing:
                # the minimum of a dip that stays positive: near-grazing if inside the band
                i = int(np.argmin(vals))
                if vals[i] < self.graze_band() + 0.05 * abs(vals).max():
                    a, b = s[max(i - 1, 0)], s[min(i + 1, len(s) - 1)]
                    for _ in range(40):
                        mid = 0.5 * (a + b)
                        a, b = (mid, b) if horner(dql, mid) < 0 else (a, mid)
                    hmin = horner(ql, 0.5 * (a + b))
                    if hmin < self.graze_band():
                        near.append((float(t_seg + j * self.h + 0.5 * (a + b)), int(m), hmin))
            return None
        a, b = float(s[first]), float(s[first + 1])

        x = 0.5 * (a + b)
        tol = 4e-16 * max(1.0, t_seg + j * self.h)
        for _ in range(80):
            fx = horner(ql, x)
            if fx > 0:
                a = x
            else:
                b = x
            d = horner(dql, x)
            xn = x - fx / d if d != 0 else 0.5 * (a + b)
            if not (a <= xn <= b):
                xn = 0.5 * (a + b)
            done = abs(xn - x) <= tol or b - a <= tol
            x = xn
            if done:
                break
        # land on the far side (h <= 0) so that the switch sees the crossing
        if horner(ql, x) > 0:
            x = b
        return j * self.h + x

    def graze_band(self) -> float:
        return 1e-9 * max(1.0, self.D)

    def _switch(self, Y, md, modes, t, forced: int):
        """All modules whose indicator sits at (or past) zero switch now, as one event;
        `forced` is the module whose root was located."""
        F = self.Frow @ Y
        eps, k = self.p.eps, self.p.k
        tol_F = 1e-10 * max(eps, self.D)
        tol_v = 1e-12
        dY = md.M @ Y
        new = list(modes)
        S = np.eye(N_Z)
        who, before, after, rates = [], [], [], []
        graze = False
        for i, m in enumerate(modes):
            if m == 0:
                dF = self.Frow[i] @ dY
                if F[i] - eps * k >= -tol_F and (dF >= 0 or i == forced):
                    new[i] = 1
                elif F[i] + eps <= tol_F and (dF <= 0 or i == forced):
                    new[i] = -1
                else:
                    continue
                rate = dF
            else:
                v = Y[2 + i]
                if m * v > tol_v and i != forced:
                    continue
                a_minus = F[i] - self.friction(m)
                rate = m * a_minus
                new[i] = self.rest_mode(F[i])
                Y[2 + i] = 0.0
                if new[i] == 0:
                    S[2 + i, 2 + i] = 0.0
                elif new[i] == -m:
                    a_plus = F[i] - self.friction(new[i])
                    if abs(a_minus) > self.graze:
                        S[2 + i, 2 + i] = a_plus / a_minus
                    else:
                        graze = True
                else:
                    # arrives at rest still driven the same way: only at grazing (SPEC section 3
                    # restarts the slide at rest)
                    graze = True
            if abs(rate) <= self.graze:
                graze = True
            who.append(i)
            before.append(m)
            after.append(new[i])
            rates.append(float(rate))
        return tuple(new), S, Event(t, tuple(who), tuple(before), tuple(after), tuple(rates), graze)


def pattern(events, T: float, periods: int = 1) -> list[str]:
    """Switching pattern per module: the sequence of modes with the switch phases t/T."""
    out = []
    for i in range(N_MODULES):
        seq = [f"{MODE_NAME[b]}->{MODE_NAME[a]}@{ev.t / T:.3f}"
               for ev in events for mi, b, a in zip(ev.modules, ev.before, ev.after) if mi == i]
        out.append(" ".join(seq) if seq else "-")
    return out


# ---------------------------------------------------------------------------
# The stroboscopic map through the FMU, and Newton on it

STATE_OUTPUTS = (["X"] + [f"module[{i}].x" for i in range(1, N_MODULES + 1)]
                 + [f"module[{i}].v" for i in range(1, N_MODULES + 1)]
                 + [f"module[{i}].mode" for i in range(1, N_MODULES + 1)]
                 + [f"module[{i}].switches" for i in range(1, N_MODULES + 1)]
                 + [f"module[{i}].time_stuck" for i in range(1, N_MODULES + 1)])


def positions(z) -> list[float]:
    """Body positions with spring stretches eta and centre of mass X = 0."""
    e1, e2 = float(z[0]), float(z[1])
    x1 = -(2 * e1 + e2) / 3
    return [x1, x1 + e1, x1 + e1 + e2]


def relative_state(x, v) -> np.ndarray:
    return np.array([x[1] - x[0], x[2] - x[1], v[0], v[1], v[2]], float)


_N_STATE = len(STATE_OUTPUTS)
SENSITIVITY_OUTPUTS = [f"sensitivity[{k}]" for k in range(1, (2 * N_MODULES) ** 2 + 1)]
_MAP_OUTPUTS = STATE_OUTPUTS + ["grazing_switches"] + SENSITIVITY_OUTPUTS
_XV_STARTS = [f"module[{i}].{f}" for f in "xv" for i in range(1, N_MODULES + 1)]


def _z_maps() -> tuple[np.ndarray, np.ndarray]:
    """R = d(x, v)/dz of `positions` (X = 0) and L = dz/d(x, v) of `relative_state`."""
    n = N_MODULES
    R = np.zeros((2 * n, N_Z))
    for j in range(n - 1):
        R[:, j] = [*positions(np.eye(N_Z)[j])[:n], *([0.0] * n)]
    R[n:, n - 1:] = np.eye(n)
    L = np.zeros((N_Z, 2 * n))
    for j in range(n - 1):
        L[j, j], L[j, j + 1] = -1.0, 1.0
    L[n - 1:, n:] = np.eye(n)
    return L, R


Z_FROM_XV, XV_FROM_Z = _z_maps()


@dataclass
class MapValue:
    """One evaluation of P^p by the FMU."""
    z: np.ndarray
    modes: tuple
    drift: float              # X(pT) - X(0)
    switches: tuple           # per module, in the p periods
    stuck_time: tuple
    J: np.ndarray | None = None   # d z_end / d z (the FMU's sensitivities), None without them
    grazing: int = 0              # grazing switches in the p periods (FMU, with sensitivities)
    tolerance: float | None = None   # the FMU's tolerance for this evaluation (None: the map's)


class StroboscopicMap:
    """P^p: p excitation periods of the FMU from the relative state z at t = 0."""

    def __init__(self, params: Dimensionless, periods: int = 1, tolerance: float = 1e-10, fmu=None,
                 sensitivities: bool = True):
        """sensitivities: each evaluation also returns the Jacobian J from the FMU's
        solver (if the FMU offers it: an FMU without the parameter gives J = None)."""
        if int(periods) != periods or periods < 1:
            raise ValueError(f"periods must be an integer >= 1, got {periods}")
        self.params = params
        self.periods = int(periods)
        self.duration = self.periods * params.period
        self.fmu = fmu or driver()
        self.tolerance = tolerance
        self.values = params.to_dimensional().fmu_values()
        self.values["tolerance"] = tolerance
        self.sensitivities = bool(sensitivities) and "sensitivities" in self.fmu.vr
        self._outputs = _MAP_OUTPUTS if self.sensitivities else STATE_OUTPUTS
        self._read = self.fmu.reader(self._outputs)
        # parameters, then the start values of x and v (the last 2N entries)
        self._start_names = list(self.values) + _XV_STARTS
        self._start = self.fmu.starter(self._start_names)
        self._start_values = list(self.values.values()) + [0.0] * (2 * N_MODULES)
        self._tolerance_index = self._start_names.index("tolerance")
        self._ints = {"sensitivities": 1} if self.sensitivities else None
        self.evaluations = 0

    def __call__(self, z, tolerance: float | None = None) -> MapValue:
        """P^p(z); tolerance: the FMU's for this evaluation (None: the map's own)."""
        vals = self._start_values
        vals[self._tolerance_index] = self.tolerance if tolerance is None else tolerance
        vals[-2 * N_MODULES:-N_MODULES] = positions(z)
        vals[-N_MODULES:] = z[N_MODULES - 1:N_Z].tolist()
        self._start(vals, self._ints)
        self.fmu.advance(self.duration)
        self.evaluations += 1
        return self._value(self._read(), tolerance=tolerance)

    def _value(self, g, g0=None, tolerance: float | None = None) -> MapValue:
        """MapValue from the outputs g at the end and g0 at the start (None: the start of
        the run, where the cumulative outputs are 0).  Called at every FMU run of Newton,
        so written for few numpy operations."""
        n = N_MODULES
        J, grazing = None, 0
        d = g[:_N_STATE] if g0 is None else g[:_N_STATE] - g0[:_N_STATE]
        if self.sensitivities:
            grazing = int(g[_N_STATE] - (0.0 if g0 is None else g0[_N_STATE]))
            J = Z_FROM_XV @ g[_N_STATE + 1:].reshape(2 * n, 2 * n) @ XV_FROM_Z
        d = d.tolist()
        return MapValue(Z_FROM_XV @ g[1:1 + 2 * n], tuple(int(m) for m in g[1 + 2 * n:1 + 3 * n]), d[0],
                        tuple(round(s) for s in d[1 + 3 * n:1 + 4 * n]), tuple(d[1 + 4 * n:1 + 5 * n]),
                        J, grazing, None if tolerance == self.tolerance else tolerance)

    def settle_and_map(self, t: float, tolerance: float | None = None) -> tuple[np.ndarray, MapValue]:
        """(from_rest(t), the map's value there) in one FMU run at the map's tolerance (or
        `tolerance`): from rest to the whole period nearest t, then on over the map's
        duration with the sensitivities restarted at its start.  (The FMU without
        sensitivities: two runs.)"""
        if not self.sensitivities:
            z = self.from_rest(t)
            return z, self(z, tolerance)
        t0 = max(1, round(t / self.params.period)) * self.params.period
        vals = self._start_values[:-2 * N_MODULES] + [0.0] * (2 * N_MODULES)    # from rest
        vals[self._tolerance_index] = self.tolerance if tolerance is None else tolerance
        self._start(vals)
        self.fmu.advance(t0)
        g0 = self._read()
        self.fmu.set_tunable({"sensitivities": 1})
        self.fmu.advance(t0 + self.duration)
        g = self._read()
        self.evaluations += 1
        return Z_FROM_XV @ g0[1:1 + 2 * N_MODULES], self._value(g, g0, tolerance)

    def from_rest(self, t: float, tolerance: float = 1e-6) -> np.ndarray:
        """The relative state after a settling run from rest to the whole period nearest t
        (a start for Newton: a loose tolerance is enough)."""
        n = max(1, round(t / self.params.period))
        self.fmu.start(dict(self.values, tolerance=min(tolerance, 0.1)))
        self.fmu.advance(n * self.params.period)
        g = self.fmu.get(STATE_OUTPUTS)
        self.evaluations += 1
        return relative_state(g[1:1 + N_MODULES], g[1 + N_MODULES:1 + 2 * N_MODULES])


@dataclass
class PeriodicOrbit:
    """A fixed point of the stroboscopic map P^p, as found by `shoot`.

    The switching pattern and the switch events come from the exact LinearFlow solution
    over the orbit, computed on first use (`exact`): shooting itself needs only the FMU."""
    params: Dimensionless
    z: np.ndarray                  # (eta_1, eta_2, v_1, v_2, v_3) at t = 0 mod pT
    modes: tuple                   # modes at the sampling instant
    periods: int                   # p: period pT of the relative motion
    V: float                       # V_s = (X(pT) - X(0)) / (pT), from the FMU
    converged: bool
    residual: float                # max |P^p(z) - z| of the FMU map at z
    iterations: int
    multipliers: np.ndarray        # eigenvalues of the monodromy matrix
    monodromy: np.ndarray
    switches: tuple                # per module over the p periods (FMU)
    stuck_fraction: tuple          # per module, share of the orbit spent stuck (FMU)
    stuck_at_sampling: tuple       # modules (1-based) stuck at t = 0, zero multipliers
    grazing: list                  # grazing switches: the FMU's count, or LinearFlow's labelled ones
    evaluations: int               # FMU runs spent (map evaluations and settling runs)
    start: str                     # where Newton started: "averaging", "given", "settled t=..."
    message: str = ""
    jacobian: str = "fmu"          # source of the monodromy matrix: "fmu" or "linear flow"
    _exact: Propagation | None = field(default=None, repr=False, compare=False)

    @property
    def exact(self) -> Propagation:
        """The exact mode-wise linear solution over the orbit (LinearFlow), on first use."""
        if self._exact is None:
            self._exact = LinearFlow(self.params).propagate(self.z, self.periods * self.params.period)
        return self._exact

    @property
    def events(self) -> list:
        """Switches over the p periods (exact flow)."""
        return self.exact.events

    @property
    def pattern(self) -> list:
        """Per module, e.g. "B->F@0.149 F->B@0.827" (exact flow)."""
        return pattern(self.events, self.params.period, self.periods)

    @property
    def grazing_detail(self) -> list:
        """Grazing switches with their times, and indicators touching zero without a
        switch (near-grazing), from the exact flow."""
        return _grazing_labels(self.exact, self.params.period)

    @property
    def stable(self) -> bool:
        """Asymptotically stable: a converged orbit (the multipliers of a point Newton did
        not bring to a fixed point say nothing about an orbit) with every multiplier inside
        the unit circle by more than round-off (a multiplier 1 is neutral, e.g. k = 0 with
        all modules sliding forward frictionless: a family of orbits with any V), and no
        grazing switch."""
        return bool(self.converged and len(self.multipliers)
                    and np.abs(self.multipliers).max() < 1.0 - NEUTRAL and not self.grazing)

    @property
    def V_s(self) -> float:
        return self.V

    def to_dict(self, detail: bool = True) -> dict:
        """detail: with the switching pattern and the labelled grazing of the exact flow
        (a LinearFlow propagation, about a millisecond); without, only what the FMU gave."""
        d = {"V": self.V, "periods": self.periods, "converged": self.converged,
             "residual": self.residual, "iterations": self.iterations,
             "z": [float(x) for x in self.z], "modes": list(self.modes),
             "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
             "max_abs_multiplier": float(np.abs(self.multipliers).max()) if len(self.multipliers) else None,
             "stable": self.stable, "switches": list(self.switches),
             "stuck_fraction": list(self.stuck_fraction),
             "stuck_at_sampling": list(self.stuck_at_sampling),
             "grazing": self.grazing, "evaluations": self.evaluations, "start": self.start,
             "message": self.message, "jacobian": self.jacobian,
             "params": {"eps": self.params.eps, "beta": self.params.beta, "Omega": self.params.Omega,
                        "k": self.params.k, "phi": list(self.params.phi)}}
        if detail:
            d["pattern"] = self.pattern
            d["grazing_detail"] = self.grazing_detail
        return d


def _grazing_labels(prop: Propagation, T: float) -> list:
    out = [{"t_over_T": ev.t / T, "modules": [m + 1 for m in ev.modules],
            "kind": "switch", "rate": list(ev.rate)} for ev in prop.events if ev.grazing]
    out += [{"t_over_T": t / T, "indicator": int(m), "kind": "near", "min_h": h}
            for t, m, h in prop.near_grazing]
    return out


def initial_modes(params: Dimensionless, z) -> tuple:
    """The FMU's rule for the modes at t = 0: the sign of v_i, and the rest rule on
    F_i(0) (springs and drive D sin phi_i) when v_i = 0 (LinearFlow.initial_modes)."""
    eps, k = params.eps, params.k
    D = eps * params.beta * params.Omega ** 2
    eta = [0.0, float(z[0]), float(z[1]), 0.0]
    modes = []
    for i in range(N_MODULES):
        v = float(z[2 + i])
        if v != 0.0:
            modes.append(1 if v > 0 else -1)
            continue
        F = eta[i + 1] - eta[i] + D * math.sin(params.phi[i])
        modes.append(1 if F > eps * k else -1 if F < -eps else 0)
    return tuple(modes)


def averaging_guess(params: Dimensionless):
    """z at t = 0 from the stable averaging solution of largest V (SPEC section 5), or None."""
    # the coarse start grid: a guess needs the attracting root, not every root
    res = solve(params.eps, params.beta, params.Omega, params.k, params.phi, grid=_COARSE)
    stable = res.stable_solutions()
    if res.diverged or not stable:
        return None
    s = max(stable, key=lambda s: s.V)
    e1, e2 = eta_from_averaging(s, res.params, 0.0)
    C, _ = velocity_coefficients(s.a, s.theta, params.eps, params.beta, params.Omega, params.phi)
    return np.array([float(e1), float(e2), *(s.V + np.asarray(C, float))])


def _evaluation_tolerance(pmap: StroboscopicMap, nr: float, loose: float | None) -> float | None:
    """The FMU's tolerance for the evaluation at the next Newton iterate (None: the map's).

    Inexact Newton: an evaluation far from the fixed point need only be accurate to a
    small share of the residual expected there, about |r|^2 by quadratic convergence;
    the map's error is at most about 4 times the FMU's tolerance (measured from 1e-8 to 1e-4), so
    FORCING |r|^2, between the map's tolerance and `loose`, keeps it below a few per
    cent of that residual.  Only evaluations at the map's own tolerance end Newton."""
    if loose is None or not loose > pmap.tolerance:
        return None
    t = FORCING * nr * nr
    return min(t, loose) if t > pmap.tolerance else None


def _newton(pmap: StroboscopicMap, flow, z, tol, max_iter, J0=None, first: MapValue | None = None,
            loose: float | None = None):
    """Newton on the sliding coordinates with FMU residuals and exact Jacobians.

    With the FMU's sensitivities every evaluation of the map brings the exact Jacobian at
    its point: a true Newton step per FMU run.  Without them (an FMU lacking the
    parameter, or pmap.sensitivities off) the Jacobian comes from `flow()` (a LinearFlow,
    made on first use), exact when convergence is slow, Broyden's update in between
    (J0: a Jacobian to start with).

    first: the map's value at z, if already known.
    loose: the loosest FMU tolerance for evaluations far from the fixed point
    (`_evaluation_tolerance`; None: every evaluation at the map's tolerance).
    Returns (z, map value at z, a Jacobian J, the z where J was computed, iterations, ok)."""
    z = np.array(z, float)
    val = first if first is not None else pmap(z)
    r = val.z - z
    nr = np.abs(r).max()
    J, J_at = None, None
    last_ratio = 0.0
    step = None
    A = None if J0 is None else np.asarray(J0, float) - _EYE
    for it in range(1, max_iter + 1):
        if nr <= tol and val.tolerance is not None:
            # small enough to end, but measured at a loose tolerance: measure again
            val = pmap(z)
            r = val.z - z
            nr = np.abs(r).max()
        # v_i of a module that the map leaves stuck: no coordinate, fixed at 0
        fixed = [2 + i for i, m in enumerate(val.modes) if m == 0]
        if val.J is not None:
            J, J_at = val.J, z
        if nr <= tol and all(z[j] == 0.0 for j in fixed):
            return z, val, J, J_at, it - 1, True
        if val.J is not None:
            A = val.J - _EYE
        elif (J is None and A is None) or last_ratio > RECOMPUTE_J:
            # the exact Jacobian; in between, Broyden's update keeps convergence superlinear
            J, J_at = flow().propagate(z, pmap.duration).J, z
            A = J - _EYE
        elif step is not None:
            s, y = step
            A = A + np.outer(y - A @ s, s) / (s @ s)
        if fixed:
            free = [j for j in range(N_Z) if j not in fixed]
            dz = np.zeros(N_Z)
            dz[fixed] = -z[fixed]
            rhs = -r[free] - A[np.ix_(free, fixed)] @ dz[fixed]
            Af = A[np.ix_(free, free)]
        else:
            free, dz, rhs, Af = slice(None), np.empty(N_Z), -r, A
        try:
            dz[free] = np.linalg.solve(Af, rhs)
        except np.linalg.LinAlgError:
            dz[free] = np.linalg.lstsq(Af, rhs, rcond=None)[0]
        lam, accepted = 1.0, False
        tolerance = _evaluation_tolerance(pmap, nr, loose)
        for _ in range(6):                   # backtracking on the FMU residual
            zn = z + lam * dz
            zn[fixed] = 0.0
            vn = pmap(zn, tolerance)
            rn = vn.z - zn
            nrn = np.abs(rn).max()
            if nrn < nr or nrn <= tol:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            return z, val, J, J_at, it, False
        last_ratio = nrn / nr if nr > 0 else 0.0
        step = (zn - z, rn - r)
        z, val, r, nr = zn, vn, rn, nrn
    if val.J is not None:
        J, J_at = val.J, z
    ok = nr <= tol and val.tolerance is None and all(z[2 + i] == 0.0 for i, m in enumerate(val.modes) if m == 0)
    return z, val, J, J_at, max_iter, ok


def shoot(params: Dimensionless, z0=None, periods: int = 1, tol: float = 1e-9, max_iter: int = 15,
          tolerance: float = 1e-10, settle_starts=(12.0, "averaging", 300.0, 1500.0), fmu=None,
          flow: LinearFlow | None = None, stable_only: bool = False, J0=None,
          sensitivities: bool = True, loose_tolerance: float | None = LOOSE_TOLERANCE) -> PeriodicOrbit:
    """Periodic steady state of period `periods` T by Newton on the FMU's stroboscopic map.

    Starts from z0 if given, then from each of `settle_starts` in turn: the state after
    settling from rest for that many time units, or "averaging" (the averaging
    solution's state).  Two periods from rest are enough for Newton on every point of
    the lines of Figs. 2 and 5 (measured: 5.3 FMU runs a point on 48 points of them; five
    periods need as many, and the averaging start costs more than it saves).  The
    settling run goes on into the first evaluation of the map (`settle_and_map`).  Converged when max |P^p(z) - z| <= tol (the FMU at
    `tolerance`).
    stable_only: an orbit with a Floquet multiplier outside the unit circle does not end
    the search (the attractor is wanted, as a settling run would find it).
    sensitivities: the Jacobians, and the monodromy matrix at the solution, from the FMU's
    solver (each map evaluation brings its own); False, or an FMU without them: from
    `flow` (LinearFlow), with Broyden updates started from J0 (continuation passes its
    neighbour's monodromy matrix; J0 is not needed with the FMU's sensitivities).
    loose_tolerance: the settling start and the Newton evaluations far from the orbit run
    the FMU at a looser tolerance, up to this (`_evaluation_tolerance`); the orbit itself
    is converged, and its V_s, multipliers and residual are measured, at `tolerance`.
    None: every run at `tolerance`.

    A module that the map leaves stuck at the sampling instant has v_i = 0 there for every
    nearby start, so its v_i is no coordinate of the map: Newton fixes it at 0 and solves
    for the remaining (sliding) coordinates; its zero Floquet multiplier is reported."""
    if not isinstance(params, Dimensionless):
        raise TypeError("shoot takes Dimensionless parameters")
    pmap = StroboscopicMap(params, periods, tolerance, fmu, sensitivities=sensitivities)
    flows = [flow]
    # a start from rest is far from the orbit: its run needs no more accuracy than Newton's first step
    settle_tolerance = max(loose_tolerance, tolerance) if loose_tolerance else None

    def get_flow() -> LinearFlow:
        if flows[0] is None:
            flows[0] = LinearFlow(params)
        return flows[0]

    tries = []     # (label, start): start() -> z, or (z, the map's value at z)
    if z0 is not None:
        tries.append(("given", lambda: np.asarray(z0, float)))
    for t in settle_starts:
        if t == "averaging":
            tries.append(("averaging", lambda: averaging_guess(params)))
        else:
            tries.append((f"settled t={t:g}", lambda t=t: pmap.settle_and_map(t, settle_tolerance)))

    def exact_J(z, J, J_at):
        """The monodromy matrix at z: the FMU's (it is at z), else LinearFlow's."""
        if J is not None and J_at is not None and (pmap.sensitivities or np.abs(J_at - z).max() <= REUSE_J):
            return J
        return get_flow().propagate(z, pmap.duration).J

    out, checked = None, None
    total_it = 0
    for label, make in tries:
        z_start, first = make(), None
        if z_start is None:
            continue
        if isinstance(z_start, tuple):
            z_start, first = z_start
        try:
            z, val, J, J_at, it, ok = _newton(pmap, get_flow, z_start, tol, max_iter,
                                              J0 if label == "given" else None, first, loose_tolerance)
        except RuntimeError:
            continue
        total_it += it
        out = (label, z, val, J, J_at, ok)
        if ok and stable_only:
            J, J_at = exact_J(z, J, J_at), z.copy()
            out = (label, z, val, J, J_at, ok)
            checked = (J, np.linalg.eigvals(J))
            if np.abs(checked[1]).max() >= 1.0 - NEUTRAL or val.grazing:
                continue
        if ok:
            break
    if out is None:
        raise RuntimeError("no start for Newton")
    label, z, val, J, J_at, ok = out
    if checked is not None and J is checked[0]:
        mult = checked[1]
    else:
        J = exact_J(z, J, J_at)
        mult = np.linalg.eigvals(J)
    T_orbit = pmap.duration
    mult = mult[np.argsort(-np.abs(mult))]
    exact = None
    if pmap.sensitivities:
        grazing = [{"kind": "switch", "count": int(val.grazing), "source": "FMU"}] if val.grazing else []
    else:
        exact = get_flow().propagate(z, pmap.duration)
        grazing = _grazing_labels(exact, params.period)
    modes0 = initial_modes(params, z)
    msg = "converged" if ok else "Newton did not converge"
    return PeriodicOrbit(
        params=params, z=z, modes=modes0, periods=pmap.periods, V=val.drift / T_orbit,
        converged=bool(ok), residual=float(np.abs(val.z - z).max()), iterations=total_it,
        multipliers=mult, monodromy=J, switches=val.switches,
        stuck_fraction=tuple(s / T_orbit for s in val.stuck_time),
        stuck_at_sampling=tuple(i + 1 for i in range(N_MODULES) if modes0[i] == 0),
        grazing=grazing, evaluations=pmap.evaluations, start=label, message=msg,
        jacobian="fmu" if pmap.sensitivities else "linear flow", _exact=exact)


def smallest_period(orbit: PeriodicOrbit, tolerance: float = 1e-10, fmu=None) -> PeriodicOrbit:
    """The orbit shot again with the smallest period q T, q a divisor of its p, whose
    Newton from orbit.z converges to a stable orbit at orbit.z (else the orbit itself).

    A fixed point of P is one of P^p too: when Newton fails for p = 1 from its starts but
    converges for p = 2, the orbit found is (in this model always, see
    dynamics.period_search) the period-1 orbit, and its period is T, not 2 T."""
    p, z = orbit.periods, orbit.z
    near = 1e-6 * max(1.0, float(np.abs(z).max()))
    for q in range(1, p):
        if p % q:
            continue
        try:
            o = shoot(orbit.params, z0=z, periods=q, tolerance=tolerance, fmu=fmu, settle_starts=(),
                      stable_only=True)
        except (RuntimeError, np.linalg.LinAlgError):
            continue
        if o.converged and o.stable and np.abs(o.z - z).max() <= near:
            o.evaluations += orbit.evaluations
            o.start = f"{orbit.start}, shot with period {p}T"
            return o
    return orbit


def steady_state_shooting(params, t_settle: float = 1500.0, periods: int = 20,
                          tolerance: float = 1e-8, converge_rtol: float = 1e-3,
                          converge_atol: float = 1e-5, fmu=None, max_multiplicity: int = 4,
                          detail: bool = False):
    """simulation.SteadyState of the stable periodic orbit of the smallest period pT,
    p = 1, 2, ..., max_multiplicity (each tried only if the lower ones gave no stable one;
    an orbit found with p > 1 is reported with its own smallest period, `smallest_period`).

    The FMU runs at the settling run's tolerance (over one period its error in V_s is
    about 1e-8 at the default 1e-8; tests hold it to 1e-6 of long settling).  When no
    stable orbit is found, the settling measurement (t_settle, periods) is returned
    with method "settling" and a message saying that shooting failed.
    detail: the orbit's summary also carries its switching pattern (PeriodicOrbit.to_dict)."""
    nondim = params if isinstance(params, Dimensionless) else params.to_dimensionless()
    unit = None
    if isinstance(params, Dimensional):
        unit = params.length_scale() / params.time_scale
    why = []
    for p in range(1, max_multiplicity + 1):
        try:
            orbit = shoot(nondim, periods=p, tolerance=tolerance, fmu=fmu, stable_only=True)
        except (RuntimeError, np.linalg.LinAlgError) as e:
            why.append(f"period {p}T: {e}")
            continue
        if orbit.converged and orbit.stable:
            orbit = smallest_period(orbit, tolerance=tolerance, fmu=fmu)
            T = orbit.periods * nondim.period
            return SteadyState(
                V=orbit.V, stuck_fraction=orbit.stuck_fraction, switches=int(sum(orbit.switches)),
                switches_per_module=tuple(orbit.switches), converged=True, V_halves=(orbit.V, orbit.V),
                t0=0.0, t1=T, V_mps=orbit.V * unit if unit else None, method="shooting",
                message=f"periodic orbit of period {orbit.periods}T (start: {orbit.start}, "
                        f"{orbit.evaluations} FMU runs, residual {orbit.residual:.1e})",
                orbit=orbit.to_dict(detail=detail))
        why.append(f"period {p}T: " + ("unstable orbit" if orbit.converged else
                                       f"Newton did not converge (residual {orbit.residual:.1e})"))
    res = steady_state(params, t_settle=t_settle, periods=periods, tolerance=tolerance,
                       converge_rtol=converge_rtol, converge_atol=converge_atol, fmu=fmu)
    res.message = "shooting failed (" + "; ".join(why) + "): settled instead"
    return res
