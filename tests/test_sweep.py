"""Sweeps: grids, the three executors, resume after SIGKILL, failed points, progress, CLI.

Short settling times (t_settle = 100) and few points keep this file fast; the
results are compared between executors exactly, so accuracy does not matter here.
"""
import io
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from vibrodrive import sweep
from vibrodrive.cli.sweep import main as sweep_main, parse_grid

FAST = {"t_settle": 100.0, "phi20": 0.0, "phi30": 3.0}


def _values(frame):
    """Everything but the wall times, which differ from run to run."""
    return frame.drop(columns="seconds")


def test_grid_is_inclusive_linspace_and_product():
    name, values = parse_grid("phi10=0:1:5")
    assert name == "phi10" and np.array_equal(values, [0, 0.25, 0.5, 0.75, 1])
    assert np.array_equal(parse_grid("k=0.3:0.9:1")[1], [0.3])
    table = sweep.grid({"k": 0.75}, {"phi10": [0, 1], "phi30": [2, 3, 4]})
    assert list(table.columns) == list(sweep.PARAMETERS)
    assert table[["phi10", "phi30"]].values.tolist() == [[0, 2], [0, 3], [0, 4], [1, 2], [1, 3], [1, 4]]
    assert (table["k"] == 0.75).all() and (table["t_settle"] == 1500).all() and (table["periods"] == 20).all()
    assert (table["eps"] == sweep.PAPER.eps).all() and (table["phi20"] == 0).all()
    with pytest.raises(ValueError, match="unknown parameter"):
        sweep.grid({"kk": 1}, {})


@pytest.fixture(scope="module")
def table():
    return sweep.grid(FAST, {"phi10": np.linspace(0, 2 * np.pi, 7)})


@pytest.fixture(scope="module")
def serial(table, fmu_path):
    return sweep.run_sweep(table, executor="serial", quiet=True, fmu_path=fmu_path)


def test_serial_result_table(serial, table):
    assert list(serial.columns) == list(sweep.PARAMETERS) + sweep.RESULTS
    assert serial[list(sweep.PARAMETERS)].equals(table)
    assert serial["error"].isna().all() and serial["converged"].notna().all()
    assert (serial["V"] > 0).all() and (serial["seconds"] > 0).all() and (serial["switches"] > 0).all()
    # not settled after t = 100, but already moving forward as the averaging predicts
    assert (serial["V_averaging"] > 0).all()


def test_processes_match_serial(serial, table, fmu_path):
    result = sweep.run_sweep(table, executor="processes", workers=2, chunk_size=2, quiet=True,
                             fmu_path=fmu_path)
    assert _values(result).equals(_values(serial))


def test_dask_cluster_matches_serial_without_shared_files(serial, table, fmu_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        result = sweep.run_sweep(table, scheduler=cluster.scheduler_address, chunk_size=2, quiet=True,
                                 fmu_path=fmu_path)
        assert _values(result).equals(_values(serial))
        # every worker wrote the FMU's bytes to its own file and kept one driver for all its chunks
        state = client.run(lambda: {sha: (path, len(sweep._IDLE[sha])) for sha, path in sweep._FMU_FILES.items()})
    assert len(state) == 2
    paths = [path for s in state.values() for path, _ in s.values()]
    assert len(set(paths)) == 2 and str(fmu_path) not in paths
    assert all(n == 1 for s in state.values() for _, n in s.values())


def test_failed_point_is_recorded_not_fatal(tmp_path, fmu_path):
    table = pd.DataFrame({"eps": [0.02, -1.0, 0.02], "phi10": [0.0, 0.0, 3.0], "t_settle": 100.0})
    out = tmp_path / "bad.parquet"
    result = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert result["error"].iloc[1].startswith("ParameterError: eps must be > 0")
    assert np.isnan(result["V"].iloc[1]) and pd.isna(result["converged"].iloc[1])
    assert result["error"].iloc[[0, 2]].isna().all() and result["V"].iloc[[0, 2]].notna().all()
    assert _values(pd.read_parquet(out)).equals(_values(result))
    again = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert again.attrs["computed"] == 0 and again["error"].iloc[1] == result["error"].iloc[1]


KILLED_SWEEP = """
import sys, numpy as np
from vibrodrive import sweep
table = sweep.grid({"t_settle": 100.0, "phi30": 3.0}, {"phi10": np.linspace(0, 6.28, 150)})
sweep.run_sweep(table, out=sys.argv[1], executor="serial", chunk_size=3, quiet=True, fmu_path=sys.argv[2])
"""


def test_resume_after_sigkill_computes_only_missing_points(tmp_path, fmu_path):
    out = tmp_path / "line.parquet"
    parts = tmp_path / "line.parquet.parts"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_SWEEP, str(out), str(fmu_path)])
    try:
        deadline = time.monotonic() + 60
        while len(list(parts.glob("part-*.parquet"))) < 5 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL and not out.exists(), "the sweep ended before it was killed"
    before = pd.concat([pd.read_parquet(f) for f in parts.glob("part-*.parquet")])
    assert 5 * 3 <= len(before) < 150

    table = sweep.grid({"t_settle": 100.0, "phi30": 3.0}, {"phi10": np.linspace(0, 6.28, 150)})
    resumed = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert resumed.attrs["computed"] == 150 - len(before) and resumed.attrs["reused"] == len(before)
    # the finished points were taken from disk, wall times and all, not run again
    kept = resumed.merge(before[["phi10", "seconds"]], on="phi10", suffixes=("", "_before"))
    assert len(kept) == len(before) and (kept["seconds"] == kept["seconds_before"]).all()
    assert not parts.exists() and _values(pd.read_parquet(out)).equals(_values(resumed))
    assert pq.read_schema(out).metadata[b"vibrodrive.fmu_sha256"]
    uninterrupted = sweep.run_sweep(table, executor="serial", quiet=True, fmu_path=fmu_path)
    assert _values(resumed).equals(_values(uninterrupted))


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("stream, quiet, shown", [(_Terminal, False, True), (_Terminal, True, False),
                                                   (io.StringIO, False, False)])
