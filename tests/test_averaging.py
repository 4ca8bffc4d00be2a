"""Tests of vibrodrive.theory.averaging (SPEC §5): closed-form averages against direct quadrature
of the exact right-hand sides (35)/(36), the paper's optimum, resonance, validity, Fig. 2a."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vibrodrive.parameters import PAPER as EXACT_PAPER
from vibrodrive.parameters import Dimensionless, ParameterError
from vibrodrive.theory import averaging as av
from differences import central_differences

PAPER = dict(eps=0.021273, beta=5.76923, Omega=1.1)
SQ2 = np.sqrt(2.0)


def ansatz_positions(t, a, th, V, eps, beta, Om, phi, cm=False):
    """x_i(t) from (30), (31) and (20) written out independently of the module."""
    ph = [Om * t + f for f in phi]
    y1 = a * np.sin(Om * t + th)
    y20 = eps * beta * Om**2 * (np.sin(ph[0]) + np.sin(ph[2]) - 2 * np.sin(ph[1])) \
        / (SQ2 * (Om**2 - 3))
    e1, e2 = (y1 + y20) / SQ2, (y1 - y20) / SQ2
    X = V * t - (eps * beta / 3) * sum(np.sin(p) for p in ph) * cm   # ripple from (32)
    return np.array([X - (2 * e1 + e2) / 3, X + (e1 - e2) / 3, X + (e1 + 2 * e2) / 3])


def ansatz_velocities(t, *args, h=1e-6):
    return (ansatz_positions(t + h, *args) - ansatz_positions(t - h, *args)) / (2 * h)


def direct_averages(a, th, V, eps, beta, Om, k, phi, cm=False, n=2**18):
    """Midpoint-rule average over one period of the full right-hand sides (35) and (32)."""
    T = 2 * np.pi / Om
    t = (np.arange(n) + 0.5) * T / n
    v = ansatz_velocities(t, a, th, V, eps, beta, Om, phi, cm)
    r = np.where(v > 0, k, -1.0)
    sig = (Om**2 - 1) / eps
    bo2, p1, p3 = beta * Om**2, phi[0], phi[2]
    c, sn = np.cos(Om * t + th), np.sin(Om * t + th)
    fa = (2 * c * (r[0] - r[2]) + bo2 * (np.sin(p3 - th) - np.sin(p1 - th))
          + bo2 * (np.sin(2 * Om * t + p3 + th) - np.sin(2 * Om * t + p1 + th))
          + SQ2 * a * sig * np.sin(2 * Om * t + 2 * th)) / (2 * SQ2 * Om)
    fth = (-2 * sn * (r[0] - r[2]) - bo2 * (np.cos(p3 - th) - np.cos(p1 - th))
           + bo2 * (np.cos(2 * Om * t + p3 + th) - np.cos(2 * Om * t + p1 + th))
           + SQ2 * a * sig * np.cos(2 * Om * t + 2 * th) - SQ2 * a * sig) / (2 * SQ2 * a * Om)
    fv = (bo2 * sum(np.sin(Om * t + f) for f in phi) - r.sum(axis=0)) / 3
    return (np.array([fa.mean(), fth.mean(), fv.mean()]), r.mean(axis=1),
            (c * r).mean(axis=1), (sn * r).mean(axis=1))


def random_cases(n=50, seed=12345):
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        eps = rng.uniform(0.01, 0.3)
        beta, Om, k = rng.uniform(1, 10), rng.uniform(0.8, 1.5), rng.uniform(0, 1)
        phi = tuple(rng.uniform(0, 2 * np.pi, 3))
        a, th = rng.uniform(0.02, 2.0), rng.uniform(0, 2 * np.pi)
        C, S = av.velocity_coefficients(a, th, eps, beta, Om, phi)
        rho = np.hypot(C, S)
        # V spread over all of Table 1's ranges, including |V| > rho_i
        V = rng.choice(rho) * rng.uniform(-1.6, 1.6) if i % 5 else 1.3 * rho.max() * rng.choice([-1, 1])
        cases.append((a, th, V, eps, beta, Om, k, phi, rho))
    return cases


CASES = random_cases()


def test_cases_cover_all_velocity_ranges():
    above = sum(any(c[2] >= r for r in c[8]) for c in CASES)
    below = sum(any(c[2] <= -r for r in c[8]) for c in CASES)
    inside = sum(all(abs(c[2]) < r for r in c[8]) for c in CASES)
    assert above >= 5 and below >= 5 and inside >= 5


@pytest.mark.parametrize("case", CASES, ids=[f"c{i}" for i in range(len(CASES))])
def test_closed_form_matches_quadrature(case):
    a, th, V, eps, beta, Om, k, phi, _ = case
    cm = CASES.index(case) % 3 == 2        # every third case with the V ripple option
    f_num, r_num, c_num, s_num = direct_averages(a, th, V, eps, beta, Om, k, phi, cm)
    mr, mc, ms = av.averages(a, th, V, eps, beta, Om, k, phi, cm)
    tol = 1e-4   # midpoint rule on a step function: error ~ (jumps) * h / T ~ 1e-5
    np.testing.assert_allclose(mr, r_num, atol=tol)
    np.testing.assert_allclose(mc, c_num, atol=tol)
    np.testing.assert_allclose(ms, s_num, atol=tol)
    p = Dimensionless(eps=eps, beta=beta, Omega=Om, k=k, phi=phi)
    np.testing.assert_allclose(av.fbar(a, th, V, p, cm), f_num, atol=tol * (1 + 1 / a))


def test_velocity_coefficients_match_derivative_of_positions():
    for a, th, V, eps, beta, Om, k, phi, _ in CASES[:10]:
        t = np.linspace(0, 20, 57)
        C, S = av.velocity_coefficients(a, th, eps, beta, Om, phi)
        v = V + C[:, None] * np.cos(Om * t) + S[:, None] * np.sin(Om * t)
        np.testing.assert_allclose(v, ansatz_velocities(t, a, th, V, eps, beta, Om, phi),
                                   atol=1e-7)


def test_paper_optimum_stable_near_045():
    res = av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1))
    assert res.valid and not res.diverged
    stable = res.stable_solutions()
    assert len(stable) == 1
    s = stable[0]
    assert abs(s.V - 0.45) < 0.02          # averaging gives 0.4543, paper's simulation 0.45
    assert s.modules == ("alternating", "forward", "alternating")   # situation II, (44)
    assert np.all(np.abs(av.fbar(s.a, s.theta, s.V, res.params)) < 1e-8)
    json.dumps(res.to_dict())


def test_stability_flag_agrees_with_slow_flow():
    """Integrate the averaged equations from a perturbed start: a stable root attracts."""
    res = av.solve(**PAPER, k=0.25, phi=(1.0, 0.0, 3.0))
    s = res.solutions[0]
    assert s.stable
    y0 = np.array([s.a, s.theta, s.V]) + [0.05, 0.1, -0.03]
    sol = solve_ivp(lambda t, y: av.fbar(y[0], y[1], y[2], res.params), (0, 60), y0,
                    rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(sol.y[:, -1], [s.a, s.theta, s.V], atol=1e-4)
    assert np.max(np.real(s.eigenvalues)) < 0


@pytest.mark.parametrize("Omega", [1.0, 1.0005, 0.9995])
def test_resonance_reports_divergence(Omega):
    res = av.solve(eps=PAPER["eps"], beta=PAPER["beta"], Omega=Omega, k=0.25, phi=(0, 0, 3.1))
    assert res.diverged and not res.valid
    assert res.solutions == []
    assert "diverge" in res.message
    json.dumps(res.to_dict())


def test_off_resonance_not_divergent():
    res = av.solve(eps=PAPER["eps"], beta=PAPER["beta"], Omega=1.05, k=0.25, phi=(0, 0, 3.1))
    assert not res.diverged and res.solutions


def test_validity_flags():
    ok = av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1))
    assert ok.valid and ok.validity["conditions_21"]
    assert abs(ok.validity["y10_max"] - 1.0) < 1e-3      # the paper's choice of L (25)
    same = av.solve(**PAPER, k=0.25, phi=(3.0, 0.0, 3.0))  # phi10 = phi30: |y10|max = 0
    assert same.validity["y10_max"] < 1e-12
    assert not same.validity["y10_O1"] and not same.valid
    assert same.solutions == [] and "no steady-state" in same.message
    near = av.validity(Dimensionless(**PAPER, k=0.25, phi=(2.9, 0.0, 3.0)))
    assert not near["y10_O1"]                                # |y10|max ~ 0.05
    big_eps = av.validity(Dimensionless(eps=0.2, beta=5.76923, Omega=1.1, k=0.25, phi=(0, 0, 3.1)))
    assert not big_eps["eps_small"] and big_eps["beta_Omega2_O1"]
    big_b = av.validity(Dimensionless(eps=0.021273, beta=50.0, Omega=1.1, k=0.25, phi=(0, 0, 3.1)))
    assert not big_b["beta_Omega2_O1"] and not big_b["conditions_21"]


def test_fig2a_line_peaks_near_antiphase():
    f1 = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    phi = np.column_stack([f1, np.zeros_like(f1), np.full_like(f1, 3.0)])
    line = av.solve_line(**PAPER, k=0.25, phi=phi)
    V = np.array([max((s.V for s in r.stable_solutions()), default=np.nan) for r in line])
    i = np.nanargmax(V)
    dist = abs(np.angle(np.exp(1j * (f1[i] - (3.0 + np.pi)))))
    assert dist < 0.2, f1[i]                   # |phi10 - phi30| ~ pi
    assert 0.42 < V[i] < 0.48
    j = np.argmin(abs(f1 - 3.0))
    assert np.isnan(V[j]) or V[j] < 0.2 * V[i]   # little left near phi10 = phi30
    # the line solver agrees with point-by-point solves
    for m in (0, 40, 95):
        r = av.solve(**PAPER, k=0.25, phi=phi[m])
        assert [round(s.V, 7) for s in r.solutions] == [round(s.V, 7) for s in line[m].solutions]


def test_eta_from_averaging_consistent_with_velocities():
    res = av.solve(**PAPER, k=0.25, phi=(1.0, 0.0, 3.0))
    s, p = res.solutions[0], res.params
    t = np.linspace(0, 30, 301)
    e1, e2 = av.eta_from_averaging(s, p, t)
    np.testing.assert_allclose((e1 + e2) / SQ2, s.a * np.sin(p.Omega * t + s.theta), atol=1e-12)
    h = 1e-6
    de1 = (np.array(av.eta_from_averaging(s.to_dict(), res.to_dict()["params"], t + h))
           - np.array(av.eta_from_averaging(s, p, t - h))) / (2 * h)
    C, S = av.velocity_coefficients(s.a, s.theta, p.eps, p.beta, p.Omega, p.phi)
    cs, sn = np.cos(p.Omega * t), np.sin(p.Omega * t)
    np.testing.assert_allclose(de1[0], (C[1] - C[0]) * cs + (S[1] - S[0]) * sn, atol=1e-7)
    np.testing.assert_allclose(de1[1], (C[2] - C[1]) * cs + (S[2] - S[1]) * sn, atol=1e-7)


def test_centre_is_not_reported_stable():
    """Modules 1 and 3 always sliding forward: no friction in f_a, f_theta -> a centre."""
    res = av.solve(0.08, 5.0, 1.2, 0.1, (3.1, 6.0, 3.3))
    s = res.solutions[0]
    assert s.modules == ("forward", "alternating", "forward")
    assert abs(np.max(np.real(s.eigenvalues))) < 1e-6 and not s.stable
    y0 = np.array([s.a, s.theta, s.V]) + [1e-2, 0.0, 0.0]
    sol = solve_ivp(lambda t, y: av.fbar(y[0], y[1], y[2], res.params), (0, 40), y0,
                    rtol=1e-10, atol=1e-12, dense_output=True)
    d = [np.hypot(sol.sol(t)[0] - s.a, s.a * (sol.sol(t)[1] - s.theta)) for t in (20, 30, 40)]
    assert min(d) > 3e-3                # the perturbation neither decays nor is damped


def test_cm_oscillation_option_region_c():
    """k = 0.75 near |phi10 - phi30| = pi: the V ripple (same order as rho_2) matters.
    Reference simulation gives V_s ~ 0.012 at phi10 = 0 (module 2 partly stuck)."""
    plain = av.solve(**PAPER, k=0.75, phi=(0.0, 0.0, 3.0))
    ripple = av.solve(**PAPER, k=0.75, phi=(0.0, 0.0, 3.0), cm_oscillation=True)
    assert plain.cm_oscillation is False and ripple.cm_oscillation is True
    v0, v1 = plain.stable_solutions()[0].V, ripple.stable_solutions()[0].V
    assert 0.03 < v0 < 0.037 and 0.008 < v1 < 0.014
    line = av.solve_line(**PAPER, k=0.75, phi=[(0.0, 0.0, 3.0)], cm_oscillation=True)
    assert abs(line[0].solutions[0].V - v1) < 1e-9


def test_averaging_is_for_three_modules_only():
    with pytest.raises(ParameterError, match="three-module"):
        av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1, 0.0, 0.0))


def test_nearest_stable_picks_the_attractor_of_the_simulation():
    res = av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1))
    stable = res.stable_solutions()
    assert stable
    for s in stable:
        assert res.nearest_stable(s.V + 1e-3) is s
    assert res.nearest_stable(float("nan")) is None


# ── written for mutants mutmut left alive (issue 12, item 4) ──────────────────
@pytest.mark.parametrize("V, modules, expected", [
    (0.1, ("forward", "forward", "forward"), "I"),
    (0.5, ("forward", "forward", "forward"), "I"),
    (0.1, ("alternating", "forward", "alternating"), "II"),
    (0.1, ("forward", "alternating", "forward"), "III"),
    (0.1, ("forward", "alternating", "alternating"), "IV"),
    (0.1, ("alternating", "alternating", "forward"), "V"),
    (0.1, ("alternating", "alternating", "alternating"), "VIII"),
    (0.0, ("forward", "forward", "forward"), None),           # Table 1 is for V > 0
    (-0.1, ("forward", "forward", "forward"), None),
    (-0.1, ("backward", "backward", "backward"), None),
    (0.1, ("forward", "backward", "forward"), None),          # a module always backward: not in Table 1
])
def test_situation_of_table_1(V, modules, expected):
    assert av.situation(V, modules) == expected


def fd_jacobian(x, params, cm, h=1e-5):
    """Central differences of fbar with another step than the module's."""
    return central_differences(lambda y: av.fbar(*y, params, cm), x, h)


