"""Energy per distance: the unit conversion against a dimensional FMU run, the Pareto
front against its definition, and the energy balance of the steady window."""
import numpy as np
import pytest

from vibrodrive.design.energy import energy, paper_units, pareto_front
from vibrodrive.design.evaluate import evaluate
from vibrodrive.parameters import Dimensional, Dimensionless
from vibrodrive.fmu.simulation import averaging_window, sample


def test_converted_power_and_speed_equal_a_dimensional_run(fmu):
    phi = (0.0, 0.0, 3.1)
    e = energy(evaluate(Dimensionless(k=0.25, phi=phi), fmu=fmu).to_dict())
    d = Dimensional(phi0=phi)
    ts = d.time_scale
    t0, _, t1 = (t * ts for t in averaging_window(d.to_dimensionless().period, 1500.0, 20))
    run = sample(d, [t0, t1], outputs=["X", "W_actuator", "W_friction"], fmu=fmu)
    dt = t1 - t0
    assert e["V_mps"] == pytest.approx((run["X"][1] - run["X"][0]) / dt, rel=1e-6)
    assert e["P_drive_W"] == pytest.approx((run["W_actuator"][1] - run["W_actuator"][0]) / dt, rel=1e-6)
    assert e["P_friction_W"] == pytest.approx((run["W_friction"][1] - run["W_friction"][0]) / dt, rel=1e-6)
    assert e["drive_force_N"] == pytest.approx(d.m * d.b * d.omega**2, rel=1e-12)
    # steady: what the actuators put in, friction takes out
    assert e["P_drive_W"] == pytest.approx(e["P_friction_W"], rel=2e-3)
    assert e["cost_of_transport"] == pytest.approx(e["P_drive_W"] / (3 * 1.3 * 10 * e["V_mps"]), rel=1e-12)


def test_paper_units():
    u = paper_units()
    assert u.length == pytest.approx(1.88, abs=0.005) and u.time == pytest.approx(0.1)
    assert u.weight == pytest.approx(39.0) and u.force == pytest.approx(130 * u.length)


def test_pareto_front_is_the_set_of_non_dominated_points():
    rng = np.random.default_rng(3)
    V, P = rng.normal(size=300), rng.uniform(size=300)
    V[5], P[7] = np.nan, np.nan
    front = set(pareto_front(V, P).tolist())
    for i in range(300):
        if not (np.isfinite(V[i]) and np.isfinite(P[i])):
            assert i not in front
            continue
        dominated = np.any((V >= V[i]) & (P <= P[i]) & ((V > V[i]) | (P < P[i])))
        assert (i in front) == (not dominated), i
    f = pareto_front(V, P)
    assert np.all(np.diff(P[f]) > 0) and np.all(np.diff(V[f]) > 0)
