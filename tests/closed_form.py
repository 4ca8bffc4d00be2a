"""Closed-form motion of one module without springs (a test helper, not library code).

(M+m) v' = A sin(omega t + phi) - R, with R = F+ while sliding forward, -F- while
sliding backward, and the module held (v = 0) while stuck.  Between mode changes
v and x are elementary functions of t; the mode changes are roots of F - F+ and
F + F- (stuck) or of v (sliding), bracketed on a grid of step h and refined by
brentq to ~1e-15 s.  Nothing here is shared with the FMU, vibrodrive.solvers.reference or
the Modelica model, so any of them can be checked against it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


@dataclass
class SingleBody:
    segments: list            # (t_start, x, mode); v = 0 at every mode change
    t_end: float
    A: float
    omega: float
    phi: float
    Mt: float
    F_plus: float
    F_minus: float

    def _R(self, mode):
        return self.F_plus if mode == 1 else -self.F_minus

    def _C(self, t):          # minus the antiderivative of sin(omega t + phi), times A/omega
        return self.A / self.omega * math.cos(self.omega * t + self.phi)

    def _S(self, t):
        return self.A / self.omega**2 * math.sin(self.omega * t + self.phi)

    def velocity(self, t, seg):
        t0, _, mode = seg
        if mode == 0:
            return 0.0
        return (self._C(t0) - self._C(t) - self._R(mode) * (t - t0)) / self.Mt

    def position(self, t, seg):
        t0, x0, mode = seg
        if mode == 0:
            return x0
        d = t - t0
        return x0 + (self._C(t0) * d - (self._S(t) - self._S(t0)) - self._R(mode) * d * d / 2) / self.Mt

    def segment_at(self, t):
        starts = [s[0] for s in self.segments]
        return self.segments[int(np.searchsorted(starts, t, side="right")) - 1]

    def at(self, t):
        """(x, v, mode) at time t."""
        seg = self.segment_at(t)
        return self.position(t, seg), self.velocity(t, seg), seg[2]

    @property
    def switches(self) -> int:
        return len(self.segments) - 1

    def switches_until(self, t) -> int:
        return sum(1 for s in self.segments[1:] if s[0] <= t)

    def time_stuck(self, t) -> float:
        ends = [s[0] for s in self.segments[1:]] + [math.inf]
        return sum(max(0.0, min(e, t) - s[0]) for s, e in zip(self.segments, ends) if s[2] == 0)


def single_body(M=1.0, m=0.3, b=1.0, omega=11.0, phi=0.0, f_plus=0.1, f_minus=0.4, g=10.0,
                t_end=20.0, h=2e-4) -> SingleBody:
    """Motion from rest at t = 0 to t_end.  h must be below the shortest excursion of
    an indicator across zero (2.6e-3 s at the grazing amplitude of the tests)."""
    Mt = M + m
    body = SingleBody([], t_end, m * b * omega**2, omega, phi, Mt, Mt * f_plus * g, Mt * f_minus * g)
    F = lambda t: body.A * math.sin(omega * t + phi)  # noqa: E731

    def rest_mode(t):
        return 1 if F(t) > body.F_plus else (-1 if F(t) < -body.F_minus else 0)

    body.segments.append((0.0, 0.0, rest_mode(0.0)))
    while True:
        seg = body.segments[-1]
        t0, mode = seg[0], seg[2]
        if mode == 0:  # (indicator positive once crossed, mode entered)
            indicators = [(lambda t: F(t) - body.F_plus, 1), (lambda t: -(F(t) + body.F_minus), -1)]
        else:          # mode * v > 0 while sliding; at its root the rest rule decides
            indicators = [(lambda t, s=seg, md=mode: -md * body.velocity(t, s), None)]
        ta, hit = t0 + 1e-9, None
        while ta < t_end and hit is None:
            tb = min(ta + h, t_end)
            for ind, new_mode in indicators:
                if ind(ta) <= 0 < ind(tb):
                    r = brentq(ind, ta, tb, xtol=1e-15, rtol=1e-15)
                    if hit is None or r < hit[0]:
                        hit = (r, new_mode)
            ta = tb
        if hit is None:
            return body
        t_hit, new_mode = hit
        body.segments.append((t_hit, body.position(t_hit, seg),
                              rest_mode(t_hit) if new_mode is None else new_mode))
