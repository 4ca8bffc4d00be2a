"""The co-simulation examples of issue 8 item 7 into results/ (run by `make reproduce`):

    python -m vibrodrive.coupling [--results DIR] [--quick]

the gait switch driven by a master's controller, and the towed payload (two FMUs, an SSP
file, ecos and libcosim) against the monolithic Modelica model; figures in
DIR/figures/, numbers in DIR/COUPLING.md.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import resources
from . import figures, payload
from .gait import gait_switch

STEPS = [0.05, 0.025, 0.0125, 0.00625, 0.003125, 0.0015625]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = resources.checkout_root() or Path.cwd()
    parser.add_argument("--results", type=Path, default=root / "results")
    parser.add_argument("--quick", action="store_true", help="three communication steps only")
    args = parser.parse_args(argv)
    steps = STEPS[:3] if args.quick else STEPS
    figs = args.results / "figures"

    g = gait_switch()
    figures.gait_switch_figure(g, figs / "coupling_gait_switch.png")

    build = args.results.parent / "build"
    ssp = payload.write_ssp((build if build.is_dir() else args.results) / "TowedPayload.ssp")
    ref = payload.reference()
    runs = {"ecos": [payload.run_ecos(ssp, h) for h in steps],
            "libcosim": [payload.run_libcosim(ssp, h) for h in steps]}
    errors = {m: [payload.coupling_error(r, ref) for r in rs] for m, rs in runs.items()}
    agree = max(abs(a - b) for a, b in zip(errors["ecos"], errors["libcosim"]))
    order = payload.observed_order(steps, errors["ecos"])
    figures.coupling_error_figure(steps, errors, order, ref,
                                  {steps[0]: runs["ecos"][0], steps[-1]: runs["ecos"][-1]},
                                  figs / "coupling_towed_payload.png")

    rows = "\n".join(f"| {h:g} | {e:.4g} | {c:.4g} | {s:.4g} |" for h, e, c, s in zip(
        steps, errors["ecos"], errors["libcosim"],
        [payload.coupling_error(r, ref, ("payload", "x_s")) for r in runs["ecos"]]))
    text = f"""# Co-simulation examples (issue 8 item 7)

Written by `python -m vibrodrive.coupling` (`make reproduce`).

## Gait switch by a master's controller

The robot starts in the uncontrolled gait phi = (0, 0, 0) at k = 0.25; at t = {g.t_switch:.2f}
(dimensionless) the master's controller runs module 3's drive faster through `delta_omega[3]`
(at most 0.31, the last step only what closes the gap) until theta_3 - theta_1 = {g.shift:.6f},
reached at t = {g.t_done:.2f}, then sets it back to 0.

- V_s before the switch (20 periods): **{g.V_before:.5f}** (the paper's Fig. 17: 0.108)
- V_s at the end (last 20 periods, t = {g.t[-1]:.0f}): **{g.V_after:.5f}** (Fig. 17: 0.449)

Figure: `figures/coupling_gait_switch.png`.

## Towed payload: two FMUs from an SSP file

`{ssp.name}`: the robot FMU (phi0 = (0, 0, 3.1)) and `TowedPayload.fmu` (a sledge, m_s = {payload.PAYLOAD['m_s']} kg,
mu_s = {payload.PAYLOAD['mu_s']}, tether k_t = {payload.PAYLOAD['k_t']} N/m, d_t = {payload.PAYLOAD['d_t']} N s/m), connected
module[3].x, module[3].v -> x_in, v_in and F_tether -> F_ext[3]. Run for 10 s by ecos and by libcosim,
both reading the SSP; compared with the monolithic Modelica model `{payload.MODELICA_MODEL}`
(rumoca, rtol 1e-10) on a 0.1 s grid. Error: max over the grid of |X - X_monolithic|.

| step h (s) | ecos: max error of X (m) | libcosim: max error of X (m) | ecos: max error of sledge x_s (m) |
|---|---|---|---|
{rows}

Observed order (least-squares slope of log error against log h, ecos): **{order:.3f}**
(a Jacobi master holding the other FMU's outputs over a step: first order expected).
ecos and libcosim differ by at most {agree:.2g} m. Robot X(10 s), monolithic: {ref.values['robot', 'X'][-1]:.4f} m.

Figure: `figures/coupling_towed_payload.png`.
"""
    args.results.mkdir(parents=True, exist_ok=True)
    (args.results / "COUPLING.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
