"""Non-smooth dynamics of the chain through the FMU (issue 9, SPEC section 9): periodic
orbits by shooting on the stroboscopic map with exact monodromy matrices (mode-wise
linear flows and saltation matrices), Floquet multipliers, continuation with labelled
bifurcations, basins of attraction and stroboscopic sections.  Figures of these
studies live in `vibrodrive.dynamics.figures`, apart from the library."""
from ..fmu.simulation import steady_state as settle
from ..parameters import ParameterError
from .basins import basins
from .continuation import Branch, arclength, continue_orbit, follow
from .orbits import PeriodicOrbit, StroboscopicMap, shoot, steady_state_shooting
from .poincare import section_from, section_from_rest

METHODS = ("settling", "shooting")


def steady_state(params, t_settle: float = 1500.0, periods: int = 20, *, method: str = "settling", **kw):
    """V_s of `params` by `method`: "settling" (vibrodrive.fmu.steady_state: settle from
    rest, average whole periods) or "shooting" (the periodic orbit itself; it falls back
    to settling when Newton does not converge, and says so in `message`)."""
    if method == "settling":
        return settle(params, t_settle=t_settle, periods=periods, **kw)
    if method == "shooting":
        return steady_state_shooting(params, t_settle=t_settle, periods=periods, **kw)
    raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")


__all__ = ["METHODS", "Branch", "PeriodicOrbit", "StroboscopicMap", "arclength", "basins", "continue_orbit", "follow",
           "section_from", "section_from_rest", "settle", "shoot", "steady_state", "steady_state_shooting"]
