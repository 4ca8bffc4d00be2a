"""Runs of the FMU: time histories and the average steady-state velocity.

Everything here takes dimensionless parameters (the paper's units) or a
dimensional set; dimensionless runs use SPEC section 2's exact mapping, under
which the FMU's seconds and metres are the dimensionless time and length.  Outputs
and result vectors have one entry per module of the FMU's chain (its N).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from fmpy import read_model_description, simulate_fmu

from ..parameters import Dimensional, Dimensionless, ParameterError
from ..rules import CONVERGE_ATOL, CONVERGE_RTOL, averaging_window, early_window, window_velocity
from .driver import FMUDriver, chain_length, check_chain, default_fmu_path

MODULE_FIELDS = ("x", "v", "mode", "R", "F", "xi")
DEFAULT_TOLERANCE = 1e-8
MAX_SAMPLES = 10_000_000  # rows of one time history; far beyond what fits a plot, not memory

_driver: FMUDriver | None = None


def driver() -> FMUDriver:
    """The process-wide FMU instance, created on first use."""
    global _driver
    if _driver is None:
        _driver = FMUDriver()
    return _driver


def default_outputs(n_modules: int) -> list[str]:
    """What `simulate` records: centre, springs, energies and every module's state and forces."""
    return (["X", "V"] + [f"eta[{j}]" for j in range(1, n_modules)] + ["W_friction", "W_actuator"]
            + [f"module[{i}].{f}" for f in MODULE_FIELDS for i in range(1, n_modules + 1)])


def steady_outputs(n_modules: int) -> list[str]:
    """What `steady_state` reads at the window's start, middle and end."""
    return (["X"] + [f"module[{i}].time_stuck" for i in range(1, n_modules + 1)]
            + [f"module[{i}].switches" for i in range(1, n_modules + 1)])


DEFAULT_OUTPUTS = default_outputs(3)   # the paper's chain


def _as_dimensional(params) -> tuple[Dimensional, float]:
    """The FMU's parameter set and the dimensional seconds per dimensionless time unit."""
    if isinstance(params, Dimensionless):
        return params.to_dimensional(), 1.0
    if isinstance(params, Dimensional):
        return params, params.time_scale
    raise TypeError(f"expected Dimensionless or Dimensional parameters, got {type(params).__name__}")


def sample(params, times, outputs=None, tolerance: float = DEFAULT_TOLERANCE,
           fmu: FMUDriver | None = None) -> pd.DataFrame:
    """One run from rest, the outputs read at each of the increasing `times`
    (nothing is recorded before the first).  Modes and switch counts are integers.
    outputs default to default_outputs of the FMU's chain."""
    fmu = fmu or driver()
    dim, _ = _as_dimensional(params)
    check_chain(params, fmu.n_modules)
    outputs = list(default_outputs(fmu.n_modules) if outputs is None else outputs)
    times = np.asarray(times, float)
    fmu.start_dimensional(dim, tolerance)
    data = np.empty((len(times), len(outputs)))
    for k, t in enumerate(times):
        fmu.advance(float(t))
        data[k] = fmu.get(outputs)
    frame = pd.DataFrame(data, columns=outputs)
    frame.insert(0, "time", times)
    for name in outputs:
        if name.endswith(".mode") or name.endswith(".switches"):
            frame[name] = frame[name].astype(int)
    return frame


