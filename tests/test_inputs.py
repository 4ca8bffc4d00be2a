"""Inputs for coupling (SPEC section 8): an external force F_ext[i] on each
body and a drive-frequency offset delta_omega[i] per module."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from vibrodrive.parameters import Dimensional, Dimensionless
from vibrodrive.fmu.simulation import averaging_window

STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))  # module 2 sticks every period
MODULE = ["x", "v", "mode", "R", "F", "xi", "theta", "der(theta)"]


def _module(fmu, i):
    names = [f"module[{i}].{f}" if not f.startswith("der(") else f"der(module[{i}].theta)" for f in MODULE]
    return dict(zip(MODULE, fmu.get(names)))


def _until_stuck(fmu, i, t):
    fmu.advance(t)
    while fmu.get([f"module[{i}].mode"])[0] != 0:
        t += 0.01
        fmu.advance(t)
    return t


def test_inputs_are_declared_like_the_modelica_ones(fmu_path):
    md = read_model_description(str(fmu_path))
    inputs = {v.name: v for v in md.modelVariables if v.causality == "input"}
    assert set(inputs) == {f"{n}[{i}]" for n in ("F_ext", "delta_omega") for i in (1, 2, 3)}
    for v in inputs.values():
        assert v.variability == "continuous" and float(v.start) == 0.0
    assert inputs["F_ext[1]"].unit == "N" and inputs["delta_omega[1]"].unit == "rad/s"
    assert md.coSimulation.canInterpolateInputs


def test_a_load_pushes_a_stuck_body_out(fmu):
    d = STICK_SLIP.to_dimensional()
    fmu.start_dimensional(d)
    t = _until_stuck(fmu, 2, 30.0)
    before = _module(fmu, 2)
    assert before["v"] == 0.0 and before["R"] == before["F"]
    F_plus = (d.M + d.m) * d.f_plus * d.g
    # a load that keeps the resultant inside the friction cone: still stuck, friction takes it
    load = 0.5 * (F_plus - before["F"])
    fmu.set_inputs({"F_ext[2]": load})
    fmu.advance(t)
    held = _module(fmu, 2)
    assert held["mode"] == 0 and held["F"] == pytest.approx(before["F"] + load, abs=1e-15) and held["R"] == held["F"]
    # one that pushes the resultant past F+: the body slides forward at once
    fmu.set_inputs({"F_ext[2]": 2.0 * (F_plus - before["F"])})
    fmu.advance(t + 1e-3)
    pushed = _module(fmu, 2)
    assert pushed["mode"] == 1 and pushed["v"] > 0 and pushed["R"] == pytest.approx(F_plus)


def test_a_jump_of_delta_omega_keeps_momentum_and_unsticks(fmu):
    d = STICK_SLIP.to_dimensional()
    fmu.start_dimensional(d)
    t = _until_stuck(fmu, 2, 30.0)
    before = _module(fmu, 2)
    W = fmu.get(["W_actuator"])[0]
    jump = 0.2
    fmu.set_inputs({"delta_omega[2]": jump})
    fmu.advance(t)  # the jump is applied at the communication point
    after = _module(fmu, 2)
    assert after["xi"] == before["xi"] and after["theta"] == before["theta"]  # the internal mass does not jump
    assert after["der(theta)"] == d.omega + jump
    xi_dot_jump = d.b * jump * np.cos(before["theta"])
    assert after["v"] == pytest.approx(-d.m * xi_dot_jump / (d.M + d.m), rel=1e-12)
    assert after["mode"] == np.sign(after["v"]) != 0  # a stuck module with a nonzero jump slides
    # the drive's impulsive work is the jump of the module's kinetic energy
    ke = 0.5 * d.m * (after["v"] + d.b * (d.omega + jump) * np.cos(before["theta"])) ** 2 + 0.5 * d.M * after["v"] ** 2
    ke0 = 0.5 * d.m * (d.b * d.omega * np.cos(before["theta"])) ** 2
    assert fmu.get(["W_actuator"])[0] - W == pytest.approx(ke - ke0, rel=1e-12)
    # a value set again unchanged is no jump
    v = fmu.get(["module[2].v"])[0]
    fmu.set_inputs({"delta_omega[2]": jump})
    fmu.advance(t)
    assert fmu.get(["module[2].v"])[0] == v


def test_energy_balances_with_inputs(fmu):
    """W_actuator + W_external = W_friction + change of kinetic and spring energy,
    through a towed load, a gait change and its jumps."""
    d = STICK_SLIP.to_dimensional()
    fmu.start_dimensional(d, tolerance=1e-10)
    rows, t = [], 0.0
    names = (["W_actuator", "W_external", "W_friction", "eta[1]", "eta[2]"]
             + [f"module[{i}].{f}" for i in (1, 2, 3) for f in ("v", "theta")]
             + [f"der(module[{i}].theta)" for i in (1, 2, 3)])
    schedule = {50.0: {"F_ext[3]": -0.01}, 100.0: {"delta_omega[1]": 0.3, "F_ext[1]": 0.004},
                150.0: {"delta_omega[1]": 0.0}, 200.0: {"delta_omega[3]": -0.2},
                230.0: {"delta_omega[3]": 0.0, "F_ext[1]": 0.0, "F_ext[3]": 0.0}}  # back to the paper's model
    while t < 260.0:
        if t in schedule:
            fmu.set_inputs(schedule[t])
        t = round(t + 0.5, 10)
        fmu.advance(t)
        rows.append(fmu.get(names))
    f = dict(zip(names, np.array(rows).T))
    energy = 0.5 * d.c * (f["eta[1]"] ** 2 + f["eta[2]"] ** 2)
    for i in (1, 2, 3):
        v = f[f"module[{i}].v"]
        xi_dot = d.b * f[f"der(module[{i}].theta)"] * np.cos(f[f"module[{i}].theta"])
        energy += 0.5 * d.M * v**2 + 0.5 * d.m * (v + xi_dot) ** 2
    e0 = 0.5 * d.m * (d.b * d.omega) ** 2 * sum(np.cos(p) ** 2 for p in d.phi0)  # at rest at t = 0
    residual = f["W_actuator"] + f["W_external"] - f["W_friction"] - (energy - e0)
    assert abs(f["W_external"][-1]) > 1e-3  # the load did work
    assert np.abs(residual).max() < 1e-7 * f["W_friction"][-1]


def _drift(fmu, t0, t1):
    fmu.advance(t0)
    x0 = fmu.get(["X"])[0]
    fmu.advance(t1)
    return (fmu.get(["X"])[0] - x0) / (t1 - t0)


def test_gait_switch_through_delta_omega(fmu):
    """The paper's gait change (0, 0, 0) -> (0, 0, 3.1) (Fig. 17) made by running
    module 3's drive faster: delta = 0.31 for tau = 10, delta*tau = 3.1."""
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 0.0))
    fmu.start_dimensional(p.to_dimensional())
    period = 2 * np.pi / p.Omega
    t0, _, t1 = averaging_window(period, 300.0, 20)
    V_before = _drift(fmu, t0, t1)
    delta, tau = 0.31, 10.0
    fmu.set_inputs({"delta_omega[3]": delta})
    fmu.advance(t1 + tau)
    fmu.set_inputs({"delta_omega[3]": 0.0})
    theta = fmu.get([f"module[{i}].theta" for i in (1, 2, 3)])
    assert theta[2] - theta[0] == pytest.approx(delta * tau, abs=1e-9)  # the phase advanced by 3.1
    # without damping the new orbit is reached slowly: 0.33 over the first 50
    # periods, 0.448 after 100, 0.4490 after 200 (measured)
    start = t1 + tau + 1200.0
    V_after = _drift(fmu, start, start + 20 * period)
    assert V_before == pytest.approx(0.10792, abs=2e-4)
    assert V_after == pytest.approx(0.44913, abs=1e-3)  # the optimal gait's steady velocity (Fig. 17)


