"""The FMU in the co-simulation masters people use, each against the direct fmpy
driver at the same instant, for every stick-slip case of the paper (issue 8).

Co-Simulation masters must agree to rounding: the FMU keeps its own step grid and
serves communication points from the dense output, so the master's step size does
not change the trajectory.  Model Exchange is integrated by the master's solver
(CVode), so it agrees to that solver's accuracy only."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from vibrodrive.fmu import FMUDriver

RUNNER = Path(__file__).resolve().parent / "masters" / "run_master.py"
# the paper's stick-slip cases (dimensional: f_plus = 0.1 is k = 0.25, 0.3 is k = 0.75)
CASES = {
    "k075_phi003 (module 2 sticks)": {"f_plus": 0.3, "phi0[3]": 3.0},
    "k075_phi295_0_3 (modules 1, 3 stick)": {"f_plus": 0.3, "phi0[1]": 2.95, "phi0[3]": 3.0},
    "k025_phi003 (no module sticks)": {"f_plus": 0.1, "phi0[3]": 3.0},
}
T_END, STEP = 30.0, 0.05       # seconds: 300 dimensionless time units, many switches
CS_MASTERS = ["fmpy-cs", "libcosim", "ecos", "container"]


def run_master(master: str, fmu: Path, params: dict) -> dict:
    proc = subprocess.run([sys.executable, str(RUNNER), master, str(fmu), json.dumps(params), str(T_END), str(STEP)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{master}: {proc.stderr[-3000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


def direct(fmu: Path, params: dict, t: float) -> tuple[float, float]:
    with FMUDriver(fmu) as d:
        d.start(params)
        d.advance(t)
        x, v = d.get(["X", "V"])
    return x, v


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("master", CS_MASTERS)
def test_co_simulation_masters_agree_with_the_direct_run(fmu_path, master, case):
    got = run_master(master, fmu_path, CASES[case])
    assert got["time"] == pytest.approx(T_END, abs=1e-9)
    x, v = direct(fmu_path, CASES[case], got["time"])
    assert got["X"] == pytest.approx(x, rel=1e-10, abs=1e-12)
    assert got["V"] == pytest.approx(v, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_model_exchange_with_cvode_agrees_with_co_simulation(fmu_path, case):
    got = run_master("fmpy-me-cvode", fmu_path, CASES[case])
    x, v = direct(fmu_path, CASES[case], got["time"])
    assert got["X"] == pytest.approx(x, rel=1e-7, abs=1e-6)   # CVode at rtol 1e-10, the FMU at 1e-8
    assert got["V"] == pytest.approx(v, rel=1e-6, abs=1e-5)


def test_fmutool_check_finds_nothing(fmu_path):
    tool = Path(sys.executable).with_name("fmutool")
    proc = subprocess.run([str(tool), "-input", str(fmu_path), "-check"], capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "seems to be compliant with FMI-2.0" in out and "No semantic error" in out, out
    assert "ERROR" not in out, out


# ---------------------------------------------------------------- FMI 3.0
# ecospy 0.7.2 registers no FMI 3 array variable, so phi0 (an array in FMI 3) cannot be
# set through it: ecos runs the FMI 3 FMU in the paper's cases with phi0 = (0, 0, 0)
UNIFORM_CASES = {"k075_phi000": {"f_plus": 0.3}, "k025_phi000": {"f_plus": 0.1}}


@pytest.mark.parametrize("case", CASES)
def test_fmpy_fmi3_co_simulation_agrees_with_the_direct_fmi2_run(fmu_path, fmu3_path, case):
    got = run_master("fmpy-cs", fmu3_path, CASES[case])
    x, v = direct(fmu_path, CASES[case], got["time"])
    assert got["time"] == pytest.approx(T_END, abs=1e-9)
    assert got["X"] == pytest.approx(x, rel=1e-10, abs=1e-12)
    assert got["V"] == pytest.approx(v, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_fmpy_fmi3_model_exchange_with_cvode_agrees_with_the_direct_fmi2_run(fmu_path, fmu3_path, case):
    got = run_master("fmpy-me-cvode", fmu3_path, CASES[case])
    x, v = direct(fmu_path, CASES[case], got["time"])
    assert got["X"] == pytest.approx(x, rel=1e-7, abs=1e-6)
    assert got["V"] == pytest.approx(v, rel=1e-6, abs=1e-5)


@pytest.mark.parametrize("case", UNIFORM_CASES)
def test_ecos_fmi3_agrees_with_the_direct_fmi2_run(fmu_path, fmu3_path, case):
    got = run_master("ecos", fmu3_path, UNIFORM_CASES[case])
    x, v = direct(fmu_path, UNIFORM_CASES[case], got["time"])
    assert got["time"] == pytest.approx(T_END, abs=1e-9)
    assert got["X"] == pytest.approx(x, rel=1e-10, abs=1e-12)
    assert got["V"] == pytest.approx(v, rel=1e-9, abs=1e-12)


def test_ecos_refuses_fmi3_array_elements_instead_of_ignoring_them(fmu3_path):
    """The runner stops rather than run a case whose phase it could not set."""
    proc = subprocess.run([sys.executable, str(RUNNER), "ecos", str(fmu3_path), json.dumps(CASES[next(iter(CASES))]),
                           "1.0", str(STEP)], capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and "array" in proc.stderr


def test_fmutool_check_finds_nothing_in_the_fmi3_fmu(fmu3_path):
    tool = Path(sys.executable).with_name("fmutool")
    proc = subprocess.run([str(tool), "-input", str(fmu3_path), "-check"], capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "seems to be compliant with FMI-3.0" in out and "No semantic error" in out, out
    assert "ERROR" not in out, out
