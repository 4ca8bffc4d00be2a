"""vibrodrive.analysis.stickslip on hand-made frames, written for the mutants mutmut left
alive there (issue 12, item 4): every branch of the stick-interval and switching-pattern
reconstruction, the window edges (samples within 1e-9 of an edge, relative, are on it:
the allowance for rounded sample times), the report and its dict, and what `analyse`
hands to the averaging and the FMU.  No FMU runs: `analyse` is driven by a stand-in."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from vibrodrive.analysis import stickslip as an
from vibrodrive.parameters import Dimensionless
from vibrodrive.rules import averaging_window

P = Dimensionless(phi=(2.95, 0.0, 3.0))
T = P.period


def state(segments, t):
    """(mode, time_stuck, switches, x) at the times t of a module whose mode is
    segments[j][1] from segments[j][0] on; x grows at the mode's sign (+1 forward)."""
    t = np.asarray(t, float)
    starts = np.array([s for s, _ in segments], float)
    modes = np.array([m for _, m in segments])
    ends = np.append(starts[1:], np.inf)
    idx = np.searchsorted(starts, t, side="right") - 1
    spent = np.clip(np.minimum(t[:, None], ends) - starts, 0.0, None)       # (samples, segments)
    return modes[idx], spent[:, modes == 0].sum(axis=1), idx, spent @ modes


def frame(t, *modules, eta=None):
    """A frame as `simulate` returns it, modules given by their segments."""
    t = np.asarray(t, float)
    cols = {"time": t, "X": 0.01 * t}
    if eta is not None:
        cols["eta[1]"], cols["eta[2]"] = eta(t)
    for i, segs in enumerate(modules, 1):
        if segs is None:
            continue
        m, ts, sw, x = state(segs, t)
        cols.update({f"module[{i}].mode": m, f"module[{i}].time_stuck": ts, f"module[{i}].switches": sw,
                     f"module[{i}].x": x})
    return pd.DataFrame(cols)


def intervals(t, segs):
    return an.stick_intervals(frame(t, segs), 1)


# ── stick_intervals ─────────────────────────────────────────────────────────
def test_no_stick_no_interval():
    assert intervals(np.arange(6.0), [(0, 1), (2.5, -1)]) == ([], True)


def test_stuck_at_the_start_and_leaving_in_the_first_interval():
    assert intervals(np.arange(4.0), [(0, 0), (0.4, 1)]) == ([(0.0, 0.4)], True)


def test_coming_to_rest_in_the_last_interval_is_stuck_to_the_end():
    assert intervals(np.arange(4.0), [(0, 1), (2.5, 0)]) == ([(2.5, 3.0)], True)
    assert intervals(np.arange(4.0), [(0, 1), (1.5, 0)]) == ([(1.5, 3.0)], True)


def test_coming_to_rest_at_the_last_sample_is_no_interval():
    # zero stuck time: a stick of length 0 is not a sticking interval
    assert intervals(np.arange(11.0), [(0, 1), (10.0, 0)]) == ([], True)


def test_leaving_and_coming_back_within_one_interval():
    # stuck until 3.2, forward 3.2-3.6, stuck 3.6-6: the interval [3, 4] holds 0.6 stuck,
    # split evenly around the gap; the lengths add up to the stuck time (5.6)
    ivs, exact = intervals(np.arange(9.0), [(0, 0), (3.2, 1), (3.6, 0), (6.0, 1)])
    assert exact is False
    assert ivs == [pytest.approx((0.0, 3.3), abs=1e-12), pytest.approx((3.7, 6.0), abs=1e-12)]


def test_a_stick_inside_one_interval_is_inexact_but_its_length_is_kept():
    ivs, exact = intervals(np.arange(6.0), [(0, 1), (2.2, 0), (2.6, 1)])
    assert exact is False and ivs == [pytest.approx((2.3, 2.7), abs=1e-12)]


