"""The shared rules (vibrodrive.rules) and that the layers apply the same ones."""
import math

import numpy as np
import pytest

from vibrodrive import Dimensionless
from vibrodrive.analysis.compare import compare_point
from vibrodrive.fmu import steady_state
from vibrodrive.rules import (STICK_MIN, averaging_window, correlation, phases_equal, phases_opposite, sticks,
                              window_velocity)
from vibrodrive.solvers.reference import steady_state_reference
from vibrodrive.sweep import grid, run_sweep
from vibrodrive.theory.averaging import solve


def test_correlation_of_flat_data_is_undefined():
    t = np.linspace(0, 10, 101)
    assert correlation(np.sin(t), 3 * np.sin(t)) == pytest.approx(1)
    assert correlation(np.sin(t), -np.sin(t)) == pytest.approx(-1)
    assert math.isnan(correlation(np.sin(t), np.zeros_like(t)))


def test_window_velocity_and_its_convergence_test():
    V, Va, Vb, ok = window_velocity((0.0, 1.0, 2.0), (0.0, 1.0, 2.0))
    assert (V, Va, Vb, ok) == (1.0, 1.0, 1.0, True)
    # halves 1.0 and 1.002: |difference| 2e-3 > 1e-3 * 1.001 + 1e-5
    assert not window_velocity((0.0, 1.0, 2.0), (0.0, 1.0, 2.002))[3]
    assert window_velocity((0.0, 1.0, 2.0), (0.0, 1.0, 2.0005))[3]


def test_thresholds():
    assert sticks(STICK_MIN * 1.01) and not sticks(STICK_MIN)
    assert phases_equal(3.0, 2.0) and not phases_equal(0.0, 3.0)       # |sin(0.5)| = 0.48 < 0.5
    assert phases_opposite(0.0, 3.0) and not phases_opposite(2.95, 3.0)


def test_every_layer_uses_the_same_window_and_nearest_solution(fmu, fmu_path):
    p = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))   # region C: module 2 sticks
    s = steady_state(p, t_settle=300.0, periods=6, fmu=fmu)
    assert (s.t0, s.t1) == pytest.approx(averaging_window(p.period, 300.0, 6)[::2])
    c = compare_point(p, t_settle=300.0, periods=6, fmu=fmu, samples_per_period=64)
    assert c["V_sim"] == pytest.approx(s.V, rel=1e-9) and c["converged"] == s.converged
    best = solve(p.eps, p.beta, p.Omega, p.k, p.phi).nearest_stable(s.V)
    assert c["V_avg"] == pytest.approx(best.V, rel=1e-9)
    row = run_sweep(grid({"k": 0.75, "phi30": 3.0, "t_settle": 300.0, "periods": 6.0}, {}), executor="serial",
                    quiet=True, fmu_path=fmu_path).iloc[0]
    assert row["V"] == pytest.approx(s.V, rel=1e-12) and row["V_averaging"] == pytest.approx(best.V, rel=1e-9)
    ref = steady_state_reference(p.eps, p.beta, p.Omega, p.k, p.phi, t_settle=300.0, periods=6)
    assert (ref["t0"], ref["t1"]) == pytest.approx((s.t0, s.t1))
    assert ref["V"] == pytest.approx(s.V, rel=1e-5) and ref["converged"] == s.converged


# ── boundaries and messages (mutmut survivors of the rules module, issue 12 item 4) ──
def test_convergence_bound_is_inclusive_for_halves_and_early_window():
    # exact binary numbers: halves 1.0 and 1.5 differ by 0.5 = atol, early V 1.75 is 0.5 off V = 1.25
    window, X = (0.0, 1.0, 2.0), (0.0, 1.0, 2.5)
    assert window_velocity(window, X, rtol=0.0, atol=0.5)[3]
    assert window_velocity(window, X, rtol=0.0, atol=0.5, early=((0.0, 1.0), (0.0, 1.75)))[3]
    assert not window_velocity(window, X, rtol=0.0, atol=0.5, early=((0.0, 1.0), (0.0, 1.875)))[3]
    assert not window_velocity(window, X, rtol=0.0, atol=0.25)[3]


def test_correlation_of_small_signals_is_defined():
    t = np.linspace(0, 10, 101)
    assert correlation(1e-4 * np.sin(t), 1e-4 * np.sin(t)) == pytest.approx(1)  # den = 5e-7


def test_phases_opposite_uses_the_difference():
    assert phases_opposite(1.0 + math.pi, 1.0)        # |cos((2 + pi)/2)| = 0.84 with the sum
    assert phases_opposite(1.0, 1.0 + math.pi) and not phases_opposite(1.0, 1.0)


@pytest.mark.parametrize("t_settle, periods, words", [(-1.0, 4, "t_settle must be finite and >= 0, got -1.0"),
                                                      (math.inf, 4, "t_settle must be finite"),
                                                      (10.0, 1, "periods must be an integer >= 2, got 1")])
def test_averaging_window_messages(t_settle, periods, words):
    from vibrodrive.parameters import ParameterError
    with pytest.raises(ParameterError, match=words):
        averaging_window(1.0, t_settle, periods)