@pytest.mark.parametrize("cm", [False, True])
def test_jacobian_is_the_derivative_of_fbar(cm):
    p = Dimensionless(eps=PAPER["eps"], beta=PAPER["beta"], Omega=PAPER["Omega"], k=0.25, phi=(0.0, 0.0, 3.1))
    s = av.solve(p.eps, p.beta, p.Omega, p.k, p.phi).stable_solutions()[0]
    x = np.array([s.a, s.theta, s.V])
    J = av.jacobian(*x, p, cm_oscillation=cm)
    assert np.allclose(J, fd_jacobian(x, p, cm), rtol=1e-6, atol=1e-9)
    if not cm:   # the default is the paper's model, without the ripple of V
        assert np.array_equal(av.jacobian(*x, p), J)
        assert not np.allclose(J, av.jacobian(*x, p, cm_oscillation=True), rtol=1e-3)


def test_continuation_recovers_what_a_poor_start_grid_misses():
    """solve_line re-solves each point from its neighbours' roots: with one start a point,
    some points of the Fig. 2 line find nothing alone, and every one is found after the
    sweeps, the same solution solve finds with its full grid."""
    phis = [(x, 0.0, 3.0) for x in np.linspace(0, 2 * np.pi, 25)]
    one = dict(n_theta=1, a_fac=(1.0,), q_fac=(0.0,))
    alone = av.solve_line(**PAPER, k=0.25, phi=phis, grid=one, sweeps=0)
    line = av.solve_line(**PAPER, k=0.25, phi=phis, grid=one)
    assert sum(not r.stable_solutions() for r in alone) >= 2
    for ph, r in zip(phis, line):
        (s,) = av.solve(**PAPER, k=0.25, phi=ph).stable_solutions()
        assert [x.V for x in r.stable_solutions()] == [pytest.approx(s.V, abs=1e-8)]