def test_stuck_time_rounded_above_the_interval_is_cut_to_it():
    # time_stuck grows by 1 + 2e-12 over a sampling interval of 1 (rounding in the FMU's
    # cumulative sum): the interval still ends at the sample, inside the frame
    f = pd.DataFrame({"time": [0.0, 1.0, 2.0], "module[1].mode": [0, 0, 1],
                      "module[1].time_stuck": [0.0, 1.0, 2.0 + 2e-12], "module[1].switches": [0, 0, 1]})
    assert an.stick_intervals(f, 1) == ([(0.0, 2.0)], True)


# ── switching_pattern ───────────────────────────────────────────────────────
@pytest.mark.parametrize("segments, pattern", [
    ([(0, 1), (3.2, 0), (3.6, 1)], "F S"),           # F S F in one interval, time spent stuck
    ([(0, 1), (3.2, -1), (3.6, 1)], "F B"),          # F B F in one interval: a direct reversal
    ([(0, -1), (3.2, 1), (3.6, -1)], "B F"),
    ([(0, 0), (3.2, -1), (3.6, 0)], "S B"),          # out of rest and back: the direction from x
    ([(0, 0), (3.2, 1), (3.6, 0)], "S F"),
    ([(0, 1), (3.2, 0), (3.6, -1)], "F S B"),        # two switches to a new mode: the third one between
    ([(0, -1), (3.2, 1), (3.6, 0)], "B F S"),
    ([(0, 1), (3.2, -1), (3.6, 0)], "F B S"),          # ... the hidden one backward
    ([(0, 0), (3.2, -1), (3.6, 1)], "S B F"),
    ([(0, 1), (3.2, 0), (3.4, -1), (3.6, 1)], "F ?"),  # three switches in one interval: unresolvable
    ([(0, 1), (2.5, 0), (4.5, -1), (6.5, 1)], "F S B"),
    ([(0, 1), (3.2, -1), (3.6, 1), (4.2, 0), (4.6, 1)], "F B F S"),   # reversal, then a stick next interval
    ([(0, 0), (3.2, -1), (3.6, 0), (4.1, 1), (4.9, 0)], "S B S F"),   # back and forward slides from rest
])
def test_pattern_of_one_module(segments, pattern):
    assert an.switching_pattern(frame(np.arange(9.0), segments), 1, 0.0, 8.0) == pattern


def test_pattern_without_x_takes_a_slide_from_rest_as_backward():
    # the frame has no module[1].x: nothing shows a forward slide, so none is reported
    f = frame(np.arange(9.0), [(0, 0), (3.2, 1), (3.6, 0)]).drop(columns="module[1].x")
    assert an.switching_pattern(f, 1, 0.0, 8.0) == "S B"


def test_pattern_sees_a_switch_in_the_last_interval():
    assert an.switching_pattern(frame(np.arange(9.0), [(0, 1), (7.5, 0)]), 1, 0.0, 8.0) == "F S"


@pytest.mark.parametrize("t_start, t_end", [(0.5, 0.8), (1.5, 1.8), (-1.8, -1.5)])
def test_pattern_window_edges_allow_1e9_relative(t_start, t_end):
    """Samples within 1e-9 max(1, |t|) before t_start or after t_end belong to the window
    (sample times are rounded), samples further out do not."""
    tol0, tol1 = 1e-9 * max(1.0, abs(t_start)), 1e-9 * max(1.0, abs(t_end))
    t = [t_start - 1.9 * tol0, t_start - tol0, (2 * t_start + t_end) / 3, (t_start + 2 * t_end) / 3,
         t_end + tol1, t_end + 1.9 * tol1]
    f = pd.DataFrame({"time": t, "module[1].mode": [-1, 0, 1, 0, -1, 1],
                      "module[1].time_stuck": [0, 0, 0, 0.01, 0.02, 0.02], "module[1].switches": [0, 1, 2, 3, 4, 5]})
    assert an.switching_pattern(f, 1, t_start, t_end) == "S F S B"


