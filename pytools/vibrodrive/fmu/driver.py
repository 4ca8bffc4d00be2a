"""Driver for the VibroDrive FMU over fmpy.

The FMU is unpacked and instantiated once per `FMUDriver`; each run resets the
instance and sets new start values.  That reuse is what makes sweeps cheap:
loading the shared library and parsing the modelDescription happen once.
The chain length is the FMU's: its modelDescription's constant N (`n_modules`).
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real, fmi2ValueReference)

from .. import resources
from ..parameters import Dimensional, ParameterError

FMU_NAME = resources.FMU_NAME


class FMUError(RuntimeError):
    """An FMI call failed; the message carries what the FMU logged."""


def default_fmu_path() -> Path:
    """$VIBRODRIVE_FMU, else the checkout's build/ FMU, else the one inside the installed package."""
    return resources.fmu_path()


def chain_length(model_description) -> int:
    """Modules of the chain the FMU was built for: its constant N, which must agree with
    its phi0[i] parameters (one per module)."""
    variables = {v.name: v for v in model_description.modelVariables}
    phases = sum(1 for name in variables if name.startswith("phi0["))
    if "N" not in variables:
        raise FMUError("the FMU's modelDescription has no variable N (number of modules)")
    n = int(variables["N"].start)
    if n < 1 or n != phases:
        raise FMUError(f"the FMU's modelDescription has N = {n} but {phases} phases phi0[i]")
    return n


def fmu_chain_length(fmu_path=None) -> int:
    """chain_length of an FMU file (reads only its modelDescription)."""
    path = Path(fmu_path) if fmu_path else default_fmu_path()
    if not path.exists():
        raise FileNotFoundError(f"FMU not found: {path} (build it with `make fmu`)")
    return chain_length(read_model_description(str(path)))


def check_chain(params, n_modules: int) -> None:
    """ParameterError unless the parameter set has one phase per module of the FMU."""
    n = params.n_modules
    if n != n_modules:
        name = "phi0" if isinstance(params, Dimensional) else "phi"
        raise ParameterError(f"{name} must be {n_modules} phases (the FMU's chain has {n_modules} modules), got {n}")


def _runs(positions: list[int]) -> list[tuple[int, int, int]]:
    """Maximal runs of consecutive positions: (first, last + 1, index of first in the list)."""
    runs = []
    for k, pos in enumerate(positions):
        if runs and runs[-1][1] == pos:
            runs[-1][1] = pos + 1
        else:
            runs.append([pos, pos + 1, k])
    return [tuple(r) for r in runs]


