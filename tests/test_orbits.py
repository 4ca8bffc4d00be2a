"""Periodic orbits by shooting (SPEC section 9): the exact mode-wise flow against the
FMU, the monodromy matrix against finite differences of the FMU's map, V_s against
long settling on the lines of Figs. 2 and 5, and the honest convergence flag."""
import json
import subprocess
import sys

import numpy as np
import pytest

from vibrodrive.dynamics.orbits import LinearFlow, StroboscopicMap, shoot, steady_state_shooting
from vibrodrive.parameters import Dimensionless
from vibrodrive.dynamics import steady_state
from differences import central_differences

PURE_SLIP = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))          # the paper's optimum
STUCK_AT_SAMPLING = Dimensionless(k=0.75, phi=(2.95, 0.0, 3.0))  # modules 1, 3 stick (B1)
# sample points of the lines of Fig. 2 (k = 0.25) and Fig. 5 (k = 0.75): phi20 = 0, phi30 = 3
LINE_POINTS = [(0.25, 0.0), (0.25, 1.5), (0.25, 3.0), (0.25, 4.5),
               (0.75, 0.0), (0.75, 2.95), (0.75, 5.0)]


def settled_state(fmu, params, t):
    return StroboscopicMap(params, fmu=fmu).from_rest(t)


@pytest.mark.parametrize("params", [PURE_SLIP, STUCK_AT_SAMPLING, Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))])
def test_exact_flow_matches_the_fmu_over_one_period(fmu, params):
    z = settled_state(fmu, params, 200.0)
    pmap = StroboscopicMap(params, fmu=fmu)
    fm = pmap(z)
    py = LinearFlow(params).propagate(z, params.period)
    assert np.abs(py.z - fm.z).max() < 1e-8
    assert py.modes == fm.modes
    assert py.X == pytest.approx(fm.drift, abs=1e-8)
    assert np.allclose(py.stuck_time, fm.stuck_time, atol=1e-8)
    assert [sum(m == i for ev in py.events for m in ev.modules) for i in range(3)] == list(fm.switches)


@pytest.mark.parametrize("params", [PURE_SLIP, STUCK_AT_SAMPLING])
def test_monodromy_matches_finite_differences_of_the_fmu_map(fmu, params):
    orbit = shoot(params, fmu=fmu)
    pmap = StroboscopicMap(params, fmu=fmu)
    J = central_differences(lambda z: pmap(z).z, orbit.z, 1e-6)
    assert np.abs(J - orbit.monodromy).max() < 1e-4 * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("k, phi10", LINE_POINTS)
def test_shooting_agrees_with_long_settling_on_the_lines_of_figs_2_and_5(fmu, k, phi10):
    params = Dimensionless(k=k, phi=(phi10, 0.0, 3.0))
    orbit = shoot(params, fmu=fmu, stable_only=True)
    settled = steady_state(params, t_settle=6000.0, fmu=fmu)
    assert orbit.converged and orbit.stable and orbit.residual <= 1e-9
    assert abs(orbit.V - settled.V) < 1e-6
    assert np.allclose(orbit.stuck_fraction, settled.stuck_fraction, atol=1e-5)


def test_a_module_stuck_at_sampling_gives_a_zero_multiplier(fmu):
    orbit = shoot(STUCK_AT_SAMPLING, fmu=fmu)
    assert orbit.converged and orbit.stuck_at_sampling == (1,)
    assert orbit.z[2] == 0.0                          # v_1 = 0 exactly, not a coordinate
    assert np.abs(orbit.monodromy[2]).max() == 0.0    # nothing reaches v_1 at the end
    assert np.abs(orbit.multipliers).min() < 1e-12
    assert orbit.stable
    assert orbit.stuck_fraction[0] > 0.4 and orbit.stuck_fraction[1] == 0.0


def test_switching_pattern_of_the_optimum(fmu):
    """Modules 1 and 3 reverse twice a period, module 2 only slides forward."""
    orbit = shoot(PURE_SLIP, fmu=fmu)
    assert orbit.pattern[1] == "-"
    for i in (0, 2):
        assert len(orbit.pattern[i].split()) == 2
    assert orbit.switches == (2, 0, 2)
    assert orbit.modes == (-1, 1, 1)
    assert 0.9 < np.abs(orbit.multipliers).max() < 1.0


def test_saltation_matrices_and_grazing_label():
    flow = LinearFlow(PURE_SLIP)
    eps, k = PURE_SLIP.eps, PURE_SLIP.k
    md = flow._mode_data((1, 1, 1))

    def state_with_F1(F1):
        # eta_1 chosen so that F_1 = eta_1 + drive(t = 0) takes the value F1
        Y = flow.augment(np.zeros(5), 0.0)
        Y[0] = F1 - flow.Frow[0] @ Y
        Y[3] = Y[4] = 0.3
        return Y

    # forward module 1 arrives at rest under F_1 < -eps: direct reversal, S = a+/a-
    modes, S, ev = flow._switch(state_with_F1(-2 * eps), md, (1, 1, 1), 0.0, forced=0)
    assert modes[0] == -1 and ev.modules == (0,)
    assert S[2, 2] == pytest.approx((-2 * eps + eps) / (-2 * eps - k * eps))
    # ... under -eps <= F_1 <= eps k: it sticks, and v_1's perturbations die
    modes, S, ev = flow._switch(state_with_F1(0.0), md, (1, 1, 1), 0.0, forced=0)
    assert modes[0] == 0 and S[2, 2] == 0.0 and not ev.grazing
    # ... with zero deceleration (F_1 = eps k): grazing, labelled, nothing divided by 0
    modes, S, ev = flow._switch(state_with_F1(eps * k), md, (1, 1, 1), 0.0, forced=0)
    assert ev.grazing and np.isfinite(S).all()