# ── analyse_frame and the report ────────────────────────────────────────────
T0, PERIODS = 2 * T, 3
T1 = T0 + PERIODS * T
M1 = [(0, 1), (0.5 * T, 0), (0.8 * T, 1),                      # a stick before the window
      (T0 + 0.3 * T, 0), (T0 + 0.6 * T, 1),                    # period 1: stuck 0.3 T
      (T0 + T + 2.2 * T / 8, 0), (T0 + T + 2.6 * T / 8, 1)]    # period 2: inside one sample interval
M2 = [(0, 1)]
M3 = [(0, 1), (T0 + 2.5 * T, 0), (T1 + 0.5 * T, 1), (T1 + 0.7 * T, 0)]


def report_frame():
    grid = np.arange(49) * T / 8                                # 0 .. 6 T, 8 samples a period
    edges = [T0 - 2e-9 * T1, T0 - 1e-9 * T1, T1 + 1e-9 * T1, T1 + 2e-9 * T1]
    t = np.sort(np.concatenate([grid, edges]))
    return frame(t, M1, M2, M3, eta=lambda t: (np.sin(P.Omega * t), -2 * np.sin(P.Omega * t)))


class Averaging:
    def __init__(self, diverged=False, message=""):
        self.diverged, self.message, self.valid = diverged, message, True

    def stable_solutions(self):
        return [1]


def test_report_of_a_frame():
    f = report_frame()
    rep = an.analyse_frame(f, P, T0, PERIODS)
    # the window: [t0, t1] with 1e-9 t1 either side
    assert rep.frame["time"].iloc[0] == T0 - 1e-9 * T1 and rep.frame["time"].iloc[-1] == T1 + 1e-9 * T1
    assert len(rep.frame) == 3 * 8 + 1 + 2
    assert rep.params is P and (rep.t0, rep.t1, rep.periods) == (T0, T1, PERIODS)
    assert rep.V == pytest.approx(0.01, rel=1e-12)
    assert rep.exact is False                                   # module 1's stick inside one interval
    assert rep.intervals[0] == [pytest.approx((T0 + 0.3 * T, T0 + 0.6 * T)),
                                pytest.approx((T0 + T + 2.3 * T / 8, T0 + T + 2.7 * T / 8))]   # centred
    assert rep.intervals[1] == [] and rep.intervals[2] == [pytest.approx((T0 + 2.5 * T, T1))]
    assert rep.stuck_fraction == pytest.approx((0.35 / 3, 0.0, 0.5 / 3))
    assert [list(p) for p in rep.stuck_per_period] == [pytest.approx([0.3, 0.05, 0]), [0, 0, 0],
                                                       pytest.approx([0, 0, 0.5])]
    assert rep.patterns == ("F", "F", "F S") and rep.pattern_repeats == (False, True, False)
    assert rep.sticking == (1, 3) and rep.eta_corr == pytest.approx(-1.0) and rep.eta_relation == "anti-phase"
    assert (rep.mechanism, rep.reason) == ("mechanism 1", "modules [1, 3] stick, eta anti-phase (corr -1.00), "
                                                          "phi10 ~ phi30")
    d = rep.to_dict()
    assert d == json.loads(json.dumps(d))
    assert d == {"params": {"eps": P.eps, "beta": P.beta, "Omega": P.Omega, "k": P.k, "phi": [2.95, 0.0, 3.0]},
                 "t0": T0, "t1": T1, "periods": PERIODS, "V": rep.V,
                 "intervals": [[[a, b] for a, b in m] for m in rep.intervals],
                 "stuck_fraction": list(rep.stuck_fraction),
                 "stuck_per_period": [list(p) for p in rep.stuck_per_period],
                 "patterns": ["F", "F", "F S"], "pattern_repeats": [False, True, False], "sticking": [1, 3],
                 "eta_corr": rep.eta_corr, "eta_relation": "anti-phase", "exact": False,
                 "mechanism": "mechanism 1", "reason": rep.reason}
    assert len(d["intervals"][0]) == 2 and d["intervals"][0][0] == list(rep.intervals[0][0])


def test_report_uses_the_averaging_given():
    rep = an.analyse_frame(report_frame(), P, T0, PERIODS, Averaging(diverged=True, message="resonance"))
    assert (rep.mechanism, rep.reason) == ("averaging invalid", "resonance")