def test_validity_values_and_the_mirror_symmetry():
    p = Dimensionless(**PAPER, k=0.25, phi=(0.0, 0.0, 3.0))
    v = av.validity(p)
    bo2, y10 = PAPER["beta"] * PAPER["Omega"] ** 2, SQ2 * PAPER["eps"] * PAPER["beta"] * PAPER["Omega"] ** 2 \
        * abs(np.sin(-1.5)) / (PAPER["Omega"] ** 2 - 1)
    assert v == {"eps": PAPER["eps"], "beta_Omega2": pytest.approx(bo2, rel=1e-14),
                 "y10_max": pytest.approx(y10, rel=1e-14), "sigma": pytest.approx(p.sigma, rel=1e-14),
                 "eps_small": True, "beta_Omega2_O1": True, "y10_O1": True, "conditions_21": True,
                 "thresholds": {"eps_max": 0.1, "beta_Omega2": [0.1, 10.0], "y10_max": [0.1, 10.0], "a_diverge": 100.0}}
    # x -> -x maps (eps, beta, k) to (eps k, beta/k, 1/k): the same motion, judged alike
    for k in (2.0, 4.0):
        a = av.validity(p.with_(k=k))
        b = av.validity(p.with_(eps=p.eps * k, beta=p.beta / k, k=1 / k))
        for key in ("eps", "beta_Omega2", "y10_max"):
            assert a[key] == pytest.approx(b[key], rel=1e-12)
        assert a["eps_small"] == b["eps_small"]
        assert a["eps"] == pytest.approx(p.eps * k, rel=1e-12)
    # eps k = 0.12 is not small although eps = 0.03 and eps / k are
    assert not av.validity(p.with_(eps=0.03, k=4.0))["eps_small"] and av.validity(p.with_(eps=0.03))["eps_small"]


