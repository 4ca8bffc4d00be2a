"""The co-simulation examples (issue 8 item 7): the towed-payload FMU on its own, the
two-FMU system from its SSP file in ecos and libcosim against the monolithic Modelica
model, the gait switch by a master's controller, and `python -m vibrodrive.coupling`."""
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy import extract
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from vibrodrive.coupling import payload as P
from vibrodrive.coupling.gait import gait_switch
from vibrodrive.coupling.__main__ import main

ROOT = Path(__file__).resolve().parents[1]
PAYLOAD_FMU = ROOT / "build" / P.PAYLOAD_FMU
M_S, MU_S, K_T, D_T, G = 1.0, 0.3, 5.0, 0.5, 10.0


@pytest.fixture(scope="module")
def payload_fmu():
    if not PAYLOAD_FMU.exists():
        pytest.fail(f"{PAYLOAD_FMU} is missing: run `make fmu`")
    return PAYLOAD_FMU


class Sledge:
    """The payload FMU driven directly, one instance per test."""
    def __init__(self, fmu, **start):
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="sledge")
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for k, v in start.items():
            self.slave.setReal([self.vr[k]], [v])
        self.t = 0.0

    def init(self):
        self.slave.exitInitializationMode()

    def step(self, h, **inputs):
        for k, v in inputs.items():
            self.slave.setReal([self.vr[k]], [v])
        self.slave.doStep(self.t, h)
        self.t += h

    def get(self, *names):
        return self.slave.getReal([self.vr[n] for n in names])


def scipy_sledge(x_in, v_in, t_end, t_eval):
    """The sledge with held inputs from rest, integrated by scipy with its stop events."""
    Fs = MU_S * M_S * G
    T = lambda y: K_T * (x_in - y[0]) + D_T * (v_in - y[1])        # noqa: E731
    t0, y, mode, out = 0.0, np.zeros(2), 0, {}
    while t0 < t_end:
        if mode == 0:
            mode = 1 if T(y) > Fs else (-1 if T(y) < -Fs else 0)
            if mode == 0:
                for t in t_eval[t_eval >= t0]:
                    out[t] = y.copy()
                break
        stop = lambda t, y, m=mode: y[1]                          # noqa: E731
        stop.terminal, stop.direction = True, -mode
        sol = solve_ivp(lambda t, y, m=mode: [y[1], (T(y) - m * Fs) / M_S], (t0, t_end), y, rtol=1e-12,
                        atol=1e-14, events=stop, dense_output=True, first_step=1e-6)
        for t in t_eval[(t_eval >= t0) & (t_eval <= sol.t[-1])]:
            out[t] = sol.sol(t)
        t0, y = sol.t[-1], sol.y[:, -1].copy()
        y[1], mode = 0.0, 0
    return np.array([out[t] for t in t_eval])


def test_payload_fmu_validates_and_passes_fmutool(payload_fmu):
    assert validate_fmu(str(payload_fmu)) == []
    tool = Path(sys.executable).with_name("fmutool")
    proc = subprocess.run([str(tool), "-input", str(payload_fmu), "-check"], capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "No semantic error" in out and "ERROR" not in out, out


@pytest.mark.parametrize("x_in, v_in", [(1.0, 0.0), (-1.5, 0.2), (0.9, 2.0)])
def test_payload_exact_solution_matches_scipy_and_does_not_depend_on_the_step(payload_fmu, x_in, v_in):
    """Held inputs: break free, slide, stop at a located v = 0, stick or slide back.
    One 6 s step and 600 steps of 0.01 s give the same trajectory (the solution is exact)."""
    t_eval = np.arange(1, 601) * 0.01
    ref = scipy_sledge(x_in, v_in, 6.0, t_eval)
    fine = Sledge(payload_fmu)
    fine.init()
    got, modes = [], set()
    for _ in t_eval:
        fine.step(0.01, x_in=x_in, v_in=v_in)
        got.append(fine.get("x_s", "v_s"))
        modes.add(fine.get("mode")[0])
    got = np.array(got)
    assert {0.0} < modes                               # it slid and it stuck
    assert np.abs(got - ref).max() < 1e-8
    coarse = Sledge(payload_fmu)
    coarse.init()
    coarse.step(6.0, x_in=x_in, v_in=v_in)
    assert coarse.get("x_s", "v_s") == pytest.approx(list(got[-1]), abs=1e-12)


def test_payload_sticks_while_the_tether_is_within_the_friction_cone(payload_fmu):
    s = Sledge(payload_fmu)
    s.init()
    s.step(5.0, x_in=0.59, v_in=0.0)                   # k_t * 0.59 = 2.95 N < mu_s m_s g = 3 N
    assert s.get("x_s", "v_s", "mode") == [0.0, 0.0, 0.0]
    assert s.get("F_tether")[0] == pytest.approx(-K_T * 0.59)   # the reaction on the robot
    s.step(0.1, x_in=0.61)                             # 3.05 N: breaks free forward
    assert s.get("mode")[0] == 1.0 and s.get("x_s")[0] > 0


def test_payload_refuses_an_overdamped_tether(payload_fmu):
    s = Sledge(payload_fmu, d_t=2 * np.sqrt(K_T * M_S) * 1.01)
    with pytest.raises(Exception):
        s.init()


@pytest.fixture(scope="module")
def reference():
    return P.reference()


@pytest.fixture(scope="module")
def ssp(tmp_path_factory, fmu_path, payload_fmu):
    return P.write_ssp(tmp_path_factory.mktemp("ssp") / "TowedPayload.ssp", fmu_path, payload_fmu)


def test_ecos_and_libcosim_run_the_ssp_alike_and_converge_at_first_order(ssp, reference):
    steps = (0.025, 0.0125)
    errors = []
    for h in steps:
        ecos, libcosim = P.run_ecos(ssp, h), P.run_libcosim(ssp, h)
        # the same Jacobi algorithm: the states agree to rounding.  F_tether is read back
        # with whatever inputs the master has written by then (ecos after the step, libcosim
        # before the next), so it is not compared.
        for key in [k for k in P.OBSERVED if k != ("payload", "F_tether")]:
            assert np.allclose(ecos.values[key], libcosim.values[key], rtol=1e-10, atol=1e-10), key
        errors.append(P.coupling_error(ecos, reference))
    # the payload slows the robot (without it X(10 s) is about 24.5 m)
    assert 8.0 < reference.values["robot", "X"][-1] < 11.0
    assert 0.85 < P.observed_order(steps, errors) < 1.3
    assert errors[-1] < 1.0


def test_gait_switch_by_the_masters_controller(fmu_path):
    r = gait_switch(fmu_path)
    assert r.shift == pytest.approx(3.1, abs=1e-9)
    assert r.V_before == pytest.approx(0.10792, abs=2e-4)
    assert r.V_after == pytest.approx(0.44913, abs=1e-3)
    assert r.t_done - r.t_switch == pytest.approx(10.0, abs=1.0)      # 3.1 / 0.31


def test_coupling_entry_writes_its_report_and_figures(tmp_path):
    assert main(["--results", str(tmp_path / "results"), "--quick"]) == 0
    text = (tmp_path / "results" / "COUPLING.md").read_text()
    order = float(re.search(r"Observed order .*?\*\*([0-9.]+)\*\*", text).group(1))
    assert 0.85 < order < 1.3
    for name in ("coupling_gait_switch.png", "coupling_towed_payload.png"):
        assert (tmp_path / "results" / "figures" / name).stat().st_size > 10000
