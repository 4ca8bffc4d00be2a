"""The rules that several layers apply, each implemented once here: the steady-state
window and its convergence test (SPEC section 4), the stuck threshold, the
correlation of two signals, and when two phases count as "equal" or "opposite".

Thresholds (chosen here; SPEC leaves them open):
- a module *sticks* when it is stuck for more than STICK_MIN = 1 % of the window:
  below that the effect on V_s is under the averaging error itself, and the FMU's
  event hysteresis makes grazing contacts of ~1e-6 of a period possible;
- a window has *converged* when V over its first and second halves agree within
  CONVERGE_RTOL * |V| + CONVERGE_ATOL;
- "phi10 ~ phi30" is |sin((phi10 - phi30)/2)| < PHASE_NEAR = 0.5 (|phi10 - phi30| < 60
  degrees) and "|phi10 - phi30| ~ pi" is |cos((phi10 - phi30)/2)| < PHASE_NEAR.
"""
from __future__ import annotations

import math

import numpy as np

from .parameters import ParameterError

STICK_MIN = 0.01
CONVERGE_RTOL, CONVERGE_ATOL = 1e-3, 1e-5
PHASE_NEAR = 0.5


def averaging_window(period: float, t_settle: float, periods: int) -> tuple[float, float, float]:
    """Window start (t_settle rounded up to a whole period), midpoint and end.

    Starting on a whole period puts every window at the same phase of the
    excitation, so windows of different runs are comparable."""
    if not (t_settle >= 0 and math.isfinite(t_settle)):
        raise ParameterError(f"t_settle must be finite and >= 0, got {t_settle}")
    if int(periods) != periods or periods < 2:
        raise ParameterError(f"periods must be an integer >= 2, got {periods}")
    n0 = math.ceil(t_settle / period - 1e-12)
    t0 = n0 * period
    return t0, (n0 + periods // 2) * period, (n0 + periods) * period


def early_window(period: float, t_settle: float, periods: int) -> tuple[float, float]:
    """A window as long as averaging_window's, after t_settle/2: far enough from the
    main window that a transient still decaying between the two shows up in V."""
    t0, _, t1 = averaging_window(period, t_settle / 2, periods)
    return t0, t1


def window_velocity(window, X, rtol: float = CONVERGE_RTOL, atol: float = CONVERGE_ATOL, early=None):
    """(V, V_first_half, V_second_half, converged) from the positions X at the window's
    (t0, tm, t1).  Converged when the halves agree within rtol |V| + atol and, given
    early = ((e0, e1), (X(e0), X(e1))) of early_window, so does V over that window:
    halves alone agree while a slow transient still drifts (at the paper's optimum V
    still moves by 7e-7 between t = 750 and 1500)."""
    (t0, tm, t1), (a, m, b) = window, X
    V_a, V_b, V = (m - a) / (tm - t0), (b - m) / (t1 - tm), (b - a) / (t1 - t0)
    converged = abs(V_a - V_b) <= rtol * abs(V) + atol
    if early is not None:
        (e0, e1), (Xe0, Xe1) = early
        converged = converged and abs((Xe1 - Xe0) / (e1 - e0) - V) <= rtol * abs(V) + atol
    return V, V_a, V_b, bool(converged)


def sticks(stuck_fraction) -> bool:
    """True where a module is stuck for more than STICK_MIN of the window (arrays too)."""
    return np.asarray(stuck_fraction) > STICK_MIN


def correlation(a, b) -> float:
    """Pearson correlation of two sampled signals; NaN when either is constant (a
    correlation of flat data is undefined, not zero)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    a, b = a - a.mean(), b - b.mean()
    den = math.sqrt(float(a @ a) * float(b @ b))
    return float(a @ b / den) if den > 1e-300 else math.nan


def phases_equal(phi10, phi30):
    """phi10 ~ phi30: |sin((phi10 - phi30)/2)| < PHASE_NEAR (arrays too)."""
    return np.abs(np.sin((np.asarray(phi10) - np.asarray(phi30)) / 2)) < PHASE_NEAR


def phases_opposite(phi10, phi30):
    """|phi10 - phi30| ~ pi: |cos((phi10 - phi30)/2)| < PHASE_NEAR (arrays too)."""
    return np.abs(np.cos((np.asarray(phi10) - np.asarray(phi30)) / 2)) < PHASE_NEAR
