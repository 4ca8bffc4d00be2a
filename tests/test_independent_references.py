"""The FMU against solutions that share none of its code (issue 12, item 2):

* vibrodrive.solvers.reference: scipy DOP853 with solve_ivp events, written from the SPEC;
* the closed-form single body (tests/closed_form.py), including a grazing amplitude
  at which an indicator's excursion across zero is shorter than a solver step;
* an energy balance whose friction work is integrated from the sampled outputs;
* the paper's fixed-step RK4 (vibrodrive.paper.fang_xu_2012.rk4).

Tolerances are about 20x the differences measured when the test was written
(noted beside each)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from closed_form import single_body
from vibrodrive.parameters import Dimensionless
from vibrodrive.solvers.reference import simulate_reference, stuck_time
from vibrodrive.paper.fang_xu_2012.rk4 import steady_state_rk4
from vibrodrive.fmu.simulation import averaging_window, simulate, steady_state

FIG17 = {"uncontrolled": (0.0, 0.0, 0.0), "optimal": (0.0, 0.0, 3.1)}


# ── vibrodrive.solvers.reference ────────────────────────────────────────────────────
def reference_window(p: Dimensionless, t_settle: float, periods: int):
    """V_s, stuck fractions and switches per module of the scipy solver over the
    FMU's own averaging window."""
    t0, tm, t1 = averaging_window(p.period, t_settle, periods)
    r = simulate_reference(p.eps, p.beta, p.Omega, p.k, p.phi, t1, t_eval=[t0, tm, t1])
    X = r.x.mean(axis=1)
    switches = tuple(sum(1 for t, j, _, _ in r.events if j == i and t0 < t <= t1) for i in range(3))
    return dict(V=(X[2] - X[0]) / (t1 - t0), stuck=tuple(stuck_time(r, t0, t1) / (t1 - t0)),
                switches=switches, t0=t0, t1=t1)


# (k, phi, t_settle, who sticks).  t = 300 is past the start-up of the stick patterns
# (the reference's own tests use it); the optimum's V_s needs 1500 (slow first mode).
REFERENCE_CASES = [
    (0.75, (0.0, 0.0, 3.0), 300.0, (False, True, False)),     # mechanism 2: module 2
    (0.75, (2.95, 0.0, 3.0), 300.0, (True, False, True)),     # mechanism 1: modules 1, 3
    (0.25, (0.0, 0.0, 3.1), 300.0, (False, False, False)),    # no sticking, transient
    (0.25, FIG17["uncontrolled"], 300.0, (False, False, False)),
    (0.25, FIG17["optimal"], 1500.0, (False, False, False)),
]


@pytest.mark.parametrize("k,phi,t_settle,sticks", REFERENCE_CASES,
                         ids=[f"k{c[0]}-phi{c[1][0]}_{c[1][2]}-t{c[2]:.0f}" for c in REFERENCE_CASES])
def test_fmu_matches_scipy_reference(fmu, k, phi, t_settle, sticks):
    p = Dimensionless(k=k, phi=phi)
    ref = reference_window(p, t_settle, 20)
    s = steady_state(p, t_settle=t_settle, periods=20, fmu=fmu)
    assert (s.t0, s.t1) == (ref["t0"], ref["t1"])
    # measured |dV| <= 4e-8, |d stuck| <= 6e-7
    assert s.V == pytest.approx(ref["V"], abs=1e-6)
    assert s.stuck_fraction == pytest.approx(ref["stuck"], abs=1e-5)
    assert s.switches_per_module == ref["switches"]
    assert tuple(f > 0.05 for f in s.stuck_fraction) == sticks
    assert s.switches >= 80  # the window is not a trivial one (measured 80 to 160)


LOOSE_CASES = [(0.75, (0.0, 0.0, 3.0)), (0.75, (2.95, 0.0, 3.0)), (0.25, (0.0, 0.0, 3.1)), (0.25, (0.0, 0.0, 0.0))]


@pytest.mark.parametrize("k,phi", LOOSE_CASES)
def test_loose_tolerance_keeps_v_s(fmu, k, phi):
    """tolerance = 1e-4 still gives V_s to 2e-4 relative (measured <= 6.6e-5), because
    steps stay below an eighth of the period whatever the error control allows (with
    T/2 the error is 2.6e-4 .. 3.3e-3).  The tight value is checked against the
    reference above."""
    p = Dimensionless(k=k, phi=phi)
    loose = steady_state(p, t_settle=300.0, tolerance=1e-4, fmu=fmu)
    tight = steady_state(p, t_settle=300.0, tolerance=1e-10, fmu=fmu)
    assert loose.V == pytest.approx(tight.V, rel=2e-4)
    assert loose.switches_per_module == tight.switches_per_module


