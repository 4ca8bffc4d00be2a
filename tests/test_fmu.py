"""The FMU as an FMU: valid, consistent between its interfaces and with its own
sources, independent of the communication step, and safe on bad input."""
import contextlib
import io
import json
import math
import shutil
from pathlib import Path
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from vibrodrive import cli
from vibrodrive.parameters import Dimensional, Dimensionless
from vibrodrive.fmu.simulation import simulate, steady_state, steady_state_model_exchange

STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))  # module 2 sticks


def test_validate_fmu_reports_nothing(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_model_description_validates_against_fmi2_schema(fmu_path):
    from pathlib import Path

    import fmpy
    from lxml import etree
    schema_dir = Path(fmpy.__file__).parent / "schema" / "fmi2"
    schema = etree.XMLSchema(etree.parse(str(schema_dir / "fmi2ModelDescription.xsd")))
    with zipfile.ZipFile(fmu_path) as z:
        doc = etree.fromstring(z.read("modelDescription.xml"))
    assert schema.validate(doc), schema.error_log


def test_fmu_contents_and_interface(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
    assert "binaries/linux64/VibroDrive_ThreeModuleSystem.so" in names
    assert {"sources/model.c", "sources/solver.c", "sources/fmi2.c", "sources/model.h"} <= names
    md = read_model_description(str(fmu_path))
    assert md.modelExchange and md.coSimulation
    assert md.numberOfEventIndicators == 9
    assert len(md.derivatives) == 11  # x, v, theta per module, W_actuator, W_external
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real" and v.name not in ("N",):
            assert v.unit, f"{v.name} has no unit"
    units = {u.name for u in md.unitDefinitions}
    assert {"kg", "m", "m/s", "N", "J", "rad"} <= units


def test_every_variable_reads_back_its_start_value(fmu, fmu_path):
    """The value references of the generator and of model.h are the same layout."""
    md = read_model_description(str(fmu_path))
    fmu.start({})
    for v in md.modelVariables:
        if v.start is not None:
            assert fmu.get([v.name])[0] == pytest.approx(float(v.start)), v.name
    # and setting by name reaches the right variable
    fmu.start({"phi0[3]": 1.25, "c": 17.0})
    assert list(fmu.get(["phi0[3]", "c", "phi0[1]"])) == [1.25, 17.0, 0.0]


def test_co_simulation_and_model_exchange_agree_on_stick_slip(fmu):
    cs = steady_state(STICK_SLIP, tolerance=1e-10, fmu=fmu)
    me = steady_state_model_exchange(STICK_SLIP, rtol=1e-10)
    assert cs.stuck_fraction[1] > 0.05  # the case really has stick-slip
    assert abs(cs.V - me.V) < 1e-4
    assert cs.switches_per_module == me.switches_per_module
    assert np.allclose(cs.stuck_fraction, me.stuck_fraction, atol=1e-4)


@pytest.mark.parametrize("phi, paper", [((0.0, 0.0, 0.0), 0.107), ((0.0, 0.0, 3.1), 0.45)])
def test_paper_fig17_velocities(fmu, phi, paper):
    # 3000: at the optimum V still moves by 5e-4 between t = 750 and 1500 (not converged)
    result = steady_state(Dimensionless(k=0.25, phi=phi), t_settle=3000.0, fmu=fmu)
    assert result.converged
    assert result.V == pytest.approx(paper, rel=0.01)


def test_paper_stick_slip_claims(fmu):
    # k = 0.75, phi = (0, 0, 3): module 2 sticks in every period, 1 and 3 never
    r = steady_state(STICK_SLIP, fmu=fmu)
    assert r.stuck_fraction[0] == 0 and r.stuck_fraction[2] == 0
    assert r.stuck_fraction[1] > 0.05
    assert r.switches_per_module[1] >= 2 * 20  # at least one stick and one release per period
    # k = 0.75, phi = (2.95, 0, 3): modules 1 and 3 stick, module 2 does not
    r = steady_state(Dimensionless(k=0.75, phi=(2.95, 0.0, 3.0)), fmu=fmu)
    assert r.stuck_fraction[0] > 0.05 and r.stuck_fraction[2] > 0.05
    assert r.stuck_fraction[1] == 0
    # k = 0.25, phi = (0, 0, 3): no module sticks
    r = steady_state(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0)), fmu=fmu)
    assert r.stuck_fraction == (0.0, 0.0, 0.0)


