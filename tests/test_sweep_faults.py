"""Sweeps under faults (issue 11): workers killed in the middle, damaged result
files, two sweeps on one output, an output that cannot be written."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pandas as pd
import pytest

from vibrodrive import sweep
from vibrodrive.cli.sweep import main as sweep_main

FAST = {"t_settle": 60.0, "phi20": 0.0, "phi30": 3.0}


def _values(frame):
    return frame.drop(columns="seconds")


@pytest.fixture(scope="module")
def line():
    return sweep.grid(FAST, {"phi10": np.linspace(0, 2 * np.pi, 24)})


@pytest.fixture(scope="module")
def clean(line, fmu_path):
    return sweep.run_sweep(line, executor="serial", quiet=True, fmu_path=fmu_path)


def _kill_when_parts_appear(parts, pids, done):
    """Kill one worker (SIGKILL) as soon as the first chunk is on disk."""
    deadline = time.monotonic() + 60
    while not done.is_set() and time.monotonic() < deadline:
        if any(parts.glob("part-*.parquet")):
            os.kill(pids()[0], signal.SIGKILL)
            return True
        time.sleep(0.002)
    return False


def _exactly_once(result, line, out):
    on_disk = pd.read_parquet(out)
    assert len(on_disk) == len(line) and not on_disk.duplicated(subset=list(sweep.PARAMETERS)).any()
    assert result["error"].isna().all(), result["error"].dropna().unique()
    assert result.attrs["lost"] == 0


def test_dask_worker_killed_mid_sweep_every_point_exactly_once(line, clean, fmu_path, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "dask.parquet"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster, \
            distributed.Client(cluster) as client:
        pids = lambda: list(client.run(os.getpid).values())   # noqa: E731
        done, killed = threading.Event(), []
        killer = threading.Thread(target=lambda: killed.append(
            _kill_when_parts_appear(out.with_name(out.name + ".parts"), pids, done)))
        killer.start()
        try:
            result = sweep.run_sweep(line, out=out, scheduler=cluster.scheduler_address, chunk_size=1,
                                     quiet=True, fmu_path=fmu_path)
        finally:
            done.set()
            killer.join()
    assert killed == [True], "the sweep ended before a worker could be killed"
    _exactly_once(result, line, out)
    assert _values(result).equals(_values(clean))


def test_process_pool_worker_killed_mid_sweep_is_replaced(line, clean, fmu_path, tmp_path, monkeypatch):
    out = tmp_path / "pool.parquet"
    pools = []
    original = sweep.concurrent.futures.ProcessPoolExecutor

    def recording(*a, **k):
        pools.append(original(*a, **k))
        return pools[-1]

    monkeypatch.setattr(sweep.concurrent.futures, "ProcessPoolExecutor", recording)

    def pids():
        while not pools or not pools[-1]._processes:
            time.sleep(0.001)
        return list(pools[-1]._processes)

    done, killed = threading.Event(), []
    killer = threading.Thread(target=lambda: killed.append(
        _kill_when_parts_appear(out.with_name(out.name + ".parts"), pids, done)))
    killer.start()
    try:
        result = sweep.run_sweep(line, out=out, executor="processes", workers=2, chunk_size=1, quiet=True,
                                 fmu_path=fmu_path)
    finally:
        done.set()
        killer.join()
    assert killed == [True], "the sweep ended before a worker could be killed"
    assert len(pools) >= 2, "the broken pool was not replaced"
    _exactly_once(result, line, out)
    assert _values(result).equals(_values(clean))


def _always_dies(sha, points):
    os._exit(3)   # a worker that crashes on every chunk, e.g. a segfaulting FMU


def test_a_chunk_that_keeps_killing_its_worker_is_lost_not_fatal(fmu_path, tmp_path, monkeypatch):
    """After `retries` replacements of the pool the points are reported lost and not persisted."""
    monkeypatch.setattr(sweep, "_run_chunk", _always_dies)   # pickled by reference: the workers run it too
    out = tmp_path / "doomed.parquet"
    table = sweep.grid(FAST, {"phi10": [0.0, 1.0, 2.0]})
    with pytest.warns(UserWarning, match="3 point\\(s\\) lost"):
        result = sweep.run_sweep(table, out=out, executor="processes", workers=2, chunk_size=1, quiet=True,
                                 fmu_path=fmu_path, retries=1)
    assert result.attrs["lost"] == 3 and result["error"].str.startswith("worker failed").all()
    assert not out.exists() and not list(out.with_name(out.name + ".parts").glob("part-*"))


@pytest.mark.parametrize("damage", ["truncate", "flip"])
def test_damaged_part_is_set_aside_and_recomputed(line, clean, fmu_path, tmp_path, damage):
    out = tmp_path / "line.parquet"
    parts = out.with_name(out.name + ".parts")
    parts.mkdir()
    half = clean.iloc[:12]
    good, bad = parts / "part-1-1.parquet", parts / "part-2-1.parquet"
    sha = sweep._fmu_file(fmu_path)[2]
    sweep._write(half.iloc[:6].reset_index(drop=True), good, sha)
    sweep._write(half.iloc[6:].reset_index(drop=True), bad, sha)
    data = bytearray(bad.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    else:   # a readable file with different numbers: only the digest tells
        frame = pd.read_parquet(bad)
        frame.loc[0, "V"] += 1.0
        table = __import__("pyarrow").Table.from_pandas(frame, preserve_index=False)
        import pyarrow.parquet as pq
        meta = dict(pq.read_schema(good).metadata)
        meta[b"vibrodrive.rows_sha256"] = pq.read_schema(bad).metadata[b"vibrodrive.rows_sha256"]
        pq.write_table(table.replace_schema_metadata(meta), bad)
        data = bytearray(bad.read_bytes())
    bad.write_bytes(bytes(data))
    with pytest.warns(UserWarning, match="damaged"):
        result = sweep.run_sweep(line, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert result.attrs["reused"] == 6 and result.attrs["computed"] == len(line) - 6
    assert _values(result).equals(_values(clean))
    assert (parts / "part-2-1.parquet.corrupt").exists() or not parts.exists()


LOCK_HOLDER = """
import sys, time
from pathlib import Path
from vibrodrive import sweep
with sweep._OutputLock(Path(sys.argv[1])):
    print("locked", flush=True)
    time.sleep(60)