def test_validity_at_the_primary_resonance():
    # Omega = 1: |y10|max = inf when phi10 != phi30, 0 when they are equal (no drive of y1)
    at = Dimensionless(eps=0.02, beta=5.0, Omega=1.0, phi=(0.0, 0.0, 3.0))
    assert av.validity(at)["y10_max"] == np.inf and not av.validity(at)["y10_O1"]
    flat = av.validity(at.with_(phi=(1.0, 0.0, 1.0)))
    assert flat["y10_max"] == 0.0 and not flat["y10_O1"]


def test_validity_thresholds_are_as_documented():
    # eps << 1 strictly below 0.1; beta Omega^2 and |y10|max inclusive ranges [0.1, 10]
    base = Dimensionless(eps=0.05, beta=5.0, Omega=1.0, k=0.25, phi=(0.0, 0.0, 0.0))
    assert not av.validity(base.with_(eps=0.1))["eps_small"] and av.validity(base.with_(eps=0.0999))["eps_small"]
    for beta in (0.1, 10.0):
        assert av.validity(base.with_(beta=beta))["beta_Omega2_O1"]
    for beta in (np.nextafter(0.1, 0), np.nextafter(10.0, 11)):
        assert not av.validity(base.with_(beta=beta))["beta_Omega2_O1"]
    # |y10|max = sqrt2 eps (beta Omega^2) / |Omega^2 - 1| (phases pi apart) lands on 10 to the bit here
    top = Dimensionless(eps=5.298002856043063, beta=1.001, Omega=2.0, k=0.25, phi=(np.pi, 0.0, 0.0))
    assert av.validity(top)["y10_max"] == 10.0 and av.validity(top)["y10_O1"]
    above = av.validity(top.with_(eps=np.nextafter(top.eps, 6.0)))
    assert above["y10_max"] > 10.0 and not above["y10_O1"]