def _V_with_communication_step(fmu, params, step, tolerance):
    from vibrodrive.fmu.simulation import averaging_window
    t0, _, t1 = averaging_window(params.period, 300.0, 10)
    fmu.start_dimensional(params.to_dimensional(), tolerance)
    n = 0
    X0 = None
    for target in (t0, t1):
        while fmu.time < target:
            fmu.advance(min(fmu.time + step, target))
            n += 1
        if X0 is None:
            X0 = fmu.get(["X"])[0]
    return (fmu.get(["X"])[0] - X0) / (t1 - t0)


def test_communication_step_does_not_change_the_trajectory(fmu):
    tolerance = 1e-8
    # The integrator keeps its own grid and serves communication points from the
    # dense output, so the trajectory is in fact the same to the last bit; the
    # promise is agreement within the tolerance.
    values = [_V_with_communication_step(fmu, STICK_SLIP, h, tolerance) for h in (0.001, 0.01, 0.1, 1.0, 10.0, 100.0)]
    assert max(values) - min(values) <= tolerance * max(1.0, abs(values[0]))


def test_simultaneous_switches_are_one_event(fmu):
    """With equal phases the three modules are one body: identical motion, the
    same switch count, and no spring ever stretched."""
    frame = simulate(Dimensionless(k=0.25, phi=(1.0, 1.0, 1.0)), t_end=60.0, dt=0.1, fmu=fmu)
    assert (frame["eta[1]"] == 0).all() and (frame["eta[2]"] == 0).all()
    assert (frame["module[1].mode"] == frame["module[3].mode"]).all()
    r = steady_state(Dimensionless(k=0.75, phi=(1.0, 1.0, 1.0)), t_settle=100.0, fmu=fmu)
    assert r.switches_per_module[0] == r.switches_per_module[1] == r.switches_per_module[2] > 0


def test_stuck_module_has_exactly_zero_velocity(fmu):
    frame = simulate(STICK_SLIP, t_end=200.0, dt=0.05, fmu=fmu)
    stuck = frame["module[2].mode"] == 0
    assert stuck.sum() > 100
    assert (frame.loc[stuck, "module[2].v"] == 0.0).all()
    assert np.allclose(frame.loc[stuck, "module[2].R"], frame.loc[stuck, "module[2].F"])


def test_energy_balance(fmu):
    """Actuator work = friction dissipation + change of kinetic and spring energy.
    W_actuator is integrated, W_friction is exact from positions: an independent check."""
    p = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))
    d = p.to_dimensional()
    frame = simulate(p, t_end=300.0, dt=1.0, fmu=fmu, tolerance=1e-10,
                     outputs=["W_actuator", "W_friction", "eta[1]", "eta[2]"]
                     + [f"module[{i}].v" for i in (1, 2, 3)] + [f"module[{i}].xi" for i in (1, 2, 3)])
    t = frame["time"].to_numpy()
    energy = 0.5 * d.c * (frame["eta[1]"] ** 2 + frame["eta[2]"] ** 2)
    for i, phi in enumerate(d.phi0, start=1):
        v = frame[f"module[{i}].v"]
        xi_dot = d.b * d.omega * np.cos(d.omega * t + phi)
        energy += 0.5 * d.M * v**2 + 0.5 * d.m * (v + xi_dot) ** 2
    residual = frame["W_actuator"] - frame["W_friction"] - (energy - energy[0])
    assert frame["W_friction"].iloc[-1] > 0
    assert np.abs(residual).max() < 1e-6 * frame["W_friction"].iloc[-1]


def test_chattering_regression_k075_phi003(fmu):
    """Used to stop with 'more than 1000 events at t = 649.89': a stuck module's
    indicator re-evaluated at the rounded event time fell back across zero."""
    r = steady_state(STICK_SLIP, tolerance=1e-8, fmu=fmu)
    assert r.converged


