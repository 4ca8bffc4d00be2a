"""Runs of the FMU: time histories and the average steady-state velocity.

Everything here takes dimensionless parameters (the paper's units) or a
dimensional set; dimensionless runs use SPEC section 2's exact mapping, under
which the FMU's seconds and metres are the dimensionless time and length.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from .fmu import FMUDriver
from .parameters import N_MODULES, Dimensional, Dimensionless, ParameterError

MODULE_FIELDS = ("x", "v", "mode", "R", "F", "xi")
DEFAULT_OUTPUTS = (["X", "V", "eta[1]", "eta[2]", "W_friction", "W_actuator"]
                   + [f"module[{i}].{f}" for f in MODULE_FIELDS for i in range(1, N_MODULES + 1)])
DEFAULT_TOLERANCE = 1e-8
MAX_SAMPLES = 10_000_000  # rows of one time history; far beyond what fits a plot, not memory

_driver: FMUDriver | None = None


def driver() -> FMUDriver:
    """The process-wide FMU instance, created on first use."""
    global _driver
    if _driver is None:
        _driver = FMUDriver()
    return _driver


def _as_dimensional(params) -> tuple[Dimensional, float]:
    """The FMU's parameter set and the dimensional seconds per dimensionless time unit."""
    if isinstance(params, Dimensionless):
        return params.to_dimensional(), 1.0
    if isinstance(params, Dimensional):
        return params, params.time_scale
    raise TypeError(f"expected Dimensionless or Dimensional parameters, got {type(params).__name__}")


def sample(params, times, outputs=DEFAULT_OUTPUTS, tolerance: float = DEFAULT_TOLERANCE,
           fmu: FMUDriver | None = None) -> pd.DataFrame:
    """One run from rest, the outputs read at each of the increasing `times`
    (nothing is recorded before the first).  Modes and switch counts are integers."""
    fmu = fmu or driver()
    dim, _ = _as_dimensional(params)
    outputs = list(outputs)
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


