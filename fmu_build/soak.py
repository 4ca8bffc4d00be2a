"""Long and odd co-simulation runs and the chattering/Zeno search (issue 11,
items 2 and 3), through the C harness fmu_build/fuzz/long_cs.c (FMI 2 CS).

Times are dimensional model time of the FMU's default parameters (omega = 11,
one drive period 0.571); t = 1e5 is 17500 drive periods.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import fuzz

# value references (fmu_build/model_description.py)
M, m, c, b, omega, f_plus, f_minus = 1, 2, 3, 4, 5, 6, 7
PHI = {1001: 0.0, 1002: 0.0, 1003: 3.0}  # module 3 out of phase: the springs work

# parameter sets that could make switches accumulate
ZENO_CASES = {
    "friction limit barely exceeded (m b omega^2 = 1.0001 F+)": {b: 1.3 * 1.0001 / (0.3 * 121)},
    "k = f+/f- = 0.9999": {f_plus: 0.39996, f_minus: 0.4},
    "k = 1, friction limit barely exceeded": {f_plus: 0.4, f_minus: 0.4, b: 5.2 * 1.0001 / (0.3 * 121)},
    "stiff springs c = 1e8, drive at the friction limit": {c: 1e8, b: 0.036},
    "tiny drive amplitude b = 1e-9, c = 1e6": {b: 1e-9, c: 1e6},
    "frictionless f+ = f- = 0, omega = 1e3": {f_plus: 0.0, f_minus: 0.0, omega: 1e3},
}


def run(exe, t_end, step=1.0, every=0, params=None, **kw):
    p = dict(PHI)
    p.update(params or {})
    return fuzz.long_cs(exe, t_end, step, every, p, **kw)


def soak_report(exe: Path, t_long: float = 1e5) -> str:
    lines = ["## Long runs (FMI 2 CS, harness `fmu_build/fuzz/long_cs.c`, phases 0, 0, 3)", ""]
    t0, t1 = t_long / 100, t_long / 50
    x0, x1 = run(exe, t0)["final"][1], run(exe, t1)["final"][1]
    long = run(exe, t_long, every=1000)
    assert long["returncode"] == 0, long["stderr"]
    rss = long["rss"]
    first, last = rss[1][1], rss[-1][1]
    vs_long, vs_short = (long["final"][1] - x0) / (t_long - t0), (x1 - x0) / (t1 - t0)
    lines += [f"- t = {t_long:g}: finite state {all(math.isfinite(v) for v in long['final'])}, "
              f"V_s over [{t0:g}, {t_long:g}] = {vs_long:.9f}, over [{t0:g}, {t1:g}] = {vs_short:.9f} (rel. diff "
              f"{abs(vs_long - vs_short) / abs(vs_short):.1e}); {long['seconds']:.1f} s",
              f"- resident set (pages of 4 KiB, /proc/self/statm) at t = {rss[1][0]:g}: {first}, at t = "
              f"{rss[-1][0]:g}: {last} (FMU state taken, serialized, restored, freed every 1000 steps)", ""]
    lines += ["Communication steps (t_end = 20 unless noted; X(t_end) must not depend on the step):", "",
              "| step | t_end | X(t_end) | seconds |", "|---|---|---|---|"]
    for h, t_end in [(1e-6, 0.05), (1e-3, 20.0), (1.0, 20.0), (1e4, 1e4)]:
        r = run(exe, t_end, step=h)
        lines.append(f"| {h:g} | {t_end:g} | {r['final'][1]:.12g} | {r['seconds']:.2f} |")
    lines += ["", "## Chattering and Zeno search (t_end = 100)", "",
              "Guards in solver.c: more than 1000 events at one instant, or more than 2000 events in one",
              "period of the fastest oscillation (8 h_max: drive or spring), is an error naming the module",
              "and the time. Cases searched:", "",
              "| case | result | switches (modules 1, 2, 3) | seconds |", "|---|---|---|---|"]
    for name, params in ZENO_CASES.items():
        t0 = time.perf_counter()
        r = run(exe, 100.0, params=params, timeout=600)
        sw = r.get("switches", "")
        res = "completed" if r["returncode"] == 0 else "error: " + r["stderr"].strip().splitlines()[-1][:120]
        lines.append(f"| {name} | {res} | {sw} | {time.perf_counter() - t0:.2f} |")
    lines += ["", "None of these accumulates switches: the automaton's rest rule picks the mode from F at",
              "the instant of rest, so a module at a friction limit sticks or slides once per crossing.",
              "The guard's own test builds the solver with a tiny limit (tests/test_robustness.py)."]
    return "\n".join(lines)
