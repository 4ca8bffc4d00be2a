"""The CLI under property-based fuzzing (issue 11): every command, given a malformed,
missing or unknown option, answers with one line naming it and exit status 2 --
never a traceback, never any work.  The options are read from the parser itself,
so a command or option added later is fuzzed too."""
import argparse
import contextlib
import io

from hypothesis import HealthCheck, given, settings, strategies as st

from vibrodrive import cli
from vibrodrive.cli import build_parser

# text that no numeric option may accept: not a number, not finite, empty
BAD_NUMBERS = ["abc", "nan", "inf", "-inf", "1e999", "", "0x", "1,5", "--"]
# for NAME=START:STOP:COUNT and NAME=VALUE specs
BAD_SPECS = ["phi10", "phi10=", "phi10=0:1", "phi10=a:b:3", "phi10=0:1:x", "phi10=0:1:0", "nope=0:1:3",
             "phi10=nan:1:3", "=1", "k=abc", "k=inf"]
# NAME[=LOW:HIGH] of `optimize --free`: "phi10" and "phi10=0:1" are good there
BAD_FREE = ["nope", "phi10=", "phi10=1:0", "phi10=a:b", "phi10=0:1:3", "Omega=0:1", "k=0.5:inf", "=1", "k=abc"]
OWN_POOL = {"--free": BAD_FREE}
SKIP = {"-h", "--help", "--out", "--fmu", "--scheduler"}   # paths and addresses: any text is a name


VALID = {"--out": "/tmp/vibrodrive-fuzz-never-written.parquet",   # required options get a valid value
         "--parameter": "Omega", "--stop": "1.2"}


def _commands():
    """command -> ([(option string, action)] for every option that takes a value, required argv)."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    table, required = {}, {}
    for name, p in sub.choices.items():
        opts, req = [], []
        for a in p._actions:
            if a.required and a.option_strings:
                req += [a.option_strings[-1], VALID[a.option_strings[-1]]]
            if not a.option_strings or a.nargs == 0 or a.option_strings[0] in SKIP:
                continue
            opts.append((a.option_strings[-1], a))
        table[name], required[name] = opts, req
    return table, required


COMMANDS, REQUIRED = _commands()


def _bad_values(action):
    spec = action.type is None or action.type is str
    choices = list(action.choices) if action.choices else None
    pool = BAD_SPECS if spec and not choices else BAD_NUMBERS
    if choices:
        pool = ["not-a-choice", ""]
    pool = OWN_POOL.get(action.option_strings[-1], pool)
    n = action.nargs if isinstance(action.nargs, int) else 1
    return st.lists(st.sampled_from(pool), min_size=n, max_size=n)


@st.composite
def bad_invocation(draw):
    name = draw(st.sampled_from(sorted(COMMANDS)))
    command = [name, *REQUIRED[name]]
    opts = COMMANDS[name]
    kind = draw(st.sampled_from(["malformed", "missing", "unknown"] if opts else ["unknown"]))
    if kind == "unknown":
        return [*command, "--no-such-option", "1"], "--no-such-option"
    option, action = draw(st.sampled_from(opts))
    if kind == "missing":
        return [*command, option], option
    values = draw(_bad_values(action))
    if (action.type is None and not action.choices and all(v in ("",) for v in values)
            and option not in OWN_POOL):
        values = ["phi10"]
    return [*command, option, *values], option


def _run(argv):
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            rc = cli.main(argv)
        except SystemExit as e:    # argparse's own exits (only --help should get here)
            rc = e.code
    return rc, out.getvalue(), err.getvalue()


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bad_invocation())
def test_bad_options_give_one_line_naming_the_option_and_status_2(case):
    argv, option = case
    rc, out, err = _run(argv)
    lines = err.strip().splitlines()
    assert rc == 2, (argv, rc, out, err)
    assert "Traceback" not in err and len(lines) == 1, (argv, err)
    named = option.lstrip("-")
    assert named in lines[0] or option in lines[0], (argv, lines[0])
    assert out == "", (argv, out)   # no work was done, nothing was printed


def test_every_command_is_fuzzed():
    assert {"steady", "simulate", "average", "compare", "sweep", "orbit", "continue"} <= set(COMMANDS)
    assert all(COMMANDS[c] for c in COMMANDS)


def test_help_of_every_command_is_available():
    for command in COMMANDS:
        rc, out, err = _run([command, "--help"])
        assert rc == 0 and "usage:" in out and err == ""
    for command in COMMANDS:
        rc, out, err = _run([command, "-h"])
        assert rc == 0 and "usage:" in out and err == ""


def test_sweep_refuses_non_finite_values_before_any_work(tmp_path):
    """Found by the fuzzing above: `--set k=inf` ran the sweep and exited 0."""
    out = tmp_path / "never.parquet"
    for argv in (["--set", "k=inf"], ["--set", "phi10=nan"], ["--grid", "phi10=0:1:2", "--set", "eps=-inf"]):
        rc, stdout, err = _run(["sweep", "--out", str(out), *argv])
        assert rc == 2 and "must be finite" in err and "--set" in err and stdout == ""
    table = tmp_path / "points.csv"
    table.write_text("phi10,k\n0,0.25\n1,inf\n")
    rc, stdout, err = _run(["sweep", "--out", str(out), "--table", str(table)])
    assert rc == 2 and "--table" in err and "not finite" in err
    assert not out.exists()


def test_free_spec_that_is_valid_is_not_drawn_as_bad():
    """hypothesis once drew `optimize --free phi10` as a malformed option (valid there, so
    the run optimised and exited 0): --free draws from its own pool, each member bad."""
    drawn = repr(_bad_values(dict(COMMANDS["optimize"])["--free"]))
    assert "'nope'" in drawn and "'phi10'" not in drawn and "'phi10=0:1'" not in drawn
    for bad in BAD_FREE:
        rc, out, err = _run(["optimize", "--free", bad])
        assert rc == 2 and "--free" in err and out == "", (bad, rc, err)
