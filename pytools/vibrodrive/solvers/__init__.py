"""Solvers independent of the FMU, for cross-checks."""
from .reference import simulate_reference, steady_state_reference, stuck_time

__all__ = ["simulate_reference", "steady_state_reference", "stuck_time"]
