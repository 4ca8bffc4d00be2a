"""Shooting (under sweep.steady_point's rule) against long settling on the lines of Figs. 2(a) and 5(a).

    python benchmarks/sweep_methods.py [--n 128] [--workers 2]

For each line (k = 0.25 and 0.75; phi20 = 0, phi30 = 3, phi10 over [0, 2 pi]): the sweep
by shooting, by settling at the paper's t_settle = 1500 and by settling at 6000 (the
reference: long enough to have converged), and prints max |V - V_6000| of the first
two, how many points shooting left to settling, and the wall time of each sweep.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from vibrodrive.sweep import grid, run_sweep

LINES = {"fig02a": 0.25, "fig05a": 0.75}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=128, help="points per line")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args(argv)
    phi = np.linspace(0.0, 2 * math.pi, args.n)
    for name, k in LINES.items():
        runs = {}
        for label, method, t_settle in (("shooting", "shooting", 1500.0), ("settling 1500", "settling", 1500.0),
                                        ("settling 6000", "settling", 6000.0)):
            table = grid({"k": k, "phi20": 0.0, "phi30": 3.0, "t_settle": t_settle}, {"phi10": phi})
            start = time.perf_counter()
            runs[label] = run_sweep(table, quiet=True, method=method, workers=args.workers)
            runs[label].attrs["wall"] = time.perf_counter() - start
        ref = runs["settling 6000"]["V"].to_numpy()
        print(f"{name} (k = {k:g}, {args.n} points):")
        for label, r in runs.items():
            err = np.abs(r["V"].to_numpy() - ref)
            extra = ""
            if label == "shooting":
                fell = r["fallback"].notna()
                extra = f", {int(fell.sum())} settled instead"
                if fell.any():
                    extra += f" (e.g. phi10 = {r.loc[fell, 'phi10'].iloc[0]:.4f}: {r.loc[fell, 'fallback'].iloc[0]})"
            print(f"  {label:14s} max |V - V_6000| = {err.max():.2e} (at phi10 = {phi[err.argmax()]:.4f}), "
                  f"{int((~r['converged'].astype(bool)).sum())} not converged, {r.attrs['wall']:.1f} s{extra}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
