"""Tests written for the mutants of theory/averaging that survived the first campaign
(issue 12): the root search from a given start, the start grid, the continuation of
solve_line and the lower edge of |y10|max = O(1).  Each asserts what the solver has to
do (find the solution a dense search finds, treat theta as an angle, ...)."""
import math

import numpy as np
import pytest

from vibrodrive.parameters import Dimensionless
from vibrodrive.theory import averaging as av
from vibrodrive.theory.averaging_batch import solve_points

PAPER = dict(eps=0.021273, beta=5.76923, Omega=1.1)
SQ2 = math.sqrt(2.0)
# one start (theta 0, a = a_ref/10, V = sqrt2 a Omega): misses the paper's solutions
POOR = dict(n_theta=1, a_fac=(0.1,), q_fac=(2.0,))
DENSE = dict(n_theta=16, a_fac=tuple(np.geomspace(0.1, 10, 9)), q_fac=(-1.0, -0.5, 0.0, 0.5, 1.0))


def test_the_ripple_model_is_solved_from_the_paper_models_solution():
    """The paper model's solution is a natural start for the model with the ripple of V
    (cm_oscillation): there it is not a root (V drops from 0.034 to 0.011 at k = 0.75), so
    the solver must iterate from it to the ripple model's solution."""
    phi = (0.0, 0.0, 3.0)
    (plain,) = av.solve(**PAPER, k=0.75, phi=phi).stable_solutions()
    (ripple,) = av.solve(**PAPER, k=0.75, phi=phi, cm_oscillation=True).stable_solutions()
    assert plain.V > 2 * ripple.V > 0
    assert av.solve(**PAPER, k=0.75, phi=phi, cm_oscillation=True, grid=POOR).solutions == []
    res = av.solve(**PAPER, k=0.75, phi=phi, cm_oscillation=True, grid=POOR,
                   extra_starts=[(plain.a, plain.theta, plain.V)])
    (s,) = res.stable_solutions()
    assert (s.V, s.a, s.theta) == (pytest.approx(ripple.V, abs=1e-9), pytest.approx(ripple.a, rel=1e-9),
                                   pytest.approx(ripple.theta, abs=1e-9))


@pytest.mark.parametrize("turns", [-4, 4])
def test_a_start_whole_turns_of_theta_away_is_the_same_start(turns):
    """theta is a phase: a guess given with theta shifted by 4 turns (|theta| > 25) must
    converge as the same guess does, to the solution with theta reported mod 2 pi."""
    phi = (0.0, 0.0, 3.1)
    (s,) = av.solve(**PAPER, k=0.25, phi=phi).stable_solutions()
    guess = (s.a * 1.1, s.theta + 0.1 + turns * 2 * math.pi, s.V * 0.9)
    (r,) = av.solve(**PAPER, k=0.25, phi=phi, grid=POOR, extra_starts=[guess]).stable_solutions()
    assert (r.V, r.a, r.theta) == (pytest.approx(s.V, abs=1e-9), pytest.approx(s.a, rel=1e-9),
                                   pytest.approx(s.theta, abs=1e-9))


def test_y10_lower_edge_is_inclusive():
    """|y10|max = O(1) is the closed range [0.1, 10]: a set landing on 0.1 to the bit
    (phases pi apart, |y10|max = sqrt2 eps beta Omega^2 / (Omega^2 - 1)) still counts."""
    p = Dimensionless(eps=0.039283710065919304, beta=1.0, Omega=1.5, k=0.25, phi=(math.pi, 0.0, 0.0))
    v = av.validity(p)
    assert v["y10_max"] == 0.1 and v["y10_O1"] and v["conditions_21"]
    below = av.validity(p.with_(eps=float(np.nextafter(p.eps, 0.0))))
    assert below["y10_max"] < 0.1 and not below["y10_O1"] and not below["conditions_21"]


@pytest.mark.parametrize("point", [(0.02, 3.9, 1.16, 0.02, (5.0, 5.7, 0.45)),
                                   (0.02, 3.9, 1.2, 0.01, (5.0, 5.7, 0.45))])
