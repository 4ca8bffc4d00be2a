"""Averaging prediction beside the FMU's simulation, point by point or along a line.

A point costs one averaging solve (ms) and one `stickslip.analyse` run (the steady
window sampled finely: V_s, stuck fractions, eta correlation, mechanism label), so
the label is always backed by the simulated orbit, not by the phases alone.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..parameters import Dimensionless, ParameterError
from ..rules import window_velocity
from ..theory.averaging import solve, solve_line
from . import stickslip

LINE_NAMES = ("phi10", "phi20", "phi30", "k", "Omega", "eps", "beta")
V_ZERO = 1e-9   # |V_sim| below this is "no drift" (numerical zero of X's drift)


def _with(params: Dimensionless, name: str, value: float) -> Dimensionless:
    if name not in LINE_NAMES:
        raise ParameterError(f"line parameter must be one of {', '.join(LINE_NAMES)}, got {name!r}")
    if name.startswith("phi"):
        phi = list(params.phi)
        phi[int(name[3]) - 1] = float(value)
        return params.with_(phi=tuple(phi))
    return params.with_(**{name: float(value)})


def compare_point(params: Dimensionless, t_settle: float = 1500.0, periods: int = 20, fmu=None,
                  samples_per_period: int = 128, cm_oscillation: bool = False,
                  averaging=None) -> dict:
    """One parameter point: a flat, JSON-ready dict (None where there is no value).

    Keys: eps beta Omega k phi10 phi20 phi30; V_avg (stable solution nearest V_sim),
    V_avg_all (every stable V), n_solutions, n_stable, a, theta; V_sim, converged
    (two window halves agree like `steady_state`'s test); abs_error = V_avg - V_sim,
    rel_error = abs_error / |V_sim| (None if |V_sim| < V_ZERO); stuck1..3 (window),
    stuck_min1..3 (least stuck period), pattern1..3, pattern_repeats (all modules);
    eta_corr, eta_relation, mechanism, reason; valid, y10_max, conditions_21, exact,
    message.  averaging: a precomputed AveragingResult."""
    p = params
    if averaging is None:
        averaging = solve(p.eps, p.beta, p.Omega, p.k, p.phi, cm_oscillation=cm_oscillation)
    rep = stickslip.analyse(p, t_settle, periods, fmu=fmu, samples_per_period=samples_per_period,
                            averaging=averaging)
    t, X = rep.frame["time"].to_numpy(), rep.frame["X"].to_numpy()
    window = (rep.t0, rep.t0 + (periods // 2) * p.period, rep.t1)
    converged = window_velocity(window, np.interp(window, t, X))[3]
    best = averaging.nearest_stable(rep.V)
    V_avg = None if best is None else float(best.V)
    # a module stuck for good can leave V_sim ~ 1e-17: no meaningful relative error then
    rel = None if V_avg is None or abs(rep.V) < V_ZERO else (V_avg - rep.V) / abs(rep.V)
    v = averaging.validity
    out = {"eps": p.eps, "beta": p.beta, "Omega": p.Omega, "k": p.k,
           "phi10": p.phi[0], "phi20": p.phi[1], "phi30": p.phi[2],
           "V_avg": V_avg, "V_avg_all": [float(s.V) for s in averaging.stable_solutions()],
           "n_solutions": len(averaging.solutions), "n_stable": len(averaging.stable_solutions()),
           "a": None if best is None else float(best.a),
           "theta": None if best is None else float(best.theta),
           "V_sim": rep.V, "converged": converged,
           "abs_error": None if V_avg is None else V_avg - rep.V, "rel_error": rel}
    for i in range(p.n_modules):
        out[f"stuck{i + 1}"] = rep.stuck_fraction[i]
        out[f"stuck_min{i + 1}"] = float(rep.stuck_per_period[i].min())
        out[f"pattern{i + 1}"] = rep.patterns[i]
    out.update({"pattern_repeats": all(rep.pattern_repeats), "eta_corr": rep.eta_corr,
                "eta_relation": rep.eta_relation, "mechanism": rep.mechanism,
                "reason": rep.reason, "valid": bool(averaging.valid),
                "y10_max": float(v.get("y10_max", math.nan)),
                "conditions_21": bool(v.get("conditions_21", False)),
                "exact": rep.exact, "message": averaging.message})
    # JSON has no inf/nan (y10_max is inf at exact resonance): None instead
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in out.items()}


def compare_line(params: Dimensionless, name: str, values, t_settle: float = 1500.0,
                 periods: int = 20, fmu=None, samples_per_period: int = 128,
                 cm_oscillation: bool = False, progress=None) -> pd.DataFrame:
    """compare_point along one parameter (name in LINE_NAMES), one row per value, in
    order; the averaging is solved for the whole line at once with continuation
    (`solve_line`), which follows a branch more reliably than isolated solves.
    progress: optional callable, called once per finished point."""
    points = [_with(params, name, x) for x in np.asarray(values, float).ravel()]
    if not points:
        raise ParameterError("a line needs at least one value")
    res = solve_line([q.eps for q in points], [q.beta for q in points],
                     [q.Omega for q in points], [q.k for q in points],
                     [q.phi for q in points], cm_oscillation=cm_oscillation)
    rows = []
    for q, r in zip(points, res):
        rows.append(compare_point(q, t_settle, periods, fmu, samples_per_period, cm_oscillation, r))
        if progress is not None:
            progress()
    df = pd.DataFrame(rows)
    df.insert(0, "value", [float(x) for x in np.asarray(values, float).ravel()])
    df.attrs["line"] = name
    return df


def _num(x, fmt):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


_COLUMNS = (("V_avg", "V_avg", ".4f"), ("V_sim", "V_sim", ".4f"), ("rel_error", "err%", "+.1%"),
            ("stuck1", "st1%", ".1%"), ("stuck2", "st2%", ".1%"), ("stuck3", "st3%", ".1%"),
            ("eta_corr", "corr", "+.2f"), ("valid", "valid", ""), ("mechanism", "mechanism", ""))


def format_table(data) -> str:
    """A fixed-width text table of a compare_line frame, or a key: value listing of a
    compare_point dict."""
    if isinstance(data, dict):
        width = max(map(len, data))
        return "\n".join(f"{k:<{width}}  {_num(v, '.6g') if isinstance(v, float) else v}"
                         for k, v in data.items())
    df = data
    first = df.attrs.get("line", "value")
    head = [first] + [h for _, h, _ in _COLUMNS]
    rows = []
    for _, r in df.iterrows():
        cells = [_num(float(r["value"]), ".4g")]
        for key, _, fmt in _COLUMNS:
            x = r.get(key)
            x = None if x is None or (isinstance(x, float) and math.isnan(x)) else x
            cells.append(_num(x, fmt) if fmt else str(x))
        rows.append(cells)
    widths = [max(len(c) for c in col) for col in zip(head, *rows)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths)).rstrip()
    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(c) for c in rows])
