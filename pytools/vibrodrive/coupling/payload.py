"""The towed payload of issue 8 item 7: two FMUs described by an SSP file, run by ecos and
libcosim, against the monolithic Modelica model of the same physics (rumoca).

    robot (VibroDrive, optimal gait phi0 = (0, 0, 3.1))
        module[3].x, module[3].v  ->  payload.x_in, payload.v_in
        payload.F_tether          ->  robot.F_ext[3]

Both masters are fixed-step Jacobi masters: over a communication step h each FMU holds
the other's output from the step's start, so the tether force the robot sees lags by up
to h and the coupling error is first order in h.  Each FMU on its own is exact to its
tolerance (the robot locates its switches, the sledge's piecewise solution is closed
form), so what is measured is the coupling error alone.

ecospy and libcosimpy are test extras (`pip install -e .[test]`), imported when used.
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .. import modelica, resources

PAYLOAD_FMU = "TowedPayload.fmu"
MODELICA_MODEL = "VibroDrive.Examples.TowedPayload"
ROBOT = {"phi0[3]": 3.1}                                       # the paper's optimal gait
PAYLOAD = {"m_s": 1.0, "mu_s": 0.3, "k_t": 5.0, "d_t": 0.5}    # sticks part of each period
CONNECTIONS = [("robot", "module[3].x", "payload", "x_in"), ("robot", "module[3].v", "payload", "v_in"),
               ("payload", "F_tether", "robot", "F_ext[3]")]
# ecos applies a parameter set by name at init: every component's set has this one
PARAMETER_SET = "start"
OBSERVED = [("robot", "X"), ("robot", "module[3].x"), ("payload", "x_s"), ("payload", "F_tether")]
MODELICA_NAMES = {("robot", "X"): "robot.X", ("robot", "module[3].x"): "robot.module[3].x",
                  ("payload", "x_s"): "sledge.x", ("payload", "F_tether"): "T"}


def write_ssp(out: Path, robot_fmu: Path | None = None, payload_fmu: Path | None = None,
              robot: dict | None = None, payload: dict | None = None, stop_time: float = 10.0) -> Path:
    """The two-FMU system as an SSP 1.0 archive: SystemStructure.ssd and both FMUs in resources/."""
    robot_fmu = Path(robot_fmu or resources.fmu_path())
    payload_fmu = Path(payload_fmu or resources.fmu_path(PAYLOAD_FMU))
    values = {"robot": {**ROBOT, **(robot or {})}, "payload": {**PAYLOAD, **(payload or {})}}
    sources = {"robot": robot_fmu, "payload": payload_fmu}
    kinds = {"robot": {"module[3].x": "output", "module[3].v": "output", "F_ext[3]": "input", "X": "output"},
             "payload": {"x_in": "input", "v_in": "input", "F_tether": "output", "x_s": "output"}}

    def component(name):
        connectors = "\n".join(f'          <ssd:Connector name={quoteattr(c)} kind="{k}"><ssc:Real/></ssd:Connector>'
                               for c, k in kinds[name].items())
        params = "\n".join(f'                    <ssv:Parameter name={quoteattr(p)}><ssv:Real value="{v!r}"/>'
                           '</ssv:Parameter>' for p, v in values[name].items())
        return f"""      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{sources[name].name}">
        <ssd:Connectors>
{connectors}
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="{PARAMETER_SET}">
                <ssv:Parameters>
{params}
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>"""

    connections = "\n".join(f'      <ssd:Connection startElement="{a}" startConnector={quoteattr(b)} '
                            f'endElement="{c}" endConnector={quoteattr(d)}/>' for a, b, c, d in CONNECTIONS)
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="TowedPayload"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="TowedPayload" description="VibroDrive towing a sledge on a spring-damper tether">
    <ssd:Elements>
{component("robot")}
{component("payload")}
    </ssd:Elements>
    <ssd:Connections>
{connections}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop_time!r}"/>
</ssd:SystemStructureDescription>
"""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd)
        for p in sources.values():
            z.write(p, f"resources/{p.name}")
    return out


