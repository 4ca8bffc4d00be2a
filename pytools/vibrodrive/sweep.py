"""Parameter sweeps: V_s from the FMU and the averaging prediction at many points.

A sweep is a table with one row per point and one column per parameter (the CLI
names of parameters(n): phi10 .. phiN0 for the FMU's N modules, k, Omega, eps, beta,
t_settle, periods; missing ones take the paper's defaults).  Result columns follow
the FMU's chain too (stuck_fraction_1 .. stuck_fraction_N).  Points run in
chunks -- in this process, in local processes, or on a Dask cluster -- and each
worker process keeps its FMU instance (keyed by the FMU's SHA-256) for all its
points: unpacking and instantiating costs far more than one ~5 ms run.

method: "settling" (default) settles every point from rest for t_settle and averages
`periods` periods; "shooting" takes the stable periodic orbit where `steady_point`'s
rule trusts it (the run from rest is seen to approach it) and settles otherwise.
Column `method` says which produced each row's V, `fallback` why shooting was not
used (empty when it was, or when settling was asked).  For an orbit of period pT,
`switches` is its count per pT times periods / p, the count of a window as long.

Persistence, for out = results/sweeps/fig2a.parquet:
  fig2a.parquet.parts/part-<ns>-<pid>.parquet  one per finished chunk
  fig2a.parquet                                the whole table, written at the end,
                                               after which the parts are removed
Every file is written under a temporary name and renamed, so a kill at any instant
leaves only whole files.  A (re)start reads both and computes only the points
missing from them; a point is identified by its parameter values, and results of
another FMU or method (both are in the Parquet metadata) are not reused.  The final file
holds exactly the points of the latest table.

One sweep per `out` at a time: a second one on the same `out` refuses at once
(SweepBusy; the lock is an flock on .<out>.lock, so it dies with its process).
Every file carries a digest of its rows; a part that is truncated or whose rows
do not match its digest is set aside (renamed *.corrupt) and its points are
recomputed, never read as data.  An output folder that cannot be written is an
error (SweepError) before any point runs.

A point that fails in the worker (ParameterError, FMUError, ...) is a result: its
message goes to `error` and is persisted.  A worker that dies (segfault, killed,
lost Dask worker) is not the points' fault: its chunk is run again, on a new
process pool if the old one broke, up to `retries` times; only then do its points
get an error row in the returned table, not persisted, so a restart retries them.

V_averaging is V of the asymptotically stable solution of the averaged equations
(what averaging.solve gives at that point alone, computed for a whole chunk at once by
averaging_batch.solve_points, so it does not depend on the chunking); when
several are stable, the one nearest the simulated V (`AveragingResult.nearest_stable`,
the rule every comparison uses); NaN when none is (or the amplitude diverges),
whether or not (21) holds, and for chains other than the paper's three modules.
"""
from __future__ import annotations

import atexit
import concurrent.futures
import errno
import fcntl
import hashlib
import itertools
import math
import multiprocessing
import os
import shutil
import sys
import tempfile
import threading
import time
import warnings
from contextlib import closing
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from fmpy import read_model_description
from tqdm import tqdm

from .dynamics import METHODS
from .dynamics import steady_state as steady_state_by
from .dynamics.orbits import relative_state
from .fmu.driver import FMUDriver, FMUError, chain_length, default_fmu_path
from .fmu.simulation import SteadyState, driver, steady_state
from .parameters import PAPER, Dimensionless, ParameterError
from .theory.averaging import solve
from .theory.averaging_batch import solve_points



def parameters(n_modules: int = 3) -> dict:
    """Parameter names of a sweep over an n-module chain, with their defaults."""
    return {**{f"phi{i}0": 0.0 for i in range(1, n_modules + 1)}, "k": 0.25, "Omega": PAPER.Omega,
            "eps": PAPER.eps, "beta": PAPER.beta, "t_settle": 1500.0, "periods": 20.0}


