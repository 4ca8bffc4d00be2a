"""Chains of N modules: normal modes, the averaging theory through them (it must reduce to
the paper's for N = 3), and the N-module FMU against it."""
import math

import numpy as np
import pytest

from vibrodrive.theory.averaging import solve
from vibrodrive.design.chain import Chain, averaging_V, chain_fmu, evaluate_chain, laplacian, normal_modes, solve_chain
from vibrodrive.design.evaluate import evaluate
from vibrodrive.parameters import PAPER, Dimensionless


@pytest.mark.parametrize("N", [2, 3, 5, 6])
def test_normal_modes_diagonalise_the_chain(N):
    w, U = normal_modes(N)
    assert np.allclose(laplacian(N) @ U, U * w**2) and np.allclose(U.T @ U, np.eye(N))
    if N == 3:
        assert w == pytest.approx([0, 1, math.sqrt(3)])


@pytest.mark.parametrize("k, phi", [(0.25, (0.0, 0.0, 3.0)), (0.25, (1.0, 0.0, 2.0)), (0.75, (1.0, 0.0, 2.0))])
def test_three_modules_reduce_to_the_paper_averaging_with_the_cm_ripple(k, phi):
    mine = [s.V for s in solve_chain(Chain(phi=phi, k=k)) if s.stable]
    paper = [s.V for s in solve(PAPER.eps, PAPER.beta, PAPER.Omega, k, phi, cm_oscillation=True).solutions if s.stable]
    # they differ only by the friction on the non-resonant mode, O(eps^2)
    assert len(mine) == len(paper) == 1 and mine[0] == pytest.approx(paper[0], rel=0.01, abs=5e-4)


def test_chain_averaging_symmetries():
    phi = (0.3, 0.0, 2.0, 4.0)
    V = averaging_V(Chain(phi=phi))
    assert averaging_V(Chain(phi=phi[::-1])) == pytest.approx(V, rel=1e-8)
    assert averaging_V(Chain(phi=tuple(x + 1.0 for x in phi))) == pytest.approx(V, rel=1e-8)
    m = Chain(phi=tuple(x + math.pi for x in phi), eps=PAPER.eps * 0.25, beta=PAPER.beta / 0.25, k=4.0)
    assert averaging_V(m) == pytest.approx(-V, rel=1e-8)
    assert abs(averaging_V(Chain(phi=phi, k=1.0))) < 1e-10


def test_chain_evaluation_of_three_modules_is_the_design_evaluation(fmu):
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    a, b = evaluate(p, fmu=fmu, t_settle=600.0, periods=4).to_dict(), \
        evaluate_chain(Chain(phi=p.phi), fmu, t_settle=600.0, periods=4)
    for key in ("V", "max_stretch", "P_drive", "P_friction", "drive_force"):
        assert b[key] == pytest.approx(a[key], rel=1e-12), key


def test_two_module_fmu_against_the_chain_averaging(tmp_path):
    from vibrodrive.fmu import FMUDriver
    with FMUDriver(chain_fmu(2, tmp_path)) as fmu:
        assert sum(n.startswith("phi0[") for n in fmu.vr) == 2
        for phi2 in (0.0, 2.0, 3.14):
            p = Chain(phi=(0.0, phi2))
            e = evaluate_chain(p, fmu, t_settle=1000.0, periods=8)
            assert e["converged"] and e["V"] == pytest.approx(averaging_V(p), rel=0.02)
