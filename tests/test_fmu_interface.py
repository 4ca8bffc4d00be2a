"""The C layer's interface: the generated header is the Python interface
table's, every output read through the binary is the value its definition gives
from the states, and the FMI state machine refuses what it must."""
import ctypes
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fmu_build"))
import model_description as md  # noqa: E402

STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))  # module 2 sticks, 1 and 3 slide both ways


def test_generated_header_is_the_interface_tables():
    assert (md.SRC / "interface.h").read_text() == md.c_header(), \
        "src/interface.h is stale: regenerate it with python -c 'import model_description as md; ...c_header()'"


def test_header_layout_matches_the_model_description_for_every_chain_length(tmp_path):
    """Compile a probe against the header for N = 2 and 5 and print what C sees."""
    probe = tmp_path / "probe.c"
    probe.write_text('#include <stdio.h>\n#include "interface.h"\n'
                     'int main(void) { printf("%d %d %d %d %d %d\\n", N_STATES, IX(1), IV(0), IW, '
                     'N_FMU_EVENT_INDICATORS, VR_MODULE_STRIDE * 2 + MF_R); return 0; }\n')
    for n in (2, 5):
        exe = tmp_path / f"probe{n}"
        subprocess.run(["gcc", "-std=c99", f"-DN_MODULES={n}", f"-I{md.SRC}", "-o", str(exe), str(probe)], check=True)
        n_states, ix1, iv0, iw, nz, vr_r2 = map(int, subprocess.check_output([str(exe)]).split())
        names = md.state_names(n)
        assert n_states == len(names)
        assert names[ix1] == "module[2].x" and names[iv0] == "module[1].v" and names[iw] == "W_actuator"
        description = md.model_description(n)
        assert f'numberOfEventIndicators="{nz}"' in description
        assert {v.name: v.vr for v in md.variables(n)}["module[2].R"] == vr_r2


# ---- every output against its definition ------------------------------------

def _expected(frame, d):
    """name -> (expected values, absolute tolerance) for every output and
    derivative of a three-module chain, from positions, velocities, modes and
    time only (cumulative outputs: from the sampled trajectory)."""
    t = frame["time"].to_numpy()
    x = np.column_stack([frame[f"module[{i}].x"] for i in (1, 2, 3)])
    v = np.column_stack([frame[f"module[{i}].v"] for i in (1, 2, 3)])
    mode = np.column_stack([frame[f"module[{i}].mode"] for i in (1, 2, 3)])
    Mt = d.M + d.m
    Fp, Fm = Mt * d.f_plus * d.g, Mt * d.f_minus * d.g
    spring = np.column_stack([d.c * (x[:, 1] - x[:, 0]), d.c * (x[:, 2] - 2 * x[:, 1] + x[:, 0]),
                              -d.c * (x[:, 2] - x[:, 1])])
    dt = np.diff(t)
    exp = {"X": (x.mean(axis=1), 1e-12), "V": (v.mean(axis=1), 1e-12),
           "eta[1]": (x[:, 1] - x[:, 0], 1e-12), "eta[2]": (x[:, 2] - x[:, 1], 1e-12)}
    P_act_total, P_fric_total = 0.0, 0.0
    for i in range(3):
        m = f"module[{i + 1}]."
        theta = d.omega * t + d.phi0[i]
        F = spring[:, i] + d.m * d.b * d.omega**2 * np.sin(theta)
        R = np.where(mode[:, i] == 1, Fp, np.where(mode[:, i] == -1, -Fm, F))
        accel = (F - R) / Mt
        xi_dot, xi_ddot = d.b * d.omega * np.cos(theta), -d.b * d.omega**2 * np.sin(theta)
        P_act = d.m * (accel + xi_ddot) * xi_dot
        P_act_total = P_act_total + P_act
        P_fric_total = P_fric_total + R * v[:, i]
        stuck = (mode[:, i] == 0).astype(float)
        exp.update({
            m + "F_spring": (spring[:, i], 1e-12), m + "F": (F, 1e-12), m + "R": (R, 1e-12),
            m + "xi": (d.b * np.sin(theta), 1e-12), m + "P_friction": (R * v[:, i], 1e-12),
            m + "P_actuator": (P_act, 1e-12),
            f"der({m}x)": (np.where(mode[:, i] == 0, 0.0, v[:, i]), 1e-12), f"der({m}v)": (accel, 1e-12),
            # cumulative: sampled finely enough that every phase is seen
            m + "time_stuck": (np.concatenate([[0], np.cumsum(0.5 * (stuck[1:] + stuck[:-1]) * dt)]), 0.02),
            m + "switches": (np.concatenate([[0], np.cumsum(mode[1:, i] != mode[:-1, i])]), 0.5),
            m + "x": (np.concatenate([[0], np.cumsum(0.5 * (v[1:, i] + v[:-1, i]) * dt)]), 1e-3),
            m + "mode": (np.where(v[:, i] > 0, 1, np.where(v[:, i] < 0, -1, mode[:, i])), 0),
            m + "theta": (theta, 1e-12), f"der({m}theta)": (np.full_like(t, d.omega), 0),
        })
    exp["der(W_actuator)"] = (P_act_total, 1e-12)
    trapz = lambda p: np.concatenate([[0], np.cumsum(0.5 * (p[1:] + p[:-1]) * dt)])  # noqa: E731
    exp["W_actuator"] = (trapz(P_act_total), 2e-3)
    exp["W_friction"] = (trapz(P_fric_total), 2e-3)
    exp["W_external"] = exp["der(W_external)"] = (np.zeros_like(t), 0)  # no external force in this run
    exp["module[1].v"] = exp["module[2].v"] = exp["module[3].v"] = None  # the states themselves
    # the solver's sensitivities are off unless asked for (tests/test_sensitivity.py)
    exp["grazing_switches"] = (np.zeros_like(t), 0)
    exp.update({f"sensitivity[{k}]": (np.zeros_like(t), 0) for k in range(1, 37)})
    return exp


