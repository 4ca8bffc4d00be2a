"""Tests of the Modelica package VibroDrive, compiled and simulated with rumoca.

The physics checks use cases with a known answer:

* equal phases: the three modules move as one body, so the springs stay exactly
  unstretched and every module follows the single-body solution, which is
  piecewise analytic (the excitation is a sine, friction is constant while
  sliding); ``closed_form.single_body`` computes it with mode changes located by
  Brent's method to ~1e-15 s;
* b = 0.1 m (excitation amplitude 3.63 N between F+ = 1.3 N and F- = 5.2 N):
  stick-slip, the module alternates between sticking and sliding forward;
* the energy balance W_actuator - W_friction = change of kinetic + spring energy,
  which holds for any phases.

Tolerances were measured with rumoca 0.10.2, solver "rk-like", rtol = 1e-10 (the
defaults of vibrodrive.modelica.simulate) and set about 20x above what was seen.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rumoca")
try:
    from vibrodrive import modelica as vm
except ImportError:  # before the package is installed: use the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pytools"))
    from vibrodrive import modelica as vm

import rumoca
from closed_form import single_body  # noqa: E402  (tests/closed_form.py: shared with the FMU tests)

SYSTEM = "VibroDrive.ThreeModuleSystem"
UNCONTROLLED = "VibroDrive.Examples.Fig17Uncontrolled"
OPTIMAL = "VibroDrive.Examples.Fig17Optimal"


# ── compilation and the flattened model ─────────────────────────────────────
@pytest.mark.parametrize("model", [SYSTEM, UNCONTROLLED, OPTIMAL])
def test_compiles_balanced(model):
    compiled = vm.compile_model(model)
    s = compiled.structure()
    assert s.is_balanced
    assert s.n_states == 15  # x, v, theta, time_stuck per module, W_friction, W_actuator, W_external
    assert sorted(compiled.states.names) == sorted(
        [f"module[{i}].{n}" for i in (1, 2, 3) for n in ("x", "v", "theta", "time_stuck")]
        + ["W_friction", "W_actuator", "W_external"])


def test_package_has_no_msl_dependency():
    root = vm.modelica_root() / "VibroDrive"
    for path in root.rglob("*.mo"):
        text = path.read_text()
        assert "Modelica." not in text.replace("Modelica.Units.SI</code>", ""), path


MODULE_VARS = {  # name -> (unit, type)
    "x": ("m", "Real"), "v": ("m/s", "Real"), "mode": (None, "Integer"), "R": ("N", "Real"),
    "F": ("N", "Real"), "F_spring": ("N", "Real"), "xi": ("m", "Real"), "xi_dot": ("m/s", "Real"),
    "xi_ddot": ("m/s2", "Real"), "time_stuck": ("s", "Real"), "switches": (None, "Integer"),
    "P_friction": ("W", "Real"), "P_actuator": ("W", "Real"),
    "M": ("kg", "Real"), "m": ("kg", "Real"), "b": ("m", "Real"), "omega": ("rad/s", "Real"),
    "phi0": ("rad", "Real"), "f_plus": ("1", "Real"), "f_minus": ("1", "Real"), "g": ("m/s2", "Real"),
    "F_plus_force": ("N", "Real"), "F_minus_force": ("N", "Real"),
    "theta": ("rad", "Real"), "F_ext": ("N", "Real"), "delta_omega": ("rad/s", "Real"),
}
TOP_PARAMETERS = {  # name -> (unit, default)
    "N": (None, 3), "M": ("kg", 1.0), "m": ("kg", 0.3), "c": ("N/m", 130.0), "b": ("m", 1.0),
    "omega": ("rad/s", 11.0), "phi0[1]": ("rad", 0.0), "phi0[2]": ("rad", 0.0), "phi0[3]": ("rad", 0.0),
    "f_plus": ("1", 0.1), "f_minus": ("1", 0.4), "g": ("m/s2", 10.0), "tolerance": ("1", 1e-8),
    "v_eps": ("m/s", 1e-10),
}
OUTPUTS = {"X": "m", "V": "m/s", "eta[1]": "m", "eta[2]": "m", "W_friction": "J", "W_actuator": "J",
           "W_external": "J"}
INPUTS = {f"{n}[{i}]": unit for n, unit in (("F_ext", "N"), ("delta_omega", "rad/s")) for i in (1, 2, 3)}


def test_flattened_variables():
    fv = vm.flattened_variables(SYSTEM)
    expected = set(TOP_PARAMETERS) | set(OUTPUTS) | set(INPUTS) | {
        f"module[{i}].{n}" for i in (1, 2, 3) for n in MODULE_VARS}
    assert set(fv) == expected
    for name, unit in INPUTS.items():
        assert fv[name]["unit"] == unit and fv[name]["causality"] == "input" and fv[name]["start"] == 0.0, name
    for name, var in fv.items():
        assert var["description"], f"{name} has no description"
    for name, (unit, default) in TOP_PARAMETERS.items():
        assert fv[name]["unit"] == unit, name
        assert fv[name]["start"] == pytest.approx(default), name
        assert fv[name]["causality"] == "parameter" and fv[name]["variability"] == "parameter"
    for name, unit in OUTPUTS.items():
        assert fv[name]["unit"] == unit and fv[name]["causality"] == "output", name
    for i in (1, 2, 3):
        for n, (unit, vtype) in MODULE_VARS.items():
            var = fv[f"module[{i}].{n}"]
            assert (var["unit"], var["type"]) == (unit, vtype), (i, n)
        assert fv[f"module[{i}].x"]["role"] == fv[f"module[{i}].v"]["role"] == "state"
        assert fv[f"module[{i}].mode"]["variability"] == "discrete"
        assert fv[f"module[{i}].F_plus_force"]["start"] == pytest.approx(1.3)
        assert fv[f"module[{i}].F_minus_force"]["start"] == pytest.approx(5.2)
        assert fv[f"module[{i}].F_plus_force"]["final"]
    assert fv["W_friction"]["role"] == "state" and fv["W_friction"]["start"] == 0.0
    # Bindings are resolved through the modification phi0 = phi0 of the array of modules.
    opt = vm.flattened_variables(OPTIMAL)
    assert opt["phi0[3]"]["start"] == pytest.approx(3.1)
    assert opt["module[3].phi0"]["start"] == pytest.approx(3.1)
    assert opt["module[3].phi0"]["binding"] == "phi0[3]"
    # The protected mode-change conditions exist but are hidden by default.
    assert "module[1].arrestForward" in vm.flattened_variables(SYSTEM, include_protected=True)


# ── simulation with rumoca ──────────────────────────────────────────────────
def _compare_with_reference(df, params, t_end):
    body = single_body(b=params.get("b", 1.0), t_end=t_end, h=1e-3)   # tests/closed_form.py
    ref = np.array([body.at(t) for t in df["time"].to_numpy()])
    err_x = np.max(np.abs(df["module[1].x"].to_numpy() - ref[:, 0]))
    err_v = np.max(np.abs(df["module[1].v"].to_numpy() - ref[:, 1]))
    return body.segments, err_x, err_v


def test_equal_phases_pure_slip_matches_exact_solution():
    params, t_end = {}, 20.0
    df = vm.simulate(SYSTEM, t_end, params, 0.01)
    # Identical modules: bitwise equal motion, springs exactly unstretched.
    for i in (2, 3):
        for n in ("x", "v", "mode", "switches"):
            assert np.array_equal(df[f"module[{i}].{n}"], df[f"module[1].{n}"])
    assert np.all(df["eta[1]"] == 0.0) and np.all(df["eta[2]"] == 0.0)
    segments, err_x, err_v = _compare_with_reference(df, params, t_end)
    # Measured 6.9e-10 m and 1.1e-9 m/s; every mode change is found.
    assert err_x < 2e-8 and err_v < 2e-8
    assert df["module[1].switches"].iloc[-1] == len(segments) - 1 == 70
    # Mostly sliding: the only stuck phase is the start, until F(t) first exceeds F+.
    assert df["module[1].time_stuck"].iloc[-1] == pytest.approx(math.asin(1.3 / 36.3) / 11, rel=1e-6)
    assert set(df["module[1].mode"]) == {-1, 0, 1}


def test_stick_slip_stuck_module_has_exactly_zero_velocity():
    params, t_end = {"b": 0.1}, 20.0
    df = vm.simulate(SYSTEM, t_end, params, 0.01)
    stuck = df["module[1].mode"] == 0
    assert stuck.sum() > 0.3 * len(df)
    assert np.all(df.loc[stuck, "module[1].v"] == 0.0)  # exactly, not approximately
    assert np.all(df.loc[stuck, "module[1].R"] == df.loc[stuck, "module[1].F"])
    # Friction limits respected while stuck; the amplitude 3.63 N never reaches F- = 5.2 N.
    assert np.all((df.loc[stuck, "module[1].F"] <= 1.3 + 1e-9) & (df.loc[stuck, "module[1].F"] >= -5.2))
    assert df["module[1].mode"].min() == 0
    assert np.all(df.loc[df["module[1].mode"] == 1, "module[1].v"] >= 0.0)
    segments, err_x, err_v = _compare_with_reference(df, params, t_end)
    assert err_x < 2e-9 and err_v < 4e-9  # measured 6.7e-11 m, 1.0e-10 m/s
    assert df["module[1].switches"].iloc[-1] == len(segments) - 1
    ref_stuck = single_body(b=0.1, t_end=t_end, h=1e-3).time_stuck(t_end)
    assert df["module[1].time_stuck"].iloc[-1] == pytest.approx(ref_stuck, abs=1e-8)


@pytest.mark.parametrize("phi", [1.5, 4.0])
def test_initial_mode_follows_rest_rule(phi):
    df = vm.simulate(SYSTEM, 2.0, {"phi0": [phi] * 3}, 0.01)
    expected = 1 if 36.3 * math.sin(phi) > 1.3 else -1
    assert df["module[1].mode"].iloc[0] == expected
    body = single_body(phi=phi, t_end=2.0, h=1e-3)
    ref = np.array([body.at(t)[0] for t in df["time"]])
    assert np.max(np.abs(df["module[1].x"] - ref)) < 2e-8


@pytest.mark.parametrize("model", [UNCONTROLLED, OPTIMAL])
def test_energy_balance(model):
    df = vm.simulate(model, 50.0, None, 0.01)
    residual = vm.energy_residual(df).abs().max()
    w_friction = df["W_friction"].iloc[-1]
    # Measured over 50 s: 7.0e-6 J of W_friction = 458 J (uncontrolled), 3.0e-6 J of 2617 J (optimal).
    assert w_friction > 100.0
    assert residual < 1e-7 * w_friction
    assert np.all(np.diff(df["W_friction"]) >= -1e-12)  # dissipation never decreases


def test_parameter_modifications():
    # phi0[3] alone is merged into the array modifier and reproduces Fig17Optimal.
    a = vm.simulate(UNCONTROLLED, 5.0, {"phi0[3]": 3.1}, 0.01)
    b = vm.simulate(OPTIMAL, 5.0, None, 0.01)
    assert np.array_equal(a["X"], b["X"])
    # N is structural: a chain of four modules.
    df = vm.simulate(SYSTEM, 2.0, {"N": 4, "phi0": [0, 0, 3.1, 1.0]}, 0.01)
    assert "module[4].x" in df and "eta[3]" in df
    assert np.allclose(df["X"], df[[f"module[{i}].x" for i in range(1, 5)]].mean(axis=1), atol=1e-12)


def test_fig17_average_velocities_match_paper():
    """Fig. 17: dimensionless V_s = 0.107 (uncontrolled) and 0.45 (optimal phases)."""
    scale = vm.length_scale() * math.sqrt(130 / 1.3)  # metres per second per dimensionless unit
    # its run time (target < 60 s) is measured by benchmarks/bench.py, not asserted here
    vs = {m: vm.average_velocity(vm.simulate(m, 200.0, None, 0.01)) / scale for m in (UNCONTROLLED, OPTIMAL)}
    assert vs[UNCONTROLLED] == pytest.approx(0.107, abs=0.002)  # measured 0.10792
    assert vs[OPTIMAL] == pytest.approx(0.45, abs=0.005)  # measured 0.44912


@pytest.mark.skipif(rumoca.version() != "0.10.2", reason="documents a limitation of rumoca 0.10.2")
def test_rumoca_rejects_very_tight_tolerance():
    """rtol = 1e-13 trips rumoca's internal dense-output consistency check."""
    with pytest.raises(rumoca.SimulationError, match="sampler state"):
        vm.simulate(OPTIMAL, 20.0, None, 0.01, rtol=1e-13)


def test_check_entry_point(capsys):
    assert vm.main(["--check", "--stop-time", "20"]) == 0
    out = capsys.readouterr().out
    assert "Fig17Uncontrolled" in out and "Fig17Optimal" in out and "check-modelica: OK" in out


def test_event_rows_and_grid_only_output():
    """rumoca adds a row at each located event; events=False keeps the output grid only."""
    full = vm.simulate(SYSTEM, 5.0, None, 0.01)
    grid = vm.simulate(SYSTEM, 5.0, None, 0.01, events=False)
    assert len(grid) == 501 and np.allclose(np.diff(grid["time"]), 0.01)
    assert len(full) > len(grid) + full["module[1].switches"].iloc[-1]
    assert np.all(np.diff(full["time"]) > 0)  # event rows are a few ulps apart, never equal
