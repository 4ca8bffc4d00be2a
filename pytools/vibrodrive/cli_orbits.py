"""`vibrodrive orbit` and `vibrodrive continue`: periodic orbits by shooting.

    vibrodrive orbit --k 0.75 --phi 2.95 0 3 --json
    vibrodrive continue --k 0.25 --phi 0 0 3.1 --parameter Omega --stop 1.6 --json

`orbit` prints the periodic steady state (V_s, period multiplicity, switching pattern
per module, Floquet multipliers, grazing labels); `continue` follows it while one
parameter (Omega, k, phi1, phi2, phi3) moves to --stop, labelling switching-pattern
changes and multipliers leaving the unit circle.
"""
from __future__ import annotations

import argparse
import json

import numpy as np

from .cli import UsageError, add_parameter_options, number, parameters_from, _describe, _driver
from .parameters import Dimensionless

_periods = number(int, at_least=1)
_positive = number(float, above=0)


def _nondim(args) -> Dimensionless:
    params = parameters_from(args)
    return params if isinstance(params, Dimensionless) else params.to_dimensionless()


def cmd_orbit(args) -> int:
    from .orbits import shoot
    params = _nondim(args)
    orbit = shoot(params, periods=args.periods, fmu=_driver(args))
    d = orbit.to_dict()
    if args.json:
        d["parameters"] = _describe(params)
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


def cmd_continue(args) -> int:
    from .continuation import continue_orbit
    params = _nondim(args)
    try:
        br = continue_orbit(params, args.parameter, args.stop, step=args.step, fmu=_driver(args),
                            periods=args.periods)
    except ValueError as e:
        raise UsageError(f"{args.prog}: error: {e}") from None
    if args.json:
        print(json.dumps(br.to_dict()))
        return 0
    print(br.message)
    print(f"{args.parameter:>10} {'V_s':>12} {'max|mu|':>9} stable switches")
    for v, o in zip(br.values, br.orbits):
        print(f"{v:10.6g} {o.V:12.8g} {np.abs(o.multipliers).max():9.5f} {'yes' if o.stable else 'no ':>6} "
              f"{list(o.switches)}")
    for i, v, kind, detail in br.labels:
        print(f"label at {args.parameter} = {v:.6g}: {kind}: {detail}")
    return 0


def add_parsers(sub) -> None:
    p = sub.add_parser("orbit", help="periodic steady state by shooting, with Floquet multipliers",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--periods", type=_periods, default=1, help="period multiplicity p of the orbit (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--fmu", help="path of the FMU")
    p.set_defaults(func=cmd_orbit)

    p = sub.add_parser("continue", help="follow a periodic orbit as one parameter changes",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--parameter", required=True, choices=("Omega", "k", "phi1", "phi2", "phi3"))
    p.add_argument("--stop", type=float, required=True, help="value of the parameter to continue to")
    p.add_argument("--step", type=_positive, default=0.02, help="initial step (default 0.02)")
    p.add_argument("--periods", type=_periods, default=1, help="period multiplicity p of the orbit (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--fmu", help="path of the FMU")
    p.set_defaults(func=cmd_continue)
