"""Directional derivatives, refused parameters and communication points, the
DefaultExperiment, and a binary that loads on old Linux."""
import ctypes
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description

from vibrodrive.fmu import FMUDriver, FMUError

ROOT = Path(__file__).resolve().parents[1]
FMU3 = ROOT / "build" / "VibroDrive_ThreeModuleSystem-fmi3.fmu"
OLDEST_GLIBC = (2, 17)


def _me(fmu_path, tmp_path):
    from fmpy.fmi2 import FMU2Model
    md = read_model_description(str(fmu_path))
    me = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu_path), unzipdir=str(tmp_path / "me")),
                   modelIdentifier=md.modelExchange.modelIdentifier)
    me.instantiate()
    return md, me, {v.name: v.valueReference for v in md.modelVariables}


def test_directional_derivatives_are_exact(fmu_path, tmp_path):
    """Against central differences of fmi2GetDerivatives, in every direction of the
    states and inputs, with modules sliding forward, stuck and sliding backward."""
    md, me, vr = _me(fmu_path, tmp_path)
    assert md.modelExchange.providesDirectionalDerivative
    start = {"module[1].v": 0.3, "module[3].v": -0.1, "phi0[1]": 0.3, "phi0[3]": 2.0}
    me.setReal([vr[k] for k in start], list(start.values()))
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()
    me.newDiscreteStates()
    me.enterContinuousTimeMode()
    assert me.getInteger([vr[f"module[{i}].mode"] for i in (1, 2, 3)]) == [1, 0, -1]
    states = [dv.variable.derivative.name for dv in md.derivatives]
    ders = [dv.variable.name for dv in md.derivatives]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    n = len(states)
    x = np.array([0.01, -0.02, 0.03, 0.3, 0.0, -0.1, 0.05, 0.7, 0.1, 2.5, 0.2][:n])
    u = {"F_ext[1]": 0.4, "F_ext[3]": -0.2, "delta_omega[1]": 0.5, "delta_omega[2]": -0.3}
    me.setTime(0.37)
    me.setReal([vr[k] for k in u], list(u.values()))

    def f(xx, uu):
        me.setContinuousStates((ctypes.c_double * n)(*xx), n)
        me.setReal([vr[k] for k in uu], list(uu.values()))
        out = (ctypes.c_double * n)()
        me.getDerivatives(out, n)
        return np.array(out)

    h = 1e-6
    for k, name in enumerate(states + inputs):
        if k < n:
            e = np.zeros(n)
            e[k] = h
            fd = (f(x + e, u) - f(x - e, u)) / (2 * h)
        else:
            up, down = dict(u), dict(u)
            up[name], down[name] = u.get(name, 0.0) + h, u.get(name, 0.0) - h
            fd = (f(x, up) - f(x, down)) / (2 * h)
            me.setReal([vr[name]], [u.get(name, 0.0)])
        me.setContinuousStates((ctypes.c_double * n)(*x), n)
        me.setReal([vr[k2] for k2 in u], list(u.values()))
        exact = np.array(me.getDirectionalDerivative([vr[d] for d in ders], [vr[name]], [1.0]))
        assert np.allclose(exact, fd, rtol=1e-7, atol=1e-7), name
    # linear in the seed
    seed = np.linspace(-1, 1, n)
    combo = np.array(me.getDirectionalDerivative([vr[d] for d in ders], [vr[s] for s in states], list(seed)))
    cols = np.array([me.getDirectionalDerivative([vr[d] for d in ders], [vr[s]], [1.0]) for s in states]).T
    assert np.allclose(combo, cols @ seed, rtol=1e-12, atol=1e-14)
    with pytest.raises(Exception):
        me.getDirectionalDerivative([vr["X"]], [vr["module[1].x"]], [1.0])  # not a state derivative
    me.terminate()
    me.freeInstance()