def test_loose_tolerance_finds_every_switch_at_a_coupled_point(fmu):
    """Module 1 sticks for 98% of the window while its neighbour slides: at loose
    tolerances the steps are long, and module 1's excursions out of the friction cone
    are found only through the rate of its force, springs included.  (Found by a
    random search for a point that tells a wrong stuck-force rate apart.)"""
    p = Dimensionless(k=0.9, phi=(4.43, 1.68, 3.86), beta=2.3575710524170908)
    ref = reference_window(p, 100.0, 10)
    assert ref["switches"] == (20, 20, 40)
    for tolerance in (1e-4, 1e-6, 1e-8):
        s = steady_state(p, t_settle=100.0, periods=10, tolerance=tolerance, fmu=fmu)
        assert s.switches_per_module == ref["switches"], tolerance
        assert s.stuck_fraction == pytest.approx(ref["stuck"], abs=1e-3)


def test_fig17_optimum_from_both_solvers_is_the_papers():
    # the paper's 0.45 for phi = (0, 0, 3.1), from the reference alone (FMU: test_fmu)
    p = Dimensionless(k=0.25, phi=FIG17["optimal"])
    assert reference_window(p, 1500.0, 20)["V"] == pytest.approx(0.45, abs=0.005)


# ── closed-form single body ─────────────────────────────────────────────────
GRAZING_B = 1.3 / 36.3 * (1 + 1e-4)  # drive amplitude 1e-4 above F+ = 1.3 N: 2.6 ms excursions
MODULE_NAMES = ("x", "v", "mode", "switches", "time_stuck")


def fmu_history(fmu, values, times):
    names = [f"module[{i}].{n}" for i in (1, 2, 3) for n in MODULE_NAMES]
    fmu.start(values)
    rows = []
    for t in times:
        fmu.advance(float(t))
        rows.append(fmu.get(names))
    return np.array(rows).reshape(len(times), 3, len(MODULE_NAMES))


def compare_single_bodies(fmu, b, phis, c=130.0, tolerance=1e-8, v_eps=1e-10, t_end=20.0):
    """Per module: max |dx|, max |dv|, mode mismatches, switch counts and stuck times of
    the FMU and of the closed form, on a 0.01 s grid."""
    times = np.linspace(0.0, t_end, int(round(t_end / 0.01)) + 1)[1:]
    values = {"b": b, "c": c, "tolerance": tolerance, "v_eps": v_eps}
    values.update({f"phi0[{i + 1}]": ph for i, ph in enumerate(phis)})
    out = fmu_history(fmu, values, times)
    rows = []
    for i, ph in enumerate(phis):
        body = single_body(b=b, phi=ph, t_end=t_end)
        ref = np.array([body.at(t) for t in times])
        o = out[:, i]
        rows.append(dict(dx=np.abs(o[:, 0] - ref[:, 0]).max(), dv=np.abs(o[:, 1] - ref[:, 1]).max(),
                         mode_mismatch=int((o[:, 2] != ref[:, 2]).sum()),
                         switches=(int(o[-1, 3]), body.switches),
                         switches_on_grid=bool(np.array_equal(o[:, 3], [body.switches_until(t) for t in times])),
                         stuck=(o[-1, 4], body.time_stuck(t_end)), x_end=ref[-1, 0]))
    return rows


@pytest.mark.parametrize("b,dx,dv", [(1.0, 2e-6, 2e-6),      # pure slip; measured 1.7e-7, 1.9e-7
                                     (0.1, 2e-7, 1e-6)])     # stick-slip; measured 1.1e-8, 5.5e-8
def test_single_body_closed_form_default_tolerance(fmu, b, dx, dv):
    for row in compare_single_bodies(fmu, b, (0.0, 0.0, 0.0)):
        assert row["dx"] < dx and row["dv"] < dv
        assert row["mode_mismatch"] == 0 and row["switches_on_grid"]
        assert row["switches"][0] == row["switches"][1] == 70
        assert row["stuck"][0] == pytest.approx(row["stuck"][1], abs=1e-6)


def test_grazing_single_body_every_excursion_is_a_switch(fmu):
    """Each period F exceeds F+ for 2.6 ms only, less than the solver's step at the
    default tolerance: found only by the extremum search in find_event (a solver that
    compares signs at step ends sees 14 of the 70 switches)."""
    rows = compare_single_bodies(fmu, GRAZING_B, (0.0, 0.0, 0.0))
    for row in rows:
        assert row["switches"] == (70, 70)
        assert row["mode_mismatch"] == 0 and row["switches_on_grid"]


