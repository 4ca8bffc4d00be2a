"""vibrodrive.fmu.simulation's own arithmetic and arguments, written for the mutants mutmut
left alive there (issue 12, item 4): the argument checks with their messages, the sample
times, the steady window and what is measured on it, the fmu and tolerance given being
the ones used, and the Model Exchange cross-check on a short window.

Most tests drive a stand-in for FMUDriver that serves a known motion (X = c t + d t^2,
module i stuck a share s_i of the time), so the measurement is checked against closed
forms without simulating; one short Model Exchange run compares with co-simulation."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vibrodrive.fmu import FMUDriver
from vibrodrive.fmu import simulation as sim
from vibrodrive.parameters import Dimensional, Dimensionless, ParameterError
from vibrodrive.rules import averaging_window, early_window

P = Dimensionless()
STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))   # module 2 sticks


class Started(Exception):
    """Raised by a stand-in told to stop at the start of a run."""


class FakeDriver:
    """Stands in for FMUDriver: records the runs it is asked for and serves, in the FMU's
    units (seconds, metres), X = c t + d t^2, module[i].time_stuck = s_i t and
    module[i].switches = floor(t / T_i)."""

    def __init__(self, c=0.1, d=0.0, stuck=(0.0, 0.25, 0.5), every=(1e9, 2.0, 4.0), stop=False):
        self.n_modules = 3
        self.c, self.d, self.stuck, self.every, self.stop = c, d, stuck, every, stop
        self.started, self.times = [], []

    def start_dimensional(self, params, tolerance=None):
        if self.stop:
            raise Started
        self.started.append((params, tolerance))
        self.times.append([])

    def advance(self, t):
        self.times[-1].append(t)

    def get(self, names):
        t = self.times[-1][-1]
        out = []
        for n in names:
            i = int(n[n.index("[") + 1:n.index("]")]) - 1 if "[" in n else None
            out.append(self.c * t + self.d * t * t if n == "X" else self.stuck[i] * t if n.endswith(".time_stuck")
                       else math.floor(t / self.every[i]) if n.endswith(".switches") else 0.0)
        return np.array(out, float)


# ── simulate ────────────────────────────────────────────────────────────────
@pytest.mark.parametrize("t_end, dt, message", [
    (0.0, 0.05, "t_end must be finite and > 0, got 0.0"),
    (math.inf, 0.05, "t_end must be finite and > 0, got inf"),
    (1.0, 0.0, "dt must be finite and > 0, got 0.0"),
    (1.0, math.inf, "dt must be finite and > 0, got inf"),
    (1e7, 0.5, "t_end/dt = 2e+07 samples is more than 1e+07: choose a larger dt"),
])
def test_simulate_rejects_bad_arguments_before_running(t_end, dt, message):
    fake = FakeDriver()
    with pytest.raises(ParameterError) as e:
        sim.simulate(P, t_end, dt, fmu=fake)
    assert str(e.value) == message and fake.started == []


def test_simulate_allows_exactly_max_samples(monkeypatch):
    # t_end/dt = MAX_SAMPLES is allowed, one more is not (a small limit keeps it cheap)
    monkeypatch.setattr(sim, "MAX_SAMPLES", 10)
    assert len(sim.simulate(P, 5.0, 0.5, fmu=FakeDriver())) == 11
    with pytest.raises(ParameterError, match="t_end/dt = 11 samples is more than 1e"):
        sim.simulate(P, 5.5, 0.5, fmu=FakeDriver())


@pytest.mark.parametrize("t_end, dt, n", [(0.3, 0.1, 4), (1.0, 0.1, 11), (0.5, 0.25, 3), (1.0, 1.1e7, 1)])
def test_simulate_samples_every_dt_up_to_and_including_t_end(t_end, dt, n):
    # 0.3/0.1 = 2.9999999999999996 and 1.0/0.1 = 10.0: t_end itself is sampled either way
    fake = FakeDriver()
    frame = sim.simulate(P, t_end, dt, fmu=fake)
    assert fake.times == [pytest.approx(list(np.arange(n) * dt), abs=1e-12)]
    assert list(frame["time"]) == pytest.approx(list(np.arange(n) * dt), abs=1e-12)


def test_simulate_defaults_and_passes_its_tolerance():
    fake = FakeDriver()
    frame = sim.simulate(P, 1.0, fmu=fake)                  # dt = 0.05, the FMU's default tolerance
    assert len(frame) == 21 and frame["time"].iloc[1] == pytest.approx(0.05)
    sim.simulate(P, 1.0, 0.5, tolerance=1e-6, fmu=fake)
    assert [tol for _, tol in fake.started] == [sim.DEFAULT_TOLERANCE, 1e-6] and sim.DEFAULT_TOLERANCE == 1e-8


# ── sample_window ───────────────────────────────────────────────────────────
@pytest.mark.parametrize("spp", [0, 1.5, -2])
def test_sample_window_rejects_bad_samples_per_period(spp):
    with pytest.raises(ParameterError) as e:
        sim.sample_window(P, 10.0, 2, spp, fmu=FakeDriver())
    assert str(e.value) == f"samples_per_period must be an integer >= 1, got {spp}"


@pytest.mark.parametrize("spp", [1, 3])
def test_sample_window_samples_the_steady_window(spp):
    fake = FakeDriver()
    frame = sim.sample_window(P, 10.0, 2, spp, tolerance=1e-7, fmu=fake)
    t0, _, t1 = averaging_window(P.period, 10.0, 2)
    expected = list(t0 + P.period * np.arange(2 * spp + 1) / spp)
    assert fake.times == [pytest.approx(expected)] and list(frame["time"]) == pytest.approx(expected)
    assert frame["time"].iloc[-1] == pytest.approx(t1) and fake.started[0][1] == 1e-7


# ── steady_state ────────────────────────────────────────────────────────────
def test_steady_state_default_window_and_measurement():
    # period 2 (Omega = pi): t_settle = 1500 is a whole number of periods, so any other
    # default would move the window
    p = P.with_(Omega=math.pi)
    c, d = 0.1, 1e-6
    fake = FakeDriver(c=c, d=d)
    s = sim.steady_state(p, fmu=fake)
    (t0, tm, t1), (e0, e1) = averaging_window(2.0, 1500.0, 20), early_window(2.0, 1500.0, 20)
    assert (s.t0, s.t1) == (t0, t1) == (1500.0, 1540.0) and (e0, e1) == (750.0, 790.0)
    assert fake.times == [sorted({e0, e1, t0, tm, t1})] and fake.started[0][1] == sim.DEFAULT_TOLERANCE
    assert s.V == pytest.approx(c + d * (t0 + t1), rel=1e-12)            # secant of X = c t + d t^2
    assert s.V_halves == pytest.approx((c + d * (t0 + tm), c + d * (tm + t1)), rel=1e-12)
    assert s.V_early == pytest.approx(c + d * (e0 + e1), rel=1e-12)
    assert s.stuck_fraction == pytest.approx((0.0, 0.25, 0.5), abs=1e-12)
    assert s.switches_per_module == (0, 20, 10) and s.switches == 30 and s.V_mps is None
    assert not s.converged     # V(early) - V = 1.5e-3 > 1e-3 V + 1e-5; the halves alone agree
    assert abs(s.V_halves[0] - s.V_halves[1]) < 1e-3 * s.V
    assert sim.steady_state(p, tolerance=1e-9, fmu=FakeDriver()).converged
    assert len(sim.steady_state(p, periods=4, fmu=fake).to_dict()) == len(s.to_dict())


def test_steady_state_dimensional_in_dimensionless_units():
    """A Dimensional set: the FMU runs in seconds and metres, the result is in the
    paper's units (V = V_mps / (L / time scale), the window in dimensionless time)."""
    dim = Dimensional()
    nd = dim.to_dimensionless()
    ts, unit = dim.time_scale, dim.length_scale() / dim.time_scale
    c, d = 0.3, 2e-4
    fake = FakeDriver(c=c, d=d)
    s = sim.steady_state(dim, t_settle=100.0, periods=4, tolerance=1e-9, fmu=fake)
    (t0, tm, t1), (e0, e1) = averaging_window(nd.period, 100.0, 4), early_window(nd.period, 100.0, 4)
    assert fake.times == [pytest.approx(sorted(x * ts for x in (e0, e1, t0, tm, t1)), rel=1e-12)]
    assert (s.t0, s.t1) == pytest.approx((t0, t1), rel=1e-12) and fake.started[0] == (dim, 1e-9)
    v_mps = c + d * (t0 + t1) * ts
    assert s.V_mps == pytest.approx(v_mps, rel=1e-12) and s.V == pytest.approx(v_mps / unit, rel=1e-12)
    assert s.V_early == pytest.approx((c + d * (e0 + e1) * ts) / unit, rel=1e-12)
    assert s.stuck_fraction == pytest.approx((0.0, 0.25, 0.5), abs=1e-12)
    # a steady motion (d = 0) converges: the early window is scaled like the main one
    assert sim.steady_state(dim, t_settle=100.0, periods=4, fmu=FakeDriver(c=c)).converged


