"""Figures of the design study (imported only by vibrodrive.design.report: the library
itself does not need matplotlib)."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt   # noqa: E402
import numpy as np                # noqa: E402
from matplotlib.lines import Line2D       # noqa: E402
from matplotlib.patches import Patch      # noqa: E402

from .maps import STICK_MIN, as_grid      # noqa: E402

DPI = 110


def _save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def phase_map(path, frame, k, marks=()):
    """V_s (FMU) over (phi10, phi30), phi20 = 0, with the averaging V_s as contours, the
    regions where modules 1/3 or 2 stick outlined, and where (21) fails hatched.
    marks: [(phi10, phi30, label)]."""
    p10, p30, V = as_grid(frame, k, "V")
    _, _, Va = as_grid(frame, k, "V_averaging")
    s = [as_grid(frame, k, f"stuck_fraction_{i}")[2] for i in (1, 2, 3)]
    _, _, ok21 = as_grid(frame.assign(c21=frame["conditions_21"].astype(float)), k, "c21")
    fig, ax = plt.subplots(figsize=(7.4, 6.0), constrained_layout=True)
    vmin, vmax = np.nanmin(V), np.nanmax(V)
    # rows are phi10, columns phi30: put phi30 on x, phi10 on y
    mesh = ax.pcolormesh(p30, p10, V, shading="nearest", cmap="viridis", vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label="$V_s$ (FMU)")
    levels = np.unique(np.round(np.linspace(vmin, vmax, 10)[1:-1], 3))
    if np.isfinite(Va).any():
        cs = ax.contour(p30, p10, Va, levels=levels, colors="w", linewidths=0.8)
        ax.clabel(cs, fontsize=7, fmt="%.2g")
    X, Y = np.meshgrid(p30, p10)
    ax.contourf(X, Y, 1.0 - ok21, levels=[0.5, 1.5], colors=["magenta"], alpha=0.35)
    ax.contour(X, Y, np.maximum(s[0], s[2]), levels=[STICK_MIN], colors="red", linewidths=1.6)
    ax.contour(X, Y, s[1], levels=[STICK_MIN], colors="orange", linewidths=1.6, linestyles="--")
    handles = [Line2D([], [], color="w", lw=0.8, label="averaging $V_s$ (white)"),
               Line2D([], [], color="red", lw=1.6, label="module 1 or 3 sticks (> 1 %)"),
               Line2D([], [], color="orange", lw=1.6, ls="--", label="module 2 sticks (> 1 %)"),
               Patch(facecolor="magenta", alpha=0.35, label="conditions (21) fail")]
    for x10, x30, label in marks:
        ax.plot([x30 % (2 * math.pi)], [x10 % (2 * math.pi)], "k*", ms=12, mfc="w")
        ax.annotate(label, (x30 % (2 * math.pi), x10 % (2 * math.pi)), xytext=(6, 6),
                    textcoords="offset points", fontsize=8)
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)
    ax.set_xlabel(r"$\phi_{30}$ (rad)")
    ax.set_ylabel(r"$\phi_{10}$ (rad)")
    ax.set_title(f"$V_s$ over the phases, k = {k:g}, $\\phi_{{20}}$ = 0, $\\Omega$ = "
                 f"{frame['Omega'].iloc[0]:g} ({len(p10)}×{len(p30)} FMU runs)")
    _save(fig, path)


def omega_study(path, rows, max_stretch):
    """V_s and the stretch of the phase-optimal gait against Omega, with and without the
    stretch bound; the averaging V_s at the unconstrained optimum's phases."""
    O = np.array([r["Omega"] for r in rows])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6.4), sharex=True, constrained_layout=True)
    for key, style, label in (("free", "o-", "phases optimal"),
                              ("bounded", "s-", f"phases optimal, max|$\\eta$| ≤ {max_stretch:g}")):
        V = np.array([r[key]["V"] if r[key]["feasible"] else np.nan for r in rows])
        S = np.array([r[key]["constraints"]["max_stretch"]["value"] for r in rows])
        a1.plot(O, V, style, label=f"FMU, {label}")
        a2.plot(O, S, style, label=label)
    a1.plot(O, [r["V_averaging"] for r in rows], "k:", label="averaging at the unbounded optimum's phases")
    a2.axhline(max_stretch, color="grey", lw=0.8)
    a1.set_ylabel("$V_s$")
    a2.set_ylabel(r"max |$\eta_i$|")
    a2.set_xlabel(r"$\Omega$")
    a1.legend(fontsize=8)
    a2.legend(fontsize=8)
    a1.set_title("Fastest gait against the drive frequency, k = 0.25")
    _save(fig, path)


def pareto(path, V, P, front, marks=()):
    """Mean drive power against V_s over a phase grid; the Pareto front; marks [(V, P, label)]."""
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    ax.plot(V, P, ".", color="0.7", ms=3, label="phase grid")
    ax.plot(np.asarray(V)[front], np.asarray(P)[front], "r.-", label="Pareto front")
    v = np.linspace(0, max([np.nanmax(V)] + [m[0] for m in marks]), 2)
    for j, (vm, pm, label) in enumerate(marks):   # lines of constant energy per metre through the marks
        ax.plot(v, v * pm / vm, ":", color=f"C{j}", lw=0.9, label=f"{pm / vm:.2f} J/m ({label})")
        ax.plot([vm], [pm], "*", color=f"C{j}", ms=11, mec="k")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("$V_s$ (m/s)")
    ax.set_ylabel("mean drive power (W)")
    ax.set_title("Speed against power over the phases (k = 0.25, $\\phi_{20}$ = 0), paper's robot")
    _save(fig, path)


def chain_lines(path, data):
    """V_s along phi_N0 (other phases 0) per chain length: FMU dots, averaging lines.
    data: {N: (phi, V_fmu, V_averaging)}."""
    fig, ax = plt.subplots(figsize=(7, 4.8), constrained_layout=True)
    for j, (N, (x, V, Va)) in enumerate(sorted(data.items())):
        color = f"C{j}"
        ax.plot(x, V, "o", color=color, ms=4, label=f"N = {N}, FMU")
        ax.plot(x, Va, "-", color=color, lw=1, label=f"N = {N}, averaging (normal modes)")
    ax.set_xlabel(r"$\phi_{N0}$ (rad), all other phases 0")
    ax.set_ylabel("$V_s$")
    ax.set_title("Chains of N modules, k = 0.25, $\\Omega$ = 1.1")
    ax.legend(fontsize=7, ncol=2)
    _save(fig, path)
