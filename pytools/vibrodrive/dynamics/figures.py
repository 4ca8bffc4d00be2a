"""Figures of the periodic-orbit studies (issue 9), apart from the library so that it
never imports matplotlib: bifurcation diagrams (continuation), basins of attraction,
stroboscopic sections.  Each is a command that recomputes its data:

    python -m vibrodrive.dynamics.figures bifurcation [--n 100]
    python -m vibrodrive.dynamics.figures basins [--n 21 --eta-max 2]
    python -m vibrodrive.dynamics.figures sections [--periods 400]
    python -m vibrodrive.dynamics.figures fold-search [--quick]
    python -m vibrodrive.dynamics.figures period-search [--quick]   (= python -m vibrodrive.dynamics.period_search)

results/ORBITS.md records what they find.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from ..fmu.simulation import driver  # noqa: E402
from ..parameters import Dimensionless  # noqa: E402
from .basins import basins  # noqa: E402
from .continuation import Branch, arclength, bifurcation_over_Omega, follow  # noqa: E402
from .orbits import shoot  # noqa: E402
from .period_search import main as period_search_main  # noqa: E402
from .poincare import section_from, section_from_rest  # noqa: E402


def plot_bifurcation(branches: list[Branch], path, title: str = "", names=None) -> None:
    """V_s along the branches; `names` (one per branch) gives each its own colour and a
    legend entry, else all are one curve."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    colours = ["C0", "C4", "C5", "C8", "C9"]
    shown = set()

    def once(label):
        if label in shown:
            return None
        shown.add(label)
        return label

    for j, br in enumerate(branches):
        x = np.array(br.values)
        ok = np.array([o.converged for o in br.orbits])
        V = br.V
        # stability from the multipliers alone (PeriodicOrbit.stable also says no to a grazing
        # orbit; grazing is marked apart)
        mu = np.array([np.abs(o.multipliers).max() if len(o.multipliers) else np.nan for o in br.orbits])
        st = (mu < 1.0 - 1e-9) & ok
        un = ~st & ok
        colour = colours[j % len(colours)] if names else "C0"
        ax.plot(np.where(st, x, np.nan), np.where(st, V, np.nan), "-", color=colour, lw=1.6,
                label=once(f"stable orbit, {names[j]}" if names else "stable orbit"))
        ax.plot(np.where(un, x, np.nan), np.where(un, V, np.nan), "--", color="C3", lw=1.2,
                label=once("unstable orbit"))
        ax.plot(x[un], V[un], ".", color="C3", ms=3)
        for i, v, kind, detail in br.labels:
            if kind == "pattern":
                ax.plot(v, V[i], "o", mfc="none", color="C2", ms=5, label=once("switching pattern changes"))
            elif kind == "fold":
                ax.plot(v, V[i], "D", color="k", ms=6, label=once("fold (limit point)"))
                ax.annotate(f"fold {v:.4g}", (v, V[i]), textcoords="offset points", xytext=(4, 6), fontsize=8)
            elif kind in ("flip", "Neimark-Sacker", "branch point"):
                ax.plot(v, V[i], "s", color="k", ms=6, label=once("multiplier crosses |mu| = 1"))
                ax.annotate(kind, (v, V[i]), textcoords="offset points", xytext=(4, 6), fontsize=8)
            elif kind == "grazing":
                ax.plot(v, V[i], "x", color="C1", ms=6, label=once("grazing"))
    name = branches[0].parameter if branches else "Omega"
    if name == "Omega":
        for r in (1.0, np.sqrt(3.0)):
            ax.axvline(r, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel(name)
    ax.set_ylabel("V_s (periodic orbit, shooting)")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def bifurcation_main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="bifurcation diagram of V_s over Omega by shooting and continuation")
    ap.add_argument("--k", type=float, default=0.25)
    ap.add_argument("--phi", type=float, nargs=3, default=(0.0, 0.0, 3.1))
    ap.add_argument("--n", type=int, default=60, help="points per branch piece (method natural)")
    ap.add_argument("--method", choices=("arclength", "natural"), default="arclength",
                    help="pseudo-arclength (default; turns round folds) or natural-parameter continuation")
    ap.add_argument("--out", type=Path, default=Path("results/figures/bifurcation_Omega.png"))
    args = ap.parse_args(argv)
    params = Dimensionless(k=args.k, phi=tuple(args.phi))
    branches = bifurcation_over_Omega(params, n=args.n, method=args.method)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot_bifurcation(branches, args.out, f"k = {args.k:g}, phi = {tuple(args.phi)}, eps = {params.eps:.4g}, "
                                         f"beta = {params.beta:.4g}")
    args.out.with_suffix(".json").write_text(json.dumps([b.to_dict() for b in branches]))
    # and over k from 0 to 1 at the same phases
    # from k = 0.01: at k = 0 forward sliding is frictionless and the orbit is neutral
    # and at the paper's other two phase sets
    phases = [tuple(args.phi)] + [ph for ph in ((0.0, 0.0, 0.0), (0.0, 0.0, 3.0)) if ph != tuple(args.phi)]
    kb = []
    for ph in phases:
        p = params.with_(phi=ph, k=0.01)
        if args.method == "arclength":
            kb.append(arclength(p, "k", (0.01, 1.0), ds=0.02, ds_max=0.1, parameter_scale=0.1))
        else:
            kb.append(follow(p, "k", np.linspace(0.01, 1.0, 2 * args.n)))
    out_k = args.out.with_name(args.out.name.replace("Omega", "k"))
    plot_bifurcation(kb, out_k, f"Omega = {params.Omega:.4g}", names=[f"phi = {ph}" for ph in phases])
    out_k.with_suffix(".json").write_text(json.dumps([b.to_dict() for b in kb]))
    for b in branches + kb:
        print(b.parameter, b.message, [(round(v, 4), k) for _, v, k, _ in b.labels])
    return 0

