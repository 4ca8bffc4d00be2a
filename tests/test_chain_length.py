"""The chain length comes from the FMU (its modelDescription's N): a five-module FMU runs
through steady, simulate and sweep, with outputs, result columns and phases for five."""
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from vibrodrive import Dimensionless, ParameterError
from vibrodrive.fmu import FMUDriver, fmu_chain_length, simulate, steady_state
from vibrodrive.sweep import grid, parameters, results, run_sweep


def cli(*args):
    return subprocess.run([sys.executable, "-m", "vibrodrive.cli", *args], capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="module")
def five(five_module_fmu):
    with FMUDriver(five_module_fmu) as driver:
        yield driver


def test_driver_reads_the_chain_length(five, fmu):
    assert five.n_modules == 5 and fmu.n_modules == 3
    assert fmu_chain_length(five.path) == 5


def test_in_phase_chain_moves_as_one_body_whatever_its_length(five, fmu):
    # equal phases: every module is the same single body, so V_s is that of three modules
    v5 = steady_state(Dimensionless(phi=(0.0,) * 5), fmu=five)
    v3 = steady_state(Dimensionless(phi=(0.0,) * 3), fmu=fmu)
    assert len(v5.stuck_fraction) == 5 and len(v5.switches_per_module) == 5
    # (the solver's error norm sees more states: agreement to the tolerance, not bit for bit)
    assert v5.V == pytest.approx(v3.V, rel=1e-6) and v3.V == pytest.approx(0.1079, abs=1e-4)
    # phases that differ along the chain: a different motion, and module 5 does its own thing
    spread = steady_state(Dimensionless(phi=(0.0, 0.0, 0.0, 0.0, 3.1)), fmu=five)
    assert abs(spread.V - v5.V) > 1e-3


def test_phase_count_must_match_the_fmu(five):
    with pytest.raises(ParameterError, match="phi must be 5 phases"):
        steady_state(Dimensionless(phi=(0.0, 0.0, 3.1)), fmu=five)


def test_simulate_records_every_module(five):
    frame = simulate(Dimensionless(phi=(0.0, 0.5, 1.0, 1.5, 2.0)), t_end=2.0, dt=0.5, fmu=five)
    assert {"module[5].x", "module[5].mode", "eta[4]"} <= set(frame.columns)
    assert "module[6].x" not in frame.columns and "eta[5]" not in frame.columns
    assert len(frame) == 5


def test_cli_steady_and_simulate_follow_the_fmu(five_module_fmu, tmp_path):
    proc = cli("steady", "--fmu", str(five_module_fmu), "--phi", "0", "0", "0", "0", "0", "--json")
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert len(d["stuck_fraction"]) == 5 and d["parameters"]["phi"] == [0.0] * 5
    assert d["V"] == pytest.approx(0.1079, abs=1e-4)
    proc = cli("steady", "--fmu", str(five_module_fmu), "--t-settle", "10")   # default: five zero phases
    assert proc.returncode == 0 and "module 5:" in proc.stdout, proc.stderr
    proc = cli("steady", "--fmu", str(five_module_fmu), "--phi", "0", "0", "3.1")
    assert proc.returncode == 2 and "--phi: expected 5 phases" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    out = tmp_path / "five.csv"
    proc = cli("simulate", "--fmu", str(five_module_fmu), "--phi", "0", "1", "2", "3", "4", "--t-end", "5",
               "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    frame = pd.read_csv(out)
    assert {"module[5].v", "eta[4]"} <= set(frame.columns) and len(frame) == 101


def test_sweep_follows_the_fmu(five_module_fmu, tmp_path):
    table = grid({"t_settle": 200.0}, {"phi50": [0.0, 3.1]}, n_modules=5)
    assert list(table.columns) == list(parameters(5))
    res = run_sweep(table, executor="serial", quiet=True, fmu_path=five_module_fmu)
    assert list(res.columns) == list(parameters(5)) + results(5)
    assert res["error"].isna().all() and res["V_averaging"].isna().all()   # no averaging for N = 5
    assert res["V"].iloc[0] == pytest.approx(0.1079, abs=1e-3) and abs(res["V"].iloc[1] - res["V"].iloc[0]) > 1e-3
    out = tmp_path / "five.parquet"
    proc = cli("sweep", "--fmu", str(five_module_fmu), "--serial", "--quiet", "--set", "t_settle=200",
               "--grid", "phi50=0:3.1:2", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    again = pd.read_parquet(out)
    np.testing.assert_allclose(again["V"], res["V"], rtol=1e-12)
    assert "stuck_fraction_5" in again.columns
    proc = cli("sweep", "--fmu", str(five_module_fmu), "--serial", "--grid", "phi60=0:1:2", "--out", str(out))
    assert proc.returncode == 2 and "unknown parameter 'phi60'" in proc.stderr