def test_start_grid_reaches_a_drift_at_the_velocity_amplitude(point):
    """With almost no forward friction (k = 0.01-0.02) the chain drifts at about the
    velocity amplitude a Omega / sqrt2 of modules 1 and 3 (module 3 never reverses,
    module 1 only just: situation VII).  The 72 default starts, spread over theta and with
    V up to half that velocity amplitude, find it as 720 dense starts do."""
    found, ref = av.solve(*point), av.solve(*point, grid=DENSE)
    (s,), (r,) = found.solutions, ref.solutions
    assert found.valid and s.stable and s.situation == "VII"
    assert s.V == pytest.approx(s.a * point[2] / SQ2, rel=0.02)
    assert s.modules == ("alternating", "forward", "forward") and s.rho[2] < s.V < s.rho[0]
    assert (s.V, s.a, s.theta) == (pytest.approx(r.V, abs=1e-8), pytest.approx(r.a, rel=1e-7),
                                   pytest.approx(r.theta, abs=1e-7))


@pytest.mark.parametrize("point", [(0.05, 2.95, 0.766, 1.29, (1.93, 2.18, 1.2)),
                                   (0.01, 4.82, 0.9565, 0.848, (5.89, 0.118, 5.44))])
def test_solve_points_is_solve_where_several_starts_reach_one_root(point):
    """Many starts converge to the one root here, each copy differing in the last bits;
    solve reports the copy of the first start in its grid's order (theta outermost, then
    a, then V) and solve_points, which stacks the same grid, must report the same bits."""
    (b,) = solve_points(*(np.array([x]) for x in point[:4]), np.array([point[4]]))
    one = av.solve(*point)
    assert len(one.solutions) == 1 and one.valid
    assert b.to_dict() == one.to_dict()


def test_continuation_fills_a_line_from_its_far_end():
    """The continuation runs both ways: four points of Fig. 2's line of which only the
    last is found from the poor start grid are all found after the default 3 sweeps, as
    when the found point comes first."""
    phis = [(x, 0.0, 3.0) for x in np.linspace(0, 2 * np.pi, 41)[15:19]]
    alone = av.solve_line(**PAPER, k=0.25, phi=phis, grid=POOR, sweeps=0)
    assert [bool(r.stable_solutions()) for r in alone] == [False, False, False, True]
    for order in (phis, phis[::-1]):
        line = av.solve_line(**PAPER, k=0.25, phi=order, grid=POOR)
        for ph, r in zip(order, line):
            (s,) = av.solve(**PAPER, k=0.25, phi=ph).stable_solutions()
            assert [x.V for x in r.stable_solutions()] == [pytest.approx(s.V, abs=1e-8)]


def test_continuation_reaches_across_a_point_beyond_the_divergence_bound():
    """A phase line just above the primary resonance, where |y10|max climbs through
    A_DIVERGE = 100 at one point: that point is diverged (no solution reported) and is
    left out of the chain, so its two neighbours seed each other and the stable large
    drift V = 52.8 (a root solve's own grid misses there) is carried across to it.  With
    the diverged point inside the chain, its neighbour would get nothing."""
    eps, beta, k = 0.03461176316070147, 6.136581630551018, 0.1805358663874217
    b = math.sqrt(2) * eps * beta / 200
    x = 5.8374008465223675 + np.linspace(0, 2 * np.pi, 21)[14:]     # phi30 turns
    phis = [(1.3575436155226344, 0.8717399572811041, xi) for xi in x]
    line = av.solve_line(eps, beta, 1 + b, k, phis)
    assert [r.diverged for r in line] == [False, False, True, False, False, False, False]
    assert av.validity(av._as_params((eps, beta, 1 + b, k, phis[2])))["y10_max"] > av.A_DIVERGE
    assert av.solve(eps, beta, 1 + b, k, phis[1]).solutions == []
    (s,) = line[1].solutions
    assert s.stable and s.V == pytest.approx(52.795, abs=1e-3)
    assert np.abs(av.fbar(s.a, s.theta, s.V, line[1].params)).max() < 1e-7
    # found from the far end (41.6 at the last point) and carried point by point
    assert [len(r.solutions) for r in line] == [0, 1, 0, 1, 1, 1, 1]
