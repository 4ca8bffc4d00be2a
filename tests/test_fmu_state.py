"""FMU state: get, set, free, serialize and deserialize, bit-identical
continuation, modes restored across a stick/slip switch, and foreign states
refused with a message."""
import struct
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description

from vibrodrive.fmu import FMUDriver, FMUError
from vibrodrive.parameters import Dimensionless

STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))  # module 2 sticks every period
OUTPUTS = ["X", "V", "W_actuator", "W_friction"] + [f"module[{i}].{f}" for i in (1, 2, 3)
                                                      for f in ("x", "v", "mode", "switches", "time_stuck")]


def _run(fmu, times):
    rows = []
    for t in times:
        fmu.advance(float(t))
        rows.append(fmu.get(OUTPUTS))
    return np.array(rows)


def test_md_declares_fmu_state(fmu_path):
    md = read_model_description(str(fmu_path))
    for interface in (md.modelExchange, md.coSimulation):
        assert interface.canGetAndSetFMUstate and interface.canSerializeFMUstate


def test_save_run_restore_run_is_bit_identical(fmu):
    fmu.start_dimensional(STICK_SLIP.to_dimensional())
    fmu.advance(37.3)
    saved = fmu.save_state()
    times = np.arange(37.3, 90.0, 0.41)[1:]
    first = _run(fmu, times)
    fmu.restore_state(saved)
    assert fmu.time == 37.3
    second = _run(fmu, times)
    assert np.array_equal(first, second)
    assert len(np.unique(first[:, OUTPUTS.index("module[2].mode")])) == 3  # the run crossed switches


def test_restore_across_a_stick_slip_switch_restores_the_modes(fmu):
    fmu.start_dimensional(STICK_SLIP.to_dimensional())
    t = 20.0
    fmu.advance(t)
    while fmu.get(["module[2].mode"])[0] != 0:  # step until module 2 is stuck
        t += 0.01
        fmu.advance(t)
    before = fmu.get(OUTPUTS)
    saved = fmu.save_state()
    while fmu.get(["module[2].mode"])[0] == 0:  # ... and on until it slides again
        t += 0.01
        fmu.advance(t)
    after = fmu.get(OUTPUTS)
    assert after[OUTPUTS.index("module[2].switches")] > before[OUTPUTS.index("module[2].switches")]
    fmu.restore_state(saved)
    assert np.array_equal(fmu.get(OUTPUTS), before)
    assert fmu.get(["module[2].mode", "module[2].v"]).tolist() == [0.0, 0.0]
    fmu.advance(t)
    assert np.array_equal(fmu.get(OUTPUTS), after)  # the same release, at the same instant


CONTINUE = """
import sys
import numpy as np
from vibrodrive.fmu import FMUDriver
from vibrodrive.parameters import Dimensionless
d = FMUDriver(sys.argv[1])
d.start({})  # any start: the restored state replaces everything
d.restore_state(open(sys.argv[2], "rb").read())
rows = []
for t in np.arange(50.0, 120.0, 0.5)[1:]:
    d.advance(float(t))
    rows.append(d.get(sys.argv[3].split(",")))
np.save(sys.argv[4], np.array(rows))
"""


def test_serialized_state_continues_identically_in_a_new_process(fmu, fmu_path, tmp_path):
    fmu.start_dimensional(STICK_SLIP.to_dimensional())
    fmu.advance(50.0)
    (tmp_path / "state.bin").write_bytes(fmu.save_state())
    here = _run(fmu, np.arange(50.0, 120.0, 0.5)[1:])
    subprocess.run([sys.executable, "-c", CONTINUE, str(fmu_path), str(tmp_path / "state.bin"), ",".join(OUTPUTS),
                    str(tmp_path / "there.npy")], check=True, timeout=120)
    assert np.array_equal(np.load(tmp_path / "there.npy"), here)


def _header(data):
    magic, version = data[:8], struct.unpack("<I", data[8:12])[0]
    guid = data[12:76].rstrip(b"\0").decode()
    n, size = struct.unpack("<II", data[76:84])
    return magic, version, guid, n, size