def simulate(params, t_end: float, dt: float = 0.05, outputs=None,
             tolerance: float = DEFAULT_TOLERANCE, fmu: FMUDriver | None = None) -> pd.DataFrame:
    """Time history sampled every dt up to t_end (in dimensionless time for a
    Dimensionless set, seconds for a Dimensional one)."""
    if not (t_end > 0 and math.isfinite(t_end)):
        raise ParameterError(f"t_end must be finite and > 0, got {t_end}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ParameterError(f"dt must be finite and > 0, got {dt}")
    if t_end / dt > MAX_SAMPLES:
        raise ParameterError(f"t_end/dt = {t_end / dt:.3g} samples is more than {MAX_SAMPLES:.0e}: choose a larger dt")
    n = int(math.floor(t_end / dt + 1e-9))
    return sample(params, np.arange(n + 1) * dt, outputs, tolerance, fmu)


@dataclass
class SteadyState:
    """Average steady-state velocity V_s over [t0, t1] and what the modules did there."""

    V: float                     # dimensionless V_s
    stuck_fraction: tuple        # per module: share of the window spent stuck
    switches: int                # mode changes of all modules in the window
    switches_per_module: tuple
    converged: bool              # the halves agree, and so does an earlier window (rules.window_velocity)
    V_halves: tuple
    t0: float
    t1: float
    V_mps: float | None = None   # V_s in m/s, for dimensional parameters
    V_early: float | None = None  # V over as many periods after t_settle/2
    method: str = "settling"     # or "shooting": a periodic orbit (vibrodrive.dynamics)
    message: str = ""            # e.g. why shooting fell back to settling
    orbit: dict | None = None    # the periodic orbit's summary when method == "shooting"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["stuck_fraction"] = list(self.stuck_fraction)
        d["switches_per_module"] = list(self.switches_per_module)
        d["V_halves"] = list(self.V_halves)
        for name in ("V_mps", "V_early", "orbit"):
            if d[name] is None:
                del d[name]
        return d


def _window_result(window, samples, unit: float = 1.0, converge_rtol: float = CONVERGE_RTOL,
                   converge_atol: float = CONVERGE_ATOL, V_mps: bool = False, early=None) -> SteadyState:
    """SteadyState from steady_outputs(n) sampled at the window's start, middle and end.
    unit: the dimensionless velocity unit in the samples' units (1 when dimensionless);
    window times are in the samples' time unit, and t0, t1 are reported divided by
    ts = the time unit (1 when dimensionless).  early: ((e0, e1), (X(e0), X(e1))) of
    rules.early_window, in the samples' units."""
    (t0, tm, t1), ts = window
    a, m, b = (np.asarray(x, float) for x in samples)
    n = (len(a) - 1) // 2
    V_early = None
    if early is not None:
        (e0, e1), (Xe0, Xe1) = early
        early = ((e0, e1), (Xe0 / unit, Xe1 / unit))
        V_early = float((Xe1 - Xe0) / unit / (e1 - e0))
    # X in dimensionless lengths per sample time unit: the velocities come out dimensionless
    V, V_a, V_b, converged = window_velocity((t0, tm, t1), (a[0] / unit, m[0] / unit, b[0] / unit),
                                             converge_rtol, converge_atol, early)
    stuck = (b[1:1 + n] - a[1:1 + n]) / (t1 - t0)
    sw = np.rint(b[1 + n:] - a[1 + n:]).astype(int)
    return SteadyState(V=float(V), stuck_fraction=tuple(float(x) for x in stuck), switches=int(sw.sum()),
                       switches_per_module=tuple(int(x) for x in sw), converged=converged,
                       V_halves=(float(V_a), float(V_b)), t0=t0 / ts, t1=t1 / ts,
                       V_mps=float(V * unit) if V_mps else None, V_early=V_early)


def steady_state(params, t_settle: float = 1500.0, periods: int = 20,
                 tolerance: float = DEFAULT_TOLERANCE, converge_rtol: float = CONVERGE_RTOL,
                 converge_atol: float = CONVERGE_ATOL, fmu: FMUDriver | None = None) -> SteadyState:
    """V_s = (X(t1) - X(t0)) / (t1 - t0) over `periods` excitation periods after
    t_settle (SPEC section 4), both in dimensionless time, settled from rest.
    Converged when the two halves of the window, and a window as long after
    t_settle/2, give the same V within converge_rtol*|V| + converge_atol.
    (vibrodrive.dynamics.steady_state also offers the periodic orbit by shooting.)"""
    fmu = fmu or driver()
    dim, ts = _as_dimensional(params)
    check_chain(params, fmu.n_modules)
    nondim = params if isinstance(params, Dimensionless) else params.to_dimensionless()
    times = tuple(t * ts for t in averaging_window(nondim.period, t_settle, periods))
    early_t = tuple(t * ts for t in early_window(nondim.period, t_settle, periods))
    fmu.start_dimensional(dim, tolerance)
    samples, early_X = [], []
    outputs = steady_outputs(fmu.n_modules)
    for t in sorted(set(times + early_t)):
        fmu.advance(t)
        values = fmu.get(outputs)
        if t in early_t:
            early_X.append(values[0])
        if t in times:
            samples.append(values)
    # dimensionless velocity unit in m/s: L / time unit
    unit = 1.0 if isinstance(params, Dimensionless) else dim.length_scale() / ts
    return _window_result((times, ts), samples, unit, converge_rtol, converge_atol,
                          V_mps=not isinstance(params, Dimensionless), early=(early_t, early_X))


def steady_state_model_exchange(params: Dimensionless, t_settle: float = 1500.0, periods: int = 20,
                                rtol: float = 1e-10, samples_per_period: int = 8,
                                converge_rtol: float = CONVERGE_RTOL, converge_atol: float = CONVERGE_ATOL,
                                fmu_path=None) -> SteadyState:
    """The same measurement through the FMU's Model Exchange interface, integrated
    by fmpy with SUNDIALS CVode: an independent integrator and event loop, used to
    cross-check the co-simulation solver.  Converged by the same rule as steady_state:
    the halves of the window, and the early window after t_settle/2."""
    times = averaging_window(params.period, t_settle, periods)
    early_t = early_window(params.period, t_settle, periods)
    path = str(fmu_path or default_fmu_path())
    check_chain(params, chain_length(read_model_description(path)))
    outputs = steady_outputs(params.n_modules)
    result = simulate_fmu(path, fmi_type="ModelExchange", solver="CVode",
                          start_values=params.to_dimensional().fmu_values(), stop_time=times[2],
                          relative_tolerance=rtol, output_interval=params.period / samples_per_period,
                          output=outputs)
    # the window's times are on the output grid; interp only absorbs rounding of the grid times
    samples = [[np.interp(t, result["time"], result[name]) for name in outputs] for t in times]
    early_X = [float(np.interp(t, result["time"], result[outputs[0]])) for t in early_t]
    return _window_result((times, 1.0), samples, 1.0, converge_rtol, converge_atol, early=(early_t, early_X))


def sample_window(params, t_settle: float, periods: int, samples_per_period: int, outputs=None,
                  tolerance: float = DEFAULT_TOLERANCE, fmu: FMUDriver | None = None) -> pd.DataFrame:
    """The steady window of `steady_state` (t_settle rounded up to a whole period, then
    `periods` periods), reached from rest unsampled and sampled `samples_per_period`
    times a period.  Samples fall on the period boundaries, so per-period differences
    of the FMU's cumulative outputs (time_stuck, switches, W_actuator) are exact."""
    if int(samples_per_period) != samples_per_period or samples_per_period < 1:
        raise ParameterError(f"samples_per_period must be an integer >= 1, got {samples_per_period}")
    t0, _, _ = averaging_window(params.period, t_settle, periods)
    n = int(periods) * int(samples_per_period)
    return sample(params, t0 + params.period * np.arange(n + 1) / samples_per_period, outputs, tolerance, fmu)
