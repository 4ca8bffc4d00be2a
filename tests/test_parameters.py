"""Parameter sets: validation with exact messages, the paper's numbers, conversions.

Written to kill the mutants mutmut found surviving in parameters.py (issue 12, item 4)."""
from __future__ import annotations

import math

import pytest

from vibrodrive.parameters import PAPER, Dimensional, Dimensionless, ParameterError


def message(fn, *args, **kw) -> str:
    with pytest.raises(ParameterError) as e:
        fn(*args, **kw)
    return str(e.value)


# ── validation: every field, exact message ─────────────────────────────────
POSITIVE_DIM = ["M", "c", "g", "f_minus", "omega"]
NONNEG_DIM = ["m", "f_plus", "b"]


@pytest.mark.parametrize("name", POSITIVE_DIM)
def test_dimensional_positive_fields(name):
    assert message(Dimensional, **{name: 0.0}) == f"{name} must be > 0, got 0.0"
    assert message(Dimensional, **{name: -2}) == f"{name} must be > 0, got -2.0"
    assert message(Dimensional, **{name: math.inf}) == f"{name} must be finite, got inf"
    assert message(Dimensional, **{name: "x"}) == f"{name} must be a number, got 'x'"
    d = Dimensional(**{name: "2.5"})       # converted to float on the way in
    assert getattr(d, name) == 2.5 and type(getattr(d, name)) is float


@pytest.mark.parametrize("name", NONNEG_DIM)
def test_dimensional_nonnegative_fields(name):
    assert getattr(Dimensional(**{name: 0}), name) == 0.0     # zero is allowed
    assert message(Dimensional, **{name: -0.5}) == f"{name} must be >= 0, got -0.5"
    assert message(Dimensional, **{name: math.nan}) == f"{name} must be finite, got nan"
    d = Dimensional(**{name: "0.25"})
    assert getattr(d, name) == 0.25 and type(getattr(d, name)) is float


@pytest.mark.parametrize("name,positive", [("eps", True), ("Omega", True), ("beta", False), ("k", False)])
def test_dimensionless_fields(name, positive):
    if positive:
        assert message(Dimensionless, **{name: 0.0}) == f"{name} must be > 0, got 0.0"
    else:
        assert getattr(Dimensionless(**{name: 0.0}), name) == 0.0
        assert message(Dimensionless, **{name: -1.0}) == f"{name} must be >= 0, got -1.0"
    assert message(Dimensionless, **{name: None if name in ("k",) else math.inf}).startswith(name + " must be")
    p = Dimensionless(**{name: "0.5"})
    assert getattr(p, name) == 0.5 and type(getattr(p, name)) is float


@pytest.mark.parametrize("cls,name", [(Dimensional, "phi0"), (Dimensionless, "phi")])
def test_phases(cls, name):
    # one phase per module, any chain length (the FMU's N decides, issue 7)
    assert getattr(cls(**{name: (0.0, 1.0)}), name) == (0.0, 1.0)
    assert message(cls, **{name: ()}) == f"{name} must have one phase per module, got none"
    assert message(cls, **{name: 3.0}) == f"{name} must be a sequence of phases (one per module), got 3.0"
    assert message(cls, **{name: (0.0, math.nan, 1.0)}) == f"{name}[2] must be finite, got nan"
    assert message(cls, **{name: (math.inf, 0.0, 1.0)}) == f"{name}[1] must be finite, got inf"
    assert message(cls, **{name: (0.0, 1.0, "a")}) == f"{name}[3] must be a number, got 'a'"
    ph = getattr(cls(**{name: [0, "1", 2]}), name)
    assert ph == (0.0, 1.0, 2.0) and type(ph) is tuple and all(type(x) is float for x in ph)


# ── the paper's numbers, eqs. (9), (25), (48)-(53) ──────────────────────────
def test_paper_case():
    d = Dimensional()
    assert (d.M, d.m, d.c, d.b, d.omega, d.f_plus, d.f_minus, d.g) == (1.0, 0.3, 130.0, 1.0, 11.0, 0.1, 0.4, 10.0)
    assert d.time_scale == pytest.approx(0.1, rel=1e-15)                 # sqrt(1.3 / 130)
    # L = sqrt2 m b omega^2 / |(M+m) omega^2 - c| = sqrt2 * 36.3 / 27.3
    assert d.length_scale() == pytest.approx(math.sqrt(2) * 36.3 / 27.3, rel=1e-14)
    assert d.length_scale() == pytest.approx(1.88, abs=0.005)
    p = d.to_dimensionless()
    assert p.eps == pytest.approx(0.4 * 1.3 * 10 / (130 * d.length_scale()), rel=1e-14)
    assert p.eps == pytest.approx(0.02127, abs=5e-6)
    assert p.beta == pytest.approx(0.3 * 130 / (1.3**2 * 10 * 0.4), rel=1e-14)   # 5.769
    assert p.Omega == pytest.approx(1.1, rel=1e-14) and p.k == pytest.approx(0.25, rel=1e-14)
    assert p.sigma == pytest.approx((1.1**2 - 1) / p.eps, rel=1e-14)
    assert p.period == pytest.approx(2 * math.pi / 1.1, rel=1e-15)
    assert (PAPER.eps, PAPER.beta, PAPER.Omega, PAPER.k, PAPER.phi) == (p.eps, p.beta, p.Omega, p.k, p.phi)
    default = Dimensionless()
    assert (default.eps, default.beta, default.Omega, default.k) == (p.eps, p.beta, p.Omega, 0.25)