def test_report_of_one_or_two_modules_names_no_mechanism():
    # a two-module frame has one spring (eta[1]) and no eta[2]: no correlation, no mechanism
    # (regression: the report used to fail on the missing eta[2] column)
    f = report_frame().drop(columns=["eta[2]"] + [c for c in report_frame() if c.startswith("module[3]")])
    rep = an.analyse_frame(f, P.with_(phi=(2.95, 0.0)), T0, PERIODS, Averaging(diverged=True, message="x"))
    assert (rep.mechanism, rep.reason) == ("none", "the mechanisms of Sect. 5 are defined for the three-module chain")
    assert len(rep.intervals) == 2 and rep.sticking == (1,) and math.isnan(rep.eta_corr)
    one = an.analyse_frame(f.drop(columns=["eta[1]"] + [c for c in f if c.startswith("module[2]")]),
                           P.with_(phi=(2.95,)), T0, PERIODS)
    assert one.sticking == (1,) and one.mechanism == "none" and one.eta_relation == "mixed"


# ── analyse: what it hands to the FMU and to the averaging ──────────────────
class FakeDriver:
    """Stands in for FMUDriver: records the run and serves a module 2 stuck a quarter of
    the time, modules 1 and 3 sliding forward."""

    def __init__(self, n_modules=3):
        self.n_modules, self.started, self.times = n_modules, [], []

    def start_dimensional(self, params, tolerance=None):
        self.started.append((params, tolerance))

    def advance(self, t):
        self.times.append(t)

    def get(self, names):
        t = self.times[-1]
        value = {"X": 0.02 * t, "module[2].time_stuck": 0.25 * t, "module[1].mode": 1, "module[3].mode": 1}
        return np.array([value.get(n, 0.0) for n in names], float)


def test_analyse_samples_the_default_window_and_solves_the_averaging(monkeypatch):
    p = P.with_(Omega=math.pi)          # period 2: t_settle = 1500 is a whole number of periods
    calls = []
    monkeypatch.setattr(an, "solve", lambda *a: calls.append(a) or Averaging(diverged=True, message="solved"))
    fake = FakeDriver()
    rep = an.analyse(p, fmu=fake)
    t0, _, t1 = averaging_window(2.0, 1500.0, 20)
    assert (rep.t0, rep.t1, rep.periods) == (t0, t1, 20) == (1500.0, 1540.0, 20)
    assert fake.times == pytest.approx(list(t0 + 2.0 * np.arange(20 * 128 + 1) / 128))
    assert fake.started == [(p.to_dimensional(), 1e-8)]
    assert calls == [(p.eps, p.beta, p.Omega, p.k, p.phi)] and rep.reason == "solved"
    assert rep.stuck_fraction == pytest.approx((0.0, 0.25, 0.0)) and rep.V == pytest.approx(0.02)


def test_analyse_passes_its_arguments(monkeypatch):
    monkeypatch.setattr(an, "solve", lambda *a: pytest.fail("solved although an averaging was given"))
    fake = FakeDriver()
    rep = an.analyse(P, t_settle=10.0, periods=2, fmu=fake, samples_per_period=4,
                     averaging=Averaging(diverged=True, message="given"), tolerance=1e-6)
    assert rep.reason == "given" and fake.started[0][1] == 1e-6 and len(fake.times) == 9


def test_analyse_of_two_modules_solves_nothing(monkeypatch):
    monkeypatch.setattr(an, "solve", lambda *a: pytest.fail("the averaging is for three modules"))
    rep = an.analyse(P.with_(phi=(0.0, 0.0)), t_settle=10.0, periods=2, fmu=FakeDriver(2), samples_per_period=4)
    assert rep.mechanism == "none" and rep.sticking == (2,)


def test_window_outputs_default_to_the_paper_chain():
    assert an.window_outputs() == an.window_outputs(3)
    assert len(an.window_outputs()) == 2 + 2 + 5 * 3 and "module[3].switches" in an.window_outputs()
    assert "module[4].x" not in an.window_outputs() and "eta[2]" in an.window_outputs()
