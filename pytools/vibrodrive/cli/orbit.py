"""`vibrodrive orbit`: the periodic steady state by shooting (SPEC section 9).

    vibrodrive orbit --k 0.75 --phi 2.95 0 3 --json

V_s over the orbit, its period multiplicity, the switching pattern per module, the
Floquet multipliers (a module stuck at the sampling instant gives a zero one) and
grazing labels.  Exit status 1 if Newton did not converge.
"""
from __future__ import annotations

import argparse
import json

from ..dynamics import shoot
from ._common import add_parameter_options, describe, dimensionless_from, driver_from, number

_periods = number(int, at_least=1)


def cmd_orbit(args) -> int:
    fmu = driver_from(args)
    params = dimensionless_from(args, fmu.n_modules)
    orbit = shoot(params, periods=args.periods, fmu=fmu)
    d = orbit.to_dict()
    if args.json:
        d["parameters"] = describe(params)
        print(json.dumps(d))
        return 0 if orbit.converged else 1
    print(f"V_s = {orbit.V:.9g} over a periodic orbit of period {orbit.periods}T "
          f"({'converged' if orbit.converged else 'NOT converged'}, residual {orbit.residual:.1e}, "
          f"start {orbit.start}, {orbit.evaluations} FMU runs)")
    print("modes at t = 0: " + " ".join(f"{m:+d}" for m in orbit.modes)
          + (f"; stuck at sampling: modules {list(orbit.stuck_at_sampling)} (zero multipliers)"
             if orbit.stuck_at_sampling else ""))
    for i, pat in enumerate(orbit.pattern):
        print(f"module {i + 1}: {pat}   (stuck {orbit.stuck_fraction[i]:.4f} of the orbit)")
    print("Floquet multipliers: " + ", ".join(f"{m.real:.6g}{m.imag:+.6g}j" for m in orbit.multipliers))
    print(f"stable: {'yes' if orbit.stable else 'no'}" + (f"; grazing: {orbit.grazing}" if orbit.grazing else ""))
    return 0 if orbit.converged else 1



def add_parser(sub):
    p = sub.add_parser("orbit", help="periodic steady state by shooting, with Floquet multipliers",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--periods", type=_periods, default=1, help="period multiplicity p of the orbit (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")
    p.set_defaults(func=cmd_orbit)
    return p

