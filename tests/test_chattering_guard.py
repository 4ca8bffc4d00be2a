"""The chattering guard of the FMU's solver counts events at one instant, not in a run
(planted mutant C17: a counter never reset reported chattering for the first pair of
events closer than its instant tolerance once a run had seen 1000 events)."""
from __future__ import annotations

import numpy as np

from vibrodrive.parameters import Dimensionless

NAMES = ["module[1].mode", "module[1].v", "module[1].switches", "module[2].switches", "module[3].switches"]


def test_two_real_switches_within_one_instant_after_a_long_run_are_not_chattering(fmu):
    fmu.start_dimensional(Dimensionless(k=0.75, phi=(0.0, 0.0, 3.0)).to_dimensional())
    fmu.advance(1000.0)   # measured: 1225 switches so far, more than the guard's 1000 events
    mode, v, n1, n2, n3 = fmu.get(NAMES)
    assert n1 + n2 + n3 > 1000 and mode == -1 and v < 0   # module 1 slides backward
    # a force pulse of 1e14 N for one ulp of t (1.1e-13 s) stops module 1 and sends it
    # forward (v = 1e14 * 1.1e-13 = 11.4), the opposite one stops it again: two genuine
    # switches 2.3e-13 s apart, inside the guard's instant 4 eps t = 8.9e-13 s
    fmu.set_inputs({"F_ext[1]": 1e14})
    fmu.advance(np.nextafter(fmu.time, np.inf))
    assert fmu.get(NAMES)[[0, 2]].tolist() == [1, n1 + 1]
    fmu.set_inputs({"F_ext[1]": -1e14})
    fmu.advance(np.nextafter(fmu.time, np.inf))
    mode, v, m1 = fmu.get(NAMES)[:3]
    assert (mode, v, m1) == (-1, 0.0, n1 + 2)
    fmu.set_inputs({"F_ext[1]": 0.0})
    fmu.advance(fmu.time + 10.0)  # and the run goes on
    assert np.all(np.isfinite(fmu.get(NAMES)))