def _solution(V, stable=True):
    return av.Solution(V=V, a=1.0, theta=0.0, eigenvalues=np.array([-1.0 + 0j]), stable=stable,
                       rho=(0.05, 0.01, 0.05), modules=("forward", "forward", "forward"))


def test_nearest_stable_among_several_and_none():
    p = Dimensionless()
    two = av.AveragingResult(p, [_solution(0.1), _solution(0.3), _solution(0.29, stable=False)], True)
    assert two.nearest_stable(0.28).V == 0.3 and two.nearest_stable(0.12).V == 0.1
    assert av.AveragingResult(p, [_solution(0.2, stable=False)], True).nearest_stable(0.2) is None
    assert av.AveragingResult(p, [], True).nearest_stable(0.2) is None
    assert av.AveragingResult(p, [_solution(0.1)], True, diverged=True).nearest_stable(0.1) is None


def test_solution_to_dict_names_its_situation():
    d = _solution(0.1).to_dict()
    assert d["situation"] == "I" and d == json.loads(json.dumps(d))
    assert set(d) == {"V", "a", "theta", "stable", "eigenvalues", "rho", "modules", "situation"}


def test_continuation_carries_roots_one_neighbour_a_sweep():
    """From a start grid that fails on most of the line, each of the (default 3) sweeps
    seeds every point with the roots of its two neighbours: what is found grows by at
    most one point either side per sweep, and every root found is solve's."""
    phis = [(x, 0.0, 3.0) for x in np.linspace(0, 2 * np.pi, 41)]
    poor = dict(n_theta=1, a_fac=(0.1,), q_fac=(2.0,))
    found = []
    for sweeps in range(5):
        line = av.solve_line(**PAPER, k=0.25, phi=phis, grid=poor, sweeps=sweeps)
        found.append({i for i, r in enumerate(line) if r.stable_solutions()})   # line: 4 sweeps, last
    default = av.solve_line(**PAPER, k=0.25, phi=phis, grid=poor)
    assert {i for i, r in enumerate(default) if r.stable_solutions()} == found[3]
    for before, after in zip(found, found[1:]):
        assert before < after <= before | {j for i in before for j in (i - 1, i + 1)}
    # the first point of a line seeds the second: only point 18 is found alone, 17 and 16 follow
    short = av.solve_line(**PAPER, k=0.25, phi=[phis[18], phis[17], phis[16]], grid=poor)
    assert 18 in found[0] and not {16, 17} & found[0] and all(r.stable_solutions() for r in short)
    for i in sorted(found[4])[::8]:
        (s,) = av.solve(**PAPER, k=0.25, phi=phis[i]).stable_solutions()
        (r,) = line[i].stable_solutions()
        assert r.V == pytest.approx(s.V, abs=1e-8)


