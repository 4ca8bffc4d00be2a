"""Stroboscopic Poincare sections (issue 9, item 5).

The relative state sampled once per excitation period, z_n = P^n(z_0), from rest and
from a few other starts, beside the fixed point that shooting finds: the section
shows how the transient approaches the periodic orbit (a focus for a complex pair of
Floquet multipliers, a node for real ones).
"""
from __future__ import annotations

import numpy as np

from .orbits import StroboscopicMap, shoot
from .parameters import Dimensionless
from .simulation import sample

SECTION_OUTPUTS = ["eta[1]", "eta[2]", "module[1].v", "module[2].v", "module[3].v"]


def section_from_rest(params: Dimensionless, n_periods: int = 400, fmu=None) -> np.ndarray:
    """z_n for n = 0..n_periods from the paper's start (all at rest): (n_periods + 1, 5)."""
    times = np.arange(n_periods + 1) * params.period
    return sample(params, times, SECTION_OUTPUTS, fmu=fmu)[SECTION_OUTPUTS].to_numpy()


def section_from(params: Dimensionless, z0, n_periods: int = 400, fmu=None) -> np.ndarray:
    pmap = StroboscopicMap(params, 1, 1e-8, fmu)
    out = [np.asarray(z0, float)]
    for _ in range(n_periods):
        out.append(pmap(out[-1]).z)
    return np.array(out)


def plot_sections(cases, path, n_periods: int = 400) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(cases), figsize=(4.3 * len(cases), 4.0), squeeze=False)
    for ax, p in zip(axes[0], cases):
        orbit = shoot(p)
        runs = [("from rest", section_from_rest(p, n_periods))]
        for j, z0 in enumerate([orbit.z + np.array([0.5, -0.5, 0.0, 0.0, 0.0]),
                                orbit.z + np.array([-0.4, 0.0, 0.3, 0.0, -0.3])]):
            runs.append((f"start {j + 1}", section_from(p, z0, n_periods)))
        for i, (label, z) in enumerate(runs):
            ax.plot(z[:, 0], z[:, 1], ".", ms=2, color=f"C{i}", label=label)
        ax.plot(orbit.z[0], orbit.z[1], "k*", ms=10, label="fixed point (shooting)")
        lead = orbit.multipliers[0]
        ax.set_title(f"k = {p.k:g}, phi = {p.phi}\nV_s = {orbit.V:.6f}, |mu|max = {abs(lead):.4f}"
                     f" ({'complex pair' if abs(lead.imag) > 1e-9 else 'real'})", fontsize=8)
        ax.set_xlabel("eta_1(nT)")
        ax.set_ylabel("eta_2(nT)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    import argparse
    from pathlib import Path
    ap = argparse.ArgumentParser(description="stroboscopic Poincare sections of the paper's three cases")
    ap.add_argument("--periods", type=int, default=400)
    ap.add_argument("--out", type=Path, default=Path("results/figures/poincare.png"))
    args = ap.parse_args(argv)
    cases = [Dimensionless(k=0.25, phi=(0.0, 0.0, 0.0)), Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)),
             Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot_sections(cases, args.out, args.periods)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