def _mismatches(frame, d):
    bad = []
    for name, spec in _expected(frame, d).items():
        if spec is None:
            continue
        value, tol = spec
        error = np.abs(frame[name].to_numpy() - value).max()
        if not error <= tol * max(1.0, np.abs(value).max()):
            bad.append(f"{name}: off by {error:g}")
    return bad


@pytest.fixture(scope="module")
def run(fmu):
    names = [v.name for v in read_model_description(str(fmu.path)).modelVariables
             if v.causality == "output" or v.name.startswith("der(") or v.name in md.state_names(3)]
    frame = simulate(STICK_SLIP, t_end=40.0, dt=0.005, outputs=names, fmu=fmu, tolerance=1e-10)
    return names, frame, STICK_SLIP.to_dimensional()


def test_every_output_is_checked(run):
    names, frame, d = run
    assert set(names) == set(_expected(frame, d))  # a new output needs its definition here
    assert set(np.unique(frame["module[2].mode"])) == {-1, 0, 1}  # every branch of R is exercised


def test_every_output_through_the_binary_is_its_definition(run):
    names, frame, d = run
    assert _mismatches(frame, d) == []


@pytest.mark.parametrize("a, b", [("module[1].R", "module[1].F"), ("module[2].R", "module[2].F"),
                                  ("module[3].P_friction", "module[3].P_actuator"), ("X", "V"),
                                  ("module[2].xi", "module[3].xi"), ("W_friction", "W_actuator")])
def test_swapped_value_references_would_be_caught(run, a, b):
    names, frame, d = run
    swapped = frame.copy()
    swapped[a], swapped[b] = frame[b], frame[a]
    assert any(n.startswith(a + ":") or n.startswith(b + ":") for n in _mismatches(swapped, d))


# ---- the state table and argument checks, through the C API ------------------