def test_module_left_exactly_on_the_friction_limit_does_not_chatter(fmu):
    """Used to stop with 'more than 1000 events at t = 2.5059': the root finder left
    modules 1 and 2 with F == F+ to the last bit; the stick test sent them forward
    (F - F+ >= 0), the rest rule back to stuck (F > F+ needed to slide), forever.
    phi10 = 2 pi and phi10 = 0 are the same gait: their V_s must agree."""
    base = Dimensional(f_minus=0.8, f_plus=0.76)
    wrapped = Dimensional(f_minus=0.8, f_plus=0.76, phi0=(2 * math.pi, 0.0, 3.1)).to_dimensionless()
    plain = Dimensional(f_minus=0.8, f_plus=0.76, phi0=(0.0, 0.0, 3.1)).to_dimensionless()
    a = steady_state(wrapped, t_settle=100.0, periods=4, fmu=fmu)
    b = steady_state(plain, t_settle=100.0, periods=4, fmu=fmu)
    assert base.f_plus / base.f_minus == pytest.approx(0.95)
    assert a.V == pytest.approx(b.V, rel=1e-9, abs=1e-12) and a.switches == b.switches
    assert a.stuck_fraction[1] > 0.1   # module 2 sticks: the case exercises the stick test


def test_driver_reuse_gives_identical_results(fmu):
    a = steady_state(STICK_SLIP, t_settle=100.0, fmu=fmu)
    steady_state(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)), t_settle=100.0, fmu=fmu)
    b = steady_state(STICK_SLIP, t_settle=100.0, fmu=fmu)
    assert a.V == b.V and a.stuck_fraction == b.stuck_fraction


BAD_RUN = """
import sys
from fmpy import read_model_description
from vibrodrive.fmu import FMUDriver, FMUError
d = FMUDriver(sys.argv[1])
name, value = sys.argv[2], float(sys.argv[3])
try:
    d.start({name: value})
except FMUError as e:
    print("ERROR:", e)
    sys.exit(3)
print("accepted")
"""


