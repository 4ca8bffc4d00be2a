"""The paper's figures of Sects. 4-6, drawn from the data the pipeline computes.

Every figure function has the same signature, f(path, *, sweeps, avg_lines, wins, rk4,
cfg), so the pipeline can loop over FIGURES.  Groups:

* V_s over a phase line (Figs. 2, 5): FMU dots, averaging curve; Fig. 2(a) also shows
  the paper's own method (RK4, h = 0.01) where it was run.
* eta phase portraits and time histories against the averaging solution (Figs. 3, 4).
* module velocities with the stuck intervals shaded (Figs. 6, 7, 9-12, 14, 15).
* eta_1, eta_2 for k = 0.25 and 0.75 (Figs. 8, 13).
* V_s over phi10 for a family of k (Fig. 16 a-c).
* V(t) and module velocities, uncontrolled against optimal (Figs. 17, 18).
Only the last SHOW_PERIODS periods of a history are drawn: the window is periodic, and
a few periods show the stick-slip pattern legibly.
"""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt   # noqa: E402
import numpy as np                # noqa: E402

from ...rules import STICK_MIN, phases_equal, phases_opposite, sticks   # noqa: E402
from ...theory.averaging import eta_from_averaging   # noqa: E402
from .cases import LINES, PHI30_FAMILY, mask_runs     # noqa: E402
from .claims import REL_OK, line_rel       # noqa: E402

SHOW_PERIODS = 5
DPI = 110
STUCK_COLOR = "#f4a582"


def _pstr(p, with_k=True) -> str:
    """Parameters for a title: the phases, k and the fixed eps, beta, Omega."""
    ph = ", ".join(f"$\\phi_{{{i + 1}0}}$ = {v:g}" for i, v in enumerate(p.phi))
    k = f"k = {p.k:g}, " if with_k else ""
    return f"{k}{ph}  ($\\varepsilon$ = {p.eps:.4f}, $\\beta$ = {p.beta:.3f}, $\\Omega$ = {p.Omega:g})"


def _save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _tail(w, periods=SHOW_PERIODS):
    """The frame's last `periods` periods."""
    f = w.frame
    return f[f["time"] >= f["time"].iloc[-1] - periods * w.T - 1e-9]


def _shade_stuck(ax, f, i):
    """Shade where module i is stuck (mode 0 at the sample); a legend entry only if it is."""
    t = f["time"].to_numpy()
    stuck = f[f"module[{i}].mode"].to_numpy() == 0
    if stuck.any():
        ax.fill_between(t, 0, 1, where=stuck, transform=ax.get_xaxis_transform(), color=STUCK_COLOR,
                        alpha=0.6, lw=0, step="mid", label="stuck")


def _intervals(x, mask):
    """(start, end) of the runs of mask along x, each widened by half a grid step."""
    h = (x[1] - x[0]) / 2 if len(x) > 1 else 0.0
    return [(x[j] - h, x[k] + h) for j, k in mask_runs(mask)]


# the paper's names of the regions of big error (Sects. 4.1, 4.2)
REGIONS = {"fig02a": ("A1", None), "fig02b": ("A2", None), "fig05a": ("B1", "C"), "fig05b": ("B2", "C")}