def plot_basins(results: list, path) -> None:
    fig, axes = plt.subplots(1, len(results), figsize=(4.2 * len(results), 4.0), squeeze=False)
    for ax, b in zip(axes[0], results):
        n_att = max(len(b.attractors), 1)
        cmap = ListedColormap(["0.85"] + [f"C{i % 10}" for i in range(n_att)])
        ax.imshow(b.label + 1, origin="lower", cmap=cmap, vmin=0, vmax=n_att,
                  extent=[b.eta1[0], b.eta1[-1], b.eta2[0], b.eta2[-1]], interpolation="nearest")
        for i, a in enumerate(b.attractors):
            ax.plot([], [], "s", color=f"C{i % 10}",
                    label=f"V_s = {a.V:.6f}, {a.periods}T, sw {list(a.switches)} ({a.count})")
        ax.plot(0, 0, "k*", ms=9, label="from rest")
        ax.set_xlabel("eta_1(0)")
        ax.set_ylabel("eta_2(0)")
        ax.set_title(f"k = {b.params.k:g}, phi = {tuple(round(x, 3) for x in b.params.phi)}", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def basins_main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="basins of attraction over initial spring stretches")
    ap.add_argument("--n", type=int, default=15)
    ap.add_argument("--eta-max", type=float, default=1.5)
    ap.add_argument("--t-settle", type=float, default=600.0)
    ap.add_argument("--out", type=Path, default=Path("results/figures/basins.png"))
    args = ap.parse_args(argv)
    cases = [Dimensionless(k=0.25, phi=(0.0, 0.0, 0.0)), Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)),
             Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))]
    res = [basins(p, args.eta_max, args.n, t_settle=args.t_settle) for p in cases]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot_basins(res, args.out)
    args.out.with_suffix(".json").write_text(json.dumps([b.to_dict() for b in res]))
    for b in res:
        print(f"k = {b.params.k}, phi = {b.params.phi}: {len(b.attractors)} attractor(s); from rest -> "
              f"{b.from_rest}; " + "; ".join(f"V={a.V:.7f} {a.periods}T sw={list(a.switches)} n={a.count}"
                                              for a in b.attractors)
              + f"; no orbit: {(b.label < 0).sum()}")
    return 0

def plot_sections(cases, path, n_periods: int = 400) -> None:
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


def sections_main(argv=None) -> int:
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



