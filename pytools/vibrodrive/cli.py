"""Command-line interface: `vibrodrive steady|simulate|...`.

Every parameter option defaults to the paper's case, so
`vibrodrive steady --k 0.25 --phi 0 0 3.1 --json` is the paper's optimum.
Bad input gives one line naming the option and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from .parameters import PAPER, Dimensional, Dimensionless, ParameterError

DIMENSIONAL_OPTIONS = {"M": "--M", "m": "--m", "c": "--c", "b": "--b", "omega": "--omega",
                       "f_plus": "--f-plus", "f_minus": "--f-minus", "g": "--g"}
DIMENSIONLESS_OPTIONS = {"eps": "--eps", "beta": "--beta", "Omega": "--Omega", "k": "--k"}


class UsageError(Exception):
    """Bad command-line input: reported in one line with exit status 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message}")


def _option_for(message: str) -> str:
    """Rewrite a ParameterError message to name the command-line option."""
    name = message.split(" ", 1)[0]
    base = name.split("[", 1)[0]
    option = {**DIMENSIONAL_OPTIONS, **DIMENSIONLESS_OPTIONS, "phi": "--phi", "phi0": "--phi",
              "t_end/dt": "--t-end/--dt", "t_end": "--t-end", "dt": "--dt", "t_settle": "--t-settle",
              "m*b": "--m*--b"}.get(base)
    return f"{option} {message[len(name):].strip()}" if option else message


def add_parameter_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("dimensionless parameters (defaults: the paper's case)")
    g.add_argument("--eps", type=float, help=f"friction parameter epsilon (default {PAPER.eps:.6g})")
    g.add_argument("--beta", type=float, help=f"excitation parameter beta (default {PAPER.beta:.6g})")
    g.add_argument("--Omega", type=float, help=f"excitation frequency Omega (default {PAPER.Omega:.6g})")
    g.add_argument("--k", type=float, help="friction ratio k = f+/f- (default 0.25)")
    g.add_argument("--phi", type=float, nargs=3, metavar=("PHI10", "PHI20", "PHI30"),
                   help="initial phases of the internal masses, rad (default 0 0 0)")
    d = p.add_argument_group("dimensional parameters (instead of the dimensionless ones; SI units)")
    defaults = Dimensional()
    for name, option in DIMENSIONAL_OPTIONS.items():
        d.add_argument(option, dest=f"dim_{name}", type=float,
                       help=f"default {getattr(defaults, name):g}")


def parameters_from(args) -> Dimensionless | Dimensional:
    dim = {name: getattr(args, f"dim_{name}") for name in DIMENSIONAL_OPTIONS
           if getattr(args, f"dim_{name}") is not None}
    nondim = {name: getattr(args, name) for name in DIMENSIONLESS_OPTIONS if getattr(args, name) is not None}
    if dim and nondim:
        raise UsageError(f"{args.prog}: error: {DIMENSIONLESS_OPTIONS[next(iter(nondim))]} cannot be combined "
                         f"with dimensional options like {DIMENSIONAL_OPTIONS[next(iter(dim))]}")
    try:
        if dim:
            if args.phi is not None:
                dim["phi0"] = tuple(args.phi)
            return Dimensional(**dim)
        if args.phi is not None:
            nondim["phi"] = tuple(args.phi)
        return Dimensionless(**nondim)
    except ParameterError as e:
        raise UsageError(f"{args.prog}: error: {_option_for(str(e))}") from None