def _mark_regions(ax, name, df, V_avg):
    """Shade and name the regions of big averaging error (> REL_OK) the paper names: near
    phi10 = phi30 (A1, A2, B1, B2) and near |phi10 - phi30| = pi (C)."""
    x = df[LINES[name]["vary"]].to_numpy()
    big = line_rel(V_avg, df["V"].to_numpy()) > REL_OK
    near = phases_equal(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    opp = phases_opposite(df["phi10"].to_numpy(), df["phi30"].to_numpy())
    first = True
    for label, region in zip(REGIONS[name], (near, opp)):
        if label is None:
            continue
        # one span per stretch of the region: from its first to its last point of big error
        spans = []
        for a, b in _intervals(x, region):
            inside = big & (x >= a) & (x <= b)
            if inside.any():
                h = (x[1] - x[0]) / 2
                spans.append((x[inside].min() - h, x[inside].max() + h))
        for a, b in spans:
            ax.axvspan(a, b, color="C1", alpha=0.15, lw=0,
                       label=f"error > {REL_OK:.0%} (regions named as in the paper)" if first else None)
            ax.text((a + b) / 2, 0.98, label, transform=ax.get_xaxis_transform(), ha="center", va="top",
                    fontsize=10, fontweight="bold", color="C1")
            first = False


# ---------------------------------------------------------------- Figs. 2 and 5

def _line_figure(path, name, label, sweeps, avg_lines, avg_pts, rk4=None):
    line = LINES[name]
    df, av = sweeps[name], avg_lines[name]
    vary = line["vary"]
    fig, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    # where conditions (21) fail, averaging is not expected to hold (regions A, B)
    invalid = np.array([not r.valid for r in av.results])
    ax.fill_between(av.x, 0, 1, where=invalid, transform=ax.get_xaxis_transform(), color="0.9",
                    lw=0, label="conditions (21) violated")
    _mark_regions(ax, name, df, avg_pts[name])
    # averaging: stable solutions as branches (j-th smallest V at each x), unstable as x
    nb = max((len(r.stable_solutions()) for r in av.results), default=0)
    for j in range(nb):
        y = np.array([sorted(s.V for s in r.stable_solutions())[j] if len(r.stable_solutions()) > j
                      else np.nan for r in av.results])
        # on top of the dots, so the curve stays visible where the two coincide
        ax.plot(av.x, y, "-", color="C0", lw=1.6, zorder=4, label="averaging (stable)" if j == 0 else None)
    un = [(x, s.V) for x, r in zip(av.x, av.results) for s in r.solutions if not s.stable]
    if un:
        ax.plot(*np.array(un).T, "x", color="C0", ms=3, alpha=0.5, label="averaging (unstable)")
    stick = sticks(df[["stuck_fraction_1", "stuck_fraction_2", "stuck_fraction_3"]].max(axis=1))
    ax.plot(df[vary][~stick], df["V"][~stick], "o", color="k", ms=3.2, alpha=0.55, zorder=3,
            label="FMU (exact), no stick")
    ax.plot(df[vary][stick], df["V"][stick], "o", mfc="none", color="C3", ms=4.5, zorder=3,
            label=f"FMU (exact), a module sticks > {STICK_MIN:.0%}")
    if rk4 is not None:
        ax.plot(rk4["line_x"], rk4["line_rk4"], "+", color="C2", ms=8, mew=1.3,
                label="RK4 h = 0.01 (paper's method)")
    fixed = ", ".join(f"$\\phi_{{{k[3]}0}}$ = {v:g}" for k, v in line["fixed"].items())
    p = df.iloc[0]
    ax.set_title(f"Fig. {label}: $V_s$ over $\\phi_{{{vary[3]}0}}$, k = {line['k']:g}, {fixed}\n"
                 f"$\\varepsilon$ = {p.eps:.4f}, $\\beta$ = {p.beta:.3f}, $\\Omega$ = {p.Omega:g}, "
                 f"window t = {p.t_settle:g} + {int(p.periods)} periods", fontsize=10)
    ax.set_xlabel(f"$\\phi_{{{vary[3]}0}}$ (rad)")
    ax.set_ylabel("average steady-state velocity $V_s$")
    ax.set_xlim(0, 2 * math.pi)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    _save(fig, path)


def fig02a(path, *, sweeps, avg_lines, avg_pts, rk4, **_):
    _line_figure(path, "fig02a", "2(a)", sweeps, avg_lines, avg_pts, rk4)


def fig02b(path, *, sweeps, avg_lines, avg_pts, **_):
    _line_figure(path, "fig02b", "2(b)", sweeps, avg_lines, avg_pts)


def fig05a(path, *, sweeps, avg_lines, avg_pts, **_):
    _line_figure(path, "fig05a", "5(a)", sweeps, avg_lines, avg_pts)


def fig05b(path, *, sweeps, avg_lines, avg_pts, **_):
    _line_figure(path, "fig05b", "5(b)", sweeps, avg_lines, avg_pts)


# ---------------------------------------------------------------- Figs. 3 and 4

def _eta_compare(path, w, label):
    """(a) eta1 phase portrait, (b) eta1(t), (c) eta2 portrait, (d) eta2(t)."""
    f = _tail(w, 3)
    t = f["time"].to_numpy()
    eta = [f["eta[1]"].to_numpy(), f["eta[2]"].to_numpy()]
    deta = [f["module[2].v"].to_numpy() - f["module[1].v"].to_numpy(),
            f["module[3].v"].to_numpy() - f["module[2].v"].to_numpy()]
    s = w.averaging.nearest_stable(w.metrics["V_s"]) if w.averaging else None
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5), layout="constrained")
    tf = np.linspace(t[0], t[-1], 1500)
    if s is not None:
        a = eta_from_averaging(s, w.averaging.params, tf)
        h = 1e-4   # central difference of the closed form: its derivative to ~1e-8
        ap, am = eta_from_averaging(s, w.averaging.params, tf + h), eta_from_averaging(s, w.averaging.params, tf - h)
        da = [(ap[j] - am[j]) / (2 * h) for j in range(2)]
    for j in range(2):
        ax_p, ax_t = axs[j, 0], axs[j, 1]
        ax_p.plot(eta[j], deta[j], ".", ms=2.5, color="k", label="FMU (exact)")
        ax_t.plot(t, eta[j], ".", ms=2.5, color="k", label="FMU (exact)")
        if s is not None:
            ax_p.plot(a[j], da[j], "-", color="C0", lw=1.3, label="averaging, eq. (30)")
            ax_t.plot(tf, a[j], "-", color="C0", lw=1.3, label="averaging, eq. (30)")
        ax_p.set_xlabel(f"$\\eta_{j + 1}$")
        ax_p.set_ylabel(f"$\\dot\\eta_{j + 1}$")
        ax_p.set_title(f"({'ac'[j]}) phase diagram $\\eta_{j + 1}$ - $\\dot\\eta_{j + 1}$", fontsize=10)
        ax_t.set_xlabel("t")
        ax_t.set_ylabel(f"$\\eta_{j + 1}$")
        ax_t.set_title(f"({'bd'[j]}) time history of $\\eta_{j + 1}$", fontsize=10)
        for ax in (ax_p, ax_t):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper right")
    m = w.metrics
    fig.suptitle(f"Fig. {label}: {_pstr(w.params)}\nrelative RMS error of averaging over the window: "
                 f"$\\eta_1$ {m.get('eta_rel_rms_1', float('nan')):.1%}, "
                 f"$\\eta_2$ {m.get('eta_rel_rms_2', float('nan')):.1%}", fontsize=10)
    _save(fig, path)


