"""Compile and simulate the Modelica package ``VibroDrive`` with rumoca.

rumoca (https://github.com/CogniPilot/rumoca) is a Modelica compiler written in
Rust with a Python API and its own ODE solvers; this module uses version 0.10.2:

* ``rumoca.Session(roots=[<dir holding VibroDrive/>])`` resolves the
  directory-style package, ``Session.load(package.mo, model=...)`` compiles a
  class, ``Session.loads(source, model=...)`` compiles a wrapper class written
  on the fly (used here to apply array and structural modifications).
* ``Model.to_dict("flat")`` is the flattened model as plain dicts (variables
  with unit, description, start/binding expression trees);
  ``Model.to_dict("dae")`` adds each variable's role (state, algebraic,
  discrete_value, parameter, output).
* ``Model.simulate(t=(t0, t1), dt=..., config=SimConfig(...), params=...)``
  integrates with rumoca's solver and returns a ``Result``; its
  ``to_dataframe()`` has one row per output point *plus one row at each located
  event* (state events are located by root finding, ``reinit`` is applied, and
  the rows after an event are a few ulps later in time, not duplicate times).

Limitations of rumoca 0.10.2 that shape this module (each was observed here):

* ``simulate(params=...)`` and ``Model.with_params`` accept only scalar tunable
  parameters: ``phi0`` (an array) is rejected as "not a tunable parameter" and
  ``phi0[3]`` as "unknown parameter", ``N`` is structural.  So parameters are
  applied as modifiers of a generated wrapper model
  ``model Run extends VibroDrive.X(b = 0.1, phi0 = {0, 0, 3.1}); end Run;``,
  which is also how a Modelica user would write it.
* ``Model.with_params`` returns a model that simulates with the new values but
  whose ``parameters[...]`` view still shows the old ones; we never read it.
* ``ParameterInfo.value`` is ``None`` for arrays and for parameters bound to
  other parameters; ``flattened_variables`` evaluates the expression trees itself.
* Relative tolerances below about 1e-12 make ``simulate`` raise
  ``rumoca.SimulationError: accepted-interval ... endpoint sampler state N is ...,
  but the checked point carries ...; the disagreement exceeds ...`` (an internal
  self-check of the dense output whose threshold shrinks with rtol). 1e-12 passes
  on some runs and fails on the 200 s Fig. 17 optimal run; 1e-10 always passed.

What rumoca's solver does with this model (measured against a piecewise-analytic
solution of the equal-phase case, see tests/test_modelica.py): every mode change
is located by root finding to ~1e-14 s, ``reinit(v, 0)`` is applied, a stuck
module has v == 0.0 exactly, several modules switching at one instant are
handled in one event, and the initial mode follows the initial equation. The
explicit solver "rk-like" is both faster and more accurate here than "auto"
(implicit), hence the default: with rtol = 1e-10 the position error is ~1e-9 m.

The package directory is found from ``$VIBRODRIVE_MODELICA_PATH`` (the directory
that contains ``VibroDrive/``), else ``<repo>/modelica`` relative to this file.
"""

from __future__ import annotations

import argparse
import math
import sys
import time as _time
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import rumoca

from . import resources
from .parameters import Dimensional

_PAPER_SI = Dimensional()   # the paper's dimensional case (48)-(51), g = 10

PACKAGE = "VibroDrive"
DEFAULT_MODEL = "VibroDrive.ThreeModuleSystem"
EXAMPLES = ("VibroDrive.Examples.Fig17Uncontrolled", "VibroDrive.Examples.Fig17Optimal")


# ── locating and compiling ──────────────────────────────────────────────────
def modelica_root() -> Path:
    """Directory that contains the ``VibroDrive`` package directory."""
    root = resources.modelica_root()
    if not (root / PACKAGE / "package.mo").is_file():
        raise FileNotFoundError(
            f"{root / PACKAGE / 'package.mo'} not found; set VIBRODRIVE_MODELICA_PATH "
            "to the directory that contains the VibroDrive package"
        )
    return root