def test_input_derivatives_interpolate_linearly(fmu):
    """delta_omega ramping at rate r over one step: the phase advance is r T^2 / 2
    and nothing jumps at the communication point."""
    d = STICK_SLIP.to_dimensional()
    fmu.start_dimensional(d)
    fmu.advance(20.0)
    theta0 = fmu.get(["module[1].theta"])[0]
    r, T = 0.05, 4.0
    fmu.set_inputs({"delta_omega[1]": 0.0}, derivatives={"delta_omega[1]": r})
    fmu.advance(20.0 + T)
    assert fmu.get(["delta_omega[1]"])[0] == pytest.approx(r * T)       # held at the ramp's end value
    assert fmu.get(["der(module[1].theta)"])[0] == pytest.approx(d.omega + r * T)
    assert fmu.get(["module[1].theta"])[0] - theta0 == pytest.approx(d.omega * T + 0.5 * r * T**2, abs=1e-9)
    with pytest.raises(Exception):
        fmu._fmu.setRealInputDerivatives([fmu.vr["delta_omega[1]"]], [2], [1.0])  # only first order
    with pytest.raises(Exception):
        fmu._fmu.setRealInputDerivatives([fmu.vr["X"]], [1], [1.0])  # not an input


def test_held_steps_converge_to_the_interpolated_ramp(fmu):
    """The same ramp of delta_omega as held steps of size h: each step's small
    jump (momentum kept) adds up to the -m b w' cos(theta) force of the
    interpolated input, to first order in h (measured: 5.8e-3, 6.4e-4, 6.4e-5
    for h = 0.4, 0.04, 0.004)."""
    d = STICK_SLIP.to_dimensional()
    names = [f"module[{i}].{f}" for i in (1, 2, 3) for f in ("x", "v")]
    r, T, t0 = 0.5, 4.0, 20.0
    fmu.start_dimensional(d, tolerance=1e-10)
    fmu.advance(t0)
    fmu.set_inputs({"delta_omega[1]": 0.0}, derivatives={"delta_omega[1]": r})
    fmu.advance(t0 + T)
    ramp = fmu.get(names)
    errors = []
    for h in (0.4, 0.04):
        fmu.start_dimensional(d, tolerance=1e-10)
        fmu.advance(t0)
        for k in range(int(round(T / h))):
            fmu.set_inputs({"delta_omega[1]": r * (k + 0.5) * h})
            fmu.advance(t0 + (k + 1) * h)
        errors.append(np.abs(fmu.get(names) - ramp).max())
    assert errors[1] < 0.2 * errors[0] and errors[1] < 2e-3, errors