def fig03(path, *, wins, **_):
    _eta_compare(path, wins["ex1"], "3")


def fig04(path, *, wins, **_):
    _eta_compare(path, wins["ex2"], "4")


# ---------------------------------------------------------------- module velocities

def _velocities(path, w, label):
    f = _tail(w)
    t = f["time"].to_numpy()
    fig, axs = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True, layout="constrained")
    for i, ax in enumerate(axs, start=1):
        _shade_stuck(ax, f, i)
        ax.plot(t, f[f"module[{i}].v"], "-", color="k", lw=1.1, label=f"$\\dot x_{i}$ (FMU)")
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_ylabel(f"$\\dot x_{i}$")
        ax.set_title(f"({'abc'[i - 1]}) $\\dot x_{i}$ - t: stuck {w.metrics[f'stuck_{i}']:.1%} of the "
                     f"window, {w.metrics[f'switches_{i}']} mode switches in {w.periods} periods",
                     fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axs[-1].set_xlabel("t")
    fig.suptitle(f"Fig. {label}: module velocities, {_pstr(w.params)}\n"
                 f"$V_s$ = {w.metrics['V_s']:.4f}; shaded: module stuck", fontsize=10)
    _save(fig, path)


def _vel(case, label):
    def f(path, *, wins, **_):
        _velocities(path, wins[case], label)
    f.__name__ = f"fig{label}"
    return f


# ---------------------------------------------------------------- Figs. 8 and 13

def _eta_pair(path, wa, wb, label):
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=False, layout="constrained")
    for ax, w, tag in zip(axs, (wa, wb), "ab"):
        f = _tail(w)
        ax.plot(f["time"], f["eta[1]"], "-", color="k", lw=1.3, label="$\\eta_1$")
        ax.plot(f["time"], f["eta[2]"], "-.", color="C3", lw=1.3, label="$\\eta_2$")
        ax.set_title(f"({tag}) k = {w.params.k:g}: corr($\\eta_1$, $\\eta_2$) = "
                     f"{w.metrics['eta_corr']:+.3f}", fontsize=10)
        ax.set_xlabel("t")
        ax.set_ylabel("$\\eta_1$, $\\eta_2$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(f"Fig. {label}: time histories of $\\eta_1$ (solid) and $\\eta_2$ (dot-dashed)\n"
                 f"{_pstr(wa.params, with_k=False)}", fontsize=10)
    _save(fig, path)


