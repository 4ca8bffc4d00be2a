"""The inputs' physics against an independent implementation: rumoca's
simulation of the Modelica source with constant F_ext and delta_omega."""
import numpy as np

from vibrodrive.modelica import simulate as simulate_modelica
from vibrodrive.parameters import Dimensionless

STICK_SLIP = Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0))


def test_constant_inputs_agree_with_the_modelica_source(fmu):
    d = STICK_SLIP.to_dimensional()
    F_ext, delta_omega = [0.002, 0.0, -0.008], [0.0, 0.05, -0.03]
    params = {k: v for k, v in d.fmu_values().items() if not k.startswith("phi0")}
    params.update(phi0=list(d.phi0), F_ext=F_ext, delta_omega=delta_omega)
    ref = simulate_modelica("VibroDrive.ThreeModuleSystem", stop_time=150.0, parameters=params,
                            output_interval=0.5, events=False)
    start = {**d.fmu_values(), **{f"F_ext[{i}]": F_ext[i - 1] for i in (1, 2, 3)},
             **{f"delta_omega[{i}]": delta_omega[i - 1] for i in (1, 2, 3)}, "tolerance": 1e-10}
    names = [f"module[{i}].{f}" for i in (1, 2, 3) for f in ("x", "v", "theta", "mode")] + ["W_external"]
    fmu.start(start)
    rows = []
    for t in ref["time"]:
        fmu.advance(float(t))
        rows.append(fmu.get(names))
    ours = dict(zip(names, np.array(rows).T))
    assert abs(ours["W_external"][-1]) > 1e-3
    assert set(np.unique(ours["module[2].mode"])) == {-1, 0, 1}  # stick-slip under the load
    for i in (1, 2, 3):
        m = f"module[{i}]."
        assert np.abs(ref[m + "x"] - ours[m + "x"]).max() < 5e-7, i
        assert np.abs(ref[m + "theta"] - ours[m + "theta"]).max() < 1e-8, i
        assert (ref[m + "mode"].to_numpy() == ours[m + "mode"]).mean() > 0.99, i
    assert np.abs(ref["W_external"] - ours["W_external"]).max() < 1e-6
