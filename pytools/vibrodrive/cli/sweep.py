"""`vibrodrive sweep`: V_s (FMU) and the averaging prediction over a grid or a table.

    vibrodrive sweep --set k=0.25 --set phi20=0 --set phi30=3 \\
        --grid phi10=0:6.2832:128 --out results/sweeps/fig2a.parquet

--grid NAME=START:STOP:COUNT is numpy.linspace (both ends included); several
--grid options make a product grid, the first varying slowest.  --table CSV gives
the points explicitly instead (one column per parameter).  Parameters given
nowhere take the paper's defaults.  Restarting a killed sweep with the same --out
computes only the missing points (of the same --method: rows of the other are
recomputed, never mixed).  Points that fail are reported in the `error` column and
counted in the summary; they do not change the exit status.

--method shooting takes each point's stable periodic orbit when the run from rest is
seen to approach it, and settles the point otherwise; columns `method` and `fallback`
say which method gave each V and why shooting was not used.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
import pandas as pd

from ..fmu.driver import fmu_chain_length
from ..sweep import METHODS, PARAMETERS, SweepError, complete, grid, parameters, run_sweep
from ._common import Parser, UsageError, number, parse_linspace

_workers_type = number(int, at_least=1)

PROG = "vibrodrive sweep"


def _fail(message: str):
    raise UsageError(f"{PROG}: error: {message}")


def _name(option: str, name: str, names=PARAMETERS) -> str:
    if name not in names:
        _fail(f"{option}: unknown parameter {name!r} (choose from {', '.join(names)})")
    return name


def _number(option: str, text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        _fail(f"{option}: {what} is not a number: {text!r}")
    if not math.isfinite(value):   # found by tests/test_cli_fuzz.py: k=inf ran the sweep
        _fail(f"{option}: {what} must be finite, got {text!r}")
    return value


def parse_set(text: str, names=PARAMETERS) -> tuple[str, float]:
    """NAME=VALUE -> (name, value); NAME one of names (the sweep's parameters)."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        _fail(f"--set: expected NAME=VALUE, got {text!r}")
    return _name("--set", name.strip(), names), _number("--set", value.strip(), f"value of {name.strip()}")


def parse_grid(text: str, names=PARAMETERS) -> tuple[str, np.ndarray]:
    """NAME=START:STOP:COUNT -> (name, numpy.linspace(START, STOP, COUNT))."""
    try:
        return parse_linspace(text, names)
    except ValueError as e:
        _fail(f"--grid: {e}")


def table_from(args, n_modules: int = 3):
    """The sweep's points from --set, --grid and --table, for an n-module chain."""
    names = parameters(n_modules)
    fixed, axes = {}, {}
    for text in args.set or []:
        name, value = parse_set(text, names)
        if name in fixed:
            _fail(f"--set: {name} given twice")
        fixed[name] = value
    for text in args.grid or []:
        name, values = parse_grid(text, names)
        if name in axes or name in fixed:
            _fail(f"--grid: {name} given twice (or also in --set)")
        axes[name] = values
    if args.table is None:
        return grid(fixed, axes, n_modules)
    if axes:
        _fail("--grid cannot be combined with --table")
    try:
        table = pd.read_csv(args.table)
    except (OSError, ValueError) as e:
        _fail(f"--table: cannot read {args.table}: {e}")
    for column in table.columns:
        _name("--table", column, names)
        values = pd.to_numeric(table[column], errors="coerce")
        if not np.isfinite(values).all():
            _fail(f"--table: column {column} of {args.table} holds values that are not finite numbers")
        if column in fixed:
            _fail(f"--set: {column} is also a column of --table")
    for name, value in fixed.items():
        table[name] = value
    try:
        return complete(table, n_modules)
    except ValueError as e:
        _fail(f"--table: {e}")


def run(args) -> int:
    if args.serial and (args.scheduler or args.workers):
        _fail("--serial cannot be combined with --scheduler or --workers")
    if args.scheduler and args.workers:
        _fail("--workers cannot be combined with --scheduler (the cluster has its own workers)")
    try:
        n_modules = fmu_chain_length(args.fmu)
    except FileNotFoundError as e:
        _fail(f"--fmu: {e}")
    except Exception as e:  # not a zip, not an FMU, no N in its modelDescription, ...
        _fail(f"--fmu: cannot read {args.fmu or 'the FMU'}: {e}")
    table = table_from(args, n_modules)
    executor = "serial" if args.serial else "dask" if args.scheduler else "processes"
    try:
        result = run_sweep(table, out=args.out, executor=executor, workers=args.workers,
                           scheduler=args.scheduler, quiet=args.quiet, fmu_path=args.fmu,
                           chunk_size=args.chunk_size, method=args.method)
    except FileNotFoundError as e:
        _fail(f"--fmu: {e}")
    except SweepError as e:   # output not writable, or another sweep is writing it
        _fail(f"--out: {e}")
    failed = result["error"].notna()
    lost = result.attrs.get("lost", 0)
    where = (f"{lost} lost with their worker, finished parts kept beside {args.out}: run again to retry them"
             if lost else f"wrote {args.out}")
    fell_back = f", {int(result['fallback'].notna().sum())} settled instead" if args.method == "shooting" else ""
    print(f"{len(result)} points ({result.attrs['computed']} computed, {result.attrs['reused']} reused "
          f"from earlier runs), {int(failed.sum())} failed{fell_back}; {where}")
    if failed.any():
        print(f"first failure: {result.loc[failed.idxmax(), 'error']}", file=sys.stderr)
    return 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("sweep", help="V_s and the averaging prediction over a parameter grid (Parquet)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="fix a parameter (phi10 .. phiN0 for the FMU's N modules, k Omega eps beta t_settle "
                        "periods); repeatable")
    p.add_argument("--grid", action="append", metavar="NAME=START:STOP:COUNT",
                   help="sweep a parameter over numpy.linspace(START, STOP, COUNT); repeatable (product)")
    p.add_argument("--table", metavar="CSV", help="explicit points: a CSV file with one column per parameter")
    p.add_argument("--method", choices=METHODS, default="settling",
                   help="settling: from rest for t_settle, then `periods` periods (default); shooting: the "
                        "stable periodic orbit where the run from rest is seen to approach it, else settling")
    p.add_argument("--out", required=True, help="Parquet file to write (parts are kept beside it while running)")
    p.add_argument("--workers", type=_workers_type, help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDR", help="run on a Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--serial", action="store_true", help="run in this process")
    p.add_argument("--chunk-size", type=_workers_type, help="points per task (default: about 8 tasks per worker)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--fmu", help="path of the FMU (default: $VIBRODRIVE_FMU or build/VibroDrive_ThreeModuleSystem.fmu)")
    p.set_defaults(func=run)
    return p


def build_parser() -> Parser:
    """A stand-alone `vibrodrive` parser with only this command (for tests and `python -m`)."""
    parser = Parser(prog="vibrodrive")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    add_parser(sub)
    return parser


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        args.prog = f"vibrodrive {args.command}"
        return args.func(args)
    except UsageError as e:
        print(str(e), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
