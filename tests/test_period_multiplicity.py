"""Period multiplicity (issue 9): the stroboscopic map is nonexpansive in the Euclidean
norm of z (the energy of the difference of two solutions, Coulomb friction being
monotone), so no orbit has a multiplier outside the unit circle and a period-2T state
exists only as a neutral family through a period-1 orbit (period_search's docstring)."""
import math

import numpy as np
import pytest

from vibrodrive.dynamics.orbits import StroboscopicMap, shoot, steady_state_shooting
from vibrodrive.dynamics.period_search import multiplicity, settle
from vibrodrive.parameters import Dimensionless

CASES = [Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)),                   # the paper's optimum
         Dimensionless(k=0.75, phi=(2.95, 0.0, 3.0)),                  # stick-slip, modules stuck at sampling
         Dimensionless(k=0.25, phi=(0.0, 1.0, 3.0), Omega=2.0, beta=30.0),     # subharmonic of spring mode 1
         Dimensionless(k=1.0, phi=(0.0, 2.1, 4.2), Omega=2 * math.sqrt(3), beta=100.0)]   # of mode 2


@pytest.mark.parametrize("params", CASES)
def test_the_stroboscopic_map_is_nonexpansive(fmu, params):
    pmap = StroboscopicMap(params, fmu=fmu)
    z0 = pmap.from_rest(30 * params.period)
    rng = np.random.default_rng(3)
    s = max(1.0, np.abs(z0).max())
    for _ in range(6):
        a, b = (z0 + s * rng.uniform(-1, 1, 5) for _ in range(2))
        pa, pb = pmap(a), pmap(b)
        assert np.linalg.norm(pa.z - pb.z) <= np.linalg.norm(a - b) * (1 + 1e-7)
        # the FMU's monodromy matrix (sensitivities and saltation matrices): norm <= 1
        assert np.linalg.svd(pa.J, compute_uv=False).max() <= 1 + 1e-9


def test_distance_to_the_period_one_orbit_never_grows_near_the_subharmonic_resonance(fmu):
    # Omega = 2: a multiplier near -1, where a flip to period 2 would be born
    params = CASES[2]
    orbit = shoot(params, fmu=fmu, stable_only=True)
    assert orbit.converged and orbit.stable
    assert np.abs(orbit.multipliers).max() > 0.99        # weakly damped, yet inside
    st = settle(params, fmu, max_periods=300, check_every=300, orbit=orbit.z)
    first, last, rise = st.to_orbit
    assert rise < 1e-8 and last < first


def test_a_period_two_state_is_a_neutral_family_through_a_period_one_orbit(fmu):
    """k = 0, every module sliding forward all the time: the relative motion is the free
    spring chain plus the forced response, and at Omega = 2 spring mode 1 (frequency 1) has
    period 2T.  z = forced response + mode 1 satisfies P^2(z) = z, P(z) != z, the
    midpoint of z and P(z) is the period-1 orbit, and shooting calls it neutral."""
    params = Dimensionless(k=0.0, phi=(0.0, 0.0, 3.1), Omega=2.0)
    Om, D = params.Omega, params.eps * params.beta * params.Omega ** 2
    K = np.array([[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    w = np.linalg.solve(K - Om ** 2 * np.eye(3), D * np.exp(1j * np.array(params.phi)))
    x, v = w.imag, Om * w.real                             # x_p(0), x_p'(0) of Im(w e^{i Om t})
    V, a = 5.0, 0.5                                        # drift far above every velocity swing
    forced = np.array([x[1] - x[0], x[2] - x[1], *(V + v)])
    z = forced + a * np.array([-1.0, -1.0, 0.0, 0.0, 0.0])  # mode (1, 0, -1) displaced by a
    P1, P2 = StroboscopicMap(params, fmu=fmu), StroboscopicMap(params, periods=2, fmu=fmu)
    once = P1(z)
    assert np.abs(P2(z).z - z).max() < 1e-8
    assert np.abs(once.z - z).max() == pytest.approx(2 * a, rel=1e-8)
    assert np.abs(P1(0.5 * (z + once.z)).z - 0.5 * (z + once.z)).max() < 1e-8
    samples = [z]
    for _ in range(6):
        samples.append(P1(samples[-1]).z)
    assert multiplicity(samples)[0] == 2
    # tol: the FMU's error over two periods of an oscillation of size 5 is about 3e-9
    orbit = shoot(params, z0=z, periods=2, fmu=fmu, settle_starts=(), tol=1e-8)
    assert orbit.converged and orbit.periods == 2
    assert orbit.V == pytest.approx(V, abs=1e-9)
    assert np.abs(np.abs(orbit.multipliers) - 1).max() < 1e-8   # all on the circle
    assert not orbit.stable


def test_multiplicity_tells_a_period_from_a_slowly_decaying_flip_oscillation():
    q, c = np.array([1.0, -2.0, 0.5, 0.4, 0.6]), np.array([0.3, 0.1, -0.2, 0.0, 0.1])
    assert multiplicity([q] * 6)[0] == 1
    assert multiplicity([q + (-1) ** n * c for n in range(6)])[0] == 2
    assert multiplicity([q + c * (n % 3) for n in range(7)])[0] == 3
    decaying = [q + (-0.9999) ** n * c for n in range(5000, 5006)]
    p, d = multiplicity(decaying)
    assert p is None and d[1] < 1e-3 * d[0]
    with pytest.raises(ValueError):
        multiplicity([q] * 4)


def test_steady_state_shooting_reports_the_smallest_period(fmu):
    """Here Newton for p = 1 fails from its starts, and p = 2 converges from the state after
    12 time units: the orbit is the period-1 orbit (P(z) = z), so its period is T.
    (Long settling, t_settle = 1e5, gives V_s = 24.3803035, 2e-7 from it.)"""
    params = Dimensionless(Omega=2.06, beta=300.0, k=0.25, phi=(0.0, 2.1, 4.2))
    twice = shoot(params, periods=2, fmu=fmu, stable_only=True, tolerance=1e-8)
    assert twice.converged and twice.stable and twice.periods == 2
    assert np.abs(StroboscopicMap(params, fmu=fmu)(twice.z).z - twice.z).max() < 1e-6
    res = steady_state_shooting(params, fmu=fmu)
    assert res.method == "shooting" and res.orbit["periods"] == 1 and "period 1T" in res.message
    assert res.orbit["stable"] and res.orbit["residual"] <= 1e-9
    assert res.V == pytest.approx(twice.V, abs=1e-7)