"""


def test_second_sweep_on_the_same_output_refuses(fmu_path, tmp_path, capsys):
    out = tmp_path / "busy.parquet"
    holder = subprocess.Popen([sys.executable, "-c", LOCK_HOLDER, str(out)], stdout=subprocess.PIPE, text=True)
    holder.stdout.reconfigure(line_buffering=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(sweep.SweepBusy, match=rf"another sweep \(pid {holder.pid}\) is writing"):
            sweep.run_sweep(sweep.grid(FAST, {"phi10": [0.0]}), out=out, executor="serial", quiet=True,
                            fmu_path=fmu_path)
        rc = sweep_main(["sweep", "--set", "t_settle=60", "--grid", "phi10=0:1:2", "--out", str(out), "--serial",
                         "--fmu", str(fmu_path)])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and "--out" in err[0] and "another sweep" in err[0]
    finally:
        holder.kill()
        holder.wait()
    # the lock dies with its holder (SIGKILL): the next sweep runs
    result = sweep.run_sweep(sweep.grid(FAST, {"phi10": [0.0]}), out=out, executor="serial", quiet=True,
                             fmu_path=fmu_path)
    assert result["error"].isna().all() and out.exists()


@pytest.mark.parametrize("where", ["under_a_file", "proc"])
def test_unwritable_output_is_an_error_before_any_work(fmu_path, tmp_path, monkeypatch, where):
    out = (tmp_path / "file.txt" / "x.parquet") if where == "under_a_file" else \
        __import__("pathlib").Path("/proc/vibrodrive-sweep/x.parquet")
    if where == "under_a_file":
        (tmp_path / "file.txt").write_text("not a folder")
    ran = []
    monkeypatch.setattr(sweep, "_run_chunk", lambda *a: ran.append(a) or [])
    with pytest.raises(sweep.SweepError, match="cannot write the sweep's output"):
        sweep.run_sweep(sweep.grid(FAST, {"phi10": [0.0]}), out=out, executor="serial", quiet=True,
                        fmu_path=fmu_path)
    assert ran == []
