"""Chains of N modules (issue 10, item 5): the N-module FMU, its steady state, and the
averaging theory generalised to N modules through the chain's normal modes.

Model (dimensionless, SPEC section 2 for N modules): x_i'' = eps beta Omega^2 sin(Omega t +
phi_i) - (L x)_i - eps r(x_i'), L the free-free path Laplacian, whose normal modes are
u_j(i) = cos(j pi (i - 1/2) / N) with omega_j = 2 sin(j pi / (2N)), j = 0 .. N-1 (j = 0 the
rigid motion; N = 3 gives the paper's 1 and sqrt 3).

Averaging (first order, every mode): x_i = V t + X0_i + Re(z_i e^{i Omega t}), z = sum_j
u_j q_j with slowly varying complex modal amplitudes.  Friction enters through its mean
and first harmonic along the ansatz, in closed form (module i slides forward on the arc
alpha_i = arccos(-V / rho_i) of each period, rho_i = |i Omega z_i|):
    <r_i> = (1 + k) alpha_i / pi - 1,    R_i = 2 (1 + k) sin(alpha_i) / pi * (i Omega z_i) / rho_i.
Averaging q'' + omega_j^2 q = f_j over a period gives the slow flow
    z' = i H(z, V) / (2 Omega),  H = (L - Omega^2) z - f + eps R,  f_i = -i eps beta Omega^2 e^{i phi_i},
    V' = -eps sum_i <r_i> / N,
whose fixed points are the steady states.  For N = 3 this is the paper's averaging with the
non-resonant mode's friction kept (an O(eps^2) difference) and the centre-of-mass ripple
included (the `cm_oscillation` option of vibrodrive.averaging).  Stability: eigenvalues of
the Jacobian of the slow flow.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import root

from ..fmu.simulation import DEFAULT_TOLERANCE
from ..parameters import PAPER, ParameterError
from ..rules import averaging_window

ROOT = Path(__file__).resolve().parents[3]
_MASS_RATIO = 0.3 / 1.3


@dataclass(frozen=True)
class Chain:
    phi: tuple
    eps: float = PAPER.eps
    beta: float = PAPER.beta
    Omega: float = PAPER.Omega
    k: float = 0.25

    def __post_init__(self):
        if len(self.phi) < 2:
            raise ParameterError(f"phi must give at least 2 phases (one per module), got {len(self.phi)}")
        for name in ("eps", "Omega"):
            if not getattr(self, name) > 0:
                raise ParameterError(f"{name} must be > 0, got {getattr(self, name)}")
        object.__setattr__(self, "phi", tuple(float(x) for x in self.phi))

    @property
    def N(self) -> int:
        return len(self.phi)

    @property
    def period(self) -> float:
        return 2 * math.pi / self.Omega

    def fmu_values(self) -> dict:
        """SPEC section 2's exact mapping (M+m = c = g = L = 1), so FMU time and length are dimensionless."""
        m = _MASS_RATIO
        v = {"M": 1 - m, "m": m, "c": 1.0, "g": 1.0, "b": self.eps * self.beta / m, "omega": self.Omega,
             "f_minus": self.eps, "f_plus": self.k * self.eps}
        v.update({f"phi0[{i + 1}]": p for i, p in enumerate(self.phi)})
        return v


def chain_fmu(N: int, folder=None) -> Path:
    """The N-module FMU, built with fmu_build/build.py when missing or older than its sources."""
    folder = Path(folder or ROOT / "build" / "chain")
    path = folder / f"VibroDrive_N{N}.fmu"
    sources = [p for p in (ROOT / "fmu_build").rglob("*") if p.suffix in (".c", ".h", ".py") and p.is_file()]
    newest = max((p.stat().st_mtime for p in sources), default=0.0)
    if not path.exists() or path.stat().st_mtime < newest:
        folder.mkdir(parents=True, exist_ok=True)
        subprocess.run([sys.executable, str(ROOT / "fmu_build" / "build.py"), "--modules", str(N),
                        "--out", str(path)], check=True, capture_output=True)
    return path


def evaluate_chain(p: Chain, fmu, t_settle: float = 1500.0, periods: int = 20, samples_per_period: int = 32,
                   tolerance: float = DEFAULT_TOLERANCE) -> dict:
    """V_s, max |eta_i|, stuck fractions and drive power over the steady window (as design.evaluate)."""
    N = p.N
    window = ["X", "W_actuator", "W_friction"] + [f"module[{i}].time_stuck" for i in range(1, N + 1)]
    etas = [f"eta[{i}]" for i in range(1, N)]
    t0, tm, t1 = averaging_window(p.period, t_settle, periods)
    values = p.fmu_values()
    values["tolerance"] = tolerance
    fmu.start(values)
    fmu.advance(t0)
    a = fmu.get(window)
    n = periods * samples_per_period
    stretch, X_mid = 0.0, math.nan
    for j, t in enumerate(t0 + (t1 - t0) * np.arange(1, n + 1) / n):
        fmu.advance(float(t))
        e = fmu.get(etas + ["X"])
        stretch = max(stretch, float(np.abs(e[:-1]).max()))
        if j + 1 == n // 2:
            X_mid = e[-1]
    b = fmu.get(window)
    V = (b[0] - a[0]) / (t1 - t0)
    V_a, V_b = (X_mid - a[0]) / (tm - t0), (b[0] - X_mid) / (t1 - tm)
    span = t1 - t0
    return {"V": float(V), "max_stretch": stretch, "drive_force": p.eps * p.beta * p.Omega**2,
            "P_drive": float((b[1] - a[1]) / span), "P_friction": float((b[2] - a[2]) / span),
            "stuck_fraction": [float(x) for x in (b[3:] - a[3:]) / span],
            "converged": bool(abs(V_a - V_b) <= 1e-3 * abs(V) + 1e-5)}