def test_mirror_x_to_minus_x_reverses_the_solution():
    """x -> -x maps (eps, beta, k) to (eps k, beta/k, 1/k): the paper's optimum (V = 0.454,
    module 2 always forward) becomes V = -0.454 with module 2 always backward."""
    k = 0.25
    (s,) = av.solve(**PAPER, k=k, phi=(0.0, 0.0, 3.1)).solutions
    (m,) = av.solve(PAPER["eps"] * k, PAPER["beta"] / k, PAPER["Omega"], 1 / k, (0.0, 0.0, 3.1)).solutions
    assert s.modules == ("alternating", "forward", "alternating") and s.stable and m.stable
    assert m.modules == ("alternating", "backward", "alternating")
    assert m.V == pytest.approx(-s.V, abs=1e-9) and m.a == pytest.approx(s.a, rel=1e-9)
    assert m.rho == pytest.approx(s.rho, rel=1e-9) and m.situation is None and s.situation == "II"


def test_each_root_once_and_its_rho_with_the_ripple():
    # near resonance (a = 1.86 > 1) every start converges to the one root: listed once
    r = av.solve(PAPER["eps"], PAPER["beta"], 1.05, 0.25, (0.0, 0.0, 3.1))
    assert len(r.solutions) == 1 and r.solutions[0].a > 1.5
    # with the ripple of V the reported rho and regimes are those of the ripple model
    (s,) = av.solve(**PAPER, k=0.75, phi=(0.0, 0.0, 3.0), cm_oscillation=True).stable_solutions()
    C, S = av.velocity_coefficients(s.a, s.theta, PAPER["eps"], PAPER["beta"], PAPER["Omega"], (0.0, 0.0, 3.0), True)
    assert s.rho == pytest.approx(tuple(np.hypot(C, S)), rel=1e-12)
    C0, S0 = av.velocity_coefficients(s.a, s.theta, PAPER["eps"], PAPER["beta"], PAPER["Omega"], (0.0, 0.0, 3.0))
    assert not np.allclose(s.rho, np.hypot(C0, S0), rtol=1e-3)


@pytest.mark.parametrize("point", [
    (0.05, 6.748598928679364, 1.4173624858768417, 0.5615219434124649, (1.904008891790084, 1.7493997150940617, 1.6013928483953153)),
    (0.15, 4.531837812705673, 1.1981476168670433, 1.1946003401212713, (4.980441724364625, 3.90926739285703, 6.2138198693009725)),
    (0.02, 2.5071608876491926, 0.84419083047206, 0.7350475251276369, (0.2760957787909324, 0.22418580334633095, 3.2351418703601045)),
    (0.02, 3.8174880867278715, 0.787033684538571, 1.1613936612585856, (1.3509102084987563, 4.220824999594331, 1.8875950419309886)),
])
def test_default_start_grid_finds_what_a_dense_grid_finds(point):
    """Off the paper's parameters (k > 1, Omega < 1, phases spread): the 72 default starts
    find the solutions 720 starts spread over theta, a/10 .. 10 a and V find (none at the
    last point, where the iteration also meets starts that no damped step improves)."""
    dense = dict(n_theta=16, a_fac=tuple(np.geomspace(0.1, 10, 9)), q_fac=(-1.0, -0.5, 0.0, 0.5, 1.0))
    found, ref = av.solve(*point), av.solve(*point, grid=dense)
    assert len(found.solutions) == len(ref.solutions) == (point[2] > 0.8)
    for s, r in zip(found.solutions, ref.solutions):
        assert (s.V, s.a, s.stable) == (pytest.approx(r.V, abs=1e-8), pytest.approx(r.a, rel=1e-7), r.stable)


def test_messages_of_the_result():
    assert av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1)).message == "1 solution(s), 1 stable"
    res = av.solve(PAPER["eps"], PAPER["beta"], 1.0005, 0.25, (0.0, 0.0, 3.0))
    assert res.message == ("primary resonance: amplitude diverges (|Omega^2-1| = 0.001, |y10|max = 173, bound "
                           "a <= 100); no finite steady state; conditions (21) violated: y10_O1")
    none = av.solve(PAPER["eps"], 0.0, 1.1, 0.25, (0.0, 0.0, 3.0))      # no drive: no amplitude a > 0
    assert none.solutions == [] and not none.diverged
    assert none.message == ("no steady-state solution (a > 0) of the averaged equations; "
                            "conditions (21) violated: beta_Omega2_O1, y10_O1")


