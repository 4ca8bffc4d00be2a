"""VibroDrive: simulation and averaging theory of the three-module
vibration-driven system of Fang and Xu (2012)."""
from .parameters import Dimensional, Dimensionless, ParameterError

__all__ = ["Dimensional", "Dimensionless", "ParameterError"]
__version__ = "0.1.0"