def fig08(path, *, wins, **_):
    _eta_pair(path, wins["m1_k25"], wins["m1_k75"], "8")


def fig13(path, *, wins, **_):
    _eta_pair(path, wins["m2_k25"], wins["m2_k75"], "13")


# ---------------------------------------------------------------- Fig. 16

def _family(path, sweeps, cfg, kmin, kmax, label, name="fig16", note=""):
    df = sweeps[name]
    ks = [k for k in sorted(df["k"].unique()) if kmin < k < kmax]
    fig, ax = plt.subplots(figsize=(9, 5), layout="constrained")
    cmap = plt.get_cmap("viridis")
    for j, k in enumerate(ks):
        d = df[df["k"] == k].sort_values("phi10")
        ax.plot(d["phi10"], d["V"], ".-", ms=3, lw=1, color=cmap(j / max(len(ks) - 1, 1)), label=f"k = {k:g}")
    # phi10 = phi30 (mechanism 1) and |phi10 - phi30| = pi (strategy (2), mechanism 2)
    ax.axvline(PHI30_FAMILY, color="0.4", ls=":", lw=1)
    ax.axvline((PHI30_FAMILY + math.pi) % (2 * math.pi), color="C3", ls="--", lw=1)
    ax.axvline((PHI30_FAMILY - math.pi) % (2 * math.pi), color="C3", ls="--", lw=1)
    ax.text(PHI30_FAMILY, 1.0, " $\\phi_{10} = \\phi_{30}$", transform=ax.get_xaxis_transform(), va="top",
            fontsize=8)
    ax.text((PHI30_FAMILY - math.pi) % (2 * math.pi), 0.5, "$|\\phi_{10}-\\phi_{30}| = \\pi$ ",
            transform=ax.get_xaxis_transform(), ha="right", fontsize=8, color="C3")
    if kmin > 0.4:
        ax.axhline(0.1, color="C1", lw=0.8, ls="--")
    p = df.iloc[0]
    ax.set_title(f"Fig. 16({label}){note}: $V_s$ (FMU) for k in ({kmin:g}, {kmax:g}), $\\phi_{{20}}$ = 0, "
                 f"$\\phi_{{30}}$ = {PHI30_FAMILY:g}\n$\\varepsilon$ = {p.eps:.4f}, $\\beta$ = {p.beta:.3f}, "
                 f"$\\Omega$ = {p.Omega:g}", fontsize=10)
    ax.set_xlabel("$\\phi_{10}$ (rad)")
    ax.set_ylabel("average steady-state velocity $V_s$")
    ax.set_xlim(0, 2 * math.pi)
    ax.grid(alpha=0.3)
    # outside the axes: the curves fill the whole plot
    ax.legend(fontsize=7, ncol=2 if len(ks) > 10 else 1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _save(fig, path)


def fig16a(path, *, sweeps, cfg, **_):
    _family(path, sweeps, cfg, 0.0, 1.0, "a")


def fig16b(path, *, sweeps, cfg, **_):
    _family(path, sweeps, cfg, 0.0, 0.5, "b")


def fig16c(path, *, sweeps, cfg, **_):
    _family(path, sweeps, cfg, 0.5, 1.0, "c")


def fig16_fminus08(path, *, sweeps, cfg, **_):
    _family(path, sweeps, cfg, 0.0, 1.0, "a", name="fig16_fminus08", note=" rerun with f- = 0.8 as printed")


# ---------------------------------------------------------------- Figs. 17 and 18

def fig17(path, *, wins, **_):
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), layout="constrained")
    for ax, case, tag in zip(axs, ("uncontrolled", "optimal"), "ab"):
        w = wins[case]
        f = _tail(w)
        m = w.metrics
        ax.plot(f["time"], f["V"], "-", color="k", lw=1.3, label="V(t) (FMU)")
        ax.axhline(m["V_s"], color="C3", ls="--", lw=1, label=f"$V_s$ = {m['V_s']:.4f}")
        ax.set_title(f"({tag}) {case}: {_pstr(w.params)}\npeak-to-peak of V = {m['V_amp_pp']:.3f}",
                     fontsize=9)
        ax.set_xlabel("t")
        ax.set_ylabel("V")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle("Fig. 17: centre-of-mass velocity V(t), uncontrolled against optimal control (k = 0.25)",
                 fontsize=10)
    _save(fig, path)


