"""Coexisting attractors (issue 9 item 4): runs from a grid of initial states."""
import numpy as np

from vibrodrive.dynamics.basins import basins, settle_from
from vibrodrive.dynamics.orbits import StroboscopicMap, shoot
from vibrodrive.parameters import Dimensionless


def test_the_optimum_has_one_attractor_on_a_grid_of_initial_states(fmu):
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    b = basins(p, eta_max=1.5, n=3, velocities=(0.4, -0.2, 0.3), t_settle=300.0, fmu=fmu)
    assert (b.label == 0).all() and len(b.attractors) == 1 and b.from_rest == 0
    assert b.attractors[0].count == 10            # the 9 grid points and the start from rest
    assert abs(b.attractors[0].V - shoot(p, fmu=fmu).V) < 1e-6


def test_settle_from_a_state_is_the_fmu_run_from_it(fmu):
    p = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))
    pmap = StroboscopicMap(p, 1, 1e-8, fmu)
    z0 = np.array([0.3, -0.2, 0.1, 0.0, -0.1])
    one = settle_from(pmap, z0, p.period)
    assert np.allclose(one, pmap(z0).z, atol=1e-12)


def test_stroboscopic_sections_approach_the_fixed_point(fmu):
    from vibrodrive.dynamics.poincare import section_from, section_from_rest
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 0.0))
    orbit = shoot(p, fmu=fmu)
    on = section_from(p, orbit.z, 20, fmu=fmu)
    assert np.abs(on - orbit.z).max() < 1e-7        # a fixed point of P stays put
    rest = section_from_rest(p, 120, fmu=fmu)
    dist = np.abs(rest - orbit.z).max(axis=1)
    # |mu|max = 0.73 per period: the transient from rest has died after 120 periods
    assert dist[0] > 1e-2 and dist[-1] < 1e-6 and dist[-1] < 1e-4 * dist[0]
