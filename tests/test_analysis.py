"""Tests of vibrodrive.analysis.stickslip: the pure functions on hand-made frames, exactness of the
stick boundaries on the FMU, and the paper's Sect. 4-5 claims about the orbits (Figs. 3-15,
Results (1) and (2) of Sect. 5.3).  Numbers quoted in comments were measured with the
FMU at t_settle = 1500, 20 periods (the defaults)."""
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from vibrodrive.analysis import stickslip as an
from vibrodrive.theory import averaging as av
from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import steady_state

P = Dimensionless()   # the paper's eps, beta, Omega (g = 10)


def frame_from_segments(segments, t_end, dt, module=1):
    """Samples every dt of a module whose mode is segments[j][1] from segments[j][0] on;
    time_stuck and switches are integrated exactly, x grows while sliding forward."""
    t = np.arange(0, t_end + dt / 2, dt)
    starts = np.array([s for s, _ in segments])
    modes = np.array([m for _, m in segments])
    idx = np.searchsorted(starts, t, side="right") - 1
    ends = np.append(starts[1:], np.inf)
    stuck = [sum(max(0.0, min(tt, e) - s) for s, e, m in zip(starts, ends, modes) if m == 0) for tt in t]
    x = [sum(m * max(0.0, min(tt, e) - s) for s, e, m in zip(starts, ends, modes)) for tt in t]
    p = f"module[{module}]."
    return pd.DataFrame({"time": t, p + "mode": modes[idx], p + "time_stuck": stuck,
                         p + "switches": idx, p + "x": x})


def test_intervals_exact_with_one_switch_per_sample():
    f = frame_from_segments([(0, 1), (2.3, 0), (5.6, 1), (8.2, -1), (9.5, 1)], 10, 1.0)
    ivs, exact = an.stick_intervals(f, 1)
    assert exact and ivs == [pytest.approx((2.3, 5.6), abs=1e-12)]


def test_intervals_several_switches_in_one_sample_are_flagged():
    # stuck 7.2-7.5 inside the sample interval [7, 8]: length exact, position approximate
    f = frame_from_segments([(0, 0), (1.5, 1), (7.2, 0), (7.5, 1)], 10, 1.0)
    ivs, exact = an.stick_intervals(f, 1)
    assert not exact
    assert ivs[0] == pytest.approx((0.0, 1.5))           # clipped at the frame start
    assert ivs[1][1] - ivs[1][0] == pytest.approx(0.3) and 7 < ivs[1][0] < ivs[1][1] < 8


def test_pattern_cyclic_and_hidden_modes():
    f = frame_from_segments([(0, 1), (2.3, 0), (5.6, 1), (8.2, -1), (9.5, 1)], 10, 1.0)
    assert an.switching_pattern(f, 1, 0, 10) == "F S F B"      # last F = first F: dropped
    # F -> S -> B within one sample interval: the hidden mode is the third one
    g = frame_from_segments([(0, 1), (3.2, 0), (3.6, -1), (6.0, 1)], 8, 1.0)
    assert an.switching_pattern(g, 1, 0, 8) == "F S B"
    # S -> F -> S within one sample interval: direction from x
    h = frame_from_segments([(0, 0), (3.2, 1), (3.6, 0)], 8, 1.0)
    assert an.switching_pattern(h, 1, 0, 8) == "S F"


def test_per_period_fraction():
    f = frame_from_segments([(0, 1), (1.0, 0), (1.5, 1), (6.0, 0), (8.0, 1)], 10, 0.5)
    assert an.stuck_fraction_per_period(f, 1, 0, 5, 2) == pytest.approx([0.1, 0.4])


def test_classify_table():
    ok = SimpleNamespace(diverged=False, valid=True, message="", stable_solutions=lambda: [1])
    bad = SimpleNamespace(diverged=False, valid=False, message="(21) violated",
                          stable_solutions=lambda: [1])
    none = SimpleNamespace(diverged=False, valid=True, message="no solution", stable_solutions=lambda: [])
    near, opp = (2.95, 0, 3), (0, 0, 3)
    assert an.classify((0, 0, 0), None, opp, ok)[0] == "none"
    assert an.classify((0, 0, 0), None, opp, bad)[0] == "averaging invalid"
    assert an.classify((0, 0.2, 0), 0.99, opp, none)[0] == "averaging invalid"
    assert an.classify((0.2, 0, 0.1), -0.95, near, bad)[0] == "mechanism 1"
    assert an.classify((0, 0.2, 0), 0.99, opp, ok)[0] == "mechanism 2"
    assert an.classify((0, 0.2, 0), 0.99, near, ok)[0] == "other stick-slip"    # wrong phases
    assert an.classify((0.2, 0, 0), 0.99, near, ok)[0] == "other stick-slip"    # eta in phase
    assert an.classify((0.005, 0, 0), -0.9, near, ok)[0] == "none"              # below 1 %