@pytest.mark.parametrize("name, value, words", [
    ("M", 0.0, ["M", "> 0"]), ("m", -0.3, ["m", ">= 0"]), ("c", -1.0, ["c"]),
    ("f_minus", -0.1, ["f_minus"]), ("f_plus", -0.1, ["f_plus"]), ("tolerance", -1e-8, ["tolerance"]),
    ("omega", float("nan"), ["omega", "finite"]), ("phi0[2]", float("inf"), ["phi0[2]", "finite"]),
    ("g", 0.0, ["g"]),
])
def test_bad_parameter_is_an_error_not_a_crash(fmu_path, name, value, words):
    proc = subprocess.run([sys.executable, "-c", BAD_RUN, str(fmu_path), name, repr(value)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    for w in words:
        assert w in proc.stdout


def test_fmu_rebuilt_from_its_sources_gives_the_same_result(fmu_path, tmp_path, fmu):
    if shutil.which("cmake") is None:
        pytest.skip("cmake is needed by fmpy compile")
    copy = tmp_path / "rebuilt.fmu"
    shutil.copy(fmu_path, copy)
    with zipfile.ZipFile(copy) as z:  # drop the shipped binary so the result can only come from sources/
        entries = {n: z.read(n) for n in z.namelist() if not n.startswith("binaries/")}
    with zipfile.ZipFile(copy, "w") as z:
        for n, data in entries.items():
            z.writestr(n, data)
    subprocess.run([sys.executable, "-m", "fmpy.cli", "compile", str(copy)], check=True,
                   capture_output=True, timeout=300)
    with zipfile.ZipFile(copy) as z:
        assert any(n.startswith("binaries/linux64/") for n in z.namelist())
    from vibrodrive.fmu import FMUDriver
    with FMUDriver(copy) as rebuilt:
        a = steady_state(STICK_SLIP, t_settle=200.0, fmu=rebuilt)
    b = steady_state(STICK_SLIP, t_settle=200.0, fmu=fmu)
    assert a.V == pytest.approx(b.V, rel=1e-12, abs=1e-14)
    assert a.switches_per_module == b.switches_per_module


def test_model_exchange_loop_with_fmpy_runs_through_sticking(fmu_path):
    """fmpy's own ME loop (CVode, sign changes at step ends) must not stall on the
    indicators of a stuck module, nor miss its release."""
    p = STICK_SLIP
    r = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", start_values=p.to_dimensional().fmu_values(),
                     stop_time=100.0, output_interval=0.05, output=["module[2].mode", "module[2].v"])
    modes = r["module[2].mode"]
    assert (modes == 0).any() and (modes == 1).any()
    assert (r["module[2].v"][modes == 0] == 0).all()


def test_cli_steady_json_paper_optimum():
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "steady", "--k", "0.25", "--phi", "0", "0", "3.1",
                           "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert {"V", "stuck_fraction", "switches", "converged"} <= set(d)
    assert d["V"] == pytest.approx(0.45, rel=0.01) and len(d["stuck_fraction"]) == 3


def test_cli_steady_dimensional_reports_metres_per_second():
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "steady", "--f-plus", "0.1", "--phi", "0", "0",
                           "3.1", "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    # the dimensional paper case is the same motion: V in m/s = V* x L x sqrt(c/(M+m))
    L = math.sqrt(2) * 0.3 * 121 / abs(1.3 * 121 - 130)
    assert d["V"] == pytest.approx(0.449, rel=2e-3)
    assert d["V_mps"] == pytest.approx(d["V"] * L * 10.0, rel=1e-9)


@pytest.mark.parametrize("args, option", [
    (["--eps", "-1"], "--eps"), (["--k", "abc"], "--k"), (["--phi", "0", "1"], "--phi"),
    (["--M", "-2"], "--M"), (["--periods", "1"], "--periods"), (["--k", "0.5", "--c", "100"], "--k"),
    (["--t-settle", "nan"], "--t-settle"), (["--m", "0"], "--m"), (["--omega", "10"], "--omega"),
    (["--fmu", str(Path(__file__).resolve().parents[1] / "README.md")], "--fmu"), (["--tolerance", "2"], "--tolerance"),
    (["--fmu", "/nonexistent.fmu"], "--fmu"),
    (["simulate", "--t-end", "1e300", "--dt", "1e-300"], "--t-end"),
    (["simulate", "--dt", "0"], "--dt"), (["average", "--beta", "-1"], "--beta"),
    (["compare", "--line", "phi10=0:1"], "--line"),
])
def test_cli_bad_input_is_one_line_and_status_2(args, option):
    command = args[:1] if args[0] in ("simulate", "average", "compare") else ["steady"]
    args = args[1:] if args[0] in ("simulate", "average", "compare") else args
    # in-process (the entry point itself runs as a subprocess in the tests above)
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            rc = cli.main([*command, *args])
        except SystemExit as e:
            rc = e.code
    assert rc == 2
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and option in lines[0], err.getvalue()
    assert "Traceback" not in err.getvalue() and out.getvalue() == ""


def test_cli_simulate_writes_csv(tmp_path):
    out = tmp_path / "run.csv"
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "simulate", "--k", "0.75", "--phi", "0", "0", "3",
                           "--t-end", "20", "--dt", "0.5", "--out", str(out)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    import pandas as pd
    frame = pd.read_csv(out)
    assert len(frame) == 41 and frame["time"].iloc[-1] == 20.0
    assert {"X", "V", "module[2].mode", "module[1].R"} <= set(frame.columns)


def test_chain_length_is_a_build_flag(tmp_path):
    """N_MODULES = 5: a valid FMU whose five modules, driven in phase, move as one body."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "five.fmu"
    subprocess.run([sys.executable, str(root / "fmu_build" / "build.py"), "--modules", "5", "--out", str(out)],
                   check=True, capture_output=True, timeout=120)
    assert validate_fmu(str(out)) == []
    md = read_model_description(str(out))
    assert md.numberOfEventIndicators == 15 and len(md.derivatives) == 17
    values = {f"phi0[{i}]": 0.7 for i in range(1, 6)}
    r = simulate_fmu(str(out), start_values=values, stop_time=5.0, output_interval=0.1,
                     output=[f"module[{i}].x" for i in range(1, 6)] + ["eta[4]"])
    assert np.all(r["eta[4]"] == 0)
    assert np.all(r["module[1].x"] == r["module[5].x"]) and np.abs(r["module[3].x"]).max() > 0
    # its sources/ rebuild the same five-module binary (they carry N_MODULES and the GUID)
    if shutil.which("cmake"):
        with zipfile.ZipFile(out) as z:
            entries = {n: z.read(n) for n in z.namelist() if not n.startswith("binaries/")}
        rebuilt = tmp_path / "five_rebuilt.fmu"
        with zipfile.ZipFile(rebuilt, "w") as z:
            for n, data in entries.items():
                z.writestr(n, data)
        subprocess.run([sys.executable, "-m", "fmpy.cli", "compile", str(rebuilt)], check=True,
                       capture_output=True, timeout=300)
        r2 = simulate_fmu(str(rebuilt), start_values=values, stop_time=5.0, output_interval=0.1,
                          output=["module[5].x"])
        assert np.array_equal(r2["module[5].x"], r["module[5].x"])


def test_guid_changes_with_the_interface():
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_build"))
    import model_description as md
    guids = {md.read_guid(md.model_description(n)) for n in (2, 3, 5)}
    assert len(guids) == 3


def test_outputs_obey_their_defining_relations(fmu):
    """Every output read through its own value reference satisfies the equation
    that defines it (catches swapped value references among the outputs)."""
    p = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))
    d = p.to_dimensional()
    names = (["X", "V", "eta[1]", "eta[2]"]
             + [f"module[{i}].{f}" for i in (1, 2, 3)
                for f in ("x", "v", "mode", "R", "F", "F_spring", "xi", "P_friction", "P_actuator")])
    frame = simulate(p, t_end=120.0, dt=0.37, outputs=names, fmu=fmu)
    t = frame["time"].to_numpy()
    x = np.column_stack([frame[f"module[{i}].x"] for i in (1, 2, 3)])
    v = np.column_stack([frame[f"module[{i}].v"] for i in (1, 2, 3)])
    assert np.allclose(frame["X"], x.mean(axis=1)) and np.allclose(frame["V"], v.mean(axis=1))
    assert np.allclose(frame["eta[1]"], x[:, 1] - x[:, 0]) and np.allclose(frame["eta[2]"], x[:, 2] - x[:, 1])
    spring = [d.c * (x[:, 1] - x[:, 0]), d.c * (x[:, 2] - 2 * x[:, 1] + x[:, 0]), -d.c * (x[:, 2] - x[:, 1])]
    Fp, Fm = (d.M + d.m) * d.f_plus * d.g, (d.M + d.m) * d.f_minus * d.g
    for i, phi in enumerate(d.phi0, start=1):
        m = f"module[{i}]."
        s = np.sin(d.omega * t + phi)
        assert np.allclose(frame[m + "xi"], d.b * s, atol=1e-12)
        assert np.allclose(frame[m + "F_spring"], spring[i - 1], atol=1e-12)
        assert np.allclose(frame[m + "F"], spring[i - 1] + d.m * d.b * d.omega**2 * s, atol=1e-12)
        mode = frame[m + "mode"].to_numpy()
        R = np.where(mode == 1, Fp, np.where(mode == -1, -Fm, frame[m + "F"]))
        assert np.allclose(frame[m + "R"], R, atol=1e-12)
        assert np.allclose(frame[m + "P_friction"], R * v[:, i - 1], atol=1e-12)
        accel = (frame[m + "F"] - R) / (d.M + d.m)
        xi_dot, xi_ddot = d.b * d.omega * np.cos(d.omega * t + phi), -d.b * d.omega**2 * s
        assert np.allclose(frame[m + "P_actuator"], d.m * (accel + xi_ddot) * xi_dot, atol=1e-12)
    assert set(np.unique(frame["module[2].mode"])) == {-1, 0, 1}


SOLVER_PROBE = r"""
#include <stdio.h>
#include <stdlib.h>
#include "model.h"
#include "solver.h"
/* Runs the co-simulation solver directly and prints its event count beside the
 * modules' switch counts: with all phases equal, three modules switching
 * together must be one event each time. */
int main(int argc, char **argv) {
    Model m = {0};
    Solver s;
    char msg[256];
    model_default_parameters(&m.p);
    for (int i = 0; i < N_MODULES; i++) m.p.phi0[i] = atof(argv[1]);
    m.p.f_plus = atof(argv[2]);
    model_initialize(&m, 0.0);
    solver_start(&s, &m, 0.0);
    if (!solver_advance(&s, &m, 20.0, msg, sizeof msg)) { printf("error %s\n", msg); return 1; }
    printf("%ld %d %d %d\n", s.events, m.switches[0], m.switches[1], m.switches[2]);
    return 0;
}
"""


def test_simultaneous_switches_are_counted_as_one_event(tmp_path):
    """White-box: the solver's own event counter, with all three modules in phase."""
    from pathlib import Path
    src = Path(__file__).resolve().parents[1] / "fmu_build" / "src"
    probe = tmp_path / "probe.c"
    probe.write_text(SOLVER_PROBE)
    exe = tmp_path / "probe"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", f"-I{src}", "-o", str(exe), str(probe),
                    str(src / "model.c"), str(src / "solver.c"), "-lm"], check=True, timeout=120)
    for phase, f_plus in ((0.0, 0.1), (1.3, 0.3)):   # pure slip and stick-slip (k = 0.75)
        out = subprocess.run([str(exe), str(phase), str(f_plus)], capture_output=True, text=True, timeout=60)
        events, *switches = map(int, out.stdout.split())
        assert switches[0] == switches[1] == switches[2] > 10
        assert events == switches[0]


