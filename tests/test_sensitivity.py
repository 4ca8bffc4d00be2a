"""The co-simulation solver's sensitivities (parameter sensitivities = 1, SPEC section 9):
the FMU's monodromy matrix against the independent exact LinearFlow and against central
finite differences of the FMU's own map; off or on, the trajectory is the same bit for
bit; the FMU state keeps them; FMI 3 gives the same matrix as FMI 2."""
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from vibrodrive.dynamics.orbits import (SENSITIVITY_OUTPUTS, STATE_OUTPUTS, LinearFlow, StroboscopicMap,
                                        positions, shoot)
from vibrodrive.fmu.driver import FMUError
from vibrodrive.parameters import Dimensional, Dimensionless
from differences import central_differences

PURE_SLIP = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))          # the paper's optimum
STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))         # module 2 sticks once a period
STUCK_AT_SAMPLING = Dimensionless(k=0.75, phi=(2.95, 0.0, 3.0))  # module 1 stuck at t = 0 mod T


def start_values(params, z, sensitivities):
    values = params.to_dimensional().fmu_values()
    values.update(tolerance=1e-10, sensitivities=sensitivities)
    for i, (x, v) in enumerate(zip(positions(z), z[2:5]), start=1):
        values[f"module[{i}].x"], values[f"module[{i}].v"] = x, float(v)
    return values


@pytest.fixture(scope="module")
def orbits(fmu):
    return {name: shoot(p, fmu=fmu) for name, p in
            [("pure slip", PURE_SLIP), ("stick-slip", STICK_SLIP), ("stuck at sampling", STUCK_AT_SAMPLING)]}


@pytest.mark.parametrize("name", ["pure slip", "stick-slip", "stuck at sampling"])
def test_fmu_monodromy_matches_linear_flow_and_finite_differences(fmu, orbits, name):
    orbit = orbits[name]
    assert orbit.converged and orbit.jacobian == "fmu" and orbit.grazing == []
    J_fmu = orbit.monodromy
    flow = LinearFlow(orbit.params)
    assert orbit.modes == flow.initial_modes(orbit.z)           # the FMU's rule, computed apart
    J_flow = flow.propagate(orbit.z, orbit.params.period).J
    assert np.abs(J_fmu - J_flow).max() < 1e-7 * max(1.0, np.abs(J_flow).max())
    pmap = StroboscopicMap(orbit.params, fmu=fmu, sensitivities=False)
    J_fd = central_differences(lambda z: pmap(z).z, orbit.z, 1e-6)
    if name == "stuck at sampling":
        # a perturbation of v_1 = 0 of either sign slides a moment and sticks again: the
        # map moves by O(h^2), its derivative is 0 (the FMU's column exactly, FD to O(h))
        assert orbit.stuck_at_sampling == (1,) and np.abs(J_fmu[:, 2]).max() == 0.0
    assert np.abs(J_fd - J_fmu).max() < 1e-4 * max(1.0, np.abs(J_fd).max())


def test_stick_slip_orbit_has_module_2_sticking_and_a_zero_row_only_when_stuck_at_sampling(orbits):
    o = orbits["stick-slip"]
    assert o.stuck_fraction[1] > 0 and o.stuck_at_sampling == ()
    assert np.abs(o.monodromy[3]).max() > 0.1            # v_2 slides at t = 0 mod T
    s = orbits["stuck at sampling"]
    assert np.abs(s.monodromy[2]).max() == 0.0 and np.abs(s.multipliers).min() < 1e-12


def test_sensitivities_change_nothing_in_the_trajectory(fmu, orbits):
    z = orbits["stick-slip"].z
    out = {}
    for sens in (0, 1):
        fmu.start(start_values(STICK_SLIP, z, sens))
        rows = []
        for t in (0.37, 2.0, 5.5, 3 * STICK_SLIP.period):
            fmu.advance(t)
            rows.append(fmu.get(STATE_OUTPUTS + ["grazing_switches"] + SENSITIVITY_OUTPUTS))
        out[sens] = np.array(rows)
    n = len(STATE_OUTPUTS)
    assert np.array_equal(out[0][:, :n], out[1][:, :n])      # bit for bit
    assert not out[0][:, n:].any()                           # off: the outputs stay 0
    assert out[1][:, n + 1:].any() and not out[1][:, n].any()   # on: S, and no grazing