def test_fmi3_directional_derivatives_match_fmi2(fmu_path, tmp_path):
    from fmpy.fmi3 import FMU3Model
    md3 = read_model_description(str(FMU3))
    with zipfile.ZipFile(FMU3) as z:  # fmpy reads only the FMI 2 spelling of the attribute
        assert 'providesDirectionalDerivatives="true"' in z.read("modelDescription.xml").decode()
    me3 = FMU3Model(guid=md3.guid, unzipDirectory=extract(str(FMU3), unzipdir=str(tmp_path / "me3")),
                    modelIdentifier=md3.modelExchange.modelIdentifier)
    me3.instantiate()
    vr3 = {v.name: v.valueReference for v in md3.modelVariables}
    me3.setFloat64([vr3["module[1].v"]], [0.3])
    me3.enterInitializationMode(startTime=0.0)
    me3.exitInitializationMode()
    md, me, vr = _me(fmu_path, tmp_path)
    me.setReal([vr["module[1].v"]], [0.3])
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()
    ders = [dv.variable.name for dv in md.derivatives]
    for known in ("module[1].theta", "module[2].x", "module[1].x"):
        a = me.getDirectionalDerivative([vr[d] for d in ders], [vr[known]], [1.0])
        b = me3.getDirectionalDerivative([vr3[d] for d in ders], [vr3[known]], [1.0])
        assert a == b, known
    me.freeInstance()
    me3.freeInstance()


@pytest.mark.parametrize("name, value, words", [
    ("omega", 0.0, ["omega", "> 0"]), ("omega", -11.0, ["omega", "> 0"]), ("b", -1.0, ["b", ">= 0"]),
    ("v_eps", 0.0, ["v_eps"]), ("tolerance", 1.0, ["tolerance"]),
])
def test_parameters_without_physical_sense_are_refused_by_name(fmu_path, name, value, words):
    with FMUDriver(fmu_path) as d:
        with pytest.raises(FMUError) as e:
            d.start({name: value})
        for w in words:
            assert w in str(e.value)


@pytest.mark.parametrize("values", [{"b": 0.0}, {"m": 0.0}, {"f_plus": 0.0, "f_minus": 0.0}])
def test_documented_limits_are_legal(fmu_path, values):
    """No drive (b = 0 or m = 0) or no friction is dull but meaningful: accepted."""
    with FMUDriver(fmu_path) as d:
        d.start(values)
        d.advance(1.0)
        assert np.isfinite(d.get(["X"])[0])


def test_non_finite_communication_point_is_refused(fmu_path):
    with FMUDriver(fmu_path) as d:
        d.start({})
        d.advance(1.0)
        for t in (float("nan"), float("inf")):
            with pytest.raises(Exception):
                d._fmu.doStep(t, 0.1)
        assert any("not finite" in m for m in d.messages)
        d.advance(2.0)  # still usable
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(FMU3))
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(FMU3)), modelIdentifier=md.coSimulation.modelIdentifier)
    s.instantiate()
    s.enterInitializationMode()
    s.exitInitializationMode()
    with pytest.raises(Exception):
        s.doStep(float("nan"), 0.1)
    s.doStep(0.0, 0.1)
    s.freeInstance()


def test_default_experiment_has_a_step_size(fmu_path):
    for path in (fmu_path, FMU3):
        de = read_model_description(str(path)).defaultExperiment
        assert float(de.stepSize) > 0 and float(de.stopTime) > float(de.startTime)


def _glibc_versions(so: Path) -> set[tuple[int, ...]]:
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    return {tuple(int(p) for p in m.split(".")) for m in re.findall(r"GLIBC_([0-9.]+)", out)}


@pytest.mark.skipif(shutil.which("objdump") is None, reason="objdump (binutils) is needed")
def test_binaries_need_no_glibc_newer_than_2_17(fmu_path, tmp_path):
    for path in (fmu_path, FMU3):
        with zipfile.ZipFile(path) as z:
            name = next(n for n in z.namelist() if n.startswith("binaries/") and n.endswith(".so"))
            so = Path(z.extract(name, tmp_path / path.stem))
        versions = _glibc_versions(so)
        assert versions and max(versions) <= OLDEST_GLIBC, f"{path.name} needs GLIBC_{max(versions)}"
