"""Command-line interface: `vibrodrive steady|simulate|average|compare|sweep|orbit|continue|optimize`.

Every parameter option defaults to the paper's case, so
`vibrodrive steady --k 0.25 --phi 0 0 3.1 --json` is the paper's optimum.
Bad input gives one line naming the option and exit status 2.
"""
from __future__ import annotations

import argparse
import sys

from ..fmu.driver import FMUError
from ..parameters import ParameterError
from . import average, compare, continuation, optimize, orbit, simulate, steady, sweep
from ._common import Parser, UsageError, option_for

COMMANDS = (steady, simulate, average, compare, sweep, orbit, continuation, optimize)


def build_parser() -> Parser:
    parser = Parser(prog="vibrodrive", description=__doc__,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for command in COMMANDS:
        command.add_parser(sub)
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
        print(f"{getattr(args, 'prog', 'vibrodrive')}: error: {option_for(str(e))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vibrodrive: interrupted", file=sys.stderr)
        return 130
    except (FMUError, OSError) as e:  # an FMU failure, a file that cannot be written, ...
        print(f"vibrodrive: error: {e}", file=sys.stderr)
        return 1