def test_sensitivity_at_a_communication_point_inside_a_step_is_the_partial_exponential(fmu, orbits):
    """S served at t inside a solver step equals S reached with a communication point
    there (the same exact flow; only where the solver's steps fall differs)."""
    z = orbits["pure slip"].z
    results = []
    for grid in ([1.234], [0.5, 1.0, 1.234]):
        fmu.start(start_values(PURE_SLIP, z, 1))
        for t in grid:
            fmu.advance(t)
        results.append(fmu.get(SENSITIVITY_OUTPUTS))
    assert np.allclose(results[0], results[1], rtol=0, atol=1e-12)


def test_setting_sensitivities_at_a_communication_point_restarts_them(fmu, orbits):
    """settle_and_map: S restarted after a settling run is the Jacobian of the map at the
    state reached, as a fresh run from that state gives it."""
    pmap = StroboscopicMap(STICK_SLIP, fmu=fmu)
    z, value = pmap.settle_and_map(30.0)
    fresh = pmap(z)
    assert np.abs(value.z - fresh.z).max() < 1e-8
    assert value.drift == pytest.approx(fresh.drift, abs=1e-8) and value.switches == fresh.switches
    assert np.abs(value.J - fresh.J).max() < 1e-6 * max(1.0, np.abs(fresh.J).max())


def test_fmu_state_round_trip_keeps_the_sensitivities(fmu, orbits):
    fmu.start(start_values(STICK_SLIP, orbits["stick-slip"].z, 1))
    fmu.advance(2.0)
    saved = fmu.save_state()
    fmu.advance(7.0)
    first = fmu.get(SENSITIVITY_OUTPUTS)
    fmu.start(start_values(PURE_SLIP, orbits["pure slip"].z, 0))   # another run in between
    fmu.restore_state(saved)
    fmu.advance(7.0)
    assert np.array_equal(fmu.get(SENSITIVITY_OUTPUTS), first)


def test_sensitivities_parameter_is_checked(fmu):
    with pytest.raises(FMUError, match="must be 0 or 1"):
        fmu.start({"sensitivities": 2})
    fmu.start({"sensitivities": 1})
    with pytest.raises(FMUError, match="not settable"):
        fmu.set_inputs({"sensitivity[1]": 0.5})


def _fmi3_sensitivities(fmu3_path, values, t_end, event_mode):
    md = read_model_description(str(fmu3_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu3_path)),
                      modelIdentifier=md.coSimulation.modelIdentifier)
    slave.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=event_mode)
    try:
        for name, value in values.items():
            if name == "sensitivities":
                slave.setInt32([vr[name]], [int(value)])
            elif name.startswith("phi0["):
                continue
            else:
                slave.setFloat64([vr[name]], [value])
        slave.setFloat64([vr["phi0"]], [values[f"phi0[{i}]"] for i in (1, 2, 3)])
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
        if event_mode:
            slave.updateDiscreteStates()
            slave.enterStepMode()
        t, returns = 0.0, 0
        while t < t_end:
            _, _, early, t = slave.doStep(t, t_end - t)
            if early:
                returns += 1
                slave.enterEventMode()
                slave.updateDiscreteStates()
                slave.enterStepMode()
        n = len(SENSITIVITY_OUTPUTS)
        return np.array(slave.getFloat64([vr["sensitivity"]], n)), returns
    finally:
        slave.terminate()
        slave.freeInstance()


def test_fmi3_co_simulation_gives_the_fmi2_sensitivities(fmu, fmu3_path, orbits):
    values = start_values(STICK_SLIP, orbits["stick-slip"].z, 1)
    fmu.start(values)
    fmu.advance(STICK_SLIP.period)
    S2 = fmu.get(SENSITIVITY_OUTPUTS)
    S3, _ = _fmi3_sensitivities(fmu3_path, values, STICK_SLIP.period, event_mode=False)
    assert np.array_equal(S2, S3)
    # with early return at each switch the saltation happens in event mode: the same S
    S3e, returns = _fmi3_sensitivities(fmu3_path, values, STICK_SLIP.period, event_mode=True)
    assert returns >= 4 and np.allclose(S3e, S2, rtol=0, atol=1e-12)


