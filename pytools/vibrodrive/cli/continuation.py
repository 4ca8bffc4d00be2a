"""`vibrodrive continue`: follow a periodic orbit while one parameter moves.

    vibrodrive continue --k 0.25 --phi 0 0 3.1 --parameter Omega --stop 1.6 --json

--method arclength (default): pseudo-arclength continuation (tangent predictor, Newton
corrector on the bordered system, step control in the arclength).  It turns round folds
(limit points) and labels them; the parameter stays within --bounds (default: from its
start value to --stop), so a branch that folds back ends at the start value.
--method natural: natural-parameter continuation, the parameter stepped from its start to
--stop; it cannot pass a fold (the branch ends there).
Both label changes of the switching pattern (sliding bifurcations), Floquet multipliers
leaving the unit circle (fold, branch point, flip, Neimark-Sacker) and grazing.
"""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..dynamics import arclength, continue_orbit
from ..dynamics.continuation import parameter_value
from ._common import UsageError, add_parameter_options, describe, dimensionless_from, driver_from, number

_periods = number(int, at_least=1)
_positive = number(float, above=0)
_finite = number(float)   # found by tests/test_cli_fuzz.py: --stop nan ran a one-point "continuation"
_steps = number(int, at_least=2)

METHODS = ("arclength", "natural")


def cmd_continue(args) -> int:
    fmu = driver_from(args)
    params = dimensionless_from(args, fmu.n_modules)
    try:
        if args.method == "natural":
            br = continue_orbit(params, args.parameter, args.stop, step=args.step, fmu=fmu,
                                periods=args.periods)
        else:
            start = parameter_value(params, args.parameter)
            bounds = tuple(args.bounds) if args.bounds else (min(start, args.stop), max(start, args.stop))
            br = arclength(params, args.parameter, bounds, ds=args.step, direction=np.sign(args.stop - start) or 1.0,
                           fmu=fmu, periods=args.periods, max_steps=args.max_steps,
                           parameter_scale=args.parameter_scale)
    except ValueError as e:
        raise UsageError(f"{args.prog}: error: {e}") from None
    if args.json:
        print(json.dumps(br.to_dict()))
        return 0
    print(f"{br.method}: {br.message}")
    print(f"{args.parameter:>10} {'V_s':>12} {'max|mu|':>9} stable switches")
    for v, o in zip(br.values, br.orbits):
        print(f"{v:10.6g} {o.V:12.8g} {np.abs(o.multipliers).max():9.5f} {'yes' if o.stable else 'no ':>6} "
              f"{list(o.switches)}")
    for i, v, kind, detail in br.labels:
        print(f"label at {args.parameter} = {v:.6g}: {kind}: {detail}")
    return 0


def add_parser(sub):
    p = sub.add_parser("continue", help="follow a periodic orbit as one parameter changes",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--parameter", required=True, choices=("Omega", "k", "phi1", "phi2", "phi3"))
    p.add_argument("--stop", type=_finite, required=True,
                   help="value of the parameter to continue towards (arclength: sets the direction and, "
                        "without --bounds, one bound)")
    p.add_argument("--method", choices=METHODS, default="arclength",
                   help="arclength (default): pseudo-arclength, turns round folds; natural: steps the "
                        "parameter itself, ends at a fold")
    p.add_argument("--bounds", type=_finite, nargs=2, metavar=("LOWER", "UPPER"),
                   help="arclength: the interval the parameter must stay in (default: start to --stop)")
    p.add_argument("--max-steps", type=_steps, default=400,
                   help="arclength: at most this many points (default 400)")
    p.add_argument("--parameter-scale", type=_positive, default=1.0,
                   help="arclength: a change of the parameter by this much weighs like a unit change of "
                        "the state in the arclength (default 1; smaller keeps the steps in the parameter short)")
    p.add_argument("--step", type=_positive, default=0.02,
                   help="initial step (default 0.02): in the parameter (natural) or in the arclength "
                        "|dz|^2 + (dlam / parameter-scale)^2 (arclength)")
    p.add_argument("--periods", type=_periods, default=1, help="period multiplicity p of the orbit (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")
    p.set_defaults(func=cmd_continue)
    return p