def number(kind=float, above=None, at_least=None, below=None):
    """An argparse type: a finite number of `kind` with the given bounds."""
    bounds = " and ".join(f"{op} {v:g}" for op, v in ((">", above), (">=", at_least), ("<", below)) if v is not None)

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid {kind.__name__} value: {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be finite{' and ' + bounds if bounds else ''}, got {text}")
        if not ((above is None or value > above) and (at_least is None or value >= at_least)
                and (below is None or value < below)):
            raise argparse.ArgumentTypeError(f"must be {bounds}, got {text}")
        return value
    return parse


_positive = number(float, above=0)
_nonnegative = number(float, at_least=0)
_periods = number(int, at_least=2)
_tolerance = number(float, above=0, below=1)


def add_window_options(p: argparse.ArgumentParser) -> None:
    """The averaging window of steady_state (SPEC section 4)."""
    p.add_argument("--t-settle", type=_nonnegative, default=1500.0,
                   help="dimensionless settling time before the window (default 1500)")
    p.add_argument("--periods", type=_periods, default=20, help="excitation periods averaged over (default 20)")


def add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--tolerance", type=_tolerance, default=None,
                   help="relative tolerance of the FMU's solver (default 1e-8)")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")


def _driver(args):
    from .fmu import FMUDriver
    try:
        return FMUDriver(args.fmu)
    except FileNotFoundError as e:
        raise UsageError(f"{args.prog}: error: --fmu: {e}") from None
    except Exception as e:  # not a zip, not an FMU, a binary that does not load, ...
        raise UsageError(f"{args.prog}: error: --fmu: cannot load {args.fmu or 'the FMU'}: {e}") from None


def cmd_steady(args) -> int:
    from .simulation import DEFAULT_TOLERANCE, steady_state
    params = parameters_from(args)
    fmu = _driver(args)
    result = steady_state(params, t_settle=args.t_settle, periods=args.periods,
                          tolerance=args.tolerance or DEFAULT_TOLERANCE, fmu=fmu)
    d = result.to_dict()
    if args.json:
        d["parameters"] = _describe(params)
        print(json.dumps(d))
    else:
        print(f"V_s = {result.V:.6g} (dimensionless)" + (f" = {result.V_mps:.6g} m/s" if result.V_mps else ""))
        print("stuck fraction: " + ", ".join(f"module {i + 1}: {s:.4f}" for i, s in enumerate(result.stuck_fraction)))
        print(f"mode switches in the window: {result.switches} {list(result.switches_per_module)}")
        print(f"window: t = {result.t0:.6g} .. {result.t1:.6g}; converged: {'yes' if result.converged else 'NO'}")
    return 0


def cmd_simulate(args) -> int:
    from .simulation import DEFAULT_TOLERANCE, simulate
    params = parameters_from(args)
    fmu = _driver(args)
    frame = simulate(params, t_end=args.t_end, dt=args.dt, tolerance=args.tolerance or DEFAULT_TOLERANCE, fmu=fmu)
    if args.out == "-":
        frame.to_csv(sys.stdout, index=False)
    else:
        frame.to_csv(args.out, index=False)
        print(f"wrote {len(frame)} rows to {args.out}", file=sys.stderr)
    return 0


def _dimensionless(args) -> Dimensionless:
    params = parameters_from(args)
    if isinstance(params, Dimensional):
        try:
            params = params.to_dimensionless()
        except ParameterError as e:
            raise UsageError(f"{args.prog}: error: {_option_for(str(e))}") from None
    return params


def cmd_average(args) -> int:
    from .averaging import solve
    p = _dimensionless(args)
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


def parse_linspace(text: str, names) -> tuple:
    """NAME=START:STOP:COUNT -> (NAME, numpy.linspace(START, STOP, COUNT)), both ends
    included; NAME must be one of names.  ValueError with a message otherwise."""
    import numpy as np
    name, sep, spec = text.partition("=")
    fields = spec.split(":")
    if not sep or not name.strip() or len(fields) != 3:
        raise ValueError(f"expected NAME=START:STOP:COUNT, got {text!r}")
    name = name.strip()
    if name not in names:
        raise ValueError(f"unknown parameter {name!r} (choose from {', '.join(names)})")
    try:
        start, stop = float(fields[0]), float(fields[1])
    except ValueError:
        raise ValueError(f"START and STOP must be numbers, got {text!r}") from None
    try:
        count = int(fields[2])
    except ValueError:
        raise ValueError(f"COUNT must be an integer, got {fields[2]!r} in {text!r}") from None
    if count < 1:
        raise ValueError(f"COUNT must be >= 1, got {count} in {text!r}")
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise ValueError(f"START and STOP must be finite, got {text!r}")
    return name, np.linspace(start, stop, count)