@pytest.mark.parametrize("dF, grazing", [(1e-3, 0), (1e-10, 3)])
def test_an_arrival_at_rest_with_almost_no_deceleration_is_counted_as_grazing(fmu, dF, grazing):
    """Three bodies sliding together (no drive, springs unstretched) under a load just
    below the forward friction limit: they decelerate at dF/(M+m) and stick at once.
    With dF = 1e-10 N (below 1e-7 of the friction scale) the arrival grazes."""
    d = Dimensional()                     # the FMU's defaults
    F_plus = (d.M + d.m) * d.f_plus * d.g
    values = {"b": 0.0, "sensitivities": 1}
    for i in (1, 2, 3):
        values.update({f"module[{i}].v": 1e-11, f"F_ext[{i}]": F_plus - dF})
    fmu.start(values)
    fmu.advance(5.0)    # the arrival: (1e-11 + v_eps) (M+m) / dF, 1.4 s at dF = 1e-10
    modes = fmu.get([f"module[{i}].mode" for i in (1, 2, 3)] + ["grazing_switches"])
    assert modes.tolist() == [0, 0, 0, grazing]
    S = fmu.get(SENSITIVITY_OUTPUTS).reshape(6, 6)
    assert np.abs(S[3:]).max() == 0.0 and np.abs(S[:3]).max() > 0.5   # stuck: the v rows died


def test_sensitivities_switched_off_at_a_communication_point_read_zero(fmu, orbits):
    fmu.start(start_values(STICK_SLIP, orbits["stick-slip"].z, 1))
    fmu.advance(1.0)
    assert np.abs(fmu.get(SENSITIVITY_OUTPUTS)).max() > 0.5
    fmu.set_tunable({"sensitivities": 0})
    fmu.advance(2.0)
    assert not fmu.get(SENSITIVITY_OUTPUTS).any()
    with pytest.raises(FMUError, match="must be 0 or 1"):
        fmu.set_tunable({"sensitivities": -1})


def test_linear_flow_handles_a_switch_just_before_the_end(orbits):
    """A switch within 1e-12 of a cell before the end of a propagation left an empty grid
    (IndexError in LinearFlow._first_root, seen at k = 0.05, phi = (3.665, 0, 3.1))."""
    orbit = orbits["stick-slip"]
    flow = LinearFlow(orbit.params)
    first = flow.propagate(orbit.z, orbit.params.period).events[0]
    short = flow.propagate(orbit.z, first.t + 1e-13 * flow.h)
    assert len(short.events) == 1 and short.events[0].t == pytest.approx(first.t, abs=1e-12)
    assert np.isfinite(short.J).all()


def test_an_input_jump_keeps_the_sensitivities_right(fmu, orbits):
    """A step of delta_omega[i] at a communication point makes v_i jump by
    -m (xi'+ - xi'-) / (M + m), an amount that does not depend on the state: the jump map
    is y -> y + c, its Jacobian I, so S passes it unchanged (a stuck module's zero row
    stays zero).  Checked against central differences of the end state over the same
    input schedule, for jumps that keep, and that change, the modes."""
    z0 = orbits["stick-slip"].z
    T = STICK_SLIP.period
    names = [f"module[{i}].{f}" for f in "xv" for i in (1, 2, 3)]

    def run(y0, sensitivities, jumps):
        values = start_values(STICK_SLIP, z0, sensitivities)
        values.update(zip(names, y0))
        fmu.start(values)
        for t, dw in jumps:
            fmu.advance(t)
            fmu.set_inputs({f"delta_omega[{i}]": w for i, w in enumerate(dw, start=1)})
        fmu.advance(T)
        g = fmu.get(names + ["grazing_switches"] + SENSITIVITY_OUTPUTS)
        return g[:6], g[6], g[7:].reshape(6, 6)

    y0 = np.array([*positions(z0), *z0[2:5]])
    for jumps in ([(0.3 * T, (0.4, 0.0, -0.3))], [(0.2 * T, (0.0, 2.0, 0.0)), (0.6 * T, (0.0, -1.5, 0.5))]):
        y1, grazing, S = run(y0, 1, jumps)
        assert grazing == 0 and np.isfinite(S).all()
        S_fd = central_differences(lambda y: run(y, 0, jumps)[0], y0, 1e-6)
        assert np.abs(S - S_fd).max() < 1e-4 * max(1.0, np.abs(S_fd).max())
        # the jumps did something: the end state differs from the run without inputs
        assert np.abs(y1 - run(y0, 0, [])[0]).max() > 1e-3
