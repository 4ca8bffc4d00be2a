"""averaging_batch.solve_points: many points in one vectorised pass, with exactly the
results of averaging.solve at each point."""
import numpy as np
import pytest

from vibrodrive.theory.averaging import solve
from vibrodrive.theory.averaging_batch import solve_points
from vibrodrive.parameters import PAPER


@pytest.mark.parametrize("k, n", [(0.25, 40), (0.75, 24)])
def test_solve_points_equals_solve_on_the_lines_of_figs_2_and_5(k, n):
    phi = np.column_stack([np.linspace(0, 2 * np.pi, n), np.zeros(n), np.full(n, 3.0)])
    batch = solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, k, phi)
    assert len(batch) == n
    for row, res in zip(phi, batch):
        one = solve(PAPER.eps, PAPER.beta, PAPER.Omega, k, row)
        assert res.to_dict() == one.to_dict()      # bit for bit, eigenvalues included
    assert sum(len(r.stable_solutions()) for r in batch) >= n - 2


def test_solve_points_mixed_parameters_divergence_and_cm_option():
    # a point at the primary resonance (no finite steady state), different k and Omega
    Omega = np.array([1.1, 1.0, 1.3, 0.8])
    k = np.array([0.25, 0.25, 0.5, 0.75])
    phi = np.array([[0.0, 0.0, 3.1], [0.0, 0.0, 3.1], [1.0, 0.5, 2.0], [4.0, 0.0, 3.0]])
    for cm in (False, True):
        batch = solve_points(PAPER.eps, PAPER.beta, Omega, k, phi, cm_oscillation=cm)
        for i in range(4):
            one = solve(PAPER.eps, PAPER.beta, Omega[i], k[i], phi[i], cm_oscillation=cm)
            assert batch[i].to_dict() == one.to_dict()
    assert batch[1].diverged and not batch[1].solutions