def results(n_modules: int = 3) -> list:
    """Result columns of a sweep over an n-module chain."""
    return (["V"] + [f"stuck_fraction_{i}" for i in range(1, n_modules + 1)]
            + ["switches", "converged", "method", "fallback", "V_averaging", "seconds", "error"])


PARAMETERS = parameters(3)   # the paper's chain
RESULTS = results(3)
EXECUTORS = ("serial", "processes", "dask")
_META = b"vibrodrive.fmu_sha256"
_DIGEST = b"vibrodrive.rows_sha256"
_METHOD = b"vibrodrive.method"   # files written before methods existed were settled
STRINGS = ("method", "fallback", "error")


class SweepError(RuntimeError):
    """The sweep cannot run as asked (e.g. its output folder cannot be written)."""


class SweepBusy(SweepError):
    """Another sweep is writing the same output."""


def _check_names(names, n_modules: int, what="parameter"):
    known = parameters(n_modules)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown {what}(s) {', '.join(map(repr, unknown))}; "
                         f"choose from {', '.join(known)}")


def grid(fixed: dict, axes: dict, n_modules: int = 3) -> pd.DataFrame:
    """Product grid over `axes` (the first axis varies slowest); `fixed` and the
    defaults fill the other parameters.  One float column per parameter."""
    _check_names(list(fixed) + list(axes), n_modules)
    both = set(fixed) & set(axes)
    if both:
        raise ValueError(f"parameter(s) both fixed and swept: {', '.join(sorted(both))}")
    values = [np.asarray(v, dtype=float).ravel() for v in axes.values()]
    rows = list(itertools.product(*values)) if axes else [()]
    table = pd.DataFrame(rows, columns=list(axes), dtype=float)
    for name, value in fixed.items():
        table[name] = float(value)
    return complete(table, n_modules)


def complete(table: pd.DataFrame, n_modules: int = 3) -> pd.DataFrame:
    """The table with every parameter column (defaults filled), as floats, in the order
    of parameters(n_modules)."""
    _check_names(table.columns, n_modules, "column")
    out = pd.DataFrame(index=range(len(table)))
    for name, default in parameters(n_modules).items():
        try:
            out[name] = pd.to_numeric(table[name]).to_numpy(dtype=float) if name in table else float(default)
        except (ValueError, TypeError) as e:
            raise ValueError(f"column {name!r} is not numeric: {e}") from None
    return out


def _key(values) -> tuple:
    # repr of a Python float keeps every bit (and spells NaN the same each time)
    return tuple(repr(float(v)) for v in values)


def _keys(table: pd.DataFrame, names) -> list:
    return [_key(row) for row in table[list(names)].itertuples(index=False)]


# ---- the steady state of one point, by the method asked ----

# The rule under which shooting replaces settling (issue 9).  The paper's V_s is the
# steady state reached from rest; shooting (Newton from 2 periods from rest) finds a
# stable periodic orbit, which could be another attractor where several coexist.  The
# orbit is used only when the run from rest, sampled once per orbit period pT, is seen
# to approach it: in windows of CHECK_WINDOW samples, a window whose every period has
# the orbit's switch count per module (the orbit's pattern), whose largest distance
# max|z_n - z*| to the orbit is at most CONTRACTION times the previous window's
# (contraction) and at most NEAR times the orbit's size max|z*| (its neighbourhood).
# A run from rest approaching another attractor keeps its distance (ratio -> 1) and
# fails.  The run goes window by window up to CHECK_BUDGET * t_settle (where it needs
# longer than t_settle to come near the orbit, settling at t_settle has not converged
# either: k = 0.05, phi = (0.873, 0, 3.1) needs 336 periods, and 1500 units of settling
# are 1.3e-5 short); if no window passes, the point is settled.  Measured on the lines
# of Figs. 2(a) and 5(a) (benchmarks/sweep_methods.py): windows of 16 periods shrink the
# distance by 0.3-0.6 from the start; the check passes after 2-6 windows (32-96
# periods, against 283 for settling at 1500; 32 points of each line).
CHECK_WINDOW = 16
CONTRACTION = 0.9
NEAR = 0.1
CHECK_BUDGET = 2.0
_CHECK_OUTPUTS = ([f"module[{i}].x" for i in (1, 2, 3)] + [f"module[{i}].v" for i in (1, 2, 3)]
                  + [f"module[{i}].switches" for i in (1, 2, 3)])


