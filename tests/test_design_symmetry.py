"""Symmetries of the chain as metamorphic tests (issue 10, item 4): no reference numbers,
only relations between runs that the physics demands.

- relabelling the end modules (phi10 <-> phi30) is the chain read backwards: the same
  motion of X, modules 1 and 3 swapped (exact, from the same start at rest);
- the mirror x -> -x turns forward into backward friction: (eps, beta, k, phi) ->
  (eps k, beta / k, 1 / k, phi + pi) gives exactly -X(t) from the same start at rest, so
  V_s reverses and every interface must take k > 1;
- a common phase shift is a shift of time: V_s is unchanged where the steady state is
  unique (the transient differs, so this one holds only in the steady state);
- hence at k = 1 the mirror with a shift of pi maps the system to itself with V_s -> -V_s:
  the drift vanishes.
Points with and without stick-slip: k = 0.25, phi = (0, 0, 3) (no module sticks),
k = 0.75, phi = (0, 0, 3) (module 2 sticks), k = 0.75, phi = (2.95, 0, 3) (1 and 3 stick).
"""
import json
import math

import numpy as np
import pytest

from vibrodrive import sweep
from vibrodrive.theory.averaging import solve, validity
from vibrodrive.cli import main
from vibrodrive.parameters import PAPER, Dimensional, Dimensionless
from vibrodrive.rules import STICK_MIN
from vibrodrive.fmu.simulation import steady_state

POINTS = [(0.25, (0.0, 0.0, 3.0), ()), (0.75, (0.0, 0.0, 3.0), (2,)), (0.75, (2.95, 0.0, 3.0), (1, 3))]
IDS = ["k0.25-no-stick", "k0.75-module2-sticks", "k0.75-modules13-stick"]
STICK = STICK_MIN
SETTLE = 3000.0   # settled by the stricter convergence test at every point here


def mirror(p: Dimensionless, shift: float = math.pi) -> Dimensionless:
    return Dimensionless(eps=p.eps * p.k, beta=p.beta / p.k, Omega=p.Omega, k=1 / p.k,
                         phi=tuple(x + shift for x in p.phi))


@pytest.fixture(scope="module")
def base(fmu):
    # 3000: by the stricter convergence test (an earlier window must agree too) the
    # k = 0.25 point is still drifting by 1e-3 between t = 750 and 1500
    return {(k, phi): steady_state(Dimensionless(k=k, phi=phi), t_settle=SETTLE, fmu=fmu) for k, phi, _ in POINTS}


@pytest.mark.parametrize("k, phi, sticking", POINTS, ids=IDS)
def test_points_have_the_stick_slip_they_are_chosen_for(base, k, phi, sticking):
    s = base[(k, phi)]
    assert s.converged
    assert tuple(i + 1 for i, f in enumerate(s.stuck_fraction) if f > STICK) == sticking


@pytest.mark.parametrize("k, phi, sticking", POINTS, ids=IDS)
def test_relabelling_end_modules_keeps_V_and_swaps_their_sticking(fmu, base, k, phi, sticking):
    s, r = base[(k, phi)], steady_state(Dimensionless(k=k, phi=phi[::-1]), t_settle=SETTLE, fmu=fmu)
    assert r.V == pytest.approx(s.V, rel=1e-9, abs=1e-12)
    assert r.stuck_fraction == pytest.approx(s.stuck_fraction[::-1], abs=1e-8)


@pytest.mark.parametrize("k, phi, sticking", POINTS, ids=IDS)
def test_mirror_reverses_V_exactly(fmu, base, k, phi, sticking):
    s = base[(k, phi)]
    m = steady_state(mirror(Dimensionless(k=k, phi=phi)), t_settle=SETTLE, fmu=fmu)
    assert m.V == pytest.approx(-s.V, rel=1e-8, abs=1e-12)
    assert m.stuck_fraction == pytest.approx(s.stuck_fraction, abs=1e-8)
    assert m.switches_per_module == s.switches_per_module


@pytest.mark.parametrize("k, phi, sticking", POINTS, ids=IDS)
@pytest.mark.parametrize("shift", [1.234, -2.5])
def test_common_phase_shift_keeps_the_steady_V(fmu, base, k, phi, sticking, shift):
    s = base[(k, phi)]
    r = steady_state(Dimensionless(k=k, phi=tuple(x + shift for x in phi)), t_settle=SETTLE, fmu=fmu)
    assert r.converged
    assert r.V == pytest.approx(s.V, rel=1e-5, abs=1e-8)
    assert r.stuck_fraction == pytest.approx(s.stuck_fraction, abs=1e-5)
    # the mirror without the pi shift, so it combines both symmetries
    m0 = steady_state(mirror(Dimensionless(k=k, phi=phi), shift=0.0), t_settle=SETTLE, fmu=fmu)
    assert m0.V == pytest.approx(-s.V, rel=1e-5, abs=1e-8)


