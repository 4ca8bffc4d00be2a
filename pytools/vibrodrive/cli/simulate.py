"""`vibrodrive simulate`: the time history of one run as CSV (FMU)."""
from __future__ import annotations

import sys

from ..fmu.simulation import DEFAULT_TOLERANCE, simulate
from ._common import add_parameter_options, add_run_options, driver_from, parameters_from, positive


def add_parser(sub):
    p = sub.add_parser("simulate", help="time history of one run as CSV (FMU)",
                       description="Simulate with the FMU and write positions, velocities, modes and forces as CSV.")
    add_parameter_options(p)
    p.add_argument("--t-end", type=positive, default=200.0,
                   help="end time (dimensionless, or s with dimensional parameters; default 200)")
    p.add_argument("--dt", type=positive, default=0.05, help="sampling interval (default 0.05)")
    p.add_argument("--out", default="-", help="CSV file to write (default: standard output)")
    add_run_options(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    fmu = driver_from(args)
    params = parameters_from(args, fmu.n_modules)
    frame = simulate(params, t_end=args.t_end, dt=args.dt, tolerance=args.tolerance or DEFAULT_TOLERANCE, fmu=fmu)
    if args.out == "-":
        frame.to_csv(sys.stdout, index=False)
    else:
        frame.to_csv(args.out, index=False)
        print(f"wrote {len(frame)} rows to {args.out}", file=sys.stderr)
    return 0