@dataclass
class Run:
    master: str
    step: float
    t: np.ndarray            # sample times
    values: dict             # (instance, variable) -> samples at t


def _grid(t_end: float, sample: float, step: float) -> list[int]:
    """Sample instants (after t = 0) as whole numbers of communication steps."""
    every = max(1, round(sample / step))
    if not math.isclose(every * step, sample, rel_tol=1e-9):
        raise ValueError(f"sample interval {sample} is not a whole number of steps {step}")
    return list(range(every, round(t_end / step) + 1, every))


def run_ecos(ssp: Path, step: float, t_end: float = 10.0, sample: float = 0.1) -> Run:
    """ecos reads the .ssp itself (components, connections, parameter sets)."""
    os.environ.setdefault("ECOS_LOG_LEVEL", "error")
    from ecospy.EcosSimulation import EcosSimulation
    grid = _grid(t_end, sample, step)
    rows, done = [], 0
    with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
        sim.init(parameter_set=PARAMETER_SET)
        for n in grid:
            if n > done:
                sim.step(n - done)
                done = n
            rows.append([sim.get_real(f"{i}::{v}") for i, v in OBSERVED])
        sim.terminate()
    return Run("ecos", step, np.array(grid) * step, dict(zip(OBSERVED, np.array(rows).T)))


def run_libcosim(ssp: Path, step: float, t_end: float = 10.0, sample: float = 0.1) -> Run:
    """libcosim reads the SystemStructure.ssd of the unpacked .ssp (its SSP loader takes a
    directory), with a fixed-step algorithm of the given step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    nanos = round(step * 1e9)
    if not math.isclose(nanos * 1e-9, step, rel_tol=1e-12):
        raise ValueError(f"libcosim counts time in ns: step {step} is not a whole number of them")
    grid = _grid(t_end, sample, step)
    with tempfile.TemporaryDirectory() as tmp:
        with zipfile.ZipFile(ssp) as z:
            z.extractall(tmp)
        execution = CosimExecution.from_ssp_file(tmp, step_size=nanos)
        slaves = {s.name.decode() if isinstance(s.name, bytes) else s.name: s.index
                  for s in execution.slave_infos()}
        refs = {}
        for inst, var in OBSERVED:
            for v in execution.slave_variables(slaves[inst]):
                name = v.name.decode() if isinstance(v.name, bytes) else v.name
                if name == var:
                    refs[inst, var] = v.reference
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer)
        rows = []
        for n in grid:
            if not execution.simulate_until(n * nanos):
                raise RuntimeError(f"libcosim: simulate_until({n * step}) failed")
            rows.append([observer.last_real_values(slaves[i], [refs[i, v]])[0] for i, v in OBSERVED])
        shutil.rmtree(tmp, ignore_errors=True)
    return Run("libcosim", step, np.array(grid) * step, dict(zip(OBSERVED, np.array(rows).T)))


def reference(t_end: float = 10.0, sample: float = 0.1, rtol: float = 1e-10) -> Run:
    """The monolithic model of the same physics, VibroDrive.Examples.TowedPayload, by rumoca."""
    params = {"phi0_3": ROBOT["phi0[3]"], **PAYLOAD}
    df = modelica.simulate(MODELICA_MODEL, stop_time=t_end, output_interval=sample, rtol=rtol,
                           parameters=params, events=False)
    df = df[df["time"] > sample / 2]            # the co-simulation runs are sampled after t = 0
    return Run("rumoca (monolithic)", 0.0, df["time"].to_numpy(),
               {k: df[c].to_numpy() for k, c in MODELICA_NAMES.items()})


def coupling_error(run: Run, ref: Run, key=("robot", "X")) -> float:
    """Largest deviation of one variable from the monolithic reference on the sample grid."""
    if len(run.t) != len(ref.t) or np.max(np.abs(run.t - ref.t)) > 1e-9:
        raise ValueError("runs on different sample grids")
    return float(np.max(np.abs(run.values[key] - ref.values[key])))


def observed_order(steps, errors) -> float:
    """Least-squares slope of log(error) against log(step)."""
    return float(np.polyfit(np.log(steps), np.log(errors), 1)[0])