def test_steady_state_method_shooting(fmu):
    shot = steady_state(PURE_SLIP, method="shooting", fmu=fmu)
    assert shot.method == "shooting" and shot.converged
    assert shot.orbit["periods"] == 1 and shot.orbit["stable"]
    long = steady_state(PURE_SLIP, t_settle=6000.0, fmu=fmu)
    assert abs(shot.V - long.V) < 1e-6
    with pytest.raises(ValueError):
        steady_state(PURE_SLIP, method="newton", fmu=fmu)


def test_shooting_falls_back_to_settling_and_says_so(fmu):
    # at the primary resonance there is no periodic orbit: the amplitude grows without bound
    params = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0), Omega=1.0)
    res = steady_state_shooting(params, t_settle=300.0, fmu=fmu, max_multiplicity=1)
    assert res.method == "settling" and res.orbit is None
    assert res.message.startswith("shooting failed")


def test_settling_convergence_compares_windows_far_apart(fmu):
    """At the optimum the window halves agree after 1500 time units while V still
    moves by 5e-4 between t = 750 and 1500; after 3000 it has settled."""
    r1500 = steady_state(PURE_SLIP, t_settle=1500.0, fmu=fmu)
    assert abs(r1500.V_halves[0] - r1500.V_halves[1]) < 1e-5   # the old test passed
    assert abs(r1500.V - r1500.V_early) > 1e-3 * r1500.V and not r1500.converged
    r3000 = steady_state(PURE_SLIP, t_settle=3000.0, fmu=fmu)
    assert r3000.converged and abs(r3000.V - r3000.V_early) < 1e-5


def test_cli_steady_method_shooting_json(fmu_path):
    out = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "steady", "--k", "0.75", "--phi", "2.95", "0", "3",
                          "--method", "shooting", "--json", "--fmu", str(fmu_path)],
                         capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    assert d["method"] == "shooting" and d["orbit"]["stuck_at_sampling"] == [1]
    assert d["V"] == pytest.approx(0.0042103, abs=1e-6)


def test_shooting_with_dimensional_parameters_reports_m_per_s(fmu):
    from vibrodrive.parameters import Dimensional
    dim = Dimensional(f_plus=0.3)
    shot = steady_state(dim, method="shooting", fmu=fmu)
    settled = steady_state(dim, t_settle=3000.0, fmu=fmu)
    assert shot.method == "shooting" and shot.V_mps is not None
    assert shot.V == pytest.approx(settled.V, abs=1e-6)
    assert shot.V_mps == pytest.approx(settled.V_mps, rel=1e-5)


def test_evaluation_tolerance_schedule(fmu):
    from vibrodrive.dynamics.orbits import FORCING, _evaluation_tolerance
    pmap = StroboscopicMap(PURE_SLIP, tolerance=1e-8, fmu=fmu)
    assert _evaluation_tolerance(pmap, 0.3, None) is None            # off
    assert _evaluation_tolerance(pmap, 0.3, 1e-9) is None            # not looser than the map's
    assert _evaluation_tolerance(pmap, 0.3, 1e-5) == 1e-5            # far: capped at the loosest
    assert _evaluation_tolerance(pmap, 1e-2, 1e-5) == pytest.approx(FORCING * 1e-4)
    assert _evaluation_tolerance(pmap, 1e-4, 1e-5) is None           # near: the map's own


def test_loose_evaluations_far_from_the_orbit_leave_it_unchanged(fmu):
    """Inexact Newton (loose FMU tolerance far from the orbit) ends on the same orbit as
    Newton at the map's tolerance throughout, and what it reports is measured there."""
    for params in (PURE_SLIP, Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))):
        exact = shoot(params, tolerance=1e-8, fmu=fmu, loose_tolerance=None)
        inexact = shoot(params, tolerance=1e-8, fmu=fmu, loose_tolerance=1e-5)
        assert exact.converged and inexact.converged
        assert abs(inexact.V - exact.V) < 1e-8
        assert np.abs(inexact.z - exact.z).max() < 1e-6
        again = StroboscopicMap(params, tolerance=1e-8, fmu=fmu)(inexact.z)   # at the map's tolerance
        assert np.abs(again.z - inexact.z).max() == pytest.approx(inexact.residual, rel=1e-9, abs=1e-15)
        assert again.drift / params.period == inexact.V
        assert np.array_equal(again.J, inexact.monodromy)


def test_newton_does_not_end_on_a_loose_evaluation(fmu):
    """A residual below tol measured at a loose tolerance is measured again at the map's."""
    from vibrodrive.dynamics.orbits import _newton
    orbit = shoot(PURE_SLIP, tolerance=1e-8, fmu=fmu)
    pmap = StroboscopicMap(PURE_SLIP, tolerance=1e-8, fmu=fmu)
    first = pmap(orbit.z, 1e-5)
    assert first.tolerance == 1e-5 and np.abs(first.z - orbit.z).max() < 1e-3
    z, val, J, J_at, it, ok = _newton(pmap, None, orbit.z, 1e-3, 5, first=first, loose=1e-5)
    assert ok and it == 0 and val.tolerance is None
    assert pmap.evaluations == 2
    assert np.array_equal(val.z, pmap(orbit.z).z)


def test_an_orbit_newton_did_not_converge_is_not_called_stable(fmu):
    """Stopped after one Newton step from the settling start, the point is no orbit: its
    multipliers (inside the circle there) must not make it 'stable'."""
    orbit = shoot(PURE_SLIP, fmu=fmu, max_iter=1, settle_starts=(12.0,))
    assert not orbit.converged and orbit.residual > 1e-6
    assert np.abs(orbit.multipliers).max() < 1.0 and not orbit.stable
    assert orbit.to_dict(detail=False)["stable"] is False
