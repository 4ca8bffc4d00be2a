"""`vibrodrive average`: the steady states the averaging method predicts (Sect. 3)."""
from __future__ import annotations

import json

from ..theory.averaging import solve
from ._common import add_parameter_options, dimensionless_from


def add_parser(sub):
    p = sub.add_parser("average", help="steady state predicted by the averaging method (Sect. 3)",
                       description="All solutions (a, theta, V) of the averaged equations, their stability, "
                                   "and the validity conditions (21) of the approximation.")
    add_parameter_options(p)
    p.add_argument("--cm-oscillation", action="store_true",
                   help="include the forced ripple of the centre-of-mass velocity in the ansatz (not in the paper)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    p = dimensionless_from(args)
    result = solve(p.eps, p.beta, p.Omega, p.k, p.phi, cm_oscillation=args.cm_oscillation)
    d = result.to_dict()
    if args.json:
        print(json.dumps(d))
        return 0
    print(f"averaging at eps={p.eps:.6g} beta={p.beta:.6g} Omega={p.Omega:.6g} k={p.k:.6g} "
          f"phi=({', '.join(f'{x:.6g}' for x in p.phi)})")
    if not result.solutions:
        print("no solution" + (f": {result.message}" if result.message else ""))
    for s in result.solutions:
        eig = ", ".join(f"{e.real:.3g}{e.imag:+.3g}j" for e in s.eigenvalues)
        print(f"  V_s = {s.V:.6g}  a = {s.a:.6g}  theta = {s.theta:.6g}  "
              f"{'stable' if s.stable else 'unstable'}  eigenvalues [{eig}]")
    v = result.validity
    print(f"validity: eps = {v['eps']:.4g}, beta*Omega^2 = {v['beta_Omega2']:.4g}, "
          f"|y10|max = {v['y10_max']:.4g}: conditions (21) {'hold' if v['conditions_21'] else 'FAIL'}")
    return 0