MISUSE = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
d = extract(path)
results = []
def status(call):
    try:
        return call()
    except Exception as e:  # fmpy raises on fmi2Error
        return type(e).__name__
me = FMU2Model(guid=md.guid, unzipDirectory=d, modelIdentifier=md.modelExchange.modelIdentifier)
me.instantiate()
me.setupExperiment(startTime=0.0); me.enterInitializationMode(); me.exitInitializationMode()
results.append(status(lambda: me.fmi2NewDiscreteStates(me.component, None)))
results.append(status(lambda: me.fmi2CompletedIntegratorStep(me.component, 1, None, None)))
from ctypes import c_double, c_int, c_void_p
def raw(fmu, name, *argtypes):
    f = getattr(fmu.dll, name)   # not bound by fmpy for this interface: call the symbol itself
    f.argtypes, f.restype = [c_void_p, *argtypes], c_int
    return f
results.append(raw(me, "fmi2DoStep", c_double, c_double, c_int)(me.component, 0.0, 1.0, 1))  # CS call on ME
cs = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier)
cs.instantiate()
cs.setupExperiment(startTime=0.0); cs.enterInitializationMode(); cs.exitInitializationMode()
results.append(raw(cs, "fmi2SetTime", c_double)(cs.component, 5.0))                 # ME call on CS
results.append(status(lambda: cs.fmi2GetRealStatus(cs.component, 2, None)))
cs.doStep(currentCommunicationPoint=-5e-10, communicationStepSize=0.0)              # within tolerance of t = 0
x = cs.getReal([md.modelVariables[[v.name for v in md.modelVariables].index("X")].valueReference])[0]
print(results, x)
"""


def test_misuse_of_the_c_api_is_an_error_not_a_crash(fmu_path):
    proc = subprocess.run([sys.executable, "-c", MISUSE, str(fmu_path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr[-2000:]
    results, x = proc.stdout.rsplit("]", 1)
    assert results.count("FMICallException") == 3 and results.count(" 3") == 2, proc.stdout  # 3 = fmi2Error
    assert float(x) == 0.0  # not NaN