def test_model_exchange_jump_in_event_mode(fmu_path, tmp_path):
    """ME: delta_omega changed in event mode jumps in fmi2NewDiscreteStates (momentum
    kept, reported as changed states); changed in continuous time it does not jump."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model
    md = read_model_description(str(fmu_path))
    me = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu_path), unzipdir=str(tmp_path / "me")),
                   modelIdentifier=md.modelExchange.modelIdentifier)
    me.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    me.setReal([vr["phi0[2]"]], [0.4])
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    me.exitInitializationMode()
    me.newDiscreteStates()
    d = Dimensional()  # the FMU's defaults: the paper's dimensional example
    theta = me.getReal([vr["module[2].theta"]])[0]
    v0 = me.getReal([vr["module[2].v"]])[0]
    me.setReal([vr["delta_omega[2]"]], [0.5])
    info = me.newDiscreteStates()
    assert info[3]  # valuesOfContinuousStatesChanged
    v1 = me.getReal([vr["module[2].v"]])[0]
    assert v1 - v0 == pytest.approx(-d.m * d.b * 0.5 * np.cos(theta) / (d.M + d.m), rel=1e-12)
    me.enterContinuousTimeMode()
    me.setReal([vr["delta_omega[2]"]], [0.0])  # continuous time: followed without a jump
    me.enterEventMode()
    info = me.newDiscreteStates()
    assert me.getReal([vr["module[2].v"]])[0] == v1
    me.terminate()
    me.freeInstance()


def test_nonfinite_input_is_refused(fmu):
    fmu.start({})
    fmu.advance(1.0)
    with pytest.raises(Exception, match="finite"):
        fmu.set_inputs({"F_ext[1]": float("nan")})


def test_model_exchange_with_a_constant_load_agrees_with_co_simulation(fmu, fmu_path):
    d = STICK_SLIP.to_dimensional()
    start = {**d.fmu_values(), "F_ext[3]": -0.008, "delta_omega[2]": 0.05}
    me = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", start_values=start, stop_time=120.0,
                      output_interval=0.5, relative_tolerance=1e-10, output=["X", "module[2].mode"])
    fmu.start(start)
    fmu.advance(120.0)
    assert fmu.get(["X"])[0] == pytest.approx(me["X"][-1], abs=1e-4)
    assert (me["module[2].mode"] == 0).any()
