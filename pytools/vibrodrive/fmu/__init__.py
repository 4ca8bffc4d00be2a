"""The FMU layer: the fmpy driver of the built FMU and the runs made with it."""
from .driver import FMU_NAME, FMUDriver, FMUError, default_fmu_path
from .simulation import (DEFAULT_OUTPUTS, SteadyState, averaging_window, sample, simulate, steady_state,
                         steady_state_model_exchange)

__all__ = ["FMU_NAME", "FMUDriver", "FMUError", "default_fmu_path", "DEFAULT_OUTPUTS", "SteadyState",
           "averaging_window", "sample", "simulate", "steady_state", "steady_state_model_exchange"]
