"""The FMI 3.0 FMU built from the same model: valid, the same trajectory as the
FMI 2.0 FMU, Co-Simulation event mode with early return at each stick/slip
switch, FMU state, and sources that rebuild it."""
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import DEFAULT_TOLERANCE, averaging_window, steady_state

ROOT = Path(__file__).resolve().parents[1]
FMU3 = ROOT / "build" / "VibroDrive_ThreeModuleSystem-fmi3.fmu"
STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))


def fmi3_values(params: Dimensionless) -> dict:
    """FMI 2 start values by scalar name -> FMI 3 (phi0 is one array)."""
    d = params.to_dimensional()
    values = {k: v for k, v in d.fmu_values().items() if not k.startswith("phi0")}
    values["phi0"] = list(d.phi0)
    return values


@pytest.fixture(scope="module")
def fmu3():
    if not FMU3.exists():
        pytest.fail(f"{FMU3} is missing: run `make fmu`")
    return FMU3


def test_fmi3_fmu_validates(fmu3):
    assert validate_fmu(str(fmu3)) == []


def test_fmi3_contents_and_capabilities(fmu3, fmu_path):
    with zipfile.ZipFile(fmu3) as z:
        names = set(z.namelist())
    assert "binaries/x86_64-linux/VibroDrive_ThreeModuleSystem.so" in names
    assert {"sources/buildDescription.xml", "sources/fmi3.c", "sources/model.c", "sources/interface.h"} <= names
    md = read_model_description(str(fmu3))
    assert md.fmiVersion == "3.0" and md.modelExchange and md.coSimulation
    cs = md.coSimulation
    assert cs.hasEventMode and cs.mightReturnEarlyFromDoStep and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    variables = {v.name: v for v in md.modelVariables}
    for name, n in (("phi0", 3), ("eta", 2), ("F_ext", 3), ("delta_omega", 3)):
        assert [int(d.start) for d in variables[name].dimensions] == [n], name
    assert md.numberOfEventIndicators == read_model_description(str(fmu_path)).numberOfEventIndicators == 9
    # every FMI 2 variable is in the FMI 3 FMU, by name or as an element of an array
    md2 = read_model_description(str(fmu_path))
    for v in md2.modelVariables:
        assert v.name in variables or v.name.split("[")[0] in variables, v.name
    assert md.defaultExperiment.stepSize == md2.defaultExperiment.stepSize


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_fmi3_and_fmi2_give_the_same_trajectory(fmu3, fmu_path, fmi_type):
    p = STICK_SLIP
    out = ["X", "module[2].mode", "module[2].v"]
    kw = dict(fmi_type=fmi_type, stop_time=150.0, output_interval=0.25, output=out, relative_tolerance=1e-10)
    r2 = simulate_fmu(str(fmu_path), start_values=p.to_dimensional().fmu_values(), **kw)
    r3 = simulate_fmu(str(fmu3), start_values=fmi3_values(p), **kw)
    assert set(np.unique(r3["module[2].mode"])) == {-1, 0, 1}
    for name in out:
        assert np.array_equal(r2[name], r3[name]), name


def test_fmi3_gives_the_papers_fig17_velocity(fmu3, fmu):
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    t0, tm, t1 = averaging_window(2 * np.pi / p.Omega, 1500.0, 20)  # steady_state's window
    x = _cs_run(fmu3, {**fmi3_values(p), "tolerance": DEFAULT_TOLERANCE}, [t0, tm, t1])[0]
    V3 = (x[2] - x[0]) / (t1 - t0)
    assert V3 == pytest.approx(0.44913, abs=1e-5)
    assert V3 == pytest.approx(steady_state(p, fmu=fmu).V, rel=1e-12)


def _instantiate(fmu3, tmp=None, **kw):
    md = read_model_description(str(fmu3))
    slave = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu3)),
                      modelIdentifier=md.coSimulation.modelIdentifier)
    slave.instantiate(**kw)
    return md, slave, {v.name: v.valueReference for v in md.modelVariables}


def _start(slave, vr, values):
    for name, value in values.items():
        slave.setFloat64([vr[name]], list(value) if isinstance(value, list) else [value])
    slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()


def _cs_run(fmu3, values, times, event_mode=False):
    """X at the given times; with event mode, also the early returns (time, switches before/after)."""
    md, slave, vr = _instantiate(fmu3, eventModeUsed=event_mode, earlyReturnAllowed=event_mode)
    _start(slave, vr, values)
    switches = [vr[f"module[{i}].switches"] for i in (1, 2, 3)]
    if event_mode:
        slave.updateDiscreteStates()
        slave.enterStepMode()
    t, xs, returns = 0.0, [], []
    for target in times:
        while t < target:
            event, _, early, t_last = slave.doStep(t, target - t)
            if early:
                assert event and t_last < target
                before = sum(slave.getInt32(switches))
                slave.enterEventMode()
                slave.updateDiscreteStates()
                slave.enterStepMode()
                returns.append((t_last, before, sum(slave.getInt32(switches))))
            t = t_last
        xs.append(slave.getFloat64([vr["X"]])[0])
    slave.terminate()
    slave.freeInstance()
    return xs, returns