def fig18(path, *, wins, **_):
    fig, axs = plt.subplots(2, 1, figsize=(8, 6.5), layout="constrained")
    for ax, case, tag in zip(axs, ("uncontrolled", "optimal"), "ab"):
        w = wins[case]
        f = _tail(w)
        for i, ls in ((1, "--"), (2, "-"), (3, ":")):
            ax.plot(f["time"], f[f"module[{i}].v"], ls, lw=1.4, label=f"$\\dot x_{i}$")
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_title(f"({tag}) {case}: {_pstr(w.params)}", fontsize=9)
        ax.set_xlabel("t")
        ax.set_ylabel("module velocity")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right", ncol=3)
    fig.suptitle("Fig. 18: $\\dot x_1$ (dashed), $\\dot x_2$ (solid), $\\dot x_3$ (dotted), k = 0.25", fontsize=10)
    _save(fig, path)


# file name -> (function, what it shows); the order is the paper's
FIGURES = {
    "fig02a": (fig02a, "V_s over phi10, k = 0.25 (+ RK4 h = 0.01)"),
    "fig02b": (fig02b, "V_s over phi30, k = 0.25"),
    "fig03": (fig03, "eta portraits/histories vs averaging, (1, 0, 3)"),
    "fig04": (fig04, "eta portraits/histories vs averaging, (2, 0, 4)"),
    "fig05a": (fig05a, "V_s over phi10, k = 0.75"),
    "fig05b": (fig05b, "V_s over phi30, k = 0.75"),
    "fig06": (_vel("m1_k25", "6"), "module velocities, k = 0.25, (2.95, 0, 3)"),
    "fig07": (_vel("m1_k75", "7"), "module velocities, k = 0.75, (2.95, 0, 3)"),
    "fig08": (fig08, "eta1, eta2 at (2.95, 0, 3)"),
    "fig09": (_vel("fig09", "9"), "module velocities, k = 0.25, (1.95, 0, 2)"),
    "fig10": (_vel("fig10", "10"), "module velocities, k = 0.25, (1, 0, 1)"),
    "fig11": (_vel("m2_k25", "11"), "module velocities, k = 0.25, (0, 0, 3)"),
    "fig12": (_vel("m2_k75", "12"), "module velocities, k = 0.75, (0, 0, 3)"),
    "fig13": (fig13, "eta1, eta2 at (0, 0, 3)"),
    "fig14": (_vel("fig14", "14"), "module velocities, k = 0.25, (2.5, 0, 2.5)"),
    "fig15": (_vel("fig15", "15"), "module velocities, k = 0.75, (2.5, 0, 2.5)"),
    "fig16a": (fig16a, "V_s over phi10 for k in (0, 1)"),
    "fig16b": (fig16b, "V_s over phi10 for k in (0, 0.5)"),
    "fig16c": (fig16c, "V_s over phi10 for k in (0.5, 1)"),
    "fig16_fminus08": (fig16_fminus08, "Fig. 16(a) with f- = 0.8 as printed (claim S15)"),
    "fig17": (fig17, "V(t), uncontrolled vs optimal"),
    "fig18": (fig18, "module velocities, uncontrolled vs optimal"),
}
