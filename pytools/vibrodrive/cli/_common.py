"""What every command of the CLI shares: the one-line error parser, the parameter,
window and run options, number parsing, and the FMU driver from --fmu."""
from __future__ import annotations

import argparse
import math
from dataclasses import asdict

import numpy as np

from ..fmu.driver import FMUDriver
from ..parameters import PAPER, Dimensional, Dimensionless, ParameterError

DIMENSIONAL_OPTIONS = {"M": "--M", "m": "--m", "c": "--c", "b": "--b", "omega": "--omega",
                       "f_plus": "--f-plus", "f_minus": "--f-minus", "g": "--g"}
DIMENSIONLESS_OPTIONS = {"eps": "--eps", "beta": "--beta", "Omega": "--Omega", "k": "--k"}


class UsageError(Exception):
    """Bad command-line input: reported in one line with exit status 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message}")


def option_for(message: str) -> str:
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
    g.add_argument("--phi", type=float, nargs="+", metavar="PHI",
                   help="initial phases of the internal masses, rad, one per module of the FMU's chain "
                        "(default all 0; the paper's chain has three: PHI10 PHI20 PHI30)")
    d = p.add_argument_group("dimensional parameters (instead of the dimensionless ones; SI units)")
    defaults = Dimensional()
    for name, option in DIMENSIONAL_OPTIONS.items():
        d.add_argument(option, dest=f"dim_{name}", type=float,
                       help=f"default {getattr(defaults, name):g}")


def parameters_from(args, n_modules: int = 3) -> Dimensionless | Dimensional:
    """The parameter set the options give, with one phase per module of an
    n_modules chain (the FMU's, or the paper's three for the averaging)."""
    if args.phi is not None and len(args.phi) != n_modules:
        raise UsageError(f"{args.prog}: error: --phi: expected {n_modules} phases (one per module of the "
                         f"chain), got {len(args.phi)}")
    phi = tuple(args.phi) if args.phi is not None else (0.0,) * n_modules
    dim = {name: getattr(args, f"dim_{name}") for name in DIMENSIONAL_OPTIONS
           if getattr(args, f"dim_{name}") is not None}
    nondim = {name: getattr(args, name) for name in DIMENSIONLESS_OPTIONS if getattr(args, name) is not None}
    if dim and nondim:
        raise UsageError(f"{args.prog}: error: {DIMENSIONLESS_OPTIONS[next(iter(nondim))]} cannot be combined "
                         f"with dimensional options like {DIMENSIONAL_OPTIONS[next(iter(dim))]}")
    try:
        if dim:
            return Dimensional(**dim, phi0=phi)
        return Dimensionless(**nondim, phi=phi)
    except ParameterError as e:
        raise UsageError(f"{args.prog}: error: {option_for(str(e))}") from None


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


positive = number(float, above=0)
nonnegative = number(float, at_least=0)
periods_type = number(int, at_least=2)
tolerance_type = number(float, above=0, below=1)


def add_window_options(p: argparse.ArgumentParser) -> None:
    """The averaging window of steady_state (SPEC section 4)."""
    p.add_argument("--t-settle", type=nonnegative, default=1500.0,
                   help="dimensionless settling time before the window (default 1500)")
    p.add_argument("--periods", type=periods_type, default=20, help="excitation periods averaged over (default 20)")


def add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--tolerance", type=tolerance_type, default=None,
                   help="relative tolerance of the FMU's solver (default 1e-8)")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")


def driver_from(args):
    try:
        return FMUDriver(args.fmu)
    except FileNotFoundError as e:
        raise UsageError(f"{args.prog}: error: --fmu: {e}") from None
    except Exception as e:  # not a zip, not an FMU, a binary that does not load, ...
        raise UsageError(f"{args.prog}: error: --fmu: cannot load {args.fmu or 'the FMU'}: {e}") from None


def dimensionless_from(args, n_modules: int = 3) -> Dimensionless:
    params = parameters_from(args, n_modules)
    if isinstance(params, Dimensional):
        try:
            params = params.to_dimensionless()
        except ParameterError as e:
            raise UsageError(f"{args.prog}: error: {option_for(str(e))}") from None
    return params


def parse_linspace(text: str, names) -> tuple:
    """NAME=START:STOP:COUNT -> (NAME, numpy.linspace(START, STOP, COUNT)), both ends
    included; NAME must be one of names.  ValueError with a message otherwise."""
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


def jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (np.ndarray, tuple)):
        return list(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def describe(params) -> dict:
    d = asdict(params)
    for key in ("phi", "phi0"):
        if key in d:
            d[key] = list(d[key])
    return d