def test_steady_state_uses_the_driver_it_is_given():
    with pytest.raises(Started):
        sim.steady_state(P, fmu=FakeDriver(stop=True))


def test_driver_is_one_process_wide_instance(monkeypatch):
    monkeypatch.setattr(sim, "_driver", None)        # as in a fresh process: created on first use
    d = sim.driver()
    assert isinstance(d, FMUDriver) and sim.driver() is d and d.n_modules == 3


# ── Model Exchange cross-check ──────────────────────────────────────────────
def test_cvode_window_agrees_with_co_simulation(fmu):
    """The Model Exchange measurement (fmpy + CVode, default rtol and output grid) on a
    short stick-slip window: same window, V and halves to 1e-6, same switches; with the
    tolerances passed (atol 0.01 accepts halves 2e-3 apart, which 1e-5 would not)."""
    cs = sim.steady_state(STICK_SLIP, t_settle=20.0, periods=3, tolerance=1e-10, converge_rtol=0.0,
                          converge_atol=0.01, fmu=fmu)
    me = sim.steady_state_model_exchange(STICK_SLIP, t_settle=20.0, periods=3, converge_rtol=0.0,
                                         converge_atol=0.01)
    assert cs.stuck_fraction[1] > 0.05 and abs(cs.V_halves[0] - cs.V_halves[1]) > 1e-3
    assert (me.t0, me.t1) == (cs.t0, cs.t1)
    assert me.V == pytest.approx(cs.V, abs=1e-6) and me.V_halves == pytest.approx(cs.V_halves, abs=1e-6)
    assert me.stuck_fraction == pytest.approx(cs.stuck_fraction, abs=1e-5)
    assert me.switches_per_module == cs.switches_per_module and me.switches == cs.switches
    assert me.converged and cs.converged and me.V_mps is None
    assert me.V_early == pytest.approx(cs.V_early, abs=1e-6)     # the same early window, too


