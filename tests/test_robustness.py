"""Robustness of the FMU's C code (issue 11, items 1-3), short versions of
`make fuzz`: the API fuzzer under ASan/UBSan, a valgrind run, regression tests
of what the fuzzer found, chattering/Zeno guards and long or odd runs."""
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fmu_build"))
import fuzz  # noqa: E402  (fmu_build/fuzz.py)

from vibrodrive.fmu import FMUDriver, FMUError  # noqa: E402
from vibrodrive.fmu.simulation import simulate  # noqa: E402
from vibrodrive.parameters import Dimensionless  # noqa: E402
from vibrodrive.solvers.reference import simulate_reference, steady_state_reference  # noqa: E402


@pytest.fixture(scope="module")
def harness():
    return fuzz.build()


def test_fuzzed_call_sequences_find_nothing(harness):
    """A few hundred random sequences over all four interfaces, in subprocesses."""
    f = fuzz.fuzz(harness["fuzz_api"], sequences=400, batch=100, first_seed=1000)
    assert f["findings"] == []
    c = f["counts"]
    assert c["sequences"] == 400
    assert min(c["fmi2_me"], c["fmi2_cs"], c["fmi3_me"], c["fmi3_cs"]) > 50
    # the oracle has teeth: many calls were known to be illegal and each returned Error
    assert c["illegal_checked"] > 1000 and c["steps_ok"] > 100
    assert c["nonfinite_ok"] == 0


@pytest.mark.parametrize("seed", [6, 10, 14])
def test_fuzz_seeds_that_found_bugs(harness, seed):
    """These batches hit undefined behaviour (a corrupted FMU state's bool) before the fix."""
    r = fuzz.run_batch(harness["fuzz_api"], seed, 200, 60, timeout=120)
    assert "finding" not in r, r


def test_fuzz_harness_reports_a_crash_as_a_finding(harness, tmp_path):
    """The campaign survives a batch that dies, and names its seed."""
    fake = tmp_path / "crash.sh"
    fake.write_text("#!/bin/sh\necho 'FINDING seed=7 boom' >&2\nkill -SEGV $$\n")
    fake.chmod(0o755)
    f = fuzz.fuzz(fake, sequences=4, batch=2, first_seed=7)
    assert [r["seed"] for r in f["findings"]] == [7, 8]
    assert "FINDING seed=7 boom" in f["findings"][0]["finding"]


def test_huge_step_is_refused_at_once(fmu):
    """doStep(1e308) used to run ~1e14 steps (found by the fuzzer)."""
    fmu.start({})
    fmu.advance(1.0)
    t0 = time.perf_counter()
    with pytest.raises(FMUError, match="beyond the time the solver resolves"):
        fmu.advance(1e308)
    assert time.perf_counter() - t0 < 5.0


def test_corrupted_payload_is_refused(fmu):
    """A valid header with a garbage payload was read as a state (found by the fuzzer under UBSan)."""
    fmu.start({})
    fmu.advance(2.0)
    good = fmu.save_state()
    x = fmu.get(["X"])[0]
    for fill in (b"\xff", b"\x02"):
        with pytest.raises(FMUError, match="corrupted"):
            fmu.restore_state(good[:84] + fill * (len(good) - 84))
    assert fmu.get(["X"])[0] == x
    fmu.restore_state(good)  # the genuine one still works
    fmu.advance(3.0)


@pytest.mark.skipif(not fuzz.shutil.which("valgrind"), reason="valgrind not installed")
def test_short_cs_run_under_valgrind(harness):
    v = fuzz.long_cs(harness["long_cs"], 20.0, 0.5, 10, valgrind=True, timeout=120)
    assert v["returncode"] == 0, v["stderr"][-2000:]
    assert v["valgrind_errors"] == 0 and v["definitely_lost"] == 0
    assert len(v["final"]) == 3 + 6 and np.all(np.isfinite(v["final"]))


def test_event_rate_guard_names_module_and_time(tmp_path):
    """With the limit lowered to 5 events per fastest period, the stick-slip gait
    trips it: an error naming the module and the time, at once, not a hang."""
    exe = fuzz.build_long_cs(tmp_path / "long_cs_guard", ["-DMAX_EVENTS_PER_PERIOD=5"])
    t0 = time.perf_counter()
    r = fuzz.long_cs(exe, 100.0, 1.0, 0, {1003: 3.0, 6: 0.3}, timeout=60)
    assert r["returncode"] != 0
    assert "more than 5 events in one period" in r["stderr"]
    assert "of module" in r["stderr"] and "before t = " in r["stderr"]
    assert time.perf_counter() - t0 < 30


def test_stick_slip_stays_below_the_event_rate_guard(harness):
    """The default limit leaves the gaits alone (k = 0.75, phases 0, 0, 3 and a stiff spring)."""
    for params in ({1003: 3.0, 6: 0.3}, {1003: 3.0, 3: 1e6, 4: 0.0359}):
        r = fuzz.long_cs(harness["long_cs"], 50.0, 1.0, 0, params, timeout=60)
        assert r["returncode"] == 0, r["stderr"]
        assert all(int(n) > 50 for n in r["switches"].split())