def test_length_scale_formula_off_the_paper():
    d = Dimensional(M=2.0, m=0.5, c=40.0, b=0.2, omega=3.0)    # (M+m) omega^2 = 22.5 < c
    assert d.length_scale() == pytest.approx(math.sqrt(2) * 0.5 * 0.2 * 9.0 / 17.5, rel=1e-14)
    assert d.time_scale == pytest.approx(math.sqrt(2.5 / 40.0), rel=1e-15)
    p = d.to_dimensionless()
    assert p.Omega == pytest.approx(3.0 * math.sqrt(2.5 / 40.0), rel=1e-14)
    assert p.beta == pytest.approx(0.5 * 40.0 * 0.2 / (2.5**2 * 10.0 * 0.4), rel=1e-14)
    q = d.to_dimensionless(L=2.0)
    assert q.eps == pytest.approx(0.4 * 2.5 * 10.0 / (40.0 * 2.0), rel=1e-14) and q.beta == p.beta


def test_length_scale_errors():
    assert message(Dimensional(c=121.0 * 1.3).length_scale) == \
        "omega is exactly at the first natural frequency: eq. (25) gives no length scale"
    assert Dimensional(c=121.0 * 1.3 + 1.0).length_scale() > 0     # near, not at, resonance
    no_drive = "m*b = 0: there is no drive, so eq. (25) gives no length scale"
    assert message(Dimensional(b=0.0).to_dimensionless) == no_drive
    assert message(Dimensional(m=0.0).to_dimensionless, L=1.0) == no_drive
    assert Dimensional(b=1.0, m=1.0).to_dimensionless(L=1.0).beta > 0
    assert message(Dimensional().to_dimensionless, L=0.0) == "L must be > 0, got 0.0"
    assert message(Dimensional().to_dimensionless, L=-1.0) == "L must be > 0, got -1.0"


def test_fmu_values():
    d = Dimensional(phi0=(0.5, 1.0, 3.0), b=0.7)
    v = d.fmu_values()
    assert v == {"M": 1.0, "m": 0.3, "c": 130.0, "b": 0.7, "omega": 11.0, "f_plus": 0.1, "f_minus": 0.4,
                 "g": 10.0, "phi0[1]": 0.5, "phi0[2]": 1.0, "phi0[3]": 3.0}


def test_dimensionless_to_dimensional_is_the_spec_mapping():
    p = Dimensionless(eps=0.03, beta=4.0, Omega=1.2, k=0.6, phi=(0.1, 0.2, 0.3))
    d = p.to_dimensional()
    m = 0.3 / 1.3
    assert (d.M, d.m, d.c, d.g) == pytest.approx((1.0 - m, m, 1.0, 1.0), rel=1e-15)
    assert d.b == pytest.approx(0.03 * 4.0 / m, rel=1e-15) and d.omega == 1.2 and d.phi0 == (0.1, 0.2, 0.3)
    assert (d.f_plus, d.f_minus) == pytest.approx((0.6 * 0.03, 0.03), rel=1e-15)
    assert d.time_scale == pytest.approx(1.0, rel=1e-15)
    back = d.to_dimensionless(L=1.0)
    assert (back.eps, back.beta, back.Omega, back.k) == pytest.approx((0.03, 4.0, 1.2, 0.6), rel=1e-14)
    assert back.phi == p.phi


def test_with_changes_only_what_is_named():
    p = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))
    q = p.with_(k=0.5)
    assert (q.k, q.phi, q.eps, q.beta, q.Omega) == (0.5, p.phi, p.eps, p.beta, p.Omega) and p.k == 0.75
    assert message(p.with_, k=-1) == "k must be >= 0, got -1.0"


@pytest.mark.parametrize("cls,name", [(Dimensional, "phi0"), (Dimensionless, "phi")])
def test_phases_may_be_negative(cls, name):
    # a phase is any finite angle: only the masses, stiffness, frequencies and friction have signs
    assert getattr(cls(**{name: (-1.0, 0.0, -7.5)}), name) == (-1.0, 0.0, -7.5)
