"""The paper's theory: first-order averaging of the chain (Sect. 3)."""
from .averaging import (AveragingResult, Solution, eta_from_averaging, fbar, jacobian, situation, solve, solve_line,
                        validity)

__all__ = ["AveragingResult", "Solution", "eta_from_averaging", "fbar", "jacobian", "situation", "solve", "solve_line",
           "validity"]
