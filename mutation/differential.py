"""Differential check of mutmut's survivors in theory/averaging (issue 12, item 4).

For each surviving mutant of a kept mutmut folder, the public functions of the module
are evaluated on a fixed set of probe points with the mutant active (mutmut's
trampolines choose the function by MUTANT_UNDER_TEST) and with the original, and the
results compared: bit for bit, and by the largest difference of any number in them.
A mutant whose results are identical everywhere is a candidate for equivalent.py (the
argument is still to be made: probes are not a proof); one whose results differ shows
where a test can kill it.

    python mutation/differential.py /work/wt/mutmut-averaging [NAME ...]
    python mutation/differential.py /work/wt/mutmut-averaging --resonance-lines 300 NAME

--resonance-lines N: instead of the fixed probes, solve_line on N random lines through the
band around the primary resonance where |y10|max > A_DIVERGE (`resonance_lines`), where
points beyond the divergence bound lie between points with roots.
"""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np


def probes():
    """(label, call) pairs exercising every public function of theory/averaging."""
    from vibrodrive.parameters import PAPER
    from vibrodrive.theory import averaging as av
    rng = np.random.default_rng(7)
    pts = [(PAPER.eps, PAPER.beta, PAPER.Omega, k, (x, 0.0, 3.0)) for k in (0.25, 0.75)
           for x in np.linspace(0, 2 * np.pi, 7)]
    for _ in range(24):
        pts.append((float(rng.choice([0.01, 0.02, 0.05, 0.15])), float(rng.uniform(1, 8)), float(rng.uniform(0.7, 1.6)),
                    float(rng.uniform(0, 1.2)), tuple(float(x) for x in rng.uniform(0, 2 * np.pi, 3))))
    pts += [(PAPER.eps, PAPER.beta, 1.0, 0.25, (0.0, 0.0, 3.0)), (PAPER.eps, PAPER.beta, 1.0, 0.25, (0.0, 0.0, 0.0))]
    out = []
    for i, (e, b, O, k, phi) in enumerate(pts):
        for cm in (False, True) if i % 4 == 0 else (False,):
            out.append((f"solve{(e, b, O, k, phi)} cm={cm}", lambda e=e, b=b, O=O, k=k, phi=phi, cm=cm:
                        av.solve(e, b, O, k, phi, cm_oscillation=cm).to_dict()))
    for k in (0.25, 0.75):
        phis = [(x, 0.0, 3.0) for x in np.linspace(0, 2 * np.pi, 9)]
        out.append((f"solve_line k={k}", lambda k=k, phis=phis:
                    [r.to_dict() for r in av.solve_line(PAPER.eps, PAPER.beta, PAPER.Omega, k, phis)]))
    out.append(("solve_line cm", lambda: [r.to_dict() for r in av.solve_line(
        PAPER.eps, PAPER.beta, PAPER.Omega, 0.75, [(0.0, 0.0, 3.0), (0.5, 0.0, 3.0)], cm_oscillation=True)]))
    p = PAPER.with_(phi=(0.0, 0.0, 3.1))
    for cm in (False, True):
        out.append((f"jacobian cm={cm}", lambda cm=cm: av.jacobian(0.7, 1.3, 0.2, p, cm_oscillation=cm)))
        out.append((f"fbar cm={cm}", lambda cm=cm: av.fbar(np.array([0.3, 0.7, 1.4]), np.array([0.1, 2.0, 4.0]),
                                                           np.array([-0.2, 0.05, 0.3]), p, cm)))
    out.append(("validity", lambda: [av.validity(q) for q in (p, PAPER.with_(Omega=1.0), PAPER.with_(eps=0.2, k=2.0))]))
    out.append(("eta", lambda: av.eta_from_averaging({"a": 0.8, "theta": 1.0}, p, np.linspace(0, 10, 11))))
    return out


def resonance_lines(n: int, seed: int = 3):
    """(label, call) pairs: solve_line on n random 21-point lines through the band around
    the primary resonance where |y10|max > A_DIVERGE (half-width b = sqrt2 eps beta / 200
    in Omega for phases pi apart): over Omega in 1 +- 3 b, or over a phase at Omega = 1 + b,
    where the band is entered and left as the phases turn."""
    from vibrodrive.theory import averaging as av
    rng = np.random.default_rng(seed)
    out = []
    for j in range(n):
        eps, beta, k = float(rng.uniform(0.005, 0.05)), float(rng.uniform(2, 12)), float(rng.uniform(0, 1))
        phi0 = rng.uniform(0, 2 * np.pi, 3)
        b = math.sqrt(2) * eps * beta / 200
        kind, m = int(rng.integers(0, 2)), 21
        phis = np.tile(phi0, (m, 1))
        if kind == 0:
            Om = 1 + np.linspace(-3 * b, 3 * b, m)
        else:
            Om = np.full(m, 1 + b)
            phis[:, int(rng.integers(0, 3))] += np.linspace(0, 2 * np.pi, m)
        out.append((f"resonance line {j} ({eps:.4f}, {beta:.3f}, k={k:.3f}, kind {kind})",
                    lambda eps=eps, beta=beta, Om=Om, k=k, phis=phis:
                    [r.to_dict() for r in av.solve_line(eps, beta, Om, k, phis)]))
    return out


def flatten(x):
    if isinstance(x, dict):
        return [v for key in sorted(x) for v in [key] + flatten(x[key])]
    if isinstance(x, (list, tuple)):
        return [v for item in x for v in flatten(item)]
    if isinstance(x, np.ndarray):
        return [float(v) for v in np.ravel(x)]
    return [x]


def run(calls):
    res = {}
    for label, call in calls:
        try:
            res[label] = flatten(call())
        except Exception as e:   # noqa: BLE001 - a mutant may fail anywhere
            res[label] = [f"{type(e).__name__}: {e}"]
    return res


def diff(a, b) -> float:
    """Largest difference of two flattened results (inf where they differ otherwise)."""
    if len(a) != len(b):
        return math.inf
    worst = 0.0
    for x, y in zip(a, b):
        if isinstance(x, float) and isinstance(y, float):
            if x != y and not (math.isnan(x) and math.isnan(y)):
                worst = max(worst, abs(x - y) if math.isfinite(x - y) else math.inf)
        elif x != y:
            return math.inf
    return worst


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    tree = Path(argv[0]).resolve()
    sys.path.insert(0, str(tree / "mutants" / "src"))
    names = argv[1:]
    lines = None
    if names[:1] == ["--resonance-lines"]:
        lines, names = int(names[1]), names[2:]
    if not names:
        meta = json.loads((tree / "mutants/src/vibrodrive/theory/averaging.py.meta").read_text())
        names = sorted(k for k, v in meta["exit_code_by_key"].items() if v == 0)
    os.environ["MUTANT_UNDER_TEST"] = ""
    calls = probes() if lines is None else resonance_lines(lines)
    base = run(calls)
    for name in names:
        os.environ["MUTANT_UNDER_TEST"] = name
        got = run(calls)
        worst = {label: diff(base[label], got[label]) for label, _ in calls}
        bad = {k: v for k, v in worst.items() if v != 0.0}
        if not bad:
            print(f"{name}: identical on {len(calls)} probes")
        else:
            label = max(bad, key=bad.get)
            print(f"{name}: differs on {len(bad)}/{len(calls)} probes, largest {bad[label]:.3g} at {label[:90]}")
    os.environ["MUTANT_UNDER_TEST"] = ""
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