# ---- averaging through the normal modes ----

def laplacian(N: int) -> np.ndarray:
    L = 2 * np.eye(N) - np.eye(N, k=1) - np.eye(N, k=-1)
    L[0, 0] = L[-1, -1] = 1
    return L


def normal_modes(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies omega_j = 2 sin(j pi / 2N) and modes u_j (columns, unit norm)."""
    j = np.arange(N)
    U = np.cos(np.outer(np.arange(N) + 0.5, j) * math.pi / N)
    return 2 * np.sin(j * math.pi / (2 * N)), U / np.linalg.norm(U, axis=0)


@dataclass
class ChainSolution:
    V: float
    z: np.ndarray           # complex displacement amplitudes of the modules
    stable: bool
    eigenvalues: np.ndarray

    @property
    def modal(self) -> np.ndarray:
        return normal_modes(len(self.z))[1].T @ self.z


def _friction(z, V, p: Chain):
    w = 1j * p.Omega * z
    rho = np.maximum(np.abs(w), 1e-300)
    alpha = np.arccos(np.clip(-V / rho, -1.0, 1.0))
    mean = (1 + p.k) * alpha / math.pi - 1
    R = 2 * (1 + p.k) * np.sin(alpha) / math.pi * w / rho
    return mean, R


def slow_flow(y, p: Chain, L=None) -> np.ndarray:
    """d/dt of y = (Re z, Im z, V) under the averaged equations."""
    N = p.N
    L = laplacian(N) if L is None else L
    z = y[:N] + 1j * y[N:2 * N]
    mean, R = _friction(z, y[-1], p)
    f = -1j * p.eps * p.beta * p.Omega**2 * np.exp(1j * np.asarray(p.phi))
    H = (L - p.Omega**2 * np.eye(N)) @ z - f + p.eps * R
    dz = 1j * H / (2 * p.Omega)
    return np.concatenate([dz.real, dz.imag, [-p.eps * mean.sum() / N]])


def solve_chain(p: Chain) -> list[ChainSolution]:
    """Every steady state of the averaged chain found from a spread of starts (the
    frictionless forced response scaled, drift between -|v| and |v|)."""
    N, L = p.N, laplacian(p.N)
    f = -1j * p.eps * p.beta * p.Omega**2 * np.exp(1j * np.asarray(p.phi))
    try:
        z_lin = np.linalg.solve(L - p.Omega**2 * np.eye(N), f)
    except np.linalg.LinAlgError:
        z_lin = f / p.eps
    v_ref = max(p.Omega * np.abs(z_lin).max(), 1e-6)
    found = []
    for scale in (1.0, 0.5, 0.2):
        for q in (0.0, 0.5, -0.5, 0.9):
            y0 = np.concatenate([(scale * z_lin).real, (scale * z_lin).imag, [q * scale * v_ref]])
            sol = root(slow_flow, y0, args=(p, L), method="hybr", options={"xtol": 1e-12})
            if not sol.success or np.abs(slow_flow(sol.x, p, L)).max() > 1e-10 * max(1.0, v_ref):
                continue
            if any(np.allclose(sol.x, s, atol=1e-7 * max(1.0, v_ref)) for s in found):
                continue
            found.append(sol.x)
    out = []
    for y in found:
        J = np.empty((2 * N + 1, 2 * N + 1))
        for j in range(2 * N + 1):
            h = 1e-7 * max(1.0, abs(y[j]))
            d = np.zeros_like(y)
            d[j] = h
            J[:, j] = (slow_flow(y + d, p, L) - slow_flow(y - d, p, L)) / (2 * h)
        ev = np.linalg.eigvals(J)
        out.append(ChainSolution(V=float(y[-1]), z=y[:N] + 1j * y[N:2 * N],
                                 stable=bool(ev.real.max() < -1e-9 * max(1.0, np.abs(ev).max())), eigenvalues=ev))
    return sorted(out, key=lambda s: s.V)


def averaging_V(p: Chain) -> float:
    """V of the stable steady state (the fastest when several are); NaN when none."""
    stable = [s.V for s in solve_chain(p) if s.stable]
    return max(stable) if stable else math.nan
