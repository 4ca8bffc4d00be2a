"""Analysis of simulated orbits: stick-slip intervals and mechanisms (Sect. 5), and the
averaging prediction beside the simulation."""
from .compare import LINE_NAMES, compare_line, compare_point, format_table
from .stickslip import (ANTI_PHASE, IN_PHASE, PHASE_NEAR, STICK_MIN, StickSlipReport, analyse, analyse_frame,
                        classify, eta_correlation, phase_relation, stick_intervals,
                        stuck_fraction_per_period, switching_pattern, window_outputs)

__all__ = ["LINE_NAMES", "compare_line", "compare_point", "format_table", "ANTI_PHASE", "IN_PHASE", "PHASE_NEAR",
           "STICK_MIN", "StickSlipReport", "analyse", "analyse_frame", "classify", "eta_correlation",
           "phase_relation", "stick_intervals", "stuck_fraction_per_period",
           "switching_pattern", "window_outputs"]
