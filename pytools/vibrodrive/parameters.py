"""Dimensional and dimensionless parameter sets and the exact conversions
between them (SPEC section 2, the paper's eqs. (9) and (25)).

Every velocity the paper quotes is in the dimensionless units, so the
dimensionless set is what the rest of the package speaks; the dimensional set
is what the FMU takes.  A set has one phase per module; the paper's chain, and the
defaults, have N_MODULES = 3, and an FMU built for another length takes as many
phases as its modelDescription's N (`vibrodrive.fmu.FMUDriver.n_modules`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

N_MODULES = 3   # the paper's chain: the length of the default phase vectors


class ParameterError(ValueError):
    """A parameter value is out of its allowed range; the message names it."""


def _check(name: str, value: float, *, positive: bool = False, nonnegative: bool = False) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value}")
    if positive and not value > 0:
        raise ParameterError(f"{name} must be > 0, got {value}")
    if nonnegative and not value >= 0:
        raise ParameterError(f"{name} must be >= 0, got {value}")
    return value


def _phases(name: str, phi) -> tuple[float, ...]:
    try:
        phi = tuple(phi)
    except TypeError:
        raise ParameterError(f"{name} must be a sequence of phases (one per module), got {phi!r}") from None
    if not phi:
        raise ParameterError(f"{name} must have one phase per module, got none")
    return tuple(_check(f"{name}[{i + 1}]", p) for i, p in enumerate(phi))


@dataclass(frozen=True)
class Dimensional:
    """SI parameters of the chain; defaults are the paper's examples (48)-(51), g = 10."""

    M: float = 1.0          # kg, body of each module
    m: float = 0.3          # kg, internal mass
    c: float = 130.0        # N/m, springs between neighbours
    b: float = 1.0          # m, amplitude of the internal mass
    omega: float = 11.0     # rad/s
    phi0: tuple = (0.0, 0.0, 0.0)  # rad
    f_plus: float = 0.1
    f_minus: float = 0.4
    g: float = 10.0         # m/s^2; 10 reproduces the paper's eps = 0.0213

    def __post_init__(self):
        for name in ("M", "c", "g"):
            object.__setattr__(self, name, _check(name, getattr(self, name), positive=True))
        for name in ("m", "f_plus", "b"):
            object.__setattr__(self, name, _check(name, getattr(self, name), nonnegative=True))
        object.__setattr__(self, "f_minus", _check("f_minus", self.f_minus, positive=True))
        object.__setattr__(self, "omega", _check("omega", self.omega, positive=True))
        object.__setattr__(self, "phi0", _phases("phi0", self.phi0))

    @property
    def n_modules(self) -> int:
        return len(self.phi0)

    @property
    def time_scale(self) -> float:
        """Seconds per dimensionless time unit: t = t* / sqrt(c/(M+m))."""
        return 1.0 / math.sqrt(self.c / (self.M + self.m))

    def length_scale(self) -> float:
        """L of eq. (25) with |sin((phi10 - phi30)/2)| = 1, as the paper fixes it."""
        detuning = abs((self.M + self.m) * self.omega**2 - self.c)
        if detuning == 0:
            raise ParameterError("omega is exactly at the first natural frequency: eq. (25) gives no length scale")
        return math.sqrt(2) * self.m * self.b * self.omega**2 / detuning

    def to_dimensionless(self, L: float | None = None) -> Dimensionless:
        """Eq. (9). L defaults to eq. (25)'s length scale."""
        L = self.length_scale() if L is None else _check("L", L, positive=True)
        if self.m * self.b == 0:
            raise ParameterError("m*b = 0: there is no drive, so eq. (25) gives no length scale")
        Mt = self.M + self.m
        return Dimensionless(
            eps=self.f_minus * Mt * self.g / (self.c * L),
            beta=self.m * self.c * self.b / (Mt**2 * self.g * self.f_minus),
            Omega=self.omega * math.sqrt(Mt / self.c),
            k=self.f_plus / self.f_minus,
            phi=self.phi0,
        )

    def fmu_values(self) -> dict[str, float]:
        """Start values for the FMU, by Modelica name."""
        values = {name: getattr(self, name) for name in ("M", "m", "c", "b", "omega", "f_plus", "f_minus", "g")}
        values.update({f"phi0[{i + 1}]": p for i, p in enumerate(self.phi0)})
        return values


# Split of the unit total mass used for dimensionless runs.  Any split gives the
# same dimensionless motion (only M+m and m*b enter eq. (1)); this one is the paper's.
_MASS_RATIO = 0.3 / 1.3


@dataclass(frozen=True)
class Dimensionless:
    """Parameters of eqs. (10)-(13); defaults are the paper's case converted exactly."""

    eps: float = field(default=None)
    beta: float = field(default=None)
    Omega: float = field(default=None)
    k: float = 0.25
    phi: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        paper = _PAPER
        for name in ("eps", "beta", "Omega"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, getattr(paper, name) if paper else None)
        object.__setattr__(self, "eps", _check("eps", self.eps, positive=True))
        object.__setattr__(self, "beta", _check("beta", self.beta, nonnegative=True))
        object.__setattr__(self, "Omega", _check("Omega", self.Omega, positive=True))
        object.__setattr__(self, "k", _check("k", self.k, nonnegative=True))
        object.__setattr__(self, "phi", _phases("phi", self.phi))

    @property
    def n_modules(self) -> int:
        return len(self.phi)

    @property
    def period(self) -> float:
        """Excitation period 2 pi / Omega."""
        return 2 * math.pi / self.Omega

    @property
    def sigma(self) -> float:
        """Detuning sigma = (Omega^2 - 1)/eps of eq. (27)."""
        return (self.Omega**2 - 1) / self.eps

    def with_(self, **changes) -> "Dimensionless":
        return replace(self, **changes)

    def to_dimensional(self) -> Dimensional:
        """SPEC section 2's exact mapping: M+m = 1 kg, c = 1 N/m, g = 1, L = 1 m,
        omega = Omega, f- = eps, f+ = k eps, m b = eps beta.  Then t* = t and x* = x."""
        m = _MASS_RATIO
        return Dimensional(M=1.0 - m, m=m, c=1.0, b=self.eps * self.beta / m, omega=self.Omega,
                           phi0=self.phi, f_plus=self.k * self.eps, f_minus=self.eps, g=1.0)


# Dimensionless() fills missing eps/beta/Omega from _PAPER, which must exist
# (as None) while it is itself being built from the dimensional defaults.
_PAPER = None
_PAPER = Dimensional().to_dimensionless()
PAPER = _PAPER
"""The paper's case: eps = 0.02127 (g = 10), beta = 5.769, Omega = 1.1, k = 0.25, phi = 0."""