def test_cvode_window_refuses_a_wrong_number_of_phases():
    with pytest.raises(ParameterError, match="phi must be 3 phases"):
        sim.steady_state_model_exchange(Dimensionless(phi=(0.0, 0.0, 0.0, 0.0)), t_settle=10.0, periods=2)


def test_cvode_window_is_an_me_run_of_fmpy_with_cvode(monkeypatch):
    """What steady_state_model_exchange asks of fmpy: Model Exchange with CVode (not the
    FMU's own co-simulation solver), the rtol given, the output grid of samples_per_period
    a period (the window's times on it), the window's outputs, up to the window's end; by
    default the window of steady_state (1500, 20 periods; period 2 here)."""
    calls = []

    def record(path, **kw):
        calls.append(kw)
        raise Started

    monkeypatch.setattr(sim, "simulate_fmu", record)
    p = STICK_SLIP.with_(Omega=math.pi)
    with pytest.raises(Started):
        sim.steady_state_model_exchange(p)
    with pytest.raises(Started):
        sim.steady_state_model_exchange(p, t_settle=10.0, periods=4, rtol=1e-7, samples_per_period=4)
    default, given = calls
    assert default["fmi_type"] == "ModelExchange" and default["solver"] == "CVode"
    assert default["stop_time"] == averaging_window(2.0, 1500.0, 20)[2] == 1540.0
    assert default["relative_tolerance"] == 1e-10 and default["output_interval"] == 2.0 / 8
    assert default["output"] == sim.steady_outputs(3) and default["start_values"] == p.to_dimensional().fmu_values()
    assert given["stop_time"] == averaging_window(2.0, 10.0, 4)[2] and given["relative_tolerance"] == 1e-7
    assert given["output_interval"] == 2.0 / 4


def test_sample_columns_and_types():
    """time first and float (also for integer times), then the outputs asked for; modes and
    switch counts as integers, everything else as floats."""
    names = ["X", "module[1].mode", "module[2].switches", "module[2].time_stuck", "W_friction"]
    frame = sim.sample(P, [0, 2, 4], names, fmu=FakeDriver())
    assert list(frame.columns) == ["time"] + names and frame["time"].dtype == float
    assert list(frame["time"]) == [0.0, 2.0, 4.0] and list(frame["module[2].switches"]) == [0, 1, 2]
    assert [frame[n].dtype.kind for n in names] == ["f", "i", "i", "f", "f"]


def test_sample_refuses_what_is_no_parameter_set():
    with pytest.raises(TypeError) as e:
        sim.sample({"k": 0.25}, [0.0], fmu=FakeDriver())
    assert str(e.value) == "expected Dimensionless or Dimensional parameters, got dict"


def test_cvode_window_is_judged_by_the_early_window_too(fmu):
    """At the optimum after 800 time units the window's halves agree within the bound
    (1.6e-4 apart) while V still rises by 0.01 since t = 400: steady_state says not
    converged, and the Model Exchange measurement must say so too (it judged by the
    halves alone)."""
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    cs = sim.steady_state(p, t_settle=800.0, fmu=fmu)
    me = sim.steady_state_model_exchange(p, t_settle=800.0, rtol=1e-7)
    for r in (cs, me):
        assert abs(r.V_halves[0] - r.V_halves[1]) <= sim.CONVERGE_RTOL * abs(r.V) + sim.CONVERGE_ATOL
        assert r.V - r.V_early > 5e-3 and not r.converged
    assert me.V_early == pytest.approx(cs.V_early, abs=1e-4)