def test_eta_correlation_sign():
    t = np.linspace(0, 20, 2001)
    assert an.eta_correlation(pd.DataFrame({"eta[1]": np.sin(t), "eta[2]": 2 * np.sin(t)})) == pytest.approx(1)
    assert an.eta_correlation(pd.DataFrame({"eta[1]": np.sin(t), "eta[2]": -np.sin(t)})) == pytest.approx(-1)


def test_boundaries_do_not_depend_on_sampling(fmu):
    # Fig. 14's case (k = 0.25, phi = (2.5, 0, 2.5)): modules 1 and 3 stick once a period
    p = P.with_(k=0.25, phi=(2.5, 0, 2.5))
    coarse = an.analyse(p, periods=4, fmu=fmu, samples_per_period=16)
    fine = an.analyse(p, periods=4, fmu=fmu, samples_per_period=512)
    assert coarse.exact and fine.exact
    for i in (0, 2):
        assert len(coarse.intervals[i]) == 4
        assert np.allclose(coarse.intervals[i], fine.intervals[i], atol=1e-6, rtol=0)
        length = sum(b - a for a, b in fine.intervals[i])
        assert length == pytest.approx(fine.stuck_fraction[i] * (fine.t1 - fine.t0), rel=1e-9)
    assert fine.stuck_fraction[0] == pytest.approx(steady_state(p, fmu=fmu).stuck_fraction[0], abs=2e-3)


@pytest.mark.parametrize("phi", [(1, 0, 3), (2, 0, 4)])
def test_eta_from_averaging_matches_orbit(fmu, phi):
    """Figs. 3 and 4 (k = 0.25): eq. (30) against the simulated steady orbit, in absolute
    time.  Measured: max |error| = 1.44 % / 1.51 % (phi = (1,0,3)) and 1.54 % / 1.27 %
    (phi = (2,0,4)) of the amplitude of eta_1 / eta_2; the simulated means are ~3e-3."""
    p = P.with_(k=0.25, phi=phi)
    res = av.solve(p.eps, p.beta, p.Omega, p.k, p.phi)
    (sol,) = res.stable_solutions()
    rep = an.analyse(p, periods=4, fmu=fmu, samples_per_period=64, averaging=res)
    t = rep.frame["time"].to_numpy()
    for sim, approx in zip((rep.frame["eta[1]"], rep.frame["eta[2]"]), av.eta_from_averaging(sol, res.params, t)):
        sim = sim.to_numpy()
        amp = (sim.max() - sim.min()) / 2
        assert np.abs(sim - approx).max() <= 0.05 * amp
    assert rep.mechanism == "none" and rep.sticking == ()


@pytest.mark.parametrize("k", [0.25, 0.75])
def test_mechanism_1_orbit(fmu, k):
    """Figs. 6-8, phi = (2.95, 0, 3): modules 1 and 3 stick every period, module 2 never;
    eta_1, eta_2 anti-synchronised.  Measured stuck fractions (1, 3): k = 0.25 15.0 % /
    19.3 %, k = 0.75 52.1 % / 16.1 %; corr(eta1, eta2) = -0.99 / -1.00."""
    rep = an.analyse(P.with_(k=k, phi=(2.95, 0, 3)), fmu=fmu, samples_per_period=64)
    assert rep.sticking == (1, 3) and rep.stuck_fraction[1] == 0
    assert min(rep.stuck_per_period[0].min(), rep.stuck_per_period[2].min()) > 0.1
    assert rep.eta_corr < -0.95 and all(rep.pattern_repeats)
    assert rep.mechanism == "mechanism 1"


def test_mechanism_1_fades_with_sin2_phi10(fmu):
    """Figs. 9, 10 (k = 0.25): at (1.95, 0, 2) module 1 does not stick and module 3 sticks
    briefly every period (measured 4.1 %); at (1, 0, 1) nothing sticks."""
    a = an.analyse(P.with_(k=0.25, phi=(1.95, 0, 2)), fmu=fmu, samples_per_period=64)
    assert a.stuck_fraction[0] == 0 and a.sticking == (3,)
    assert a.stuck_per_period[2].min() > 0.02 and a.stuck_fraction[2] < 0.1
    b = an.analyse(P.with_(k=0.25, phi=(1, 0, 1)), fmu=fmu, samples_per_period=64)
    assert max(b.stuck_fraction) == 0


