"""The FMU layer: the fmpy driver of the built FMU and the runs made with it."""
from ..rules import averaging_window
from .driver import FMU_NAME, FMUDriver, FMUError, chain_length, check_chain, default_fmu_path, fmu_chain_length
from .simulation import (DEFAULT_OUTPUTS, SteadyState, default_outputs, sample, sample_window, simulate,
                         steady_outputs, steady_state, steady_state_model_exchange)

__all__ = ["FMU_NAME", "FMUDriver", "FMUError", "chain_length", "check_chain", "default_fmu_path",
           "fmu_chain_length", "DEFAULT_OUTPUTS", "SteadyState", "averaging_window", "default_outputs", "sample",
           "sample_window", "simulate", "steady_outputs", "steady_state", "steady_state_model_exchange"]
