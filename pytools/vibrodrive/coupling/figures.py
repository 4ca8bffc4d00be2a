"""Figures of the coupling examples (matplotlib stays out of the library modules)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt   # noqa: E402
import numpy as np                # noqa: E402
from matplotlib.ticker import NullFormatter   # noqa: E402


def gait_switch_figure(r, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(r.t, r.V, lw=1.0, color="#1f77b4", label="V over each excitation period")
    ax.axvspan(r.t_switch, r.t_done, color="#d62728", alpha=0.25,
               label=f"controller: delta_omega[3] > 0, phase +{r.shift:.2f} rad")
    ax.axhline(r.V_before, ls=":", color="gray")
    ax.axhline(r.V_after, ls="--", color="gray")
    ax.text(r.t[-1], r.V_before, f"V_s = {r.V_before:.4f}  ", ha="right", va="bottom")
    ax.text(r.t[-1], r.V_after, f"V_s = {r.V_after:.4f}  ", ha="right", va="top")
    ax.set_xlabel("dimensionless time t")
    ax.set_ylabel("V (dimensionless)")
    ax.set_title("Gait switch phi = (0, 0, 0) -> (0, 0, 3.1) by a co-simulation master (k = 0.25)")
    ax.legend(loc="center right", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def coupling_error_figure(steps, errors: dict, order: float, ref, runs: dict, out: Path) -> Path:
    """Left: the robot's X(t) for the reference and two steps; right: error against step."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.plot(ref.t, ref.values["robot", "X"], "k", lw=1.5, label="monolithic (rumoca)")
    a.plot(ref.t, ref.values["payload", "x_s"], "k:", lw=1.0, label="sledge, monolithic")
    for h, run in runs.items():
        a.plot(run.t, run.values["robot", "X"], lw=1.0, label=f"ecos, h = {h:g} s")
    a.set_xlabel("t (s)")
    a.set_ylabel("X (m)")
    a.set_title("Robot towing a sledge")
    a.legend(fontsize=8)
    steps = np.asarray(steps)
    for name, e in errors.items():
        b.loglog(steps, e, "o-" if name == "ecos" else "x--", label=name)
    first = next(iter(errors.values()))
    b.loglog(steps, first[0] * steps / steps[0], color="gray", lw=0.8, label="slope 1")
    b.xaxis.set_minor_formatter(NullFormatter())
    b.set_xlabel("communication step h (s)")
    b.set_ylabel("max |X - X_monolithic| (m)")
    b.set_title(f"Coupling error, observed order {order:.2f}")
    b.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
