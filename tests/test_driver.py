"""The fmpy driver in one process: several instances side by side, each with its own
messages; closing one never breaks another (issue 12: the process-global logger
proxy once routed A's errors to B and segfaulted after B was closed)."""
import pytest
from fmpy import simulate_fmu

from vibrodrive.fmu import FMUDriver, FMUError


def test_each_driver_keeps_its_own_messages_and_survives_another_closing(fmu_path):
    a = FMUDriver(fmu_path)
    b = FMUDriver(fmu_path)
    try:
        with pytest.raises(FMUError, match=r"invalid parameter M = -1"):
            a.start({"M": -1.0})
        assert any("M = -1" in m for m in a.messages)
        assert b.messages == []
        b.close()
        # fmpy's own simulate_fmu installs its process-global proxy; ours must not care
        simulate_fmu(str(fmu_path), stop_time=0.1, output_interval=0.05)
        with pytest.raises(FMUError, match=r"invalid parameter c = -2"):
            a.start({"c": -2.0})
        a.start({"c": 130.0})
        a.advance(1.0)
        assert a.messages == []
    finally:
        a.close()
        b.close()


def test_percent_signs_in_messages_arrive_verbatim(fmu_path):
    with FMUDriver(fmu_path) as a:
        with pytest.raises(FMUError) as err:
            a.start({"phi0[2]": float("nan")})
    assert "%" not in str(err.value)  # a doubled '%%' would show up unhalved here
    assert "phi0[2]" in str(err.value)
