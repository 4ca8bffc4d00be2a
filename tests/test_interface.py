"""The Modelica model is the one source of the FMU's interface and of its physics:
names, units, descriptions and start values agree with rumoca's flattening, and
rumoca's simulation of the Modelica source agrees with the FMU."""
import sys
from pathlib import Path

import numpy as np
import pytest

from vibrodrive.modelica import flattened_variables, simulate as simulate_modelica
from vibrodrive.parameters import Dimensionless
from vibrodrive.fmu.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_build"))
import model_description  # noqa: E402

# In the Modelica source but not the FMU: per-module copies of the system's
# parameters and inputs (bound to them), the friction limits derived from them, and the
# internal mass's velocity and acceleration (closed-form functions of time).
MODELICA_ONLY_FIELDS = {"M", "m", "b", "omega", "phi0", "f_plus", "f_minus", "g", "F_ext", "delta_omega",
                        "F_plus_force", "F_minus_force", "xi_dot", "xi_ddot"}


@pytest.fixture(scope="module")
def flat():
    return flattened_variables("VibroDrive.ThreeModuleSystem")


def test_every_fmu_variable_is_a_modelica_variable_with_the_same_metadata(flat):
    for v in model_description.variables(3):
        if v.solver_only:       # the co-simulation solver's sensitivities: not the model's
            continue
        if v.derivative_of:
            assert v.derivative_of in flat
            continue
        assert v.name in flat, v.name
        m = flat[v.name]
        assert m["type"] == v.type, v.name
        assert (m["unit"] or None) == v.unit, v.name
        assert m["description"] == v.description, v.name
        if v.start is not None:
            assert m["start"] == pytest.approx(v.start), v.name
        if v.causality == "parameter":
            assert m["variability"] == "parameter", v.name


def test_every_modelica_variable_is_in_the_fmu_or_accounted_for(flat):
    fmu_names = {v.name for v in model_description.variables(3)}
    for name in set(flat) - fmu_names:
        assert name.startswith("module[") and name.split(".", 1)[1] in MODELICA_ONLY_FIELDS, name


def _compare(params: Dimensionless, t_end: float):
    d = params.to_dimensional()
    modelica_params = {k: v for k, v in d.fmu_values().items() if not k.startswith("phi0")}
    modelica_params["phi0"] = list(d.phi0)
    ref = simulate_modelica("VibroDrive.ThreeModuleSystem", stop_time=t_end, parameters=modelica_params,
                            output_interval=0.5, events=False)
    ours = simulate(params, t_end=t_end, dt=0.5, tolerance=1e-10)
    n = min(len(ref), len(ours))
    assert np.allclose(ref["time"][:n], ours["time"][:n])
    return ref.iloc[:n].reset_index(drop=True), ours.iloc[:n].reset_index(drop=True)


@pytest.mark.parametrize("params", [Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0)),   # module 2 sticks
                                    Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))])  # pure slip
def test_rumoca_simulation_of_the_modelica_source_agrees_with_the_fmu(params):
    # rumoca's own solver reaches rtol 1e-10 on this model but not 1e-12 over long
    # runs (see vibrodrive.modelica), so 1e-10 is as tight as the comparison goes.
    # Measured over 300 time units: positions agree to 4e-9 (stick-slip) and 5e-8
    # (pure slip), and the modes agree at every sample.
    ref, ours = _compare(params, 300.0)
    for i in (1, 2, 3):
        assert np.abs(ref[f"module[{i}].x"] - ours[f"module[{i}].x"]).max() < 5e-7
        assert np.abs(ref[f"module[{i}].v"] - ours[f"module[{i}].v"]).max() < 5e-7
        assert (ref[f"module[{i}].mode"] == ours[f"module[{i}].mode"]).mean() > 0.99