class FMUDriver:
    """One Co-Simulation instance of the FMU, reused for many runs."""

    def __init__(self, fmu_path: str | os.PathLike | None = None):
        path = Path(fmu_path) if fmu_path else default_fmu_path()
        if not path.exists():
            raise FileNotFoundError(f"FMU not found: {path} (build it with `make fmu`)")
        self.path = path
        self._unzipdir = extract(str(path))
        self.model_description = read_model_description(self._unzipdir)
        self.vr = {v.name: v.valueReference for v in self.model_description.modelVariables}
        self.types = {v.name: v.type for v in self.model_description.modelVariables}
        self.n_modules = chain_length(self.model_description)
        self.messages: list[str] = []
        self._hot: dict = {}   # reader/starter functions by their names
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        # No fmpy.logging.addLoggerProxy: it keeps one logger per process, so a second
        # driver would receive this one's messages and a closed driver's dead callback
        # would be called (a segfault).  The FMU hands over preformatted messages
        # (every '%' doubled), so each instance's own callback reads them directly.
        self._fmu = FMU2Slave(guid=self.model_description.guid, unzipDirectory=self._unzipdir,
                              modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                              instanceName="vibrodrive")
        self._fmu.instantiate(callbacks=self._callbacks)
        # The calls made at every run (reset, initialization, doStep, the prebuilt
        # start and read) go to the FMI C functions directly, with their prototypes as
        # fmpy declared them: fmpy's Python wrappers (argument conversion, call logging)
        # were about a third of a one-period run, the unit of shooting's Newton.
        self._dll, self._component = self._fmu.dll, self._fmu.component
        self._fresh = True
        self.time = 0.0

    def _log(self, env, instance, status, category, message):
        self.messages.append(message.decode("utf-8", "replace").replace("%%", "%"))

    def _call(self, what: str, fn, *args):
        try:
            return fn(*args)
        except Exception as e:
            detail = "; ".join(self.messages[-3:]) or str(e)
            raise FMUError(f"{what}: {detail}") from None

    def _check(self, what: str, status: int) -> None:
        """FMUError for a status above fmi2Warning (as fmpy raises) from a direct C call."""
        if status > 1:
            detail = "; ".join(self.messages[-3:]) or f"status {status}"
            raise FMUError(f"{what}: {detail}")

    def start(self, values: dict[str, float], start_time: float = 0.0) -> None:
        """Reset the instance, set start values by name (Reals, and Integer parameters
        such as sensitivities) and initialize."""
        self._reset()
        unknown = [n for n in values if n not in self.vr]
        if unknown:
            raise KeyError(f"unknown FMU variable(s): {', '.join(unknown)}")
        names = [n for n in values if self.types[n] != "Integer"]
        self._call("setting start values", self._fmu.setReal, [self.vr[n] for n in names],
                   [float(values[n]) for n in names])
        self._set_integers({n: values[n] for n in values if self.types[n] == "Integer"})  # e.g. sensitivities
        self._initialize(start_time)

    def _reset(self) -> None:
        self.messages.clear()
        if not self._fresh:
            self._check("fmi2Reset", self._dll.fmi2Reset(self._component))
        self._fresh = False

    def _set_integers(self, ints: dict) -> None:
        if ints:
            n = len(ints)
            self._check("setting Integer parameters", self._dll.fmi2SetInteger(
                self._component, (fmi2ValueReference * n)(*[self.vr[k] for k in ints]), n,
                (fmi2Integer * n)(*[int(v) for v in ints.values()])))

    def _initialize(self, start_time: float) -> None:
        dll, c = self._dll, self._component
        self._check("fmi2SetupExperiment", dll.fmi2SetupExperiment(c, 0, 0.0, start_time, 0, 0.0))
        self._check("fmi2EnterInitializationMode", dll.fmi2EnterInitializationMode(c))
        self._check("fmi2ExitInitializationMode", dll.fmi2ExitInitializationMode(c))
        self.time = start_time

    def start_dimensional(self, params: Dimensional, tolerance: float | None = None) -> None:
        check_chain(params, self.n_modules)
        values = params.fmu_values()
        if tolerance is not None:
            values["tolerance"] = tolerance
        self.start(values)

    def advance(self, t: float) -> None:
        """Advance the co-simulation to time t in one communication step."""
        if t < self.time:
            raise ValueError(f"cannot go back in time from {self.time} to {t}")
        status = self._dll.fmi2DoStep(self._component, self.time, t - self.time, 1)
        if status > 1:
            self._check(f"fmi2DoStep to t = {t}", status)
        self.time = t

    def get(self, names: list[str]) -> np.ndarray:
        """Current values of the named variables (Reals and Integers) as floats."""
        reals = [n for n in names if self.types[n] == "Real"]
        ints = [n for n in names if self.types[n] == "Integer"]
        out = {}
        if reals:
            out.update(zip(reals, self._call("fmi2GetReal", self._fmu.getReal, [self.vr[n] for n in reals])))
        if ints:
            out.update(zip(ints, self._call("fmi2GetInteger", self._fmu.getInteger, [self.vr[n] for n in ints])))
        return np.array([out[n] for n in names], dtype=float)

    def starter(self, names: list[str]):
        """Cached per list of names: see _starter."""
        return self._cached(self._starter, names)

    def _cached(self, make, names: list[str]):
        key = (make.__name__, tuple(names))
        if key not in self._hot:
            self._hot[key] = make(list(names))
        return self._hot[key]

    def _starter(self, names: list[str]):
        """A function start(values) that does start(dict(zip(names, values))) for the Real
        variables `names` and the Integer ones given as start(values, ints={name: value}),
        with the value-reference arrays built once (for loops of many short runs)."""
        unknown = [n for n in names if n not in self.vr or self.types[n] != "Real"]
        if unknown:
            raise KeyError(f"unknown FMU Real variable(s): {', '.join(unknown)}")
        vr_real = (fmi2ValueReference * len(names))(*[self.vr[n] for n in names])
        real_values = (fmi2Real * len(names))()
        set_real, c = self._dll.fmi2SetReal, self._component

        def start(values, ints: dict | None = None) -> None:
            self._reset()
            real_values[:] = [float(v) for v in values]
            self._check("setting start values", set_real(c, vr_real, len(names), real_values))
            self._set_integers(ints or {})
            self._initialize(0.0)
        return start

    def set_tunable(self, values: dict[str, int]) -> None:
        """Set tunable Integer parameters at the current communication point (sensitivities = 1
        restarts the solver's sensitivities here)."""
        names = list(values)
        self._call("fmi2SetInteger", self._fmu.setInteger, [self.vr[n] for n in names],
                   [int(values[n]) for n in names])

    def reader(self, names: list[str]):
        """Cached per list of names: see _reader."""
        return self._cached(self._reader, names)

    def _reader(self, names: list[str]):
        """A function of no arguments returning get(names): the value-reference and value
        arrays are built once, for loops that read the same variables after every run."""
        reals = [k for k, n in enumerate(names) if self.types[n] == "Real"]
        ints = [k for k, n in enumerate(names) if self.types[n] == "Integer"]
        vr_real = (fmi2ValueReference * len(reals))(*[self.vr[names[k]] for k in reals])
        vr_int = (fmi2ValueReference * len(ints))(*[self.vr[names[k]] for k in ints])
        real_values, int_values = (fmi2Real * len(reals))(), (fmi2Integer * len(ints))()
        real_view, int_view = np.frombuffer(real_values, float), np.frombuffer(int_values, np.int32)
        get_real, get_integer, c = self._dll.fmi2GetReal, self._dll.fmi2GetInteger, self._component
        # the values go into place by runs of consecutive names (slices: cheaper than an
        # index array for the usual lists, where Reals and Integers come in blocks)
        real_runs, int_runs = _runs(reals), _runs(ints)

        def read() -> np.ndarray:
            out = np.empty(len(names))
            if reals:
                self._check("fmi2GetReal", get_real(c, vr_real, len(reals), real_values))
                for a, b, k in real_runs:
                    out[a:b] = real_view[k:k + b - a]
            if ints:
                self._check("fmi2GetInteger", get_integer(c, vr_int, len(ints), int_values))
                for a, b, k in int_runs:
                    out[a:b] = int_view[k:k + b - a]
            return out
        return read

    def set_inputs(self, values: dict[str, float], derivatives: dict[str, float] | None = None) -> None:
        """Set inputs (F_ext[i], delta_omega[i]) for the coming communication steps;
        with `derivatives` (first order) they ramp linearly over the next step."""
        names = list(values)
        self._call("fmi2SetReal (inputs)", self._fmu.setReal, [self.vr[n] for n in names],
                   [float(values[n]) for n in names])
        if derivatives:
            names = list(derivatives)
            self._call("fmi2SetRealInputDerivatives", self._fmu.setRealInputDerivatives,
                       [self.vr[n] for n in names], [1] * len(names), [float(derivatives[n]) for n in names])

    def save_state(self) -> bytes:
        """The instance's complete state, serialized (fmi2GetFMUstate + fmi2SerializeFMUstate)."""
        state = self._call("fmi2GetFMUstate", self._fmu.getFMUstate)
        try:
            return bytes(self._call("fmi2SerializeFMUstate", self._fmu.serializeFMUstate, state))
        finally:
            self._fmu.freeFMUstate(state)

    def restore_state(self, data: bytes) -> None:
        """Continue from a state of save_state (this process's or another's, same FMU build)."""
        self.messages.clear()
        state = self._call("fmi2DeSerializeFMUstate", self._fmu.deSerializeFMUstate, data)
        try:
            self._call("fmi2SetFMUstate", self._fmu.setFMUstate, state)
        finally:
            self._fmu.freeFMUstate(state)
        self.time = self._fmu.getRealStatus(2)  # fmi2LastSuccessfulTime

    def close(self) -> None:
        if self._fmu is not None:
            try:
                self._fmu.freeInstance()
            finally:
                self._fmu = None
                shutil.rmtree(self._unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
