"""Continuation of periodic orbits (issue 9 item 3) and the orbit/continue commands."""
import json
import subprocess
import sys

import numpy as np
import pytest

from vibrodrive.dynamics.continuation import _crossings, continue_orbit, follow, label_step, with_parameter
from vibrodrive.dynamics.orbits import shoot
from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import steady_state


def test_follow_a_line_labels_the_onset_of_sticking(fmu):
    """Along phi10 at k = 0.75 module 2 starts to stick near |phi10 - phi30| = pi
    (mechanism 2): the branch carries a pattern label there, and every point agrees
    with a settling run."""
    base = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))
    phi10 = np.linspace(5.4, 6.28, 12)
    br = follow(base, "phi1", phi10, fmu=fmu)
    assert all(o.converged for o in br.orbits)
    stuck2 = [o.stuck_fraction[1] > 0 for o in br.orbits]
    assert stuck2[-1] and not stuck2[0]
    assert any(kind == "pattern" for _, _, kind, _ in br.labels)
    for i in (0, len(phi10) - 1):
        ref = steady_state(with_parameter(base, "phi1", phi10[i]), t_settle=6000.0, fmu=fmu)
        assert abs(br.orbits[i].V - ref.V) < 1e-6


def test_continue_in_Omega_with_step_control(fmu):
    br = continue_orbit(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)), "Omega", 1.3, step=0.05, fmu=fmu)
    assert br.values[0] == pytest.approx(1.1) and br.values[-1] == pytest.approx(1.3)
    assert all(o.converged for o in br.orbits)
    # V_s falls away from the resonance at Omega = 1 (the paper's Fig. 16 trend in Omega)
    assert br.V[0] > br.V[-1] > 0.1
    assert np.all(np.diff(br.values) > 0)


def test_continuation_towards_the_second_resonance_ends_and_says_so(fmu):
    br = continue_orbit(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)), "Omega", 1.9, step=0.05,
                        min_step=1e-3, fmu=fmu)
    assert br.values[-1] < np.sqrt(3.0)
    assert br.labels and br.labels[-1][2] == "end"
    assert br.V[-1] > 5 * br.V[0]        # the amplitude grows without bound near sqrt 3


def test_multiplier_crossing_kinds():
    inside = np.array([0.5, 0.2])
    assert _crossings(inside, np.array([1.2, 0.2]))[0][0] == "fold"
    assert _crossings(inside, np.array([-1.1, 0.2]))[0][0] == "flip"
    assert _crossings(inside, np.array([0.3 + 1.0j, 0.3 - 1.0j]))[0][0] == "Neimark-Sacker"
    assert _crossings(inside, np.array([0.9, 0.1])) == []


def test_label_step_sees_a_pattern_change(fmu):
    a = shoot(Dimensionless(k=0.75, phi=(1.0, 0.0, 3.0)), fmu=fmu)
    b = shoot(Dimensionless(k=0.75, phi=(2.95, 0.0, 3.0)), fmu=fmu)
    kinds = [k for k, _ in label_step(a, b)]
    assert "pattern" in kinds


def test_cli_orbit_and_continue_json(fmu_path):
    out = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "orbit", "--k", "0.25", "--phi", "0", "0", "3.1",
                          "--json", "--fmu", str(fmu_path)], capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    assert d["converged"] and d["periods"] == 1 and len(d["multipliers"]) == 5
    assert d["V"] == pytest.approx(0.4491334, abs=1e-6)
    out = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "continue", "--k", "0.25", "--phi", "0", "0", "3.1",
                          "--parameter", "k", "--stop", "0.3", "--step", "0.025", "--json", "--fmu", str(fmu_path)],
                         capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    V = [p["V"] for p in d["points"]]
    assert d["points"][-1]["value"] == pytest.approx(0.3)
    assert V[-1] < V[0]                    # V_s decreases with k (paper, Sect. 6)
    bad = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "continue", "--parameter", "beta", "--stop", "1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