def test_long_run_is_finite_memory_flat_and_steady(harness):
    """t = 1e4 (a short version of make fuzz's 1e5): finite, V_s over [1e3, 1e4] as over
    [1e3, 2e3], RSS flat."""
    X = {t: fuzz.long_cs(harness["long_cs"], t, 1.0, 0, {1003: 3.0}, timeout=60)["final"][1] for t in (1e3, 2e3)}
    long = fuzz.long_cs(harness["long_cs"], 1e4, 1.0, 500, {1003: 3.0}, timeout=120)
    assert long["returncode"] == 0 and np.all(np.isfinite(long["final"]))
    v_short, v_long = (X[2e3] - X[1e3]) / 1e3, (long["final"][1] - X[1e3]) / 9e3
    assert v_long == pytest.approx(v_short, rel=1e-4)
    pages = [p for _, p in long["rss"]]
    assert pages[-1] - pages[1] <= 16  # 64 KiB over 20 state round trips and 1e4 steps


@pytest.mark.parametrize("h, t_end", [(1e-6, 0.01), (1e-3, 5.0), (1e4, 1e4)])
def test_communication_steps_do_not_change_the_trajectory(harness, h, t_end):
    ref = fuzz.long_cs(harness["long_cs"], t_end, t_end, 0, {1003: 3.0}, timeout=60)
    r = fuzz.long_cs(harness["long_cs"], t_end, h, 0, {1003: 3.0}, timeout=120)
    assert r["returncode"] == 0 and ref["returncode"] == 0
    assert r["final"][1] == pytest.approx(ref["final"][1], rel=1e-9, abs=1e-12)


# ── legal extremes against the scipy reference (issue 11, item 3) ─────────────────────
# (parameters, measured max |dx| when written); tolerance 2e-6 is ~4x the largest
EXTREMES = [
    dict(k=1.5),                    # f+ > f-: k > 1
    dict(k=1.0),                    # symmetric friction
    dict(Omega=0.2, beta=200.0),    # spring stiff against the drive (Omega = omega sqrt(Mt/c))
    dict(Omega=0.1, beta=800.0),
    dict(beta=1e-9),                # drive barely there (m -> 0 or b -> 0): nobody moves
]


@pytest.mark.parametrize("kw", EXTREMES, ids=[",".join(f"{k}={v}" for k, v in e.items()) for e in EXTREMES])
def test_legal_extremes_match_scipy_reference(fmu, kw):
    p = Dimensionless(phi=(0.0, 0.0, 3.0), **kw)
    f = simulate(p, 60.0, dt=20.0, fmu=fmu)
    x = f[[f"module[{i}].x" for i in (1, 2, 3)]].values[1:]
    r = simulate_reference(p.eps, p.beta, p.Omega, p.k, p.phi, 60.0, t_eval=[20.0, 40.0, 60.0])
    assert np.all(np.isfinite(x))
    assert np.abs(x - r.x).max() < 2e-6


@pytest.mark.parametrize("values", [{"m": 0.0}, {"b": 0.0}], ids=["m=0", "b=0"])
def test_no_drive_nobody_moves(fmu, values):
    """m = 0 or b = 0: no force, every module stays at rest, in the FMU and in the
    scipy reference at beta = 0 (which once never returned there)."""
    fmu.start({**values, "phi0[3]": 3.0})
    fmu.advance(50.0)
    out = fmu.get([f"module[{i}].{q}" for i in (1, 2, 3) for q in ("x", "v")] + ["W_friction"])
    assert np.all(out == 0.0)
    p = Dimensionless(beta=0.0, phi=(0.0, 0.0, 3.0))
    r = simulate_reference(p.eps, p.beta, p.Omega, p.k, p.phi, 50.0, t_eval=[10.0, 50.0, 60.0])
    assert list(r.times) == [10.0, 50.0] and np.all(r.x == 0.0) and np.all(r.v == 0.0)
    assert r.events == [] and r.initial_modes == (0, 0, 0)
    whole = simulate_reference(p.eps, p.beta, p.Omega, p.k, p.phi, 50.0)
    assert list(whole.times) == [0.0, 50.0] and np.all(whole.modes == 0)
    s = steady_state_reference(p.eps, p.beta, p.Omega, p.k, p.phi, t_settle=30.0, periods=4)
    assert s["V"] == 0.0 and s["converged"] and s["stuck_fraction"] == (1.0, 1.0, 1.0)


def test_frictionless_chain_keeps_its_momentum(fmu):
    """f+ = f- = 0, equal phases: each body keeps (M+m) v + m xi_dot, so
    x(t) = m b (omega t cos(phi) - sin(omega t + phi) + sin(phi)) / (M+m)."""
    fmu.start({"f_plus": 0.0, "f_minus": 0.0})
    fmu.advance(100.0)
    x = fmu.get([f"module[{i}].x" for i in (1, 2, 3)])
    M, m, b, omega = 1.0, 0.3, 1.0, 11.0
    expected = m * b * (omega * 100.0 - np.sin(omega * 100.0)) / (M + m)
    assert x == pytest.approx([expected] * 3, rel=1e-8)


@pytest.mark.parametrize("name", ["F_ext[1]", "delta_omega[2]"])
def test_overflowing_input_fails_the_next_step_not_silently(fmu, name):
    """An input of 1e308 is finite, so accepted; the step after it must fail with a
    message, never go on with a non-finite state."""
    fmu.start({})
    fmu.advance(1.0)
    fmu.set_inputs({name: 1e308})
    with pytest.raises(FMUError, match="non-finite state|beyond the time the solver resolves"):
        fmu.advance(2.0)
