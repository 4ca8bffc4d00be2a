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