@pytest.mark.parametrize("phi", [(0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (2.95, 0.0, 3.0), (1.0, 0.0, 2.0)])
def test_equal_friction_gives_no_drift(fmu, phi):
    s = steady_state(Dimensionless(k=1.0, phi=phi), t_settle=SETTLE, fmu=fmu)
    assert s.converged
    # the drift scale of these phases at k = 0.25 is 0.1 .. 0.45
    assert abs(s.V) < 1e-7


@pytest.mark.parametrize("k, phi, sticking", POINTS, ids=IDS)
def test_averaging_obeys_the_mirror(k, phi, sticking):
    p = Dimensionless(k=k, phi=phi)
    m = mirror(p)
    a = solve(p.eps, p.beta, p.Omega, p.k, p.phi)
    b = solve(m.eps, m.beta, m.Omega, m.k, m.phi)
    assert sorted(-s.V for s in b.solutions) == pytest.approx(sorted(s.V for s in a.solutions), abs=1e-7)
    assert [s.stable for s in sorted(b.solutions, key=lambda s: -s.V)] == \
        [s.stable for s in sorted(a.solutions, key=lambda s: s.V)]
    # the validity of the approximation is a property of the motion, not of which way is forward
    va, vb = validity((p.eps, p.beta, p.Omega, p.k, p.phi)), validity((m.eps, m.beta, m.Omega, m.k, m.phi))
    for key in ("eps_small", "beta_Omega2_O1", "y10_O1", "conditions_21"):
        assert va[key] == vb[key], key
    assert vb["y10_max"] == pytest.approx(va["y10_max"], rel=1e-12)


def test_averaging_drift_vanishes_at_equal_friction():
    for phi in [(0.0, 0.0, 3.0), (1.0, 0.0, 2.0)]:
        res = solve(PAPER.eps, PAPER.beta, PAPER.Omega, 1.0, phi)
        assert res.solutions and all(abs(s.V) < 1e-9 for s in res.solutions)


def test_cli_takes_k_above_one(fmu_path, capsys):
    p = mirror(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0)))
    args = ["--eps", repr(p.eps), "--beta", repr(p.beta), "--k", repr(p.k), "--phi", *map(repr, p.phi)]
    assert main(["steady", *args, "--json", "--fmu", str(fmu_path)]) == 0
    steady = json.loads(capsys.readouterr().out)
    assert steady["V"] == pytest.approx(-0.448, abs=0.002) and steady["parameters"]["k"] == 4.0
    assert main(["average", *args, "--json"]) == 0
    avg = json.loads(capsys.readouterr().out)
    assert avg["validity"]["conditions_21"] and [s["V"] < 0 for s in avg["solutions"]] == [True]
    # dimensional: the feet grip better forward than backward
    assert main(["steady", "--f-plus", "0.4", "--f-minus", "0.1", "--phi", "0", "0", "3", "--json",
                 "--fmu", str(fmu_path)]) == 0
    assert json.loads(capsys.readouterr().out)["V"] < -0.4


def test_sweep_takes_k_above_one(fmu_path):
    table = sweep.grid({"phi20": 0.0, "phi30": 3.0, "t_settle": 300.0}, {"k": [0.75, 1 / 0.75]})
    table.loc[1, "eps"], table.loc[1, "beta"] = PAPER.eps * 0.75, PAPER.beta / 0.75
    table.loc[1, "phi10"], table.loc[1, "phi20"], table.loc[1, "phi30"] = math.pi, math.pi, 3.0 + math.pi
    out = sweep.run_sweep(table, executor="serial", quiet=True, fmu_path=fmu_path)
    assert out["error"].isna().all()
    assert out.loc[1, "V"] == pytest.approx(-out.loc[0, "V"], rel=1e-8)
    assert out.loc[1, "V_averaging"] == pytest.approx(-out.loc[0, "V_averaging"], rel=1e-6)


def test_dimensional_mirror_swaps_the_friction_coefficients(fmu):
    d = Dimensional(phi0=(0.0, 0.0, 3.0))
    s = steady_state(d, t_settle=SETTLE, fmu=fmu)
    m = steady_state(Dimensional(f_plus=d.f_minus, f_minus=d.f_plus, phi0=tuple(x + math.pi for x in d.phi0)),
                     t_settle=SETTLE, fmu=fmu)
    assert m.V_mps == pytest.approx(-s.V_mps, rel=1e-8)
