"""averaging_batch.solve_points: many points in one vectorised pass, with exactly the
results of averaging.solve at each point."""
import numpy as np
import pytest

from vibrodrive.parameters import PAPER, ParameterError
from vibrodrive.theory.averaging import _finish, solve, validity
from vibrodrive.theory import averaging_batch
from vibrodrive.theory.averaging_batch import _first_distinct, solve_points


def same_as_solve(batch, eps, beta, Omega, k, phi, cm=False):
    for i, res in enumerate(batch):
        pick = [np.broadcast_to(q, len(batch))[i] for q in (eps, beta, Omega, k)]
        one = solve(*pick, phi[i], cm_oscillation=cm)
        assert res.to_dict() == one.to_dict(), i     # bit for bit, eigenvalues included
        assert [s.eigenvalues.dtype for s in res.solutions] == [s.eigenvalues.dtype for s in one.solutions]


@pytest.mark.parametrize("k, n", [(0.25, 40), (0.75, 24)])
def test_solve_points_equals_solve_on_the_lines_of_figs_2_and_5(k, n):
    phi = np.column_stack([np.linspace(0, 2 * np.pi, n), np.zeros(n), np.full(n, 3.0)])
    batch = solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, k, phi)
    assert len(batch) == n
    same_as_solve(batch, PAPER.eps, PAPER.beta, PAPER.Omega, k, phi)
    assert sum(len(r.stable_solutions()) for r in batch) >= n - 2


def test_solve_points_equals_solve_on_a_map_with_unstable_and_missing_solutions(monkeypatch):
    # phi10 x phi30 at Omega = 1.6, k = 0.1: stable, unstable and no solutions, modules
    # forward and alternating; Omega = 1 (resonance) on the last row: diverged, or many
    # roots. Small
    # blocks of points and chunks of rows, so that both split the map.
    monkeypatch.setattr(averaging_batch, "_BLOCK", 7)
    monkeypatch.setattr(averaging_batch, "_CHUNK", 300)
    g = np.linspace(0, 2 * np.pi, 6)
    A, B = np.meshgrid(g, g, indexing="ij")
    phi = np.column_stack([A.ravel(), np.ones(A.size), B.ravel()])
    Omega = np.where(np.arange(len(phi)) >= 30, 1.0, 1.6)
    batch = solve_points(PAPER.eps, PAPER.beta, Omega, 0.1, phi)
    same_as_solve(batch, PAPER.eps, PAPER.beta, Omega, 0.1, phi)
    kinds = {(len(r.solutions), len(r.stable_solutions()), r.diverged) for r in batch}
    assert {(1, 1, False), (1, 0, False), (0, 0, False), (0, 0, True)} <= kinds
    assert {m for r in batch for s in r.solutions for m in s.modules} == {"forward", "alternating"}
    # Omega = 1 with phi10 = phi30 (no forcing of y1): many roots, none stable
    assert max(len(r.solutions) for r in batch) > 1
    assert any(r.solutions and "conditions (21) violated" in r.message for r in batch)


def test_solve_points_mixed_parameters_divergence_and_cm_option():
    # a point at the primary resonance (no finite steady state), different k and Omega;
    # Omega = 1.2082, where Python's float pow and numpy's array power differ in the
    # last bit of Omega**3 (_finish sees floats, the Newton iteration arrays)
    Omega = np.array([1.1, 1.0, 1.3, 0.8, 1.2082])
    k = np.array([0.25, 0.25, 0.5, 0.75, 0.25])
    phi = np.array([[0.0, 0.0, 3.1], [0.0, 0.0, 3.1], [1.0, 0.5, 2.0], [4.0, 0.0, 3.0], [4.0, 0.0, 3.0]])
    assert 1.2082 ** 3 != (np.array([1.2082]) ** 3)[0]
    for cm in (False, True):
        batch = solve_points(PAPER.eps, PAPER.beta, Omega, k, phi, cm_oscillation=cm)
        same_as_solve(batch, PAPER.eps, PAPER.beta, Omega, k, phi, cm)
    assert batch[1].diverged and not batch[1].solutions


def test_singular_jacobian_fallback_is_per_point(monkeypatch):
    # a LinAlgError of the batched solve (one singular Jacobian) makes every point solve
    # its own rows, as _newton does; here every batch of more than one point's rows fails
    solve_3x3 = np.linalg.solve

    def failing(J, b):
        if len(J) > 72:
            raise np.linalg.LinAlgError("singular matrix")
        return solve_3x3(J, b)

    n = 6
    phi = np.column_stack([np.linspace(0, 2 * np.pi, n), np.zeros(n), np.full(n, 3.0)])
    expected = [solve(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, q).to_dict() for q in phi]
    monkeypatch.setattr(np.linalg, "solve", failing)
    assert [r.to_dict() for r in solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, phi)] == expected


def test_batched_deduplication_keeps_what_finish_keeps():
    # candidate roots of three points: clusters closer than _finish's 1e-6 tolerances,
    # theta on both sides of 2 pi, and a chain a, a + 1e-6, a + 2e-6 (tolerance 1.6e-6 here) where only the
    # first and the third are kept (the rule compares with kept roots only)
    p = PAPER.with_(phi=(0.0, 0.0, 3.0))
    val = validity(p)
    two_pi = 2 * np.pi
    pts = [[(0.5, 1.0, 0.1), (0.5 + 5e-7, 1.0, 0.1), (0.5, 1.0 + 3e-7, 0.1 - 5e-7), (0.8, 2.0, 0.2)],
           [(0.3, two_pi - 2e-7, 0.05), (0.3, 1e-7, 0.05), (0.3, 3.0, 0.05)],
           [(0.6, 0.5, 0.0), (0.6 + 1.0e-6, 0.5, 0.0), (0.6 + 2.0e-6, 0.5, 0.0), (0.6, 0.5, 2e-6)]]
    X = np.array([[np.log(a), th, V] for rows in pts for a, th, V in rows])
    group = np.repeat(np.arange(3), [len(r) for r in pts])
    x = np.column_stack([np.exp(X[:, 0]), X[:, 1] % two_pi, X[:, 2]])
    kept = _first_distinct(x, group)
    assert kept.sum() == 2 + 2 + 3
    ev = lambda a, th, V: np.array([-1.0, -2.0, -3.0])   # noqa: E731  (stability is not the point here)
    for g in range(3):
        all_rows = _finish(p, None, None, val, False, filtered=X[group == g], eigenvalues=ev).to_dict()
        distinct = _finish(p, None, None, val, False, filtered=X[(group == g) & kept], eigenvalues=ev).to_dict()
        assert all_rows == distinct


def test_solve_points_errors_and_shapes():
    phi = np.array([[0.0, 0.0, 3.0], [1.0, 0.0, 3.0]])
    with pytest.raises(ParameterError, match="3 phases"):
        solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, phi[:, :2])
    with pytest.raises(ParameterError, match="3 phases"):
        solve(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, phi[0, :2])
    with pytest.raises(ParameterError, match="one value per point"):
        solve_points(PAPER.eps, PAPER.beta, [1.1, 1.2, 1.3], 0.25, phi)
    bad = phi.copy()
    bad[1, 2] = np.nan
    for call in (lambda: solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, bad),
                 lambda: solve(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, bad[1])):
        with pytest.raises(ParameterError, match="finite"):
            call()
    assert solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, np.zeros((0, 3))) == []
    one = solve_points(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, phi[1])   # one point, phi (3,)
    assert len(one) == 1 and one[0].to_dict() == solve(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, phi[1]).to_dict()
