"""Checks of the event-driven reference solver against the paper and a closed-form case."""
import math
import os
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

try:
    from vibrodrive.solvers.reference import PAPER, simulate_reference, steady_state_reference, stuck_time
except ImportError:  # running from a checkout without the package installed
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "pytools"))
    from vibrodrive.solvers.reference import PAPER, simulate_reference, steady_state_reference, stuck_time

EPS, BETA, OMEGA = PAPER["eps"], PAPER["beta"], PAPER["Omega"]
T = 2 * math.pi / OMEGA


def steady(k, phi, t_settle, periods=10):
    return steady_state_reference(EPS, BETA, OMEGA, k, phi, t_settle=t_settle, periods=periods)


def test_paper_parameters():
    # (48)-(50) with g = 10 and L from (25): the paper quotes 0.0213, 5.77, 1.1
    assert EPS == pytest.approx(0.02127, abs=1e-5)
    assert BETA == pytest.approx(5.76923, abs=1e-5)
    assert OMEGA == pytest.approx(1.1, abs=1e-12)


def single_body(k, phase, t_end, eps=EPS, A=EPS * BETA * OMEGA**2, W=OMEGA):
    """One vibro-robot x'' = A sin(W t + phase) - eps r from rest, the automaton solved
    with the closed-form velocity and position of each mode; switching times by a fine
    scan plus brentq (independent of solve_ivp)."""
    F = lambda s: A * math.sin(W * s + phase)
    C = lambda s: A / W * math.cos(W * s + phase)       # minus the integral of F
    S = lambda s: A / W**2 * math.sin(W * s + phase)
    t, x = 0.0, 0.0
    mode = 1 if F(0) > eps * k else (-1 if F(0) < -eps else 0)
    while True:
        t0, x0, c = t, x, (eps * k if mode > 0 else -eps)
        if mode == 0:  # indicators that become positive when the module leaves rest
            gs = [lambda s: F(s) - eps * k, lambda s: -(F(s) + eps)]
        else:          # ... or when it comes back to rest (v0 == 0 after every switch)
            gs = [lambda s: -mode * (C(t0) - C(s) - c * (s - t0))]
        t_hit, s, h = None, t0 + 1e-9, 1e-3
        while t_hit is None and s < t_end:
            s1 = min(s + h, t_end)
            roots = [(brentq(g, s, s1, xtol=1e-15), j) for j, g in enumerate(gs)
                     if g(s) <= 0 < g(s1)]
            if roots:
                t_hit, which = min(roots)
            s = s1
        t = t_end if t_hit is None else t_hit
        if mode != 0:
            d = t - t0
            x = x0 + C(t0) * d - (S(t) - S(t0)) - c * d * d / 2
        if t_hit is None:
            return x
        if mode == 0:
            mode = 1 if which == 0 else -1
        elif (mode > 0 and F(t) < -eps) or (mode < 0 and F(t) > eps * k):
            mode = -mode
        else:
            mode = 0


@pytest.mark.parametrize("k,phase,beta", [(0.25, 0.0, BETA), (0.75, 1.3, BETA), (0.5, 4.0, BETA),
                                          (0.75, 0.5, 1.0), (0.25, 2.0, 1.2)])
def test_equal_phases_is_three_independent_single_bodies(k, phase, beta):
    # equal phases: springs never stretch, every module is the same one-body robot.
    # beta = 1.0, 1.2 make the excitation comparable to friction, so modules stick.
    t_end = 40.0
    r = simulate_reference(EPS, beta, OMEGA, k, (phase,) * 3, t_end, t_eval=[t_end])
    x = r.x[-1]
    assert np.ptp(x) < 1e-12
    assert x[0] == pytest.approx(single_body(k, phase, t_end, A=EPS * beta * OMEGA**2), abs=1e-8)
    if beta < 2:
        assert any(e[3] == 0 for e in r.events)
    # simultaneous switches: all three modules switch in the same event
    times = np.array([e[0] for e in r.events])
    assert len(times) % 3 == 0 and np.ptp(times.reshape(-1, 3), axis=1).max() == 0.0


def test_fig17_uncontrolled():
    res = steady(0.25, (0.0, 0.0, 0.0), t_settle=200.0)
    assert res["converged"]
    assert res["V"] == pytest.approx(0.107, abs=0.002)  # paper: 0.107


def test_fig17_optimal():
    res = steady(0.25, (0.0, 0.0, 3.1), t_settle=3000.0)  # slow first-mode transient: 1500 is not settled
    assert res["converged"]
    assert res["V"] == pytest.approx(0.45, abs=0.005)  # paper: 0.45
    assert max(res["stuck_fraction"]) == 0.0


def per_period_stuck(k, phi, t_settle, periods=6):
    t1 = t_settle + periods * T
    r = simulate_reference(EPS, BETA, OMEGA, k, phi, t1, t_eval=[t1])
    return np.array([stuck_time(r, t_settle + n * T, t_settle + (n + 1) * T) / T
                     for n in range(periods)])


def test_stick_mechanism_2_module_2_sticks_for_large_k():
    # Figs. 11/12, region C: k = 0.75, phi = (0, 0, 3), module 2 sticks in every period
    s = per_period_stuck(0.75, (0.0, 0.0, 3.0), t_settle=300.0)
    assert (s[:, 1] > 0.05).all()
    assert (s[:, [0, 2]] == 0).all()


def test_stick_mechanism_1_modules_1_and_3_stick():
    # Fig. 7: k = 0.75, phi = (2.95, 0, 3): modules 1 and 3 stick, module 2 does not
    s = per_period_stuck(0.75, (2.95, 0.0, 3.0), t_settle=300.0)
    assert (s[:, [0, 2]] > 0.05).all()
    assert (s[:, 1] == 0).all()


def test_no_stick_for_small_k():
    # Fig. 11: k = 0.25, phi = (0, 0, 3): no module sticks
    s = per_period_stuck(0.25, (0.0, 0.0, 3.0), t_settle=300.0)
    assert (s == 0).all()


def test_tolerance_independence_and_stuck_velocity_exact():
    kw = dict(t_eval=np.linspace(0, 150, 301))
    a = simulate_reference(EPS, BETA, OMEGA, 0.75, (2.95, 0, 3), 150.0, rtol=1e-9, atol=1e-11, **kw)
    b = simulate_reference(EPS, BETA, OMEGA, 0.75, (2.95, 0, 3), 150.0, **kw)
    assert np.abs(a.x - b.x).max() < 1e-6
    assert (b.v[b.modes == 0] == 0.0).all()      # stuck means v == 0 exactly
    assert (b.v * b.modes >= -1e-9).all()        # sliding velocity on its own side


def test_random_parameters_make_progress():
    # grazing and simultaneous switches must neither hang nor raise
    rng = np.random.default_rng(7)
    for n in range(8):
        phi = rng.uniform(0, 2 * math.pi, 3)
        if n % 4 == 0:
            phi[2] = phi[0]
        r = simulate_reference(EPS, BETA, OMEGA, rng.uniform(0.05, 1.0), phi, 60.0)
        assert r.times[-1] == pytest.approx(60.0)
