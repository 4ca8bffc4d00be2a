"""`vibrodrive steady`: the average steady-state velocity V_s of one point (FMU)."""
from __future__ import annotations

import json

from ..dynamics import METHODS, steady_state
from ..fmu.simulation import DEFAULT_TOLERANCE
from ._common import add_parameter_options, add_run_options, add_window_options, describe, driver_from, parameters_from


def add_parser(sub):
    p = sub.add_parser("steady", help="average steady-state velocity V_s of one point (FMU)",
                       description="Simulate with the FMU, settle, and average X over whole periods (SPEC section 4).")
    add_parameter_options(p)
    add_window_options(p)
    p.add_argument("--method", choices=METHODS, default="settling",
                   help="settling: settle from rest and average whole periods (default); shooting: the periodic "
                        "orbit by Newton on the stroboscopic map, falling back to settling if Newton fails")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_run_options(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    fmu = driver_from(args)
    params = parameters_from(args, fmu.n_modules)
    # shooting: with the orbit's switching pattern (the exact flow, computed for this point only)
    extra = {"detail": True} if args.method == "shooting" else {}
    result = steady_state(params, t_settle=args.t_settle, periods=args.periods,
                          tolerance=args.tolerance or DEFAULT_TOLERANCE, fmu=fmu, method=args.method, **extra)
    d = result.to_dict()
    if args.json:
        d["parameters"] = describe(params)
        print(json.dumps(d))
    else:
        print(f"V_s = {result.V:.6g} (dimensionless)" + (f" = {result.V_mps:.6g} m/s" if result.V_mps else ""))
        print("stuck fraction: " + ", ".join(f"module {i + 1}: {s:.4f}" for i, s in enumerate(result.stuck_fraction)))
        print(f"mode switches in the window: {result.switches} {list(result.switches_per_module)}")
        print(f"window: t = {result.t0:.6g} .. {result.t1:.6g}; converged: {'yes' if result.converged else 'NO'}")
        if result.orbit:
            mult = result.orbit["max_abs_multiplier"]
            print(f"method: shooting; {result.message}; max |Floquet multiplier| = {mult:.6g}")
            print("switching pattern per module: " + " | ".join(result.orbit["pattern"]))
        elif result.message:
            print(f"method: settling; {result.message}")
    return 0