def fold_search_cases(quick: bool = False):
    """(group, params, parameter, bounds) of the branches searched for limit points (folds).
    Over Omega: the paper's three sets with beta scaled by 1, 0.3 and 0.1; a grid of phases
    at k = 0.25 and 0.75 (each over the three pieces between the resonances); through
    Omega = 1 where phi10 = phi30 nearly cancels the forcing of the first mode (the
    resonance then stays bounded by friction).  Over k from 0.01 to 1 at the paper's
    phases and six Omega; over phi10 round the circle at k = 0.25, 0.75 and four Omega."""
    paper = [(0.25, (0.0, 0.0, 3.1)), (0.25, (0.0, 0.0, 0.0)), (0.75, (0.0, 0.0, 3.0))]
    pieces = ((0.5, 0.97), (1.03, 1.70), (1.77, 2.5))
    beta = Dimensionless().beta
    out = []
    for bf in ((1.0,) if quick else (1.0, 0.3, 0.1)):
        for k, phi in paper:
            for lo, hi in pieces:
                out.append((f"beta x{bf:g}", Dimensionless(k=k, phi=phi, Omega=lo).with_(beta=beta * bf),
                            "Omega", (lo, hi)))
    if not quick:
        for k in (0.25, 0.75):
            for phi2 in (0.0, 2.0):
                for phi1 in (0.0, 1.5, 3.0, 4.5):
                    for phi3 in (1.0, 2.0, 3.0, 4.0, 5.0):
                        for lo, hi in pieces:
                            out.append(("phase grid", Dimensionless(k=k, phi=(phi1, phi2, phi3), Omega=lo),
                                        "Omega", (lo, hi)))
    for k, p3s in ((0.75, (0.3, 0.35, 0.36, 0.37, 0.38)), (0.25, (0.05, 0.1, 0.15, 0.2))):
        for p3 in (p3s[:1] if quick else p3s):
            out.append(("bounded resonance", Dimensionless(k=k, phi=(0.0, 3.0, p3), Omega=0.8), "Omega",
                        (0.8, 1.25)))
    for Om in ((1.1,) if quick else (0.7, 0.9, 1.1, 1.3, 1.5, 2.0)):
        for k, phi in paper:
            out.append(("over k", Dimensionless(k=0.01, phi=phi, Omega=Om), "k", (0.01, 1.0)))
    for Om in ((1.1,) if quick else (0.7, 1.1, 1.5, 2.0)):
        for k in (0.25, 0.75):
            out.append(("over phi10", Dimensionless(k=k, phi=(0.0, 0.0, 3.0), Omega=Om), "phi1", (0.0, 2 * np.pi)))
    return out


def fold_search_main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="search branches over Omega, k and phi10 for limit points (folds) "
                                             "by pseudo-arclength continuation")
    ap.add_argument("--quick", action="store_true", help="a subset (16 branches): the paper's three sets over Omega, k and phi10 at Omega = 1.1")
    ap.add_argument("--max-steps", type=int, default=500)
    ap.add_argument("--out", type=Path, default=Path("results/figures/fold_search.json"))
    args = ap.parse_args(argv)
    fmu = driver()
    rows = []
    for group, p, name, bounds in fold_search_cases(args.quick):
        br = arclength(p, name, bounds, ds=0.05, fmu=fmu, max_steps=args.max_steps, parameter_scale=0.1)
        mu = [float(np.abs(o.multipliers).max()) for o in br.orbits]
        turns = int(sum(np.diff(np.sign(np.diff(br.values))) != 0)) if len(br.values) > 2 else 0
        row = {"group": group, "k": p.k, "beta": p.beta, "Omega": p.Omega, "phi": list(p.phi), "parameter": name,
               "bounds": list(bounds), "points": len(br.values), "end": br.values[-1] if br.values else None,
               "V_max": float(br.V.max()) if br.orbits else None,
               "max_abs_multiplier": max(mu) if mu else None,
               "outside_unit_circle": int(sum(m > 1 + 1e-7 for m in mu)),
               "direction_reversals": turns,
               "labels": [(float(v), kind) for _, v, kind, _ in br.labels if kind not in ("pattern", "grazing")]}
        rows.append(row)
        print(f"{group:18s} k={p.k:<5g} beta={p.beta:.4g} Omega={p.Omega:<5g} phi={p.phi} {name} in {bounds}: "
              f"{len(br.values)} points to {row['end']:.6g}, max|mu| = {row['max_abs_multiplier']:.6f}, "
              f"{row['outside_unit_circle']} outside, reversals {turns}, labels {row['labels']}", flush=True)
    folds = [r for r in rows if any(k == "fold" for _, k in r["labels"])]
    print(f"{len(rows)} branches, {sum(r['points'] for r in rows)} orbits, {len(folds)} with a fold, "
          f"{sum(r['outside_unit_circle'] > 0 for r in rows)} with a multiplier outside the unit circle")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1))
    return 0


COMMANDS = {"bifurcation": bifurcation_main, "basins": basins_main, "sections": sections_main,
            "fold-search": fold_search_main, "period-search": period_search_main}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        print(f"usage: python -m vibrodrive.dynamics.figures {{{','.join(COMMANDS)}}} [options]", file=sys.stderr)
        return 2
    return COMMANDS[argv[0]](argv[1:])


if __name__ == "__main__":
    raise SystemExit(main())