def approaches_from_rest(params: Dimensionless, orbit: dict, t_max: float, fmu: FMUDriver,
                         tolerance: float = 1e-8) -> tuple[int, str | None]:
    """(periods run from rest, None) when that run approaches `orbit` (PeriodicOrbit.to_dict)
    by the rule above within t_max; otherwise (periods run, why not)."""
    p = int(orbit["periods"])
    T = p * params.period
    z_star = np.asarray(orbit["z"], float)
    sw_orbit = np.asarray(orbit["switches"], float)
    near = NEAR * float(np.abs(z_star).max())
    n_max = max(2 * CHECK_WINDOW, int(t_max // T))
    read = fmu.reader(_CHECK_OUTPUTS)
    fmu.start_dimensional(params.to_dimensional(), tolerance)
    last = None
    previous = math.inf
    far, pattern = 0.0, True
    for n in range(1, n_max + 1):
        fmu.advance(n * T)
        g = read()
        z, sw = relative_state(g[:3], g[3:6]), g[6:9]
        far = max(far, float(np.abs(z - z_star).max()))
        pattern = pattern and last is not None and np.array_equal(sw - last, sw_orbit)
        last = sw
        if n % CHECK_WINDOW == 0:
            if pattern and far <= CONTRACTION * previous and (far <= near or far <= 1e-6):
                return n * p, None
            previous, far, pattern = far, 0.0, True
    return n_max * p, (f"the run from rest did not approach the orbit of period {p}T by t = {n_max * T:.0f} "
                       f"(distance {previous:.1e} in the last {CHECK_WINDOW} periods)")


def steady_point(params: Dimensionless, t_settle: float = 1500.0, periods: int = 20,
                 method: str = "settling", fmu: FMUDriver | None = None) -> SteadyState:
    """V_s of one point as the sweeps and the paper's pipeline measure it.

    "settling": from rest, `periods` periods after t_settle.  "shooting": the stable
    periodic orbit when the run from rest approaches it (the rule above), else settling;
    the result's `method` says which, its `message` why shooting was not used."""
    if method not in METHODS:
        raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    fmu = fmu or driver()
    if method == "settling" or fmu.n_modules != 3:
        s = steady_state(params, t_settle=t_settle, periods=periods, fmu=fmu)
        if method != "settling":        # the orbits are the paper's three-module chain's
            s.message = f"shooting is for three modules, this FMU has {fmu.n_modules}: settled instead"
        return s
    try:
        s = steady_state_by(params, t_settle=t_settle, periods=periods, method="shooting", fmu=fmu)
    except (ParameterError, FMUError):  # the point's own fault: settling would fail the same way
        raise
    except Exception as e:              # shooting broke down: not the point's fault, settle it
        r = steady_state(params, t_settle=t_settle, periods=periods, fmu=fmu)
        r.message = f"shooting failed ({type(e).__name__}: {e}): settled instead"
        return r
    if s.method != "shooting":          # no stable orbit: already settled, and says so
        return s
    n, why = approaches_from_rest(params, s.orbit, CHECK_BUDGET * t_settle, fmu)
    if why is None:
        s.message += f"; the run from rest approaches it (checked over {n} periods)"
        return s
    r = steady_state(params, t_settle=t_settle, periods=periods, fmu=fmu)
    r.message = f"shooting not trusted ({why}): settled instead"
    return r


# ---- worker side: one FMU file per process, drivers reused for every point ----

_FMU_FILES: dict = {}     # sha256 -> local path of the FMU in this process
_IDLE: dict = {}          # sha256 -> drivers not in use (one per thread that needed one)
_LOCK = threading.Lock()  # Dask runs tasks in threads; a driver serves one at a time


def _install(sha: str, path: str | None = None, data: bytes | None = None) -> None:
    """Make the FMU known in this process (writing `data` to a private temp dir,
    removed at exit) and instantiate one driver now, before the first chunk."""
    if not os.path.exists(_FMU_FILES.get(sha, "")):
        if data is not None:
            folder = tempfile.mkdtemp(prefix="vibrodrive-fmu-")
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
            path = os.path.join(folder, f"{sha[:16]}.fmu")
            with open(path, "wb") as f:
                f.write(data)
        _FMU_FILES[sha] = str(path)
    with _LOCK:
        if not _IDLE.get(sha):
            _IDLE[sha] = [FMUDriver(_FMU_FILES[sha])]


def _point(p: dict, driver) -> tuple[dict, Dimensionless | None]:
    """The FMU's row of one point, and its parameter set when the averaging applies."""
    start = time.perf_counter()
    n = driver.n_modules
    row = {name: math.nan for name in results(n)[:1 + n]}
    row.update(switches=None, converged=None, method=None, fallback=None, V_averaging=math.nan, error=None)
    params = None
    method = p.get("method", "settling")
    try:
        params = Dimensionless(eps=p["eps"], beta=p["beta"], Omega=p["Omega"], k=p["k"],
                               phi=tuple(p[f"phi{i}0"] for i in range(1, n + 1)))
        periods = int(p["periods"]) if float(p["periods"]).is_integer() else p["periods"]
        s = steady_point(params, t_settle=p["t_settle"], periods=periods, method=method, fmu=driver)
        switches = s.switches
        if s.method == "shooting":   # the orbit's count per pT, as many periods as a window
            switches = int(round(s.switches * periods / s.orbit["periods"]))
        row.update(V=s.V, switches=switches, converged=s.converged, method=s.method,
                   fallback=s.message if s.method != method else None,
                   **{f"stuck_fraction_{i + 1}": f for i, f in enumerate(s.stuck_fraction)})
    except Exception as e:
        row["error"] = f"{type(e).__name__}: {e}"
    row["seconds"] = time.perf_counter() - start
    # the averaging is the three-module theory
    return row, (params if row["error"] is None and n == 3 else None)


def _add_averaging(rows: list, params: list) -> None:
    """V_averaging of every row with parameters, in one vectorised pass over the chunk
    (solve_points gives each point exactly what averaging.solve gives it alone, so the
    chunking does not matter); its time is shared out over the rows."""
    todo = [(row, p) for row, p in zip(rows, params) if p is not None]
    if not todo:
        return
    start = time.perf_counter()
    try:
        res = solve_points([p.eps for _, p in todo], [p.beta for _, p in todo], [p.Omega for _, p in todo],
                           [p.k for _, p in todo], [p.phi for _, p in todo])
    except Exception:   # one point the batch cannot take: each point alone, its own error
        res = []
        for row, p in todo:
            try:
                res.append(solve(p.eps, p.beta, p.Omega, p.k, p.phi))
            except Exception as e:
                row["error"] = f"averaging: {type(e).__name__}: {e}"
                res.append(None)
    share = (time.perf_counter() - start) / len(todo)
    for (row, _), r in zip(todo, res):
        if r is None:
            continue
        best = r.nearest_stable(row["V"])
        row["V_averaging"] = math.nan if best is None else best.V
        row["seconds"] += share


def _run_chunk(sha: str, points: list) -> list:
    with _LOCK:
        idle = _IDLE.setdefault(sha, [])
        driver = idle.pop() if idle else None
    rows, params = [], []
    for p in points:
        driver = driver or FMUDriver(_FMU_FILES[sha])
        row, par = _point(p, driver)
        rows.append(row)
        params.append(par)
        if (row["error"] or "").startswith(FMUError.__name__):
            driver.close()   # an instance that failed may be in any state: start afresh
            driver = None
    if driver is not None:
        with _LOCK:
            _IDLE[sha].append(driver)
    _add_averaging(rows, params)
    return rows


def _plugin_class():
    from distributed.diagnostics.plugin import WorkerPlugin

    class FMUPlugin(WorkerPlugin):
        """Ships the FMU's bytes to every Dask worker (also ones that join later), so
        workers need no shared file system: each writes its own copy."""

        def __init__(self, sha: str, data: bytes):
            self.sha, self.data, self.name = sha, data, f"vibrodrive-fmu-{sha[:16]}"

        def setup(self, worker):
            _install(self.sha, data=self.data)

    FMUPlugin.__qualname__ = "FMUPlugin"   # importable as vibrodrive.sweep.FMUPlugin
    return FMUPlugin


def __getattr__(name):
    # FMUPlugin is made on first use, so that serial runs and local worker processes
    # do not import distributed (a quarter of a second); pickle finds it here by name
    if name == "FMUPlugin":
        globals()[name] = _plugin_class()
        return globals()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# ---- client side ----

def _fmu_file(fmu_path) -> tuple[Path, bytes, str, int]:
    """The FMU's path, bytes, SHA-256 and chain length."""
    path = Path(fmu_path) if fmu_path else default_fmu_path()
    if not path.exists():
        raise FileNotFoundError(f"FMU not found: {path} (build it with `make fmu`)")
    data = path.read_bytes()
    return path, data, hashlib.sha256(data).hexdigest(), chain_length(read_model_description(str(path)))


def _digest(frame: pd.DataFrame) -> bytes:
    """SHA-256 of a table's values and column names: what a reader checks a file against."""
    h = hashlib.sha256("\x1f".join(map(str, frame.columns)).encode())
    h.update(pd.util.hash_pandas_object(frame, index=False).to_numpy().tobytes())
    return h.hexdigest().encode()


def _write(frame: pd.DataFrame, path: Path, sha: str, method: str = "settling") -> None:
    table = pa.Table.from_pandas(frame, preserve_index=False)
    table = table.replace_schema_metadata({**table.schema.metadata, _META: sha.encode(), _METHOD: method.encode(),
                                           _DIGEST: _digest(frame)})
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)   # atomic: readers see the old file or the whole new one


def _frame(rows: list, points: list, n_modules: int) -> pd.DataFrame:
    frame = pd.DataFrame(points, columns=list(parameters(n_modules))).astype(float)
    res = pd.DataFrame(rows, columns=results(n_modules))
    res["switches"] = res["switches"].astype("Int64")
    res["converged"] = res["converged"].astype("boolean")
    # through Arrow, so the returned table has exactly the dtypes read_parquet gives;
    # `error` (and method, fallback) are string columns even when every value is empty
    table = pa.Table.from_pandas(pd.concat([frame, res], axis=1), preserve_index=False)
    for name in STRINGS:
        i = table.schema.get_field_index(name)
        table = table.set_column(i, name, table[name].cast(pa.string()))
    return table.to_pandas()


def _load_done(out: Path, parts: Path, sha: str, n_modules: int, method: str) -> dict:
    """Finished points of earlier runs of this FMU and method: key -> result row."""
    files = sorted(parts.glob("part-*.parquet")) if parts.is_dir() else []
    # files being written when a run was killed
    for tmp in [*out.parent.glob(f".{out.name}.*.tmp"), *(parts.glob(".*.tmp") if parts.is_dir() else [])]:
        tmp.unlink(missing_ok=True)
    done, stale = {}, 0
    for f in ([out] if out.exists() else []) + files:
        try:
            table = pq.read_table(f)
            meta = table.schema.metadata or {}
            frame = table.to_pandas()
            if meta.get(_DIGEST) != _digest(frame):
                raise ValueError("its rows do not match the digest written with them")
        except Exception as e:   # truncated by a crash, flipped bits, foreign file: recompute
            aside = f.with_name(f.name + ".corrupt")
            os.replace(f, aside)
            warnings.warn(f"{f} is damaged ({e}); moved to {aside.name}, its points are recomputed")
            continue
        if _METHOD not in meta and "method" not in frame:   # written before methods existed: settled
            frame["method"] = np.where(frame["error"].isna(), "settling", None)
            frame["fallback"] = None
        # another FMU, another method, or another layout of the columns
        if (meta.get(_META, b"").decode() != sha or meta.get(_METHOD, b"settling").decode() != method
                or not set(results(n_modules)) <= set(frame.columns)):
            stale += 1
            continue
        done.update(zip(_keys(frame, parameters(n_modules)), frame[results(n_modules)].to_dict("records")))
    if stale:
        warnings.warn(f"{stale} earlier result file(s) under {out} came from a different FMU, method or "
                      "version; recomputing")
    return done


def _lost(chunk: list, e: BaseException, n_modules: int) -> list:
    row = {name: math.nan for name in results(n_modules)}
    row.update(switches=None, converged=None, method=None, fallback=None,
               error=f"worker failed: {type(e).__name__}: {e}")
    return [dict(row) for _ in chunk]


def _execute(executor, points, sha, path, data, workers, scheduler, chunk_size, n_modules, retries=2):
    """Run `points` in chunks; yield (chunk, rows, persist) as chunks finish.  The
    pool or cluster connection lives for the whole sweep, not per chunk; a chunk
    whose worker died runs again (a broken process pool is replaced), `retries`
    times at most, so every point is yielded exactly once."""
    client = pool = None
    try:
        if executor == "dask":
            from distributed import Client, as_completed
            client = Client(scheduler)
            client.register_plugin(sys.modules[__name__].FMUPlugin(sha, data))
            workers = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        elif executor == "processes":
            as_completed = concurrent.futures.as_completed
            workers = workers or os.cpu_count()
        # ~8 tasks per worker balance the load; the cap bounds what a kill can lose
        size = chunk_size or max(1, min(64, math.ceil(len(points) / (8 * (workers or 1)))))
        chunks = [points[i:i + size] for i in range(0, len(points), size)]
        if executor == "serial" or not chunks:
            _install(sha, path=str(path))
            for c in chunks:
                yield c, _run_chunk(sha, c), True
            return
        tries = [0] * len(chunks)
        queue = list(range(len(chunks)))
        while queue:
            if executor == "processes" and pool is None:
                # spawn: the parent may run threads (tqdm, Dask), which fork does not survive
                pool = concurrent.futures.ProcessPoolExecutor(
                    min(workers, len(queue)), multiprocessing.get_context("spawn"),
                    initializer=_install, initargs=(sha, str(path)))
            submit = pool.submit if executor == "processes" else (
                lambda fn, *a: client.submit(fn, *a, pure=False))
            futures = {submit(_run_chunk, sha, chunks[i]): i for i in queue}
            queue = []
            for f in as_completed(futures):
                i = futures[f]
                try:
                    rows = f.result()
                except Exception as e:   # the worker died: not the points' fault
                    if isinstance(e, concurrent.futures.process.BrokenProcessPool) and pool is not None:
                        pool.shutdown(cancel_futures=True)
                        pool = None
                    tries[i] += 1
                    if tries[i] <= retries:
                        queue.append(i)
                    else:
                        yield chunks[i], _lost(chunks[i], e, n_modules), False
                    continue
                yield chunks[i], rows, True
    finally:
        if pool:
            pool.shutdown(cancel_futures=True)
        if client:
            client.close()


def _writable(out: Path) -> None:
    """Fail before any work if `out` cannot be written."""
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out.parent, prefix=f".{out.name}.", suffix=".probe"):
            pass
    except OSError as e:
        raise SweepError(f"cannot write the sweep's output {out}: {e.strerror or e}") from None
    if out.exists() and out.is_dir():
        raise SweepError(f"cannot write the sweep's output {out}: it is a directory")


