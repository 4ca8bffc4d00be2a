"""`vibrodrive optimize`: maximise V_s (FMU) over freed parameters under design constraints.

    vibrodrive optimize --k 0.25 --free phi10,phi30 --json
    vibrodrive optimize --k 0.25 --free phi10,phi30 --free Omega=0.9:1.3 --max-stretch 0.8 \\
        --max-drive-force 0.16 --out results/design/opt.json --workers 2

--free NAME[=LOW:HIGH][,NAME...]: phases phi10 phi20 phi30 (default 0:2pi), Omega (default
0.9:1.3), k = f+/f- (default 0.05:0.95); the others keep the values of the parameter
options (the paper's case by default).  --max-stretch bounds max|eta_i| over the steady
window, --max-drive-force the drive amplitude eps beta Omega^2 (= m b omega^2 in the units
of eqs. (10)-(13)).  With --out, every evaluation is cached in OUT.evaluations.jsonl as it
is done, and a rerun with the same options reuses them.  --json prints one object: V,
params (every parameter of the optimum, phases as phi), constraints (values and bounds),
evaluations (simulations the search used), and more.
"""
from __future__ import annotations

import argparse
import json
import sys

from tqdm import tqdm

from ..design.optimize import Constraints, Evaluator, optimize, parse_free
from ..parameters import Dimensional, ParameterError
from ._common import UsageError, add_parameter_options, number, parameters_from

PROG = "vibrodrive optimize"
_positive = number(float, above=0)
_count = number(int, at_least=1)
_nonneg_int = number(int, at_least=0)


def _fail(message: str):
    raise UsageError(f"{PROG}: error: {message}")


def cmd_optimize(args) -> int:
    params = parameters_from(args)
    if isinstance(params, Dimensional):
        try:
            params = params.to_dimensionless()
        except ParameterError as e:
            _fail(str(e))
    free = []
    for text in args.free or []:
        try:
            free += parse_free(text)
        except ValueError as e:
            _fail(f"--free: {e}")
    if not free:
        _fail("--free: free at least one parameter (e.g. --free phi10,phi30)")
    names = [n for n, _, _ in free]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        _fail(f"--free: {', '.join(dup)} given twice")
    if args.max_drive_force is not None and "Omega" not in names:
        print(f"{PROG}: note: Omega is fixed, so --max-drive-force only checks the given point", file=sys.stderr)
    constraints = Constraints(args.max_stretch, args.max_drive_force)
    cache = f"{args.out}.evaluations.jsonl" if args.out else None
    budget = (args.maxiter + 1) * args.popsize * len(free) + args.polish + 1
    with tqdm(total=budget, desc="optimize", unit="sim", file=sys.stderr,
              disable=args.quiet or not sys.stderr.isatty()) as bar:
        try:
            evaluator = Evaluator(cache=cache, workers=args.workers, fmu_path=args.fmu, t_settle=args.t_settle,
                                  periods=args.periods, samples_per_period=args.samples_per_period, progress=bar)
        except FileNotFoundError as e:
            _fail(f"--fmu: {e}")
        with evaluator:
            result = optimize(params, free, constraints, evaluator=evaluator, seed=args.seed, popsize=args.popsize,
                              maxiter=args.maxiter, polish_evaluations=args.polish)
    d = result.to_dict()
    if args.out:
        with open(args.out, "w") as f:
            json.dump(d, f, indent=1)
    if args.json:
        print(json.dumps(d))
        return 0
    p = result.params
    print(f"V_s = {result.V:.6g} at phi = ({', '.join(f'{x:.4f}' for x in p.phi)}), Omega = {p.Omega:.6g}, "
          f"k = {p.k:.6g}{'' if result.feasible else '  (NO feasible point found)'}")
    c = result.constraints
    print(f"max stretch {c['max_stretch']['value']:.4g} (bound {c['max_stretch']['bound']}), "
          f"drive force {c['drive_force']['value']:.4g} (bound {c['drive_force']['bound']}), "
          f"converged: {'yes' if c['converged'] else 'NO'}")
    print(f"{result.evaluations} simulations ({result.computed} computed, {result.reused} reused)"
          + (f"; wrote {args.out}" if args.out else ""))
    return 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("optimize", help="maximise V_s over freed parameters under stretch/force bounds (FMU)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parameter_options(p)
    p.add_argument("--free", action="append", metavar="NAME[=LOW:HIGH],...",
                   help="parameters to optimise: phi10 phi20 phi30 Omega k; repeatable")
    p.add_argument("--max-stretch", type=_positive, help="bound on max|eta_i| over the steady window")
    p.add_argument("--max-drive-force", type=_positive, help="bound on eps beta Omega^2 (drive force amplitude)")
    p.add_argument("--t-settle", type=number(float, at_least=0), default=1500.0,
                   help="settling time before the window (default 1500)")
    p.add_argument("--periods", type=number(int, at_least=2), default=20, help="window length in periods (default 20)")
    p.add_argument("--samples-per-period", type=_count, default=32,
                   help="samples of eta per period for the stretch (default 32)")
    p.add_argument("--seed", type=int, default=1, help="seed of differential evolution (default 1)")
    p.add_argument("--popsize", type=_count, default=12, help="population per free parameter (default 12)")
    p.add_argument("--maxiter", type=_nonneg_int, default=30, help="generations (default 30)")
    p.add_argument("--polish", type=_nonneg_int, default=60,
                   help="simulations of the Nelder-Mead polish (default 60; 0: none)")
    p.add_argument("--workers", type=_count, default=1, help="local worker processes (default 1)")
    p.add_argument("--out", help="write the result as JSON here; evaluations cached in OUT.evaluations.jsonl")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")
    p.set_defaults(func=cmd_optimize)
    return p
