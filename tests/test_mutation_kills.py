"""Small exact checks written for mutants mutmut found surviving (issue 12, item 4):
serialisations, thresholds at their boundary values, and the classifier's messages."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from vibrodrive.analysis.stickslip import ANTI_PHASE, IN_PHASE, PHASE_NEAR, STICK_MIN, classify, eta_correlation, phase_relation
from vibrodrive.theory.averaging import solve
from vibrodrive.theory.averaging_batch import solve_points
from vibrodrive.parameters import PAPER, Dimensional, Dimensionless
from vibrodrive.fmu.simulation import steady_state


def test_phase_relation_boundaries_are_inclusive():
    assert (IN_PHASE, ANTI_PHASE) == (0.5, -0.5)
    assert phase_relation(IN_PHASE) == "in-phase" and phase_relation(np.nextafter(IN_PHASE, 0)) == "mixed"
    assert phase_relation(ANTI_PHASE) == "anti-phase" and phase_relation(np.nextafter(ANTI_PHASE, 0)) == "mixed"
    assert phase_relation(0.0) == "mixed" and phase_relation(1.0) == "in-phase" and phase_relation(-1.0) == "anti-phase"


def test_eta_correlation_degenerate_and_exact():
    flat = pd.DataFrame({"eta[1]": [1.0, 1.0, 1.0], "eta[2]": [0.0, 1.0, 2.0]})
    assert math.isnan(eta_correlation(flat))                      # no variance: correlation undefined
    t = np.linspace(0, 10, 101)
    anti = pd.DataFrame({"eta[1]": np.sin(t), "eta[2]": -2 * np.sin(t) + 3})
    assert eta_correlation(anti) == pytest.approx(-1.0, abs=1e-12)
    ints = pd.DataFrame({"eta[1]": [0, 1, 2, 3], "eta[2]": [0, 1, 2, 4]})   # integer columns
    assert eta_correlation(ints) == pytest.approx(np.corrcoef([0, 1, 2, 3], [0, 1, 2, 4])[0, 1], rel=1e-12)


def test_classify_messages_and_boundaries():
    assert STICK_MIN == 0.01 and PHASE_NEAR == 0.5
    assert classify((0.0, 0.0, 0.0), None, (0.0, 0.0, 3.0)) == ("none", "no module sticks and conditions (21) hold")
    assert classify((STICK_MIN, 0.0, 0.0), None, (0.0, 0.0, 3.0))[0] == "none"   # exactly STICK_MIN: not stuck
    assert classify((0.2, 0.0, 0.3), -0.9, (2.95, 0.0, 3.0)) == \
        ("mechanism 1", "modules [1, 3] stick, eta anti-phase (corr -0.90), phi10 ~ phi30")
    assert classify((0.0, 0.2, 0.0), 0.95, (0.0, 0.0, 3.0)) == \
        ("mechanism 2", "modules [2] stick, eta in-phase (corr +0.95), |phi10 - phi30| ~ pi")
    assert classify((0.0, 0.2, 0.0), None, (0.0, 0.0, 3.0)) == ("other stick-slip", "modules [2] stick, eta unknown")
    # the phase difference is phi10 - phi30, halved: (3, 0, 0.1) is near pi apart, (1.0, 0, 2.0) is not
    assert classify((0.0, 0.2, 0.0), 0.95, (3.0, 0.0, 0.1))[0] == "mechanism 2"
    assert classify((0.3, 0.0, 0.0), -0.9, (1.0, 0.0, 2.0))[0] == "mechanism 1"      # |sin(-0.5)| = 0.48
    assert classify((0.3, 0.0, 0.0), -0.9, (1.0, 0.0, 3.5))[0] == "other stick-slip"  # |sin(-1.25)| = 0.95
    # exactly on |sin(d/2)| = PHASE_NEAR: not "near"
    d = 2 * math.asin(PHASE_NEAR)
    assert abs(math.sin(d / 2)) == PHASE_NEAR
    assert classify((0.3, 0.0, 0.0), -0.9, (d, 0.0, 0.0))[0] == "other stick-slip"
    assert classify((0.0, 0.3, 0.0), 0.9, (2 * math.acos(0.49), 0.0, 0.0))[0] == "mechanism 2"
    assert classify((0.0, 0.3, 0.0), 0.9, (2 * math.acos(0.51), 0.0, 0.0))[0] == "other stick-slip"


class _Avg:
    def __init__(self, diverged=False, stable=(), valid=True, message=""):
        self.diverged, self._stable, self.valid, self.message = diverged, list(stable), valid, message

    def stable_solutions(self):
        return self._stable


def test_classify_with_averaging():
    assert classify((0.0, 0.0, 0.0), None, (0, 0, 3), _Avg(stable=[])) == \
        ("averaging invalid", "no stable averaging solution")
    assert classify((0.0, 0.0, 0.0), None, (0, 0, 3), _Avg(diverged=True, stable=[1], message="resonance")) == \
        ("averaging invalid", "resonance")
    assert classify((0.0, 0.0, 0.0), None, (0, 0, 3), _Avg(stable=[1], valid=False, message="(21) fails")) == \
        ("averaging invalid", "(21) fails")
    assert classify((0.0, 0.0, 0.0), None, (0, 0, 3), _Avg(stable=[1])) [0] == "none"


def test_averaging_result_to_dict_round_trips_through_json():
    r = solve(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, (0.0, 0.0, 3.1))
    d = json.loads(json.dumps(r.to_dict()))
    assert d["params"] == {"eps": PAPER.eps, "beta": PAPER.beta, "Omega": PAPER.Omega, "k": 0.25,
                           "phi": [0.0, 0.0, 3.1], "cm_oscillation": False}
    assert d["valid"] == r.valid and d["diverged"] == r.diverged and d["message"] == r.message
    assert d["validity"] == json.loads(json.dumps(r.validity))
    assert len(d["solutions"]) == len(r.solutions) > 0
    for s, sd in zip(r.solutions, d["solutions"]):
        assert (sd["V"], sd["a"], sd["theta"], sd["stable"]) == (s.V, s.a, s.theta, s.stable)
        assert sd["eigenvalues"] == [[float(e.real), float(e.imag)] for e in s.eigenvalues]
        assert sd["rho"] == list(s.rho) and sd["modules"] == list(s.modules)


def test_steady_state_to_dict(fmu):
    s = steady_state(Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0)), t_settle=100.0, periods=4, fmu=fmu)
    d = s.to_dict()
    assert d == {"V": s.V, "stuck_fraction": list(s.stuck_fraction), "switches": s.switches,
                 "switches_per_module": list(s.switches_per_module), "converged": s.converged,
                 "V_halves": list(s.V_halves), "t0": s.t0, "t1": s.t1, "V_early": s.V_early,
                 "method": "settling", "message": ""}
    assert all(type(x) is int for x in d["switches_per_module"]) and type(d["switches"]) is int
    assert type(d["converged"]) is bool and all(type(x) is float for x in d["stuck_fraction"])
    dim = steady_state(Dimensional(f_plus=0.3, phi0=(0.0, 0.0, 3.0)), t_settle=100.0, periods=4, fmu=fmu)
    assert dim.to_dict()["V_mps"] == dim.V_mps and type(dim.V_mps) is float
    # halves in dimensionless units for a dimensional run too
    assert dim.V_halves == pytest.approx(s.V_halves, rel=1e-6)


def test_solve_points_equals_solve_off_the_figure_lines():
    """averaging_batch.solve_points is bit for bit averaging.solve (its rows iterate as
    `_newton` does) also off the lines test_averaging_points covers: phi10 = pi on Fig. 2's
    line, near the primary resonance, a large eps and k > 1, with and without the ripple."""
    pts = [(PAPER.eps, PAPER.beta, PAPER.Omega, 0.25, (math.pi, 0.0, 3.0)),
           (0.02, 5.01, 1.006, 0.33, (5.98, 1.0, 2.0)), (0.15, 7.28, 1.398, 0.27, (1.886, 0.5, 4.0)),
           (0.05, 2.87, 1.492, 0.61, (5.32, 2.0, 0.3)), (0.05, 5.49, 1.213, 1.4, (2.58, 0.0, 5.0))]
    for cm in (False, True):
        batch = solve_points(*(np.array([p[j] for p in pts]) for j in range(4)), np.array([p[4] for p in pts]),
                             cm_oscillation=cm)
        for p, b in zip(pts, batch):
            assert b.to_dict() == solve(*p, cm_oscillation=cm).to_dict()
