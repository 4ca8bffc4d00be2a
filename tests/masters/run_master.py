"""Run the VibroDrive FMU in one co-simulation master and print X and V at the end
as JSON.  Each master runs in a process of its own (tests/test_importers.py), so a
crash or a master's noisy native logging never touches the test process.

    python run_master.py MASTER FMU PARAMS_JSON T_END STEP
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def fmi3_arrays(fmu, params):
    """Scalar start values by FMI 2 name (phi0[3]) -> FMI 3 arrays (phi0 = [..]) for an
    FMI 3 FMU, whose array elements are not variables of their own."""
    from fmpy import read_model_description
    md = read_model_description(fmu)
    if not md.fmiVersion.startswith("3"):
        return params
    arrays = {v.name: v for v in md.modelVariables if v.dimensions}
    out = {}
    for name, value in params.items():
        base = name.split("[")[0]
        if base in arrays and "[" in name:
            if base not in out:
                out[base] = [float(x) for x in str(arrays[base].start).split()]
            out[base][int(name[len(base) + 1:-1]) - 1] = value
        else:
            out[name] = value
    return out


def fmpy_run(fmu, params, t_end, step, fmi_type):
    from fmpy import simulate_fmu
    params = fmi3_arrays(fmu, params)
    # CVode's own tolerance for ME; in CS fmpy would hand a tolerance to the FMU's
    # solver through fmi2SetupExperiment, so there it passes none (the FMU's default)
    extra = dict(solver="CVode", relative_tolerance=1e-10) if fmi_type == "ModelExchange" else {}
    r = simulate_fmu(fmu, fmi_type=fmi_type, start_values=params, stop_time=t_end,
                     output_interval=step, output=["X", "V"], **extra)
    return float(r["time"][-1]), float(r["X"][-1]), float(r["V"][-1])


def libcosim_run(fmu, params, t_end, step):
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)
    vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
    nanos = round(step * 1e9)
    execution = CosimExecution.from_step_size(nanos)
    robot = execution.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="robot"))
    for name, value in params.items():
        execution.real_initial_value(robot, vr[name], value)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    if not execution.simulate_until(round(t_end * 1e9)):
        raise RuntimeError("libcosim: simulate_until failed")
    x, v = observer.last_real_values(robot, [vr["X"], vr["V"]])
    return round(t_end * 1e9) / 1e9, float(x), float(v)


def ecos_run(fmu, params, t_end, step):
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.EcosSimulationStructure import EcosSimulationStructure
    if any("[" in k for k in params) and fmi3_arrays(fmu, params) != params:
        # ecospy 0.7.2 registers no FMI 3 array variable: phi0 cannot be set through it
        raise SystemExit("ecos cannot set FMI 3 array elements " + ", ".join(params))
    with EcosSimulationStructure() as structure:
        structure.add_model("robot", fmu)
        structure.add_parameter_set("start", {f"robot::{k}": v for k, v in params.items()})
        with EcosSimulation(structure=structure, step_size=step) as sim:
            sim.init(parameter_set="start")
            sim.step(round(t_end / step))     # whole steps: ecos adds the step to its clock
            out = sim.get_time(), sim.get_real("robot::X"), sim.get_real("robot::V")
            sim.terminate()
    return tuple(float(x) for x in out)


def container_run(fmu, params, t_end, step):
    """The fmu-manipulation-toolbox container around the FMU, simulated by fmpy."""
    from fmpy import simulate_fmu
    tool = Path(sys.executable).with_name("fmucontainer")
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(fmu, Path(tmp) / Path(fmu).name)
        Path(tmp, "robot.csv").write_text("rule;from_fmu;from_port;to_fmu;to_port\n"
                                          f"FMU;{Path(fmu).name};;;\n"
                                          f"OUTPUT;{Path(fmu).name};X;;X\nOUTPUT;{Path(fmu).name};V;;V\n")
        proc = subprocess.run([str(tool), "-container", f"robot.csv:{step}", "-auto-parameter",
                               "-fmu-directory", tmp], cwd=tmp, capture_output=True, text=True)
        container = Path(tmp, "robot.fmu")
        if not container.exists():
            raise RuntimeError(f"fmucontainer made no FMU: {proc.stdout[-2000:]} {proc.stderr[-2000:]}")
        prefix = Path(fmu).stem.lower() + "."
        r = simulate_fmu(str(container), start_values={prefix + k: v for k, v in params.items()},
                         stop_time=t_end, output_interval=step, output=["X", "V"])
    return float(r["time"][-1]), float(r["X"][-1]), float(r["V"][-1])


MASTERS = {
    "fmpy-cs": lambda *a: fmpy_run(*a, fmi_type="CoSimulation"),
    "fmpy-me-cvode": lambda *a: fmpy_run(*a, fmi_type="ModelExchange"),
    "libcosim": libcosim_run,
    "ecos": ecos_run,
    "container": container_run,
}

if __name__ == "__main__":
    master, fmu, params, t_end, step = sys.argv[1:]
    os.environ.setdefault("ECOS_LOG_LEVEL", "error")
    t, x, v = MASTERS[master](fmu, json.loads(params), float(t_end), float(step))
    print(json.dumps({"time": t, "X": x, "V": v}))