@lru_cache(maxsize=4)
def _session(root: str):
    return rumoca.Session(roots=[root])


def _format_value(value: Any) -> str:
    """A Python value as a Modelica literal (numbers, booleans, sequences)."""
    if isinstance(value, _Expr):
        return str(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return _format_value(value.tolist())
    if isinstance(value, (list, tuple)):
        return "{" + ", ".join(_format_value(v) for v in value) + "}"
    raise TypeError(f"cannot write {value!r} as a Modelica value")


def _modifiers(model: str, parameters: Mapping[str, Any]) -> dict[str, Any]:
    """Merge element overrides such as ``phi0[3]`` into whole-array modifiers.

    Modelica cannot modify one element of an array parameter, so ``phi0[3]=3.1``
    becomes ``phi0 = {<default 1>, <default 2>, 3.1}``.
    """
    mods: dict[str, Any] = {}
    elements: dict[str, dict[int, Any]] = {}
    for name, value in parameters.items():
        if name.endswith("]") and "[" in name and "." not in name:
            base, index = name[:-1].split("[", 1)
            elements.setdefault(base, {})[int(index)] = value
        else:
            mods[name] = value
    if elements:
        defaults = flattened_variables(model)
        for base, by_index in elements.items():
            if base in mods:
                current = list(mods[base])
            else:
                size = sum(1 for n in defaults if n.startswith(base + "["))
                if size == 0:
                    raise KeyError(f"{model} has no array parameter {base!r}")
                current = [defaults[f"{base}[{i}]"]["start"] for i in range(1, size + 1)]
            for i, value in by_index.items():
                current[i - 1] = value
            mods[base] = current
    return mods


@lru_cache(maxsize=64)
def _compile(model: str, modifier_text: str, root: str):
    session = _session(root)
    if not modifier_text:
        return session.load(str(Path(root) / PACKAGE / "package.mo"), model=model)
    # A wrapper model carries the modifications (see the module docstring).
    source = f"model VibroDriveRun\n  extends {model}({modifier_text});\nend VibroDriveRun;\n"
    return session.loads(source, model="VibroDriveRun", filename="VibroDriveRun.mo")


def compile_model(model: str = DEFAULT_MODEL, parameters: Mapping[str, Any] | None = None):
    """Compile ``model`` (optionally with parameter modifications) to a ``rumoca.Model``.

    ``parameters`` maps top-level parameter names to values; arrays may be given
    whole (``{"phi0": [0, 0, 3.1]}``) or by element (``{"phi0[3]": 3.1}``), and
    structural parameters such as ``N`` are allowed (give ``phi0`` to match).
    Results are cached per (model, modifications).
    """
    mods = _modifiers(model, parameters or {})
    text = ", ".join(f"{k} = {_format_value(v)}" for k, v in sorted(mods.items()))
    return _compile(model, text, str(modelica_root()))


def flat_dict(model: str = DEFAULT_MODEL, stage: str = "flat") -> dict[str, Any]:
    """rumoca's own dict of the compiled model (``stage`` is "flat" or "dae")."""
    return compile_model(model).to_dict(stage)


# ── the flattened variables ─────────────────────────────────────────────────
_BINARY = {
    "Add": lambda a, b: a + b,
    "Sub": lambda a, b: a - b,
    "Mul": lambda a, b: a * b,
    "Div": lambda a, b: a / b,
    "Exp": lambda a, b: a**b,
    "Pow": lambda a, b: a**b,
}
_BINARY_TEXT = {"Add": "+", "Sub": "-", "Mul": "*", "Div": "/", "Exp": "^", "Pow": "^",
                "And": "and", "Or": "or", "Eq": "==", "Neq": "<>", "Lt": "<", "Le": "<=",
                "Gt": ">", "Ge": ">="}


class _Unresolved(Exception):
    """An expression that is not a constant of the parameters (e.g. uses pre())."""


def _subscript_name(name: str, subscripts: Sequence[Any]) -> str:
    if not subscripts:
        return name
    idx = []
    for s in subscripts:
        if "Index" not in s:
            raise _Unresolved
        idx.append(str(s["Index"]["value"]))
    return f"{name}[{','.join(idx)}]"


def _eval(expr: Any, lookup) -> Any:
    """Evaluate one of rumoca's flat expression trees (the subset bindings use)."""
    if "Literal" in expr:
        (value,) = expr["Literal"]["value"].values()
        return value
    if "VarRef" in expr:
        ref = expr["VarRef"]
        return lookup(_subscript_name(ref["name"]["name"], ref.get("subscripts", [])))
    if "Binary" in expr:
        node = expr["Binary"]
        if node["op"] not in _BINARY:
            raise _Unresolved
        return _BINARY[node["op"]](_eval(node["lhs"], lookup), _eval(node["rhs"], lookup))
    if "Unary" in expr:
        node = expr["Unary"]
        operand = _eval(node.get("rhs", node.get("expr", node.get("arg"))), lookup)
        if node["op"] == "Minus":
            return -operand
        if node["op"] == "Plus":
            return operand
        raise _Unresolved
    if "Array" in expr:
        return [_eval(e, lookup) for e in expr["Array"]["elements"]]
    raise _Unresolved


def _text(expr: Any) -> str:
    """A readable rendering of an expression tree (for the ``binding`` field)."""
    if expr is None:
        return ""
    if "Literal" in expr:
        (value,) = expr["Literal"]["value"].values()
        return _format_value(value)
    if "VarRef" in expr:
        ref = expr["VarRef"]
        try:
            return _subscript_name(ref["name"]["name"], ref.get("subscripts", []))
        except _Unresolved:
            return ref["name"]["name"] + "[...]"
    if "Binary" in expr:
        node = expr["Binary"]
        op = _BINARY_TEXT.get(node["op"], node["op"])
        return f"({_text(node['lhs'])} {op} {_text(node['rhs'])})"
    if "Unary" in expr:
        node = expr["Unary"]
        operand = node.get("rhs", node.get("expr", node.get("arg")))
        return ("-" if node["op"] == "Minus" else node["op"] + " ") + _text(operand)
    if "BuiltinCall" in expr:
        node = expr["BuiltinCall"]
        return f"{node['function'].lower()}({', '.join(_text(a) for a in node['args'])})"
    if "Array" in expr:
        return "{" + ", ".join(_text(e) for e in expr["Array"]["elements"]) + "}"
    return "<" + next(iter(expr)) + ">"


def _element_names(name: str, dims: Sequence[int]) -> list[tuple[str, tuple[int, ...]]]:
    """``eta`` with dims [2] -> [("eta[1]", (0,)), ("eta[2]", (1,))]."""
    out = [(name, ())]
    for size in dims:
        out = [(f"{n}[{i + 1}]" if not idx else f"{n[:-1]},{i + 1}]", idx + (i,))
               for n, idx in out for i in range(size)]
    return out


def _pick(value: Any, idx: tuple[int, ...]) -> Any:
    for i in idx:
        if not isinstance(value, list):  # `each start = ...`: one value for every element
            return value
        value = value[i]
    return value


class _Expr(str):
    """A Modelica expression written into a modifier as it is."""


def _held_inputs(model: str, parameters: Mapping[str, Any]) -> dict[str, Any]:
    """parameters plus a binding for every top-level input they leave open:
    held at its start value, as an FMU holds an input nobody sets (rumoca
    cannot simulate an unbound input). Arrays of inputs are of size N."""
    out = dict(parameters)
    for name, var in flattened_variables(model).items():
        base = name.split("[", 1)[0]
        if var["causality"] != "input" or "." in name or base in out \
                or any(k.startswith(base + "[") for k in out):
            continue
        start = 0.0 if var["start"] is None else float(var["start"])
        out[base] = _Expr(f"fill({start!r}, N)") if "[" in name else start
    return out


@lru_cache(maxsize=16)
def _flattened_variables(model: str, include_protected: bool) -> dict[str, dict[str, Any]]:
    compiled = compile_model(model)
    flat = compiled.to_dict("flat")
    roles = {v["name"]: v["role"] for v in compiled.to_dict("dae")["storage"]["variables"]}
    declared = flat["variables"]
    types = flat["variable_type_names"]
    final = flat.get("variable_final_flags", {})

    # Scalar name -> (declared variable, element index) for every array element.
    scalars: dict[str, tuple[str, tuple[int, ...]]] = {}
    for name, var in declared.items():
        for scalar, idx in _element_names(name, var.get("dims") or []):
            scalars[scalar] = (name, idx)

    cache: dict[str, Any] = {}

    def value_of(scalar: str, stack: tuple[str, ...] = ()) -> Any:
        """Numeric value of a parameter's binding (or any variable's start)."""
        if scalar in cache:
            return cache[scalar]
        if scalar in stack or scalar not in scalars:
            raise _Unresolved
        name, idx = scalars[scalar]
        var = declared[name]
        is_param = var["variability"] != "Empty"
        expr = var.get("binding") if is_param and var.get("binding") is not None else var.get("start")
        if expr is None:
            raise _Unresolved
        result = _pick(_eval(expr, lambda n: value_of(n, stack + (scalar,))), idx)
        cache[scalar] = result
        return result

    result: dict[str, dict[str, Any]] = {}
    for scalar, (name, idx) in scalars.items():
        var = declared[name]
        if var.get("is_protected") and not include_protected:
            continue
        variability_node = var["variability"]
        if isinstance(variability_node, dict):  # {"Parameter": {...}} / {"Constant": ...}
            variability = next(iter(variability_node)).lower()
        else:
            variability = "discrete" if var.get("is_discrete_type") else "continuous"
        causality_node = var["causality"]
        if isinstance(causality_node, dict):  # {"Output": {...}} / {"Input": ...}
            causality = next(iter(causality_node)).lower()
        else:
            causality = "parameter" if variability in ("parameter", "constant") else "local"
        try:
            start = value_of(scalar)
        except (_Unresolved, TypeError, ZeroDivisionError, IndexError):
            start = None
        vtype = types.get(name, "Real")
        if start is not None:
            start = {"Real": float, "Integer": int, "Boolean": bool}.get(vtype, lambda v: v)(start)
        binding = var.get("binding")
        result[scalar] = {
            "type": vtype,
            "unit": var.get("unit"),
            "quantity": var.get("quantity"),
            "description": var.get("description"),
            "start": start,
            "variability": variability,  # parameter | constant | discrete | continuous
            "causality": causality,  # parameter | input | output | local
            "role": roles.get(name),  # rumoca's DAE role: state, algebraic, ...
            "binding": _text(binding) if binding is not None and "Literal" not in binding
                       and "Array" not in binding else None,
            "final": bool(final.get(name, False)),
            "protected": bool(var.get("is_protected")),
        }
    return result


def flattened_variables(model: str = DEFAULT_MODEL, include_protected: bool = False
                        ) -> dict[str, dict[str, Any]]:
    """The flattened scalar variables of ``model``: name -> attributes.

    Names are Modelica's flattened names, arrays expanded element by element
    (``M``, ``phi0[3]``, ``eta[1]``, ``module[2].x``). Each entry has ``type``
    (Real/Integer/Boolean), ``unit``, ``quantity``, ``description``, ``start``
    (a number: a parameter's value with its binding evaluated, e.g.
    ``module[3].phi0`` -> ``phi0[3]``; a variable's start value; None when not
    constant), ``variability``, ``causality``, ``role`` (rumoca's state /
    algebraic / discrete_value / parameter / output), ``binding`` (text of a
    non-literal binding), ``final`` and ``protected``. Protected variables (the
    mode-change conditions) are left out unless ``include_protected``.
    """
    return {k: dict(v) for k, v in _flattened_variables(model, include_protected).items()}


# ── simulation ──────────────────────────────────────────────────────────────
def simulate(
    model: str = DEFAULT_MODEL,
    stop_time: float = 10.0,
    parameters: Mapping[str, Any] | None = None,
    output_interval: float = 0.01,
    *,
    start_time: float = 0.0,
    rtol: float = 1e-10,
    atol: float | None = None,
    solver: str = "rk-like",
    max_wall_seconds: float | None = None,
    include_protected: bool = False,
    events: bool = True,
):
    """Simulate ``model`` with rumoca's own solver; return a pandas DataFrame.

    Columns: ``time`` first, then every flattened variable rumoca records
    (states, algebraics, discrete variables, outputs; no parameters). Rows are
    the output grid plus one row just after each located event. Integer and
    Boolean variables are converted from rumoca's floats. With ``events=False``
    only the rows on the grid ``start_time + k*output_interval`` are kept (for
    comparisons with a fixed-grid result). ``df.attrs`` holds
    ``termination``, rumoca's ``metrics``, the wall time ``wall_seconds`` and
    the ``parameters`` used. ``atol`` defaults to ``rtol * 1e-2``.
    """
    compiled = compile_model(model, _held_inputs(model, parameters or {}))
    config = rumoca.SimConfig(solver=solver, rtol=rtol, atol=rtol * 1e-2 if atol is None else atol,
                              dt=output_interval, max_wall_seconds=max_wall_seconds)
    t0 = _time.perf_counter()
    result = compiled.simulate(t=(start_time, stop_time), dt=output_interval, config=config)
    wall = _time.perf_counter() - t0
    df = result.to_dataframe().reset_index()
    if "time" not in df.columns:  # rumoca names its index "time"; be defensive
        df = df.rename(columns={df.columns[0]: "time"})
    info = flattened_variables(model, include_protected=True)
    drop = []
    for col in df.columns[1:]:
        var = info.get(col)
        if var is None:
            continue
        if var["protected"] and not include_protected:
            drop.append(col)
        elif var["type"] == "Integer":
            df[col] = df[col].round().astype("int64")
        elif var["type"] == "Boolean":
            df[col] = df[col] != 0
    df = df.drop(columns=drop)
    if not events:
        k = (df["time"] - start_time) / output_interval
        df = df[(k - k.round()).abs() < 1e-6]
        df = df[~k[df.index].round().duplicated(keep="first")].reset_index(drop=True)
    df.attrs.update(model=model, termination=result.termination, metrics=dict(result.metrics),
                    wall_seconds=wall, parameters=dict(parameters or {}))
    return df


# ── derived quantities used by the check and the tests ──────────────────────
def length_scale(M=_PAPER_SI.M, m=_PAPER_SI.m, c=_PAPER_SI.c, b=_PAPER_SI.b, omega=_PAPER_SI.omega) -> float:
    """The paper's length unit L, eq. (25) with |sin((phi10 - phi30)/2)| = 1."""
    return Dimensional(M=M, m=m, c=c, b=b, omega=omega).length_scale()


def average_velocity(df, omega: float = _PAPER_SI.omega, settle_fraction: float = 0.5) -> float:
    """Drift of X over a whole number of excitation periods after ``settle_fraction``."""
    t = df["time"].to_numpy()
    x = df["X"].to_numpy()
    period = 2 * math.pi / omega
    t_end = t[-1]
    n = int((t_end - settle_fraction * t_end) // period)
    if n < 1:
        raise ValueError("simulation too short for one excitation period after settling")
    t1 = t_end
    t0 = t1 - n * period
    return float((np.interp(t1, t, x) - np.interp(t0, t, x)) / (t1 - t0))


def energy_residual(df, M=_PAPER_SI.M, m=_PAPER_SI.m, c=_PAPER_SI.c, N=_PAPER_SI.n_modules):
    """W_actuator - W_friction - (change of kinetic + spring energy), per row.

    Kinetic energy counts bodies and internal masses (absolute velocity v + xi_dot).
    """
    kinetic = sum(0.5 * M * df[f"module[{i}].v"] ** 2
                  + 0.5 * m * (df[f"module[{i}].v"] + df[f"module[{i}].xi_dot"]) ** 2
                  for i in range(1, N + 1))
    spring = sum(0.5 * c * df[f"eta[{j}]"] ** 2 for j in range(1, N))
    e = kinetic + spring
    return df["W_actuator"] - df["W_friction"] - (e - e.iloc[0])


# ── make check-modelica ─────────────────────────────────────────────────────
def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vibrodrive.modelica",
                                     description="Compile and simulate the VibroDrive Modelica package with rumoca.")
    parser.add_argument("--check", action="store_true",
                        help="compile ThreeModuleSystem and the Examples, simulate the Examples, print a summary")
    parser.add_argument("--stop-time", type=float, default=200.0,
                        help="simulated seconds for each example (default 200 s = 2000 dimensionless, "
                             "about 1 s of wall time each); from 150 s on V_s is compared with the paper")
    parser.add_argument("--rtol", type=float, default=1e-10)
    parser.add_argument("--solver", default="rk-like", help="rumoca solver: rk-like, auto or bdf")
    args = parser.parse_args(argv)
    if not args.check:
        parser.print_help()
        return 2

    failures = 0
    print(f"rumoca {rumoca.version()}, package {modelica_root() / PACKAGE}")
    for name in (DEFAULT_MODEL, *EXAMPLES):
        try:
            t0 = _time.perf_counter()
            compiled = compile_model(name)
            structure = compiled.structure()
            variables = flattened_variables(name)
            missing = [v for v in variables.values() if not v["description"]]
            if not structure.is_balanced or missing:
                raise RuntimeError(f"balanced={structure.is_balanced}, {len(missing)} variables without description")
            print(f"compiled {name}: {structure.n_states} states, {len(variables)} public scalars, "
                  f"balanced, {_time.perf_counter() - t0:.2f} s")
        except Exception as exc:  # report and carry on so every failure is listed
            failures += 1
            print(f"FAILED to compile {name}: {type(exc).__name__}: {exc}")

    L = length_scale()
    time_unit = _PAPER_SI.time_scale  # seconds per dimensionless time unit
    paper = {EXAMPLES[0]: 0.107, EXAMPLES[1]: 0.45}  # dimensionless V_s, Fang & Xu Fig. 17
    for name in EXAMPLES:
        try:
            df = simulate(name, stop_time=args.stop_time, output_interval=0.01, rtol=args.rtol,
                          solver=args.solver)
            vs = average_velocity(df)
            res = float(energy_residual(df).abs().max())
            switches = [int(df[f"module[{i}].switches"].iloc[-1]) for i in (1, 2, 3)]
            print(f"simulated {name.split('.')[-1]}: t = 0..{args.stop_time:g} s in "
                  f"{df.attrs['wall_seconds']:.2f} s, V_s = {vs:.4f} m/s = {vs * time_unit / L:.4f} "
                  f"dimensionless (paper {paper[name]}), switches {switches}, |energy residual| <= {res:.1e} J")
            if not math.isfinite(vs) or res > 1e-6 * float(df["W_friction"].iloc[-1]):
                raise RuntimeError("non-finite average velocity or energy balance violated")
            vs_star = vs * time_unit / L
            if args.stop_time >= 150 and abs(vs_star - paper[name]) > 0.03 * paper[name]:
                raise RuntimeError(f"V_s = {vs_star:.4f} differs from the paper's {paper[name]} by more than 3 %")
        except Exception as exc:
            failures += 1
            print(f"FAILED to simulate {name}: {type(exc).__name__}: {exc}")
    print("check-modelica:", "OK" if failures == 0 else f"{failures} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