class _OutputLock:
    """flock on .<out>.lock for the whole sweep; released by the kernel if the process dies."""

    def __init__(self, out: Path):
        self.out, self.path = out, out.with_name(f".{out.name}.lock")
        self.fd = None

    def __enter__(self):
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            holder = os.pread(self.fd, 64, 0).decode(errors="replace").strip() or "?"
            os.close(self.fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise SweepBusy(f"another sweep (pid {holder}) is writing {self.out}: "
                                "wait for it to finish or choose another output") from None
            raise
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, str(os.getpid()).encode(), 0)
        return self

    def __exit__(self, *exc):
        os.ftruncate(self.fd, 0)
        os.close(self.fd)   # the lock file stays: unlinking it would race a starting sweep


def run_sweep(table: pd.DataFrame, out=None, executor: str = "processes", workers: int | None = None,
              scheduler: str | None = None, quiet: bool = False, fmu_path=None,
              chunk_size: int | None = None, retries: int = 2, method: str = "settling") -> pd.DataFrame:
    """Run every point of `table`; the full result table in the input order.

    method: "settling" or "shooting" (the orbit where `steady_point` trusts it); part of
    the identity of `out`'s rows, so a resumed sweep never mixes the two.
    executor: "serial", "processes" (`workers` local processes, default all cores)
    or "dask" (given `scheduler`, e.g. "tcp://host:8786"; implied by it).
    attrs: "computed" points run now, "reused" taken from `out`, "lost" with a worker that
    died `retries` + 1 times.  Raises SweepError if `out` cannot be written, SweepBusy if
    another sweep is writing it.
    Local processes are spawned, so a script using them needs `if __name__ == "__main__":`."""
    executor = "dask" if scheduler else executor
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if executor == "dask" and not scheduler:
        raise ValueError("the dask executor needs a scheduler address")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    path, data, sha, n = _fmu_file(fmu_path)
    table = complete(table, n)
    out = Path(out) if out is not None else None
    if out is None:
        return _run(table, None, executor, workers, scheduler, quiet, path, data, sha, n, chunk_size, retries,
                    method)
    _writable(out)
    with _OutputLock(out):
        return _run(table, out, executor, workers, scheduler, quiet, path, data, sha, n, chunk_size, retries,
                    method)