def test_extra_starts_are_used():
    """A start grid that misses the paper's optimum finds it from one extra (a, theta, V)
    guess, given as a (1, 3) array, a flat triple or among other guesses."""
    poor = dict(n_theta=1, a_fac=(0.1,), q_fac=(2.0,))
    (s,) = av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1)).stable_solutions()
    assert not av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1), grid=poor).stable_solutions()
    guess = (s.a * 1.1, s.theta + 0.1, s.V * 0.9)
    for extra in ([guess], guess, [(0.05, 0.0, 0.0), guess]):
        (r,) = av.solve(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1), grid=poor, extra_starts=extra).stable_solutions()
        assert (r.V, r.a) == (pytest.approx(s.V, abs=1e-9), pytest.approx(s.a, rel=1e-8))


def test_parameters_as_a_mapping_or_a_sequence():
    """fbar and validity take a Dimensionless, a mapping or a sequence (eps, beta, Omega,
    k, phi): the same set gives the same numbers (values unlike the paper's defaults)."""
    p = Dimensionless(eps=0.05, beta=3.0, Omega=1.3, k=0.6, phi=(0.5, 0.0, 2.0))
    as_map = {"eps": 0.05, "beta": 3.0, "Omega": 1.3, "k": 0.6, "phi": [0.5, 0, 2]}
    as_seq = (0.05, 3.0, 1.3, 0.6, (0.5, 0, 2))
    args = (np.array([0.3, 0.8]), np.array([0.4, 2.0]), np.array([0.01, -0.02]))
    for q in (as_map, as_seq):
        assert np.array_equal(av.fbar(*args, q), av.fbar(*args, p)) and av.validity(q) == av.validity(p)


def test_averages_default_to_the_paper_model():
    x = (0.7, 1.3, 0.02, 0.05, 3.0, 1.3, 0.6, (0.5, 0.0, 2.0))
    for plain, explicit in zip(av.averages(*x), av.averages(*x, cm=False)):
        assert np.array_equal(plain, explicit)
    assert not np.allclose(av.averages(*x)[1], av.averages(*x, cm=True)[1])


def test_velocity_coefficients_without_y1():
    """a = 0 (no first mode): the modules move with y20 alone, eq. (30): module 2's
    coefficient is sqrt2 c2 / 3 and modules 1 and 3 get -c2 / (3 sqrt2) each, all finite."""
    eps, beta, Om, phi = PAPER["eps"], PAPER["beta"], PAPER["Omega"], (0.5, 0.0, 2.0)
    W = eps * beta * Om ** 3 / (SQ2 * (Om ** 2 - 3))
    c2 = W * (np.cos(phi[0]) + np.cos(phi[2]) - 2 * np.cos(phi[1]))
    C, S = av.velocity_coefficients(0.0, 0.3, eps, beta, Om, phi)
    assert np.all(np.isfinite(C)) and np.all(np.isfinite(S))
    assert C == pytest.approx([-c2 / (3 * SQ2), SQ2 * c2 / 3, -c2 / (3 * SQ2)], rel=1e-12)


# ── _finish on hand-made candidate roots (its rules, apart from any root finding) ──
def _finish_of(rows, y10_max=1.0):
    X = np.array([[math.log(a), th, V] for a, th, V in rows], float)
    val = {"y10_max": y10_max, "conditions_21": True}
    return av._finish(Dimensionless(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1)), X, np.zeros(len(X)), val, False,
                   eigenvalues=lambda a, th, V: np.array([-1.0, -2.0, -3.0]), filtered=X)


def test_finish_a_root_beyond_a_diverge_makes_the_point_diverged():
    """A root with a > 100 (the averaging's small-amplitude assumption broken) flags the
    point diverged and drops every solution, even with a small |y10|max."""
    res = _finish_of([(0.5, 1.0, 0.1), (150.0, 1.0, 0.2)])
    assert res.diverged and res.solutions == [] and not res.valid
    ok = _finish_of([(0.5, 1.0, 0.1), (99.0, 1.0, 0.2)])
    assert not ok.diverged and len(ok.solutions) == 2 and ok.valid


def test_finish_merges_copies_of_a_root_across_theta_2pi_and_keeps_the_rest():
    """Copies of one root at theta just above 0 and just below 2 pi are one solution; a
    duplicate does not end the scan: distinct roots after it are kept."""
    res = _finish_of([(0.5, 1e-8, 0.1), (0.5, 2 * math.pi - 1e-8, 0.1), (0.8, 2.0, 0.3)])
    assert [round(s.a, 6) for s in res.solutions] == [0.5, 0.8]
    res = _finish_of([(0.5, 1.0, 0.1), (0.5, 1.0 + 1e-9, 0.1), (0.8, 2.0, 0.3), (0.9, 3.0, 0.4)])
    assert len(res.solutions) == 3