def test_serialized_header_carries_version_guid_and_chain_length(fmu):
    fmu.start({})
    fmu.advance(1.0)
    data = fmu.save_state()
    magic, version, guid, n, size = _header(data)
    assert magic == b"VIBROFMS" and version == 2
    assert guid == fmu.model_description.guid and n == 3 and size == len(data) - 84


@pytest.mark.parametrize("patch, words", [
    (lambda d: d[:12] + b"{00000000-0000-0000-0000-000000000000}".ljust(64, b"\0") + d[76:], ["GUID"]),
    (lambda d: d[:8] + struct.pack("<I", 99) + d[12:], ["format version 99"]),
    (lambda d: d[:76] + struct.pack("<I", 5) + d[80:], ["5 modules"]),
    (lambda d: d[:-1], ["bytes"]),
    (lambda d: b"garbage" * 40, ["not a serialized VibroDrive FMU state"]),
])
def test_foreign_state_is_refused_with_an_error(fmu, patch, words):
    fmu.start({})
    fmu.advance(3.0)
    good = fmu.save_state()
    x = fmu.get(["X"])[0]
    with pytest.raises(FMUError) as e:
        fmu.restore_state(patch(good))
    for w in words:
        assert w in str(e.value)
    assert fmu.get(["X"])[0] == x  # the instance is untouched and goes on
    fmu.advance(4.0)


def test_state_of_another_chain_length_is_refused(tmp_path):
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    two = tmp_path / "two.fmu"
    subprocess.run([sys.executable, str(root / "fmu_build" / "build.py"), "--modules", "2", "--out", str(two)],
                   check=True, capture_output=True, timeout=120)
    with FMUDriver(two) as a, FMUDriver(root / "build" / "VibroDrive_ThreeModuleSystem.fmu") as b:
        a.start({})
        a.advance(2.0)
        b.start({})
        with pytest.raises(FMUError, match="GUID"):
            b.restore_state(a.save_state())


def test_model_exchange_state_round_trip(fmu_path, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model
    md = read_model_description(str(fmu_path))
    me = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu_path), unzipdir=str(tmp_path / "x")),
                   modelIdentifier=md.modelExchange.modelIdentifier)
    me.instantiate()
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()
    me.newDiscreteStates()
    me.enterContinuousTimeMode()
    me.setTime(1.5)
    import ctypes
    n = len(md.derivatives)
    x = [0.01 * k for k in range(n)]
    me.setContinuousStates((ctypes.c_double * n)(*x), n)
    state = me.getFMUstate()
    data = me.serializeFMUstate(state)
    me.setTime(3.0)
    me.setContinuousStates((ctypes.c_double * n)(), n)
    me.freeFMUstate(state)
    restored = me.deSerializeFMUstate(data)
    me.setFMUstate(restored)
    got = (ctypes.c_double * n)()
    me.getContinuousStates(got, n)
    assert list(got) == x
    vr = {v.name: v.valueReference for v in md.modelVariables}
    theta = x[[dv.variable.name for dv in md.derivatives].index("der(module[1].theta)")]
    assert me.getReal([vr["module[1].xi"]])[0] == pytest.approx(np.sin(theta))
    assert me.getReal([vr["module[1].time_stuck"]])[0] == 1.5  # stuck since t = 0: the time came back too
    me.freeFMUstate(restored)
    me.terminate()
    me.freeInstance()


def test_state_taken_before_initialization_is_refused_after_it(fmu):
    fmu.start({})
    fmu._fmu.reset()
    early = fmu._fmu.getFMUstate()
    fmu._fmu.setupExperiment(startTime=0.0)
    fmu._fmu.enterInitializationMode()
    fmu._fmu.exitInitializationMode()
    fmu.messages.clear()
    with pytest.raises(Exception):
        fmu._fmu.setFMUstate(early)
    assert any("before initialization" in m for m in fmu.messages)
    fmu._fmu.freeFMUstate(early)
