"""`vibrodrive compare`: the averaging prediction beside the FMU's V_s, with the
stick-slip mechanism, at a point or along a one-parameter line."""
from __future__ import annotations

import argparse
import json
import math
import sys

from tqdm import tqdm

from ..analysis.compare import LINE_NAMES, compare_line, compare_point, format_table
from ._common import (add_parameter_options, add_run_options, add_window_options, dimensionless_from, driver_from,
                      jsonable, parse_linspace)


def _line_spec(text: str):
    try:
        return parse_linspace(text, LINE_NAMES)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def add_parser(sub):
    p = sub.add_parser("compare", help="averaging prediction beside the FMU's V_s, with stick-slip mechanism",
                       description="For a point, or a one-parameter line, the averaging V_s beside the simulated one, "
                                   "the relative error, stuck fractions and the mechanism (SPEC section 6) that "
                                   "explains a discrepancy.")
    add_parameter_options(p)
    p.add_argument("--line", type=_line_spec, metavar="NAME=START:STOP:COUNT",
                   help="a one-parameter line instead of a point (NAME: phi10, phi20, phi30, k, Omega, eps, beta)")
    add_window_options(p)
    p.add_argument("--cm-oscillation", action="store_true",
                   help="include the forced ripple of the centre-of-mass velocity in the averaging ansatz")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    fmu = driver_from(args)
    p = dimensionless_from(args, fmu.n_modules)
    if args.line:
        name, values = args.line
        with tqdm(total=len(values), desc="compare", unit="pt",
                  disable=args.quiet or not sys.stderr.isatty()) as bar:
            frame = compare_line(p, name, values, t_settle=args.t_settle, periods=args.periods, fmu=fmu,
                                 cm_oscillation=args.cm_oscillation, progress=bar.update)
        if args.json:
            rows = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
                    for r in frame.to_dict(orient="records")]
            print(json.dumps({"line": name, "points": rows}, default=jsonable, allow_nan=False))
        else:
            print(format_table(frame))
        return 0
    d = compare_point(p, t_settle=args.t_settle, periods=args.periods, fmu=fmu, cm_oscillation=args.cm_oscillation)
    print(json.dumps(d, default=jsonable, allow_nan=False) if args.json else format_table(d))
    return 0
