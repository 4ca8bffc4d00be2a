"""VibroDrive: simulation and averaging theory of the three-module
vibration-driven system of Fang and Xu (2012).  See README, "Python API", for the layers."""
from .parameters import PAPER, Dimensional, Dimensionless, ParameterError

__all__ = ["PAPER", "Dimensional", "Dimensionless", "ParameterError"]
__version__ = "0.1.0"
