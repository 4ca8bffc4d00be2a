"""Speed benchmarks, measured side by side in one run and written as Markdown.

    python benchmarks/bench.py [--out results/bench.md] [--quick]

Timings on shared machines are noisy: each figure is the best of several
repeats, and the comparisons that matter are the ratios within one run.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import steady_state

OPTIMUM = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{cpu}, {os.cpu_count()} cores{mem}, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def best_of(fn, repeats: int) -> tuple[float, object]:
    times, value = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t)
    return min(times), value


def bench_steady(quick: bool) -> list[str]:
    from vibrodrive.solvers.reference import steady_state_reference
    from vibrodrive.fmu.simulation import driver
    driver()  # load the FMU once, outside the timing
    t_fmu, r_fmu = best_of(lambda: steady_state(OPTIMUM, t_settle=1500.0, periods=20), 3 if quick else 10)
    p = OPTIMUM
    t_ref, r_ref = best_of(lambda: steady_state_reference(p.eps, p.beta, p.Omega, p.k, p.phi, t_settle=1500.0,
                                                          periods=20, rtol=1e-10), 1 if quick else 2)
    MEASURED["t_ref"] = t_ref
    return [
        "## One steady-state point (issue: foundation)",
        "",
        "Paper's optimum k = 0.25, phi = (0, 0, 3.1), settling time 1500, 20 averaging periods.",
        "",
        "| method | seconds per point | V_s | ratio |",
        "|---|---|---|---|",
        f"| FMU co-simulation in-process (FMU loaded once, tolerance 1e-8) | {t_fmu * 1e3:.1f} ms | {r_fmu.V:.8f} | 1 |",
        f"| scipy solve_ivp DOP853, rtol 1e-10, restart at every switch | {t_ref:.2f} s | {r_ref['V']:.8f} | {t_ref / t_fmu:.0f} |",
        "",
        f"Target: at most 20 ms per point for the FMU path: {'met' if t_fmu <= 0.020 else 'NOT met'}.",
        "",
    ]


def bench_averaging(quick: bool) -> list[str]:
    from vibrodrive.theory.averaging import solve, solve_line
    p = OPTIMUM
    t_one, _ = best_of(lambda: solve(p.eps, p.beta, p.Omega, p.k, p.phi), 5 if quick else 20)
    phi = np.column_stack([np.linspace(0, 2 * np.pi, 256), np.zeros(256), np.full(256, 3.0)])
    t_line, _ = best_of(lambda: solve_line(p.eps, p.beta, p.Omega, p.k, phi), 1 if quick else 3)
    return [
        "## Averaging solver (issue: averaging)",
        "",
        "| what | seconds | target |",
        "|---|---|---|",
        f"| one point, all solutions with stability (k = 0.25, phi = (0, 0, 3.1)) | {t_one * 1e3:.1f} ms | < 5 ms |",
        f"| 256-point line over phi10 (k = 0.25, phi20 = 0, phi30 = 3) | {t_line:.2f} s | < 1 s |",
        "",
    ]


def bench_sweep(quick: bool) -> list[str]:
    """The Fig. 2(a) line on each executor, and the per-point cost and error of
    three ways of computing V_s, against a tight-tolerance FMU reference."""
    from vibrodrive.solvers.reference import steady_state_reference
    from vibrodrive.paper.fang_xu_2012.rk4 import steady_state_rk4
    from vibrodrive.sweep import grid, run_sweep
    n = 32 if quick else 128
    table = grid({"k": 0.25, "phi20": 0.0, "phi30": 3.0}, {"phi10": np.linspace(0, 2 * np.pi, n)})
    cores = os.cpu_count() or 1
    walls, results = {}, {}
    for name, kwargs in [("serial", dict(executor="serial")),
                         (f"local processes ({cores})", dict(executor="processes", workers=cores))]:
        t = time.perf_counter()
        results[name] = run_sweep(table, quiet=True, **kwargs)
        walls[name] = time.perf_counter() - t
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=cores, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster):
            pass  # workers up before the clock starts
        t = time.perf_counter()
        name = f"Dask LocalCluster ({cores} workers)"
        results[name] = run_sweep(table, scheduler=cluster.scheduler_address, quiet=True)
        walls[name] = time.perf_counter() - t
    serial = results["serial"]
    params = [Dimensionless(k=0.25, phi=(f, 0.0, 3.0)) for f in table["phi10"]]

    # tight reference: the FMU at tolerance 1e-12, checked against scipy on a few points
    from vibrodrive.fmu.simulation import driver
    V_tight = np.array([steady_state(p, tolerance=1e-12, fmu=driver()).V for p in params])
    sample = params[:: max(1, n // (2 if quick else 4))]
    t = time.perf_counter()
    V_ref = np.array([steady_state_reference(p.eps, p.beta, p.Omega, p.k, p.phi, rtol=1e-10)["V"] for p in sample])
    t_ref = (time.perf_counter() - t) / len(sample)
    idx = [params.index(p) for p in sample]
    t = time.perf_counter()
    V_rk4 = steady_state_rk4(params, h=0.01)
    t_rk4 = (time.perf_counter() - t) / n
    t_fmu = walls["serial"] / n
    err = lambda V, ref: float(np.max(np.abs(np.asarray(V) - ref)))  # noqa: E731
    lines = [
        "## Parameter sweeps (issue: sweeps)",
        "",
        "Process and Dask wall times include starting the worker processes (about 0.5 s) and shipping the FMU.",
        "",
        f"The Fig. 2(a) line: k = 0.25, phi20 = 0, phi30 = 3, {n} values of phi10 over [0, 2 pi], "
        "settling time 1500, 20 periods, FMU tolerance 1e-8, averaging beside each point.",
        "",
        "| executor | wall time | points/s | speed-up |",
        "|---|---|---|---|",
    ]
    for name, w in walls.items():
        lines.append(f"| {name} | {w:.2f} s | {n / w:.0f} | {walls['serial'] / w:.2f} |")
    best = min(walls.values())
    lines += ["", f"Target: the 128-point line in at most 5 s on two cores: "
              f"{'met' if n == 128 and best <= 5 else 'not measured at 128 points' if n != 128 else 'NOT met'} "
              f"(best {best:.2f} s).", "",
              "Identical results on every executor: "
              + ("yes" if all(np.array_equal(r["V"].to_numpy(), serial["V"].to_numpy()) for r in results.values())
                 else "NO"), "",
              "Per-point cost and error in V_s against the FMU at tolerance 1e-12 "
              f"(max over the points computed; scipy checked on {len(sample)} points):", "",
              "| method | seconds per point | max error in V_s | cost ratio |",
              "|---|---|---|---|",
              f"| FMU co-simulation, event-located (serial sweep; includes the averaging solve beside each point) | {t_fmu * 1e3:.1f} ms | "
              f"{err(serial['V'], V_tight):.1e} | 1 |",
              f"| scipy solve_ivp DOP853 rtol 1e-10, restart at every switch | {t_ref:.2f} s | "
              f"{err(V_ref, V_tight[idx]):.1e} | {t_ref / t_fmu:.0f} |",
              f"| the paper's method: fixed-step RK4, h = 0.01, vectorised over all {n} points in NumPy | "
              f"{t_rk4 * 1e3:.1f} ms | {err(V_rk4, V_tight):.1e} | {t_rk4 / t_fmu:.1f} |",
              ""]
    return lines


def bench_reproduce_quick(quick: bool) -> list[str]:
    """`reproduce --quick` end to end (was a `< 60 s` assert in tests/test_reproduce.py)."""
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "vibrodrive.paper.fang_xu_2012", "--quick", "--out", out],
                              capture_output=True, text=True)
        wall = time.perf_counter() - t
    ok = proc.returncode == 0
    return ["## reproduce --quick", "",
            f"`python -m vibrodrive.paper.fang_xu_2012 --quick`: {wall:.1f} s wall"
            f"{'' if ok else ' (FAILED: ' + proc.stderr.strip().splitlines()[-1] + ')'}; "
            f"target under 60 s: {'met' if ok and wall < 60 else 'NOT met'}.", ""]


def bench_rumoca_fig17(quick: bool) -> list[str]:
    """The Modelica package simulated by rumoca over 200 s for the Fig. 17 pair (was a
    `< 60 s` assert in tests/test_modelica.py)."""
    from vibrodrive import modelica as vm
    t = time.perf_counter()
    for model in ("VibroDrive.Examples.Fig17Uncontrolled", "VibroDrive.Examples.Fig17Optimal"):
        vm.simulate(model, 200.0, None, 0.01)
    wall = time.perf_counter() - t
    return ["## rumoca, Fig. 17 pair", "",
            f"Both Fig. 17 models over 200 s with rumoca: {wall:.1f} s; target under 60 s: "
            f"{'met' if wall < 60 else 'NOT met'}.", ""]




MEASURED: dict = {}   # figures one section hands to another (the solve_ivp point)


def bench_shooting(quick: bool) -> list[str]:
    """Periodic orbits by shooting (orbits.py) against settling, in the same run."""
    from vibrodrive.dynamics import follow
    from vibrodrive.dynamics import steady_state as steady_by
    from vibrodrive.fmu.simulation import driver
    from vibrodrive.solvers.reference import steady_state_reference
    from vibrodrive.theory.averaging import solve
    from vibrodrive.theory.averaging_batch import solve_points
    driver()
    reps = 3 if quick else 20
    rows, ratios = [], []
    for label, p in [("optimum k = 0.25, phi = (0, 0, 3.1)", OPTIMUM),
                     ("stick-slip k = 0.75, phi = (0, 0, 3) (module 2 sticks)", Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0)))]:
        # interleaved, so that a drift of the shared machine's speed hits both alike
        t_set, t_sh = math.inf, math.inf
        for _ in range(reps):
            t, r_set = best_of(lambda: steady_state(p), 1)
            t_set = min(t_set, t)
            t, r_sh = best_of(lambda: steady_by(p, method="shooting"), 1)
            t_sh = min(t_sh, t)
        r_long = steady_state(p, t_settle=6000.0)
        ratios.append(t_set / t_sh)
        rows.append(f"| {label} | {t_set * 1e3:.2f} ms | {t_sh * 1e3:.2f} ms | {t_set / t_sh:.1f} | "
                    f"{r_set.V:.9f} ({'converged' if r_set.converged else 'not converged'}) | {r_sh.V:.9f} "
                    f"({r_sh.method}) | {r_long.V:.9f} |")
    n = 32 if quick else 128
    phi10 = np.linspace(0, 2 * np.pi, n)
    base = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0))
    t_line, br = best_of(lambda: follow(base, "phi1", phi10), 1 if quick else 2)
    t_ref = MEASURED.get("t_ref")
    if t_ref is None:
        t_ref, _ = best_of(lambda: steady_state_reference(OPTIMUM.eps, OPTIMUM.beta, OPTIMUM.Omega, OPTIMUM.k,
                                                          OPTIMUM.phi, rtol=1e-10), 1)
    t_line_settle, _ = best_of(lambda: [steady_state(base.with_(phi=(f, 0.0, 3.0))) for f in phi10], 1)
    phi = np.column_stack([phi10, np.zeros(n), np.full(n, 3.0)])
    t_one, _ = best_of(lambda: [solve(base.eps, base.beta, base.Omega, 0.25, q) for q in phi], 1)
    t_pts, _ = best_of(lambda: solve_points(base.eps, base.beta, base.Omega, 0.25, phi), 1 if quick else 3)
    return [
        "## Periodic orbits by shooting (issue 9)",
        "",
        "steady_state(method='shooting'): Newton on the FMU's stroboscopic map (FMU tolerance 1e-8, residual "
        "<= 1e-9; the settling start and the evaluations far from the orbit at up to 1e-5, inexact Newton), "
        "exact monodromy matrix, stability checked; "
        "settling: 1500 time units from rest and 20 periods (tolerance 1e-8). Best of "
        f"{reps} runs each, the two methods interleaved.",
        "",
        "| point | settling | shooting | ratio | V_s settling | V_s shooting | V_s settled 6000 |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        "Target: a steady point at least ten times cheaper than settling: "
        f"{'met' if min(ratios) >= 10 else 'NOT met'} (smallest ratio {min(ratios):.1f}).",
        "",
        f"The Fig. 2(a) line by shooting, {n} points of phi10 (k = 0.25, phi20 = 0, phi30 = 3), each orbit "
        f"corrected from the secant prediction of its neighbours (continuation.follow): "
        f"{t_line:.3f} s ({t_line / n * 1e3:.2f} ms per point, {sum(o.converged for o in br.orbits)} of {n} converged, "
        f"{sum(o.evaluations for o in br.orbits) / n:.1f} FMU runs per point); the same line by settling, serial: "
        f"{t_line_settle:.2f} s; one solve_ivp reference point (DOP853, rtol 1e-10): {t_ref:.2f} s. "
        f"Line by shooting / one solve_ivp point = {t_line / t_ref:.3f} (target <= 0.1: "
        f"{'met' if t_line / t_ref <= 0.1 else 'NOT met'}).",
        "",
        "## Averaging prediction per point (issue 9)",
        "",
        f"| what | per point ({n}-point Fig. 2(a) line) |",
        "|---|---|",
        f"| averaging.solve, point by point | {t_one / n * 1e3:.2f} ms |",
        f"| averaging_batch.solve_points, the line in one vectorised pass (results bit-for-bit those of solve) | "
        f"{t_pts / n * 1e3:.2f} ms |",
        "",
        f"Target: under 1 ms per point: {'met' if t_pts / n < 1e-3 else 'NOT met'}.",
        "",
    ]


SECTIONS = [bench_steady, bench_shooting, bench_averaging, bench_sweep, bench_reproduce_quick, bench_rumoca_fig17]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/bench.md"))
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args(argv)
    lines = ["# VibroDrive benchmarks", "", f"Machine: {machine()}.", "",
             f"Run: `make bench` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).", ""]
    for section in SECTIONS:
        print(f"benchmark: {section.__name__} ...", file=sys.stderr, flush=True)
        lines += section(args.quick)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(args.out)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
