"""Negative cases (issue 12, item 3): a window that is not yet steady is reported as
such, and the averaging window is where it is documented to be."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vibrodrive.parameters import Dimensionless, ParameterError
from vibrodrive.solvers.reference import steady_state_reference
from vibrodrive.fmu.simulation import averaging_window, sample, steady_state

OPTIMAL = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))  # slow first-mode transient (~1000 time units)
STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))


# ── convergence ─────────────────────────────────────────────────────────────
@pytest.mark.parametrize("t_settle", [0.0, 100.0, 600.0])
def test_settling_too_short_is_not_converged(fmu, t_settle):
    # measured |V_first - V_second| = 0.105, 0.055, 9.0e-4 against the criterion
    # 1e-3 |V| + 1e-5 = 1.9e-4 .. 4.6e-4: the transient is still visible
    s = steady_state(OPTIMAL, t_settle=t_settle, fmu=fmu)
    assert not s.converged
    assert abs(s.V_halves[0] - s.V_halves[1]) > 1e-3 * abs(s.V) + 1e-5
    assert s.V < 0.449  # still climbing towards the steady 0.4491


def test_settled_window_is_converged(fmu):
    # at 1500 the halves agree (4.3e-7) but V after 750 is still 1.1e-3 lower: not converged
    assert not steady_state(OPTIMAL, t_settle=1500.0, fmu=fmu).converged
    s = steady_state(OPTIMAL, t_settle=3000.0, fmu=fmu)
    assert s.converged
    assert abs(s.V_halves[0] - s.V_halves[1]) < 1e-5 and abs(s.V_early - s.V) < 1e-5


def test_stick_slip_from_rest_is_not_converged(fmu):
    # the first periods from rest differ (measured 3.2e-3 between halves); at t = 50 the
    # halves agree but V after t = 25 is 5e-3 off; by t = 100 both agree
    assert not steady_state(STICK_SLIP, t_settle=0.0, fmu=fmu).converged
    assert not steady_state(STICK_SLIP, t_settle=50.0, fmu=fmu).converged
    assert steady_state(STICK_SLIP, t_settle=100.0, fmu=fmu).converged


def test_convergence_tolerances_are_the_ones_passed(fmu):
    # at t = 600 the halves differ by 9.0e-4 with V = 0.4474, and V after t = 300 is
    # 0.4235 (2.4e-2 lower): the earlier window decides
    assert not steady_state(OPTIMAL, t_settle=600.0, fmu=fmu).converged
    assert steady_state(OPTIMAL, t_settle=600.0, converge_rtol=6e-2, fmu=fmu).converged
    assert steady_state(OPTIMAL, t_settle=600.0, converge_atol=3e-2, fmu=fmu).converged
    assert not steady_state(OPTIMAL, t_settle=600.0, converge_rtol=1e-3, converge_atol=2e-2, fmu=fmu).converged


def test_reference_solver_also_reports_the_transient():
    r = steady_state_reference(OPTIMAL.eps, OPTIMAL.beta, OPTIMAL.Omega, OPTIMAL.k, OPTIMAL.phi,
                               t_settle=100.0, periods=10)
    assert not r["converged"]


def test_cli_says_not_converged(capsys):
    from vibrodrive.cli import main
    rc = main(["steady", "--k", "0.25", "--phi", "0", "0", "3.1", "--t-settle", "100"])
    out = capsys.readouterr().out
    assert rc == 0 and "converged: NO" in out


# ── the averaging window ────────────────────────────────────────────────────
@pytest.mark.parametrize("period,t_settle,periods,n0", [
    (2 * math.pi / 1.1, 1500.0, 20, 263),   # 1500 / 5.712 = 262.6 -> starts at period 263
    (2 * math.pi / 1.1, 0.0, 20, 0),
    (2.0, 10.0, 4, 5),                      # t_settle on a whole period: starts there
    (2.0, 10.5, 7, 6),                      # odd count: the first half is the shorter
    (0.5, 1.0 + 1e-13, 2, 2),               # rounding of t_settle / period does not add a period
])
def test_averaging_window_start_middle_end(period, t_settle, periods, n0):
    t0, tm, t1 = averaging_window(period, t_settle, periods)
    assert t0 == n0 * period and t0 >= t_settle - 1e-9
    assert tm == (n0 + periods // 2) * period
    assert t1 == (n0 + periods) * period


@pytest.mark.parametrize("t_settle,periods", [(-1.0, 20), (math.nan, 20), (math.inf, 20),
                                              (100.0, 1), (100.0, 0), (100.0, 2.5)])
def test_averaging_window_rejects_bad_arguments(t_settle, periods):
    with pytest.raises(ParameterError):
        averaging_window(1.0, t_settle, periods)


def test_steady_state_reports_its_window_and_measures_on_it(fmu):
    """V_s, halves and stuck fractions recomputed from X and time_stuck sampled at the
    documented window times by an independent run."""
    s = steady_state(STICK_SLIP, t_settle=100.0, periods=6, fmu=fmu)
    T = STICK_SLIP.period
    n0 = math.ceil(100.0 / T)
    assert (s.t0, s.t1) == (n0 * T, (n0 + 6) * T)
    names = ["X"] + [f"module[{i}].time_stuck" for i in (1, 2, 3)] + [f"module[{i}].switches" for i in (1, 2, 3)]
    f = sample(STICK_SLIP, [n0 * T, (n0 + 3) * T, (n0 + 6) * T], outputs=names, fmu=fmu)
    X = f["X"].to_numpy()
    assert s.V == pytest.approx((X[2] - X[0]) / (6 * T), rel=1e-12)
    assert s.V_halves == pytest.approx(((X[1] - X[0]) / (3 * T), (X[2] - X[1]) / (3 * T)), rel=1e-12)
    stuck = [(f[f"module[{i}].time_stuck"].iloc[2] - f[f"module[{i}].time_stuck"].iloc[0]) / (6 * T) for i in (1, 2, 3)]
    assert s.stuck_fraction == pytest.approx(stuck, abs=1e-12)
    sw = [int(f[f"module[{i}].switches"].iloc[2] - f[f"module[{i}].switches"].iloc[0]) for i in (1, 2, 3)]
    assert list(s.switches_per_module) == sw and s.switches == sum(sw)
    # a window one period later is a different measurement
    later = steady_state(STICK_SLIP, t_settle=n0 * T + 0.5 * T, periods=6, fmu=fmu)
    assert later.t0 == pytest.approx((n0 + 1) * T, rel=1e-15)


def test_dimensional_window_in_dimensionless_time(fmu):
    from vibrodrive.parameters import Dimensional
    d = Dimensional(f_plus=0.3, phi0=(0.0, 0.0, 3.0))           # k = 0.75
    s = steady_state(d, t_settle=100.0, periods=4, fmu=fmu)
    nd = d.to_dimensionless()
    t0, _, t1 = averaging_window(nd.period, 100.0, 4)
    assert (s.t0, s.t1) == pytest.approx((t0, t1), rel=1e-12)
    u = steady_state(nd, t_settle=100.0, periods=4, fmu=fmu)
    assert s.V == pytest.approx(u.V, rel=1e-6)
    assert s.V_mps == pytest.approx(u.V * d.length_scale() / d.time_scale, rel=1e-6)
    assert s.stuck_fraction == pytest.approx(u.stuck_fraction, abs=1e-6)
    assert u.V_mps is None and "V_mps" not in u.to_dict()
    assert np.isclose(s.to_dict()["V_mps"], s.V_mps)
