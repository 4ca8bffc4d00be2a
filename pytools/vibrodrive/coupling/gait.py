"""The gait switch of issue 8 item 7: a master's own controller changes the robot's gait.

The robot starts in the uncontrolled gait phi = (0, 0, 0) (the paper's Fig. 17, V_s about
0.108 at k = 0.25).  Once that gait has settled, the controller runs module 3's drive faster
through the input delta_omega[3] until its phase leads module 1's by 3.1 rad, the paper's
optimal shift, then sets the offset back to 0; V climbs to the optimal gait's 0.449.

The controller only reads the FMU's outputs (the drive phases module[i].theta) and writes
its input: on each communication step it asks for the rate that closes the remaining phase
gap within that step, capped at `delta_max`, so the shift lands on 3.1 to rounding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..fmu import FMUDriver
from ..parameters import Dimensionless
from ..rules import averaging_window


@dataclass
class GaitSwitch:
    t: np.ndarray            # end of each excitation period (dimensionless time)
    V: np.ndarray            # centre velocity averaged over that period
    t_switch: float          # the controller starts advancing module 3
    t_done: float            # the shift reached its target
    shift: float             # theta_3 - theta_1 after the switch
    V_before: float          # V_s of the uncontrolled gait, 20 periods before the switch
    V_after: float           # V_s of the new gait, the last 20 periods


def gait_switch(fmu_path=None, k: float = 0.25, target: float = 3.1, delta_max: float = 0.31,
                t_settle: float = 300.0, t_after: float = 1300.0, steps_per_period: int = 8) -> GaitSwitch:
    p = Dimensionless(k=k, phi=(0.0, 0.0, 0.0))
    period = 2 * math.pi / p.Omega
    h = period / steps_per_period
    t_switch = averaging_window(period, t_settle, 20)[2]
    n_total = steps_per_period * math.ceil((t_switch + t_after) / period)
    times, X = [0.0], [0.0]
    t_done, shift = math.nan, 0.0
    with FMUDriver(fmu_path) as robot:
        robot.start_dimensional(p.to_dimensional())
        X[0] = float(robot.get(["X"])[0])
        for n in range(1, n_total + 1):
            t = n * h
            if t - h >= t_switch - 1e-9 and math.isnan(t_done):
                th1, th3 = robot.get(["module[1].theta", "module[3].theta"])
                gap = target - (th3 - th1)
                if gap <= 1e-12:
                    t_done, shift = t - h, float(th3 - th1)
                    robot.set_inputs({"delta_omega[3]": 0.0})
                else:
                    robot.set_inputs({"delta_omega[3]": min(delta_max, gap / h)})
            robot.advance(t)
            if n % steps_per_period == 0:
                times.append(t)
                X.append(float(robot.get(["X"])[0]))
    times, X = np.array(times), np.array(X)
    V = np.diff(X) / np.diff(times)
    n_switch = int(round(t_switch / period))
    return GaitSwitch(t=times[1:], V=V, t_switch=t_switch, t_done=t_done, shift=shift,
                      V_before=float((X[n_switch] - X[n_switch - 20]) / (20 * period)),
                      V_after=float((X[-1] - X[-21]) / (20 * period)))