def _line_spec(text: str):
    from .compare import LINE_NAMES
    try:
        return parse_linspace(text, LINE_NAMES)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def cmd_compare(args) -> int:
    import math

    from .compare import compare_line, compare_point, format_table
    p = _dimensionless(args)
    fmu = _driver(args)
    if args.line:
        name, values = args.line
        from tqdm import tqdm
        with tqdm(total=len(values), desc="compare", unit="pt",
                  disable=args.quiet or not sys.stderr.isatty()) as bar:
            frame = compare_line(p, name, values, t_settle=args.t_settle, periods=args.periods, fmu=fmu,
                                 cm_oscillation=args.cm_oscillation, progress=bar.update)
        if args.json:
            rows = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
                    for r in frame.to_dict(orient="records")]
            print(json.dumps({"line": name, "points": rows}, default=_jsonable, allow_nan=False))
        else:
            print(format_table(frame))
        return 0
    d = compare_point(p, t_settle=args.t_settle, periods=args.periods, fmu=fmu, cm_oscillation=args.cm_oscillation)
    print(json.dumps(d, default=_jsonable, allow_nan=False) if args.json else format_table(d))
    return 0


def _jsonable(value):
    import numpy as np
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (np.ndarray, tuple)):
        return list(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _describe(params) -> dict:
    from dataclasses import asdict
    d = asdict(params)
    for key in ("phi", "phi0"):
        if key in d:
            d[key] = list(d[key])
    return d


def build_parser() -> Parser:
    parser = Parser(prog="vibrodrive", description=__doc__,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True

    p = sub.add_parser("steady", help="average steady-state velocity V_s of one point (FMU)",
                       description="Simulate with the FMU, settle, and average X over whole periods (SPEC section 4).")
    add_parameter_options(p)
    add_window_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_run_options(p)
    p.set_defaults(func=cmd_steady)

    p = sub.add_parser("simulate", help="time history of one run as CSV (FMU)",
                       description="Simulate with the FMU and write positions, velocities, modes and forces as CSV.")
    add_parameter_options(p)
    p.add_argument("--t-end", type=_positive, default=200.0,
                   help="end time (dimensionless, or s with dimensional parameters; default 200)")
    p.add_argument("--dt", type=_positive, default=0.05, help="sampling interval (default 0.05)")
    p.add_argument("--out", default="-", help="CSV file to write (default: standard output)")
    add_run_options(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("average", help="steady state predicted by the averaging method (Sect. 3)",
                       description="All solutions (a, theta, V) of the averaged equations, their stability, "
                                   "and the validity conditions (21) of the approximation.")
    add_parameter_options(p)
    p.add_argument("--cm-oscillation", action="store_true",
                   help="include the forced ripple of the centre-of-mass velocity in the ansatz (not in the paper)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_average)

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
    p.set_defaults(func=cmd_compare)

    from . import cli_optimize, cli_sweep
    cli_sweep.add_parser(sub)
    cli_optimize.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = None
    try:
        args = parser.parse_args(argv)
        args.prog = f"vibrodrive {args.command}"
        return args.func(args)
    except UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except ParameterError as e:  # a value only the model itself can judge (e.g. omega at resonance)
        print(f"{getattr(args, 'prog', 'vibrodrive')}: error: {_option_for(str(e))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vibrodrive: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # an FMU failure, a file that cannot be written, ...
        from .fmu import FMUError
        if isinstance(e, (FMUError, OSError)):
            print(f"vibrodrive: error: {e}", file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":
    sys.exit(main())