def test_progress_bar_only_on_a_terminal_and_not_quiet(monkeypatch, fmu_path, stream, quiet, shown):
    err = stream()
    monkeypatch.setattr(sys, "stderr", err)
    sweep.run_sweep(sweep.grid(FAST, {"phi10": [0.0, 1.0]}), executor="serial", quiet=quiet, fmu_path=fmu_path)
    text = err.getvalue()
    assert ("2/2" in text and "pt/s" in text) if shown else text == ""


@pytest.mark.parametrize("argv, message", [
    (["--set", "kk=1"], "--set: unknown parameter 'kk'"),
    (["--set", "k"], "--set: expected NAME=VALUE"),
    (["--set", "k=x"], "--set: value of k is not a number"),
    (["--grid", "phi10=0:1"], "--grid: expected NAME=START:STOP:COUNT"),
    (["--grid", "foo=0:1:3"], "--grid: unknown parameter 'foo'"),
    (["--grid", "phi10=0:1:0"], "--grid: COUNT must be >= 1"),
    (["--grid", "phi10=0:1:2.5"], "--grid: COUNT must be an integer"),
    (["--grid", "k=0:1:2", "--set", "k=1"], "--grid: k given twice"),
    (["--serial", "--workers", "2"], "--serial cannot be combined"),
    (["--workers", "0"], "--workers: must be >= 1"),
])
def test_cli_errors_name_the_option(capsys, tmp_path, argv, message):
    assert sweep_main(["sweep", *argv, "--out", str(tmp_path / "x.parquet")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vibrodrive sweep: error: ") and message in err and err.count("\n") == 1


def test_cli_grid_and_table(capsys, tmp_path, fmu_path):
    out = tmp_path / "sweeps" / "a.parquet"
    argv = ["sweep", "--set", "t_settle=100", "--set", "phi30=3", "--grid", "phi10=0:3:3",
            "--out", str(out), "--serial", "--quiet", "--fmu", str(fmu_path)]
    assert sweep_main(argv) == 0
    assert "3 points (3 computed, 0 reused" in capsys.readouterr().out
    written = pd.read_parquet(out)
    assert written["phi10"].tolist() == [0, 1.5, 3] and (written["phi30"] == 3).all()

    csv = tmp_path / "points.csv"
    csv.write_text("phi10,phi30\n0,3\n1.5,3\n")
    argv = ["sweep", "--table", str(csv), "--set", "t_settle=100", "--out", str(out), "--serial", "--quiet",
            "--fmu", str(fmu_path)]
    assert sweep_main(argv) == 0
    assert "2 points (0 computed, 2 reused" in capsys.readouterr().out
    assert _values(pd.read_parquet(out)).equals(_values(written.iloc[:2]))


def test_wired_into_main_cli(capsys):
    from vibrodrive.cli import build_parser, main
    commands = next(a for a in build_parser()._actions if a.dest == "command").choices
    if "sweep" not in commands:
        pytest.skip("vibrodrive.cli does not register `sweep` yet")
    assert main(["sweep", "--grid", "phi10=0:1:0", "--out", "x.parquet"]) == 2
    assert "vibrodrive sweep: error: --grid: COUNT must be >= 1" in capsys.readouterr().err