def test_event_mode_returns_early_at_every_switch_and_changes_nothing(fmu3):
    times = list(np.arange(1.0, 60.0, 1.0))
    plain, _ = _cs_run(fmu3, fmi3_values(STICK_SLIP), times)
    early, returns = _cs_run(fmu3, fmi3_values(STICK_SLIP), times, event_mode=True)
    assert np.array_equal(plain, early)  # the same trajectory, switch for switch
    assert len(returns) > 20
    for t_last, before, after in returns:
        assert after > before  # each early return is a switch, made in event mode
    # lastSuccessfulTime is the switching instant: strictly increasing, never a grid point
    ts = [r[0] for r in returns]
    assert all(b > a for a, b in zip(ts, ts[1:])) and not set(ts) & set(times)


def test_fmi3_state_serialize_and_restore(fmu3):
    md, slave, vr = _instantiate(fmu3)
    _start(slave, vr, fmi3_values(STICK_SLIP))
    slave.doStep(0.0, 30.0)
    state = slave.getFMUState()
    data = slave.serializeFMUState(state)
    slave.freeFMUState(state)
    slave.doStep(30.0, 20.0)
    x = slave.getFloat64([vr["X"], vr["module[2].v"]])
    restored = slave.deserializeFMUState(data)
    slave.setFMUState(restored)
    slave.freeFMUState(restored)
    assert slave.getFloat64([vr["time"]]) == [30.0]
    slave.doStep(30.0, 20.0)
    assert slave.getFloat64([vr["X"], vr["module[2].v"]]) == x
    with pytest.raises(Exception):
        slave.deserializeFMUState(data[:12] + b"{0}".ljust(64, b"\0") + data[76:])  # another FMU's token
    slave.terminate()
    slave.freeInstance()


def test_fmi3_arrays_read_and_write_whole(fmu3):
    md, slave, vr = _instantiate(fmu3)
    slave.setFloat64([vr["phi0"]], [0.5, 1.0, 1.5])
    _start(slave, vr, {})
    assert slave.getFloat64([vr["phi0"]], 3) == [0.5, 1.0, 1.5]
    slave.setFloat64([vr["F_ext"]], [0.0, 0.1, 0.0])
    assert slave.getFloat64([vr["F_ext"], vr["eta"]], 5)[:3] == [0.0, 0.1, 0.0]
    with pytest.raises(Exception):
        slave.getFloat64([vr["phi0"]], 2)  # wrong count
    slave.freeInstance()


def test_fmi3_rebuilt_from_its_sources_gives_the_same_result(fmu3, tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake is needed by fmpy compile")
    copy = tmp_path / "rebuilt3.fmu"
    with zipfile.ZipFile(fmu3) as z:
        entries = {n: z.read(n) for n in z.namelist() if not n.startswith("binaries/")}
    with zipfile.ZipFile(copy, "w") as z:
        for n, data in entries.items():
            z.writestr(n, data)
    subprocess.run([sys.executable, "-m", "fmpy.cli", "compile", str(copy)], check=True, capture_output=True,
                   timeout=300)
    times = [10.0, 40.0]
    assert _cs_run(copy, fmi3_values(STICK_SLIP), times) == _cs_run(fmu3, fmi3_values(STICK_SLIP), times)


def test_fmi3_calls_outside_their_states_are_refused(fmu3):
    import ctypes
    md, slave, vr = _instantiate(fmu3)  # no event mode requested

    def raw(name, *argtypes):
        fn = getattr(slave.dll, name)
        fn.argtypes, fn.restype = [ctypes.c_void_p, *argtypes], ctypes.c_int
        return lambda *a: fn(slave.component, *a)
    ERROR = 3
    one = (ctypes.c_uint * 1)(vr["X"])
    out = (ctypes.c_double * 1)()
    get = raw("fmi3GetFloat64", ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t, ctypes.POINTER(ctypes.c_double),
              ctypes.c_size_t)
    step = raw("fmi3DoStep", ctypes.c_double, ctypes.c_double, ctypes.c_int, *[ctypes.c_void_p] * 4)
    flag = [ctypes.byref(ctypes.c_bool()) for _ in range(3)] + [ctypes.byref(ctypes.c_double())]
    assert get(one, 1, out, 1) == ERROR                     # Instantiated
    assert step(0.0, 1.0, 1, *flag) == ERROR
    assert raw("fmi3SetBoolean", ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t)(
        None, 0, None, 0) == 0                               # nothing to set is fine in Instantiated
    slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()                           # -> Step Mode (no event mode)
    assert get(one, 1, out, 1) == 0 and get(one, 1, out, 2) == ERROR  # count checked
    assert raw("fmi3EnterEventMode")() == ERROR              # not requested at instantiation
    assert raw("fmi3UpdateDiscreteStates", *[ctypes.c_void_p] * 6)(*[None] * 6) == ERROR
    assert raw("fmi3GetContinuousStateDerivatives", ctypes.c_void_p, ctypes.c_size_t)(None, 0) == ERROR  # ME only
    assert step(float("nan"), 1.0, 1, *flag) == ERROR
    assert step(0.0, 1.0, 1, *flag) == 0
    slave.terminate()
    assert step(1.0, 1.0, 1, *flag) == ERROR                 # Terminated
    slave.freeInstance()