def simulate(params, t_end: float, dt: float = 0.05, outputs=DEFAULT_OUTPUTS,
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
    converged: bool              # the two halves agree, and so does an earlier window (see steady_state)
    V_halves: tuple
    t0: float
    t1: float
    V_mps: float | None = None   # V_s in m/s, for dimensional parameters
    V_early: float | None = None  # V over the same number of periods after t_settle/2
    method: str = "settling"     # "settling", or "shooting" (a periodic orbit, see orbits.py)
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


def averaging_window(period: float, t_settle: float, periods: int) -> tuple[float, float, float]:
    """Window start (t_settle rounded up to a whole period), midpoint and end.

    Starting on a whole period puts every window at the same phase of the
    excitation, so windows of different runs are comparable."""
    if not (t_settle >= 0 and math.isfinite(t_settle)):
        raise ParameterError(f"t_settle must be finite and >= 0, got {t_settle}")
    if int(periods) != periods or periods < 2:
        raise ParameterError(f"periods must be an integer >= 2, got {periods}")
    n0 = math.ceil(t_settle / period - 1e-12)
    t0 = n0 * period
    return t0, (n0 + periods // 2) * period, (n0 + periods) * period


STEADY_OUTPUTS = (["X"] + [f"module[{i}].time_stuck" for i in range(1, N_MODULES + 1)]
                  + [f"module[{i}].switches" for i in range(1, N_MODULES + 1)])


def early_window(period: float, t_settle: float, periods: int) -> tuple[float, float]:
    """A window of the same length after t_settle/2: far enough from the main window
    that a transient still decaying between the two shows up in V."""
    t0, _, t1 = averaging_window(period, t_settle / 2, periods)
    return t0, t1


def _window_result(window, samples, unit: float = 1.0, converge_rtol: float = 1e-3,
                   converge_atol: float = 1e-5, V_mps: bool = False, early=None) -> SteadyState:
    """SteadyState from STEADY_OUTPUTS sampled at the window's start, middle and end.
    unit: the dimensionless velocity unit in the samples' units (1 when dimensionless);
    window times are in the samples' time unit, and t0, t1 are reported divided by
    ts = the time unit (1 when dimensionless).  early: optional ((e0, e1), (X(e0), X(e1)))
    of the earlier window; converged then also needs its V to agree."""
    (t0, tm, t1), ts = window
    a, m, b = (np.asarray(x, float) for x in samples)
    V_a, V_b = (m[0] - a[0]) / (tm - t0), (b[0] - m[0]) / (t1 - tm)
    V_dim = (b[0] - a[0]) / (t1 - t0)
    V = V_dim / unit
    stuck = (b[1:1 + N_MODULES] - a[1:1 + N_MODULES]) / (t1 - t0)
    sw = np.rint(b[1 + N_MODULES:] - a[1 + N_MODULES:]).astype(int)

    def agree(Vx, Vy):
        return abs(Vx - Vy) / unit <= converge_rtol * abs(V) + converge_atol

    converged = bool(agree(V_a, V_b))
    V_early = None
    if early is not None:
        (e0, e1), (Xe0, Xe1) = early
        V_early_dim = (Xe1 - Xe0) / (e1 - e0)
        V_early = float(V_early_dim / unit)
        converged = converged and bool(agree(V_early_dim, V_dim))
    return SteadyState(V=float(V), stuck_fraction=tuple(float(x) for x in stuck), switches=int(sw.sum()),
                       switches_per_module=tuple(int(x) for x in sw), converged=converged,
                       V_halves=(float(V_a / unit), float(V_b / unit)), t0=t0 / ts, t1=t1 / ts,
                       V_mps=float(V_dim) if V_mps else None, V_early=V_early)


def steady_state(params, t_settle: float = 1500.0, periods: int = 20,
                 tolerance: float = DEFAULT_TOLERANCE, converge_rtol: float = 1e-3,
                 converge_atol: float = 1e-5, fmu: FMUDriver | None = None,
                 method: str = "settling") -> SteadyState:
    """V_s = (X(t1) - X(t0)) / (t1 - t0) over `periods` excitation periods after
    t_settle (SPEC section 4), both in dimensionless time.  Converged when the two
    halves of the window, and a window of the same length after t_settle/2, give the
    same V within converge_rtol*|V| + converge_atol: agreeing halves alone pass while
    the transient still drifts slowly.

    method="shooting": the periodic orbit itself, by Newton on the stroboscopic map
    (orbits.steady_state_shooting); it falls back to this settling run when Newton
    does not converge, and says so in `message`."""
    if method == "shooting":
        from .orbits import steady_state_shooting
        return steady_state_shooting(params, t_settle=t_settle, periods=periods, tolerance=tolerance,
                                     converge_rtol=converge_rtol, converge_atol=converge_atol, fmu=fmu)
    if method != "settling":
        raise ParameterError(f"method must be 'settling' or 'shooting', got {method!r}")
    fmu = fmu or driver()
    dim, ts = _as_dimensional(params)
    nondim = params if isinstance(params, Dimensionless) else params.to_dimensionless()
    times = tuple(t * ts for t in averaging_window(nondim.period, t_settle, periods))
    early_t = tuple(t * ts for t in early_window(nondim.period, t_settle, periods))
    fmu.start_dimensional(dim, tolerance)
    samples, early_X = [], []
    for t in sorted(set(times + early_t)):
        fmu.advance(t)
        values = fmu.get(STEADY_OUTPUTS)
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
                                converge_rtol: float = 1e-3, converge_atol: float = 1e-5,
                                fmu_path=None) -> SteadyState:
    """The same measurement through the FMU's Model Exchange interface, integrated
    by fmpy with SUNDIALS CVode: an independent integrator and event loop, used to
    cross-check the co-simulation solver."""
    from fmpy import simulate_fmu
    from .fmu import default_fmu_path

    times = averaging_window(params.period, t_settle, periods)
    early_t = early_window(params.period, t_settle, periods)
    result = simulate_fmu(str(fmu_path or default_fmu_path()), fmi_type="ModelExchange", solver="CVode",
                          start_values=params.to_dimensional().fmu_values(), stop_time=times[2],
                          relative_tolerance=rtol, output_interval=params.period / samples_per_period,
                          output=list(STEADY_OUTPUTS))
    # the window's times are on the output grid; interp only absorbs rounding of the grid times
    samples = [[np.interp(t, result["time"], result[name]) for name in STEADY_OUTPUTS] for t in times]
    early_X = [np.interp(t, result["time"], result["X"]) for t in early_t]
    return _window_result((times, 1.0), samples, 1.0, converge_rtol, converge_atol,
                          early=(early_t, early_X))
