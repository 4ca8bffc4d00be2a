"""`vibrodrive continue`: follow a periodic orbit while one parameter moves.

    vibrodrive continue --k 0.25 --phi 0 0 3.1 --parameter Omega --stop 1.6 --json

Natural-parameter continuation with a predictor-corrector and step control; switching-
pattern changes (sliding bifurcations), multipliers leaving the unit circle (fold,
flip, Neimark-Sacker) and grazing are labelled.
"""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..dynamics import continue_orbit
from ._common import UsageError, add_parameter_options, describe, dimensionless_from, driver_from, number

_periods = number(int, at_least=1)
_positive = number(float, above=0)
_finite = number(float)   # found by tests/test_cli_fuzz.py: --stop nan ran a one-point "continuation"


def cmd_continue(args) -> int:
    fmu = driver_from(args)
    params = dimensionless_from(args, fmu.n_modules)
    try:
        br = continue_orbit(params, args.parameter, args.stop, step=args.step, fmu=fmu,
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



def add_parser(sub):
    p = sub.add_parser("continue", help="follow a periodic orbit as one parameter changes",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--parameter", required=True, choices=("Omega", "k", "phi1", "phi2", "phi3"))
    p.add_argument("--stop", type=_finite, required=True, help="value of the parameter to continue to")
    p.add_argument("--step", type=_positive, default=0.02, help="initial step (default 0.02)")
    p.add_argument("--periods", type=_periods, default=1, help="period multiplicity p of the orbit (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")
    p.set_defaults(func=cmd_continue)
    return p