def _run(table, out, executor, workers, scheduler, quiet, path, data, sha, n, chunk_size, retries,
         method) -> pd.DataFrame:
    names = list(parameters(n))
    keys = _keys(table, names)
    parts = out.with_name(out.name + ".parts") if out else None
    done = _load_done(out, parts, sha, n, method) if out else {}
    reused = sum(k in done for k in set(keys))
    # each point carries the method to its worker (_run_chunk's signature stays (sha, points))
    todo = {k: {**p, "method": method} for k, p in zip(keys, table.to_dict("records")) if k not in done}
    if out:
        parts.mkdir(parents=True, exist_ok=True)
    lost = 0   # points whose worker died: in the returned table, never on disk
    bar = tqdm(total=len(todo), desc="sweep", unit="pt", file=sys.stderr, smoothing=0.1,
               disable=quiet or not sys.stderr.isatty())
    with bar, closing(_execute(executor, list(todo.values()), sha, path, data, workers, scheduler,
                               chunk_size, n, retries)) as runs:
        for points, rows, persist in runs:
            done.update(zip((_key(p[name] for name in names) for p in points), rows))
            if persist and out:
                _write(_frame(rows, points, n), parts / f"part-{time.time_ns()}-{os.getpid()}.parquet", sha, method)
            lost += 0 if persist else len(points)
            bar.update(len(points))
    result = _frame([done[k] for k in keys], table.to_dict("records"), n)
    if out and lost:
        warnings.warn(f"{lost} point(s) lost with their worker; the parts under {parts} are kept: "
                      "run the sweep again to retry them")
    elif out:
        _write(result, out, sha, method)
        shutil.rmtree(parts, ignore_errors=True)   # only now: the consolidated file holds them
    result.attrs.update(computed=len(todo), reused=reused, lost=lost)
    return result