def test_mechanism_2_orbit(fmu):
    """Figs. 11-13, phi = (0, 0, 3): k = 0.25 no module sticks and x2' > 0 throughout
    (pattern "F"); k = 0.75 module 2 sticks every period (measured 23.9 %), eta in phase
    (corr +1.00)."""
    low = an.analyse(P.with_(k=0.25, phi=(0, 0, 3)), fmu=fmu, samples_per_period=64)
    assert max(low.stuck_fraction) == 0 and low.patterns[1] == "F"
    high = an.analyse(P.with_(k=0.75, phi=(0, 0, 3)), fmu=fmu, samples_per_period=64)
    assert high.sticking == (2,) and high.stuck_per_period[1].min() > 0.2
    assert high.patterns[1] == "F B S" and high.pattern_repeats[1]
    assert high.eta_corr > 0.99 and high.mechanism == "mechanism 2"


def test_result_1_module_2_sticks_less_for_small_k(fmu):
    """Result (1): for |phi10 - phi30| ~ pi, module 2 sticks less easily for smaller k.
    On 13 points each side of |phi10 - phi30| = pi (+-0.3, phi30 = 3) module 2 never sticks
    at k = 0.25 and sticks 8.9-33.3 % at k = 0.75.  Along k at (0, 0, 3) sticking starts
    between k = 0.45 (0) and 0.5 (8.8 %).  It is not monotone above the onset: the
    fraction peaks near k = 0.65 (35.6 %) and falls to 2.9 % at k = 1 - so "more
    difficult for smaller k" holds as an onset, not as a fraction ordering for all k."""
    for x in np.linspace(-0.3, 0.3, 13):
        for phi10 in (3 - (math.pi + x), 3 + math.pi + x):
            lo = steady_state(P.with_(k=0.25, phi=(phi10, 0, 3)), fmu=fmu).stuck_fraction
            hi = steady_state(P.with_(k=0.75, phi=(phi10, 0, 3)), fmu=fmu).stuck_fraction
            assert lo[1] == 0 and hi[1] > 0.08, (phi10, lo, hi)
    onset = [steady_state(P.with_(k=k, phi=(0, 0, 3)), fmu=fmu).stuck_fraction[1] for k in (0.45, 0.5, 0.65, 1.0)]
    assert onset[0] == 0 and onset[1] > 0.05 and onset[2] > onset[3]


def test_result_2_modules_1_3_stick_more_easily_for_small_k(fmu):
    """Result (2): for phi10 ~ phi30, modules 1 and 3 stick more easily for smaller k.
    The paper's pair (2.5, 0, 2.5) (Figs. 14, 15): measured 9.0 % / 9.0 % at k = 0.25,
    0 at k = 0.75.  Along phi10 = phi30 (33 points) the phases where they stick at
    k = 0.75 (2.55-3.34) are a strict subset of those at k = 0.25 (2.16-3.93).
    Not true as a fraction ordering: at phi10 = phi30 = 3 k = 0.75 sticks MORE (29.5 %
    against 20.4 %), and at (2.5, 0, 2.5) nothing sticks for k <= 0.15 (onset ~0.2)."""
    lo = steady_state(P.with_(k=0.25, phi=(2.5, 0, 2.5)), fmu=fmu).stuck_fraction
    hi = steady_state(P.with_(k=0.75, phi=(2.5, 0, 2.5)), fmu=fmu).stuck_fraction
    assert min(lo[0], lo[2]) > 0.05 and lo[1] == 0 and max(hi) == 0
    xs = np.linspace(0, 2 * math.pi, 33)
    sticks = {k: {round(x, 6) for x in xs
                  if max(np.delete(steady_state(P.with_(k=k, phi=(x, 0, x)), fmu=fmu).stuck_fraction, 1)) > an.STICK_MIN}
              for k in (0.25, 0.75)}
    assert sticks[0.75] < sticks[0.25]
    at3 = [steady_state(P.with_(k=k, phi=(3, 0, 3)), fmu=fmu).stuck_fraction[0] for k in (0.25, 0.75)]
    assert at3[1] > at3[0]          # the documented exception
    assert max(steady_state(P.with_(k=0.15, phi=(2.5, 0, 2.5)), fmu=fmu).stuck_fraction) == 0
