"""Speed benchmarks, measured side by side in one run and written as Markdown.

    python benchmarks/bench.py [--out results/bench.md] [--quick]

Timings on shared machines are noisy: each figure is the best of several
repeats, and the comparisons that matter are the ratios within one run.
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from vibrodrive.parameters import Dimensionless
from vibrodrive.simulation import steady_state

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
    from vibrodrive.reference import steady_state_reference
    from vibrodrive.simulation import driver
    driver()  # load the FMU once, outside the timing
    t_fmu, r_fmu = best_of(lambda: steady_state(OPTIMUM, t_settle=1500.0, periods=20), 3 if quick else 10)
    p = OPTIMUM
    t_ref, r_ref = best_of(lambda: steady_state_reference(p.eps, p.beta, p.Omega, p.k, p.phi, t_settle=1500.0,
                                                          periods=20, rtol=1e-10), 1 if quick else 2)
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
    from vibrodrive.averaging import solve, solve_line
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


SECTIONS = [bench_steady, bench_averaging]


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