@pytest.mark.parametrize("phis,c", [((0.0, 0.0, 0.0), 130.0),
                                    # springs 1e-9 N/m: the modules move on their own, each
                                    # grazing at its own phase, so their events interleave
                                    ((0.0, 0.9, 2.3), 1e-9)],
                         ids=["one-body", "modules-graze-apart"])
def test_grazing_motion_matches_closed_form(fmu, phis, c):
    # tolerance 1e-12, v_eps 1e-14: the slides reach only 1.7e-7 m/s and 4e-10 m
    rows = compare_single_bodies(fmu, GRAZING_B, phis, c=c, tolerance=1e-12, v_eps=1e-14)
    for row in rows:
        assert row["switches"] == (70, 70)
        assert row["mode_mismatch"] == 0 and row["switches_on_grid"]
        assert 1e-8 < row["x_end"] < 2e-8          # 35 slides of 3.7e-10 m each
        assert row["dx"] < 3e-12 and row["dv"] < 3e-10      # measured 1.5e-13, 1.2e-11
        assert row["stuck"][0] == pytest.approx(row["stuck"][1], abs=1e-5)  # measured 6e-7


# ── energy balance from the sampled trajectory ──────────────────────────────
@pytest.mark.parametrize("k,phi", [(0.75, (0.0, 0.0, 3.0)), (0.75, (2.95, 0.0, 3.0)), (0.25, (0.0, 0.0, 3.1))])
def test_energy_balance_from_sampled_trajectory(fmu, k, phi):
    """d/dt (kinetic + spring energy of the bodies) = drive power - R v, integrated by
    the trapezoidal rule from the sampled v and R (R v is continuous: every mode change
    happens at v = 0).  R itself is checked against the friction law by mode, so a
    wrong friction force in the model cannot balance its own books."""
    p = Dimensionless(k=k, phi=phi)
    dt, t_end = 0.004, 120.0
    names = [f"module[{i}].{n}" for n in ("v", "R", "F", "mode") for i in (1, 2, 3)]
    frame = simulate(p, t_end=t_end, dt=dt, fmu=fmu, tolerance=1e-10,
                     outputs=names + ["eta[1]", "eta[2]", "W_friction"])
    t = frame["time"].to_numpy()
    v = frame[[f"module[{i}].v" for i in (1, 2, 3)]].to_numpy()
    R = frame[[f"module[{i}].R" for i in (1, 2, 3)]].to_numpy()
    F = frame[[f"module[{i}].F" for i in (1, 2, 3)]].to_numpy()
    mode = frame[[f"module[{i}].mode" for i in (1, 2, 3)]].to_numpy()
    # dimensionless units: friction eps k forward, -eps backward, F while stuck
    law = np.where(mode > 0, p.eps * p.k, np.where(mode < 0, -p.eps, F))
    assert np.abs(R - law).max() < 1e-12
    assert (mode == 0).any() or k < 0.5
    drive = p.eps * p.beta * p.Omega**2 * np.sin(p.Omega * t[:, None] + np.array(p.phi))
    trap = lambda y: np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])  # noqa: E731
    W_drive, W_friction = trap((drive * v).sum(axis=1)), trap((R * v).sum(axis=1))
    energy = 0.5 * (v**2).sum(axis=1) + 0.5 * (frame["eta[1]"] ** 2 + frame["eta[2]"] ** 2).to_numpy()
    residual = W_drive - W_friction - (energy - energy[0])
    assert W_friction[-1] > 0.1
    assert np.abs(residual).max() < 1e-5 * W_friction[-1]            # measured 4.5e-7 relative
    # the model's own bookkeeping agrees with the sampled integral
    assert np.abs(frame["W_friction"].to_numpy() - W_friction).max() < 1e-5 * W_friction[-1]  # 1.9e-7


# ── the paper's RK4 ─────────────────────────────────────────────────────────
def test_rk4_matches_fmu_at_fig17_pair(fmu):
    ps = [Dimensionless(k=0.25, phi=FIG17["uncontrolled"]), Dimensionless(k=0.25, phi=FIG17["optimal"])]
    V_rk4 = steady_state_rk4(ps, t_settle=1500.0, periods=20)
    V_fmu = [steady_state(p, t_settle=1500.0, periods=20, fmu=fmu).V for p in ps]
    # measured 0.107957 vs 0.107924 and 0.449111 vs 0.449133: RK4 h = 0.01 is within
    # 4e-5 of the event-located solution, and both are the paper's 0.107 and 0.45
    assert V_rk4 == pytest.approx(V_fmu, abs=2e-4)
    assert V_rk4[0] == pytest.approx(0.107, abs=0.002) and V_rk4[1] == pytest.approx(0.45, abs=0.005)