@pytest.fixture
def api(fmu_path, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model, FMU2Slave
    m = read_model_description(str(fmu_path))
    unzipped = extract(str(fmu_path), unzipdir=str(tmp_path / "x"))
    made = []

    def make(kind):
        cls = FMU2Model if kind == "ME" else FMU2Slave
        f = cls(guid=m.guid, unzipDirectory=unzipped, modelIdentifier=m.coSimulation.modelIdentifier)
        f.instantiate()
        made.append(f)
        return f
    yield make, {v.name: v.valueReference for v in m.modelVariables}
    for f in made:
        f.freeInstance()


def raw(fmu, name, *argtypes):
    fn = getattr(fmu.dll, name)
    fn.argtypes, fn.restype = [ctypes.c_void_p, *argtypes], ctypes.c_int
    return lambda *a: fn(fmu.component, *a)


OK, ERROR = 0, 3
NX = len(md.state_names(3))
VRS = ctypes.POINTER(ctypes.c_uint)
REALS = ctypes.POINTER(ctypes.c_double)


def test_calls_outside_their_states_are_refused(api):
    make, vr = api
    cs = make("CS")
    X = (ctypes.c_uint * 1)(vr["X"])
    out = (ctypes.c_double * 1)()
    get_real = raw(cs, "fmi2GetReal", VRS, ctypes.c_size_t, REALS)
    assert get_real(X, 1, out) == ERROR                                         # Instantiated
    assert raw(cs, "fmi2Terminate")() == ERROR
    assert raw(cs, "fmi2DoStep", ctypes.c_double, ctypes.c_double, ctypes.c_int)(0.0, 1.0, 1) == ERROR
    assert raw(cs, "fmi2ExitInitializationMode")() == ERROR
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    assert raw(cs, "fmi2SetupExperiment", ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int,
               ctypes.c_double)(0, 0.0, 0.0, 0, 0.0) == ERROR                   # only in Instantiated
    cs.exitInitializationMode()
    assert get_real(X, 1, out) == OK
    assert raw(cs, "fmi2GetDerivatives", REALS, ctypes.c_size_t)((ctypes.c_double * NX)(), NX) == ERROR  # ME on CS
    assert raw(cs, "fmi2EnterInitializationMode")() == ERROR
    cs.terminate()
    assert raw(cs, "fmi2DoStep", ctypes.c_double, ctypes.c_double, ctypes.c_int)(0.0, 1.0, 1) == ERROR
    assert get_real(X, 1, out) == OK                                             # reading after Terminate is fine
    me = make("ME")
    assert raw(me, "fmi2GetDerivatives", REALS, ctypes.c_size_t)((ctypes.c_double * NX)(), NX) == ERROR  # Instantiated
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()                                                 # -> Event Mode
    assert raw(me, "fmi2SetContinuousStates", REALS, ctypes.c_size_t)((ctypes.c_double * NX)(), NX) == ERROR
    assert raw(me, "fmi2CompletedIntegratorStep", ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)(
        1, None, None) == ERROR
    assert raw(me, "fmi2DoStep", ctypes.c_double, ctypes.c_double, ctypes.c_int)(0.0, 1.0, 1) == ERROR
    me.enterContinuousTimeMode()
    assert raw(me, "fmi2NewDiscreteStates", ctypes.c_void_p)(None) == ERROR       # Continuous-Time Mode


def test_null_arrays_and_wrong_counts_are_refused(api):
    make, vr = api
    me = make("ME")
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()
    get_real = raw(me, "fmi2GetReal", VRS, ctypes.c_size_t, REALS)
    X = (ctypes.c_uint * 1)(vr["X"])
    assert get_real(None, 1, (ctypes.c_double * 1)()) == ERROR
    assert get_real(X, 1, None) == ERROR
    assert get_real(None, 0, None) == OK
    assert get_real((ctypes.c_uint * 1)(999), 1, (ctypes.c_double * 1)()) == ERROR  # no such variable
    for fn in ("fmi2GetDerivatives", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates"):
        f = raw(me, fn, REALS, ctypes.c_size_t)
        assert f((ctypes.c_double * 8)(), 6) == ERROR and f(None, 7) == ERROR and f((ctypes.c_double * NX)(), NX) == OK
    z = raw(me, "fmi2GetEventIndicators", REALS, ctypes.c_size_t)
    assert z((ctypes.c_double * 9)(), 8) == ERROR and z((ctypes.c_double * 9)(), 9) == OK
    set_real = raw(me, "fmi2SetReal", VRS, ctypes.c_size_t, REALS)
    assert set_real((ctypes.c_uint * 1)(vr["c"]), 1, (ctypes.c_double * 1)(5.0)) == ERROR  # parameter after init
    assert set_real((ctypes.c_uint * 1)(vr["X"]), 1, (ctypes.c_double * 1)(5.0)) == ERROR  # an output
    assert raw(me, "fmi2GetInteger", VRS, ctypes.c_size_t, ctypes.c_void_p)(X, 1, None) == ERROR