def test_unique_keeps_roots_that_differ_beyond_its_rounding():
    X = np.array([[math.log(0.5), 1.0, 0.1], [math.log(0.501), 1.0, 0.1], [math.log(0.5), 1.0, 0.1 + 1e-12]])
    assert len(av._unique(X)) == 2


def test_finish_lists_only_rows_that_newton_converged():
    """A candidate counts only if its Newton residual is below 1e-9: the same root handed
    over with a residual of 0.5 (a start that stopped early) is not listed."""
    p = Dimensionless(**PAPER, k=0.25, phi=(0.0, 0.0, 3.1))
    s = av.solve(p.eps, p.beta, p.Omega, p.k, p.phi).solutions[0]
    X = np.array([[math.log(s.a), s.theta, s.V]])
    val = av.validity(p)
    assert len(av._finish(p, X, np.array([0.0]), val, False).solutions) == 1
    assert av._finish(p, X, np.array([0.5]), val, False).solutions == []


def test_solve_line_finds_what_solve_finds_where_continuation_stalls():
    """Fig. 16's family at k = 0.45 (phi20 = 0, phi30 = 3), phi10 on a 121-point grid:
    at phi10 = 0.890 Newton from both neighbours' roots stalls beside a kink of the
    averaged equations (|G| ~ 2e-3, V 3e-5 off) and the coarse grid misses the root, so
    solve_line reported no solution where solve (its default grid) finds the stable one.
    A point that continuation leaves without a root now gets solve's full search."""
    x = np.linspace(0.0, 2 * np.pi, 121)[16:19]
    phi = np.column_stack([x, np.zeros(3), np.full(3, 3.0)])
    P = EXACT_PAPER     # the claims' lines use the paper's case exactly
    line = av.solve_line(P.eps, P.beta, P.Omega, 0.45, phi)
    for ph, r in zip(phi, line):
        (s,) = av.solve(P.eps, P.beta, P.Omega, 0.45, tuple(ph)).stable_solutions()
        assert [v.V for v in r.stable_solutions()] == [pytest.approx(s.V, abs=1e-9)]
    assert line[1].stable_solutions()[0].V == pytest.approx(0.07704, abs=1e-5)


def test_solve_line_searches_in_full_where_a_stretch_has_no_root():
    """Small drifts (V ~ 1e-4, situation VIII, outside conditions (21)) that the coarse
    grid misses along a whole stretch, so no neighbour seeds them: each point left without
    a root gets solve's full search.  A grid given explicitly is used alone."""
    eps, beta, Omega, k = 0.0235, 3.908, 0.78, 0.6266
    phis = [(5.01, p, 5.42) for p in np.linspace(1.95, 2.15, 5)]
    line = av.solve_line(eps, beta, Omega, k, phis)
    alone = av.solve_line(eps, beta, Omega, k, phis, grid=av._COARSE)
    for ph, r, a in zip(phis, line, alone):
        expected = [s.V for s in av.solve(eps, beta, Omega, k, ph).stable_solutions()]
        assert [s.V for s in r.stable_solutions()] == pytest.approx(expected, abs=1e-12)
        assert a.solutions == []
    assert [len(r.stable_solutions()) for r in line] == [1, 1, 1, 1, 0]
    assert 0 < line[3].stable_solutions()[0].V < 2e-4 and line[3].stable_solutions()[0].situation == "VIII"


def test_solve_line_continues_from_what_its_full_search_finds():
    """A stretch of small drifts (situation VIII) that the coarse grid misses everywhere and
    solve's grid misses at the last two points: the full search finds the others, and
    continuation from them reaches those two (a sweep after the full search)."""
    eps, beta, Omega, k = 0.0414, 2.11, 0.644, 0.6
    phis = [(1.42, p, 0.80) for p in np.linspace(0.42, 0.82, 9)]
    alone = [av.solve(eps, beta, Omega, k, ph) for ph in phis]
    assert [len(r.stable_solutions()) for r in alone] == [1] * 7 + [0, 0]
    line = av.solve_line(eps, beta, Omega, k, phis)
    V = [[s.V for s in r.stable_solutions()] for r in line]
    assert all(len(v) == 1 for v in V) and all(r.stable_solutions()[0].situation == "VIII" for r in line)
    assert [v[0] for v in V[:7]] == pytest.approx([r.stable_solutions()[0].V for r in alone[:7]], abs=1e-12)
    assert np.all(np.diff([v[0] for v in V]) < 0) and V[-1][0] == pytest.approx(4.07e-4, abs=2e-6)
