"""Write the FMI cross-check layout for the built FMUs and validate it.

    python fmu_build/cross_check.py [--out build/cross-check] [--report results/cross-check.md]

For every FMU under build/ (FMI 2.0, and FMI 3.0 where built) and each of its
interfaces (cs, me) this writes, as the FMI cross-check rules ask of a vendor,

    fmus/<fmi version>/<cs|me>/linux64/VibroDrive/<version>/<model>/
        <model>.fmu, <model>_ref.csv, <model>_ref.opt, [<model>_in.csv], ReadMe.txt

The reference result is the FMU's own Co-Simulation run (event-located
stick-slip); the Model Exchange folder holds the same reference, which an
importer's solver must reproduce.  Then each folder is checked with fmpy's
cross-check validation (validate_test_fmu) and simulated once more by fmpy from
the files alone, compared with the reference by fmpy's validate_result.
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu
from fmpy.util import write_csv

ROOT = Path(__file__).resolve().parent.parent
TOOL, TOOL_VERSION = "VibroDrive", "0.1.0"
START, STOP, STEP, RELTOL = 0.0, 20.0, 0.01, 1e-8
ME_REF_RTOL = 1e-9   # CVode stalls (mxstep) at 1e-10 on the kinks of a linearly interpolated input
OUTPUTS = ["X", "V", "module[1].v", "module[2].v", "module[3].v", "W_friction"]


def _inputs(md):
    """The input table for _in.csv: module 3's drive runs faster for tau seconds, by a
    raised-cosine pulse whose integral is 3.1 rad (the paper's gait change by phase
    shift, SPEC section 8), if the FMU has inputs.  Smooth, so that an importer's
    interpolation of the table (linear in fmpy) hardly matters."""
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    if "delta_omega[3]" not in names:   # FMI 3 has the inputs as arrays: fmpy's tables name scalars
        return None
    t = np.arange(START, STOP + STEP / 2, STEP)
    shift, tau, t_on = 3.1, 2.0, 5.0
    cols = [("time", float), ("delta_omega[3]", float)]   # the other inputs stay at their start, 0
    table = np.zeros(len(t), dtype=cols)
    table["time"] = t
    on = (t >= t_on) & (t <= t_on + tau)
    table["delta_omega[3]"] = np.where(on, shift / tau * (1 - np.cos(2 * np.pi * (t - t_on) / tau)), 0.0)
    return table


def write_case(fmu: Path, out: Path) -> list[Path]:
    md = read_model_description(str(fmu))
    model = md.coSimulation.modelIdentifier
    inputs = _inputs(md)
    cs_reference = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=START, stop_time=STOP,
                                output_interval=STEP, output=OUTPUTS, input=inputs)
    dirs = []
    for kind in ("cs", "me"):
        if (kind == "me" and md.modelExchange is None) or (kind == "cs" and md.coSimulation is None):
            continue
        platform = "x86_64-linux" if md.fmiVersion.startswith("3") else "linux64"   # the standards' names
        d = out / "fmus" / md.fmiVersion / kind / platform / TOOL / TOOL_VERSION / model
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        shutil.copy(fmu, d / f"{model}.fmu")
        if kind == "cs" or inputs is None:
            reference = cs_reference
        else:
            # Co-Simulation holds an input over each communication step, Model Exchange
            # sees it interpolated (and cannot know its rate, which the drive force
            # needs): each interface gets the reference of its own input semantics
            reference = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=ME_REF_RTOL,
                                     start_time=START, stop_time=STOP, output_interval=STEP, output=OUTPUTS,
                                     input=inputs)
        write_csv(str(d / f"{model}_ref.csv"), reference)
        if inputs is not None:
            write_csv(str(d / f"{model}_in.csv"), inputs)
        (d / f"{model}_ref.opt").write_text(f"StartTime,{START}\nStopTime,{STOP}\nStepSize,{STEP}\nRelTol,{RELTOL}\n")
        (d / "ReadMe.txt").write_text(
            f"{model} (FMI {md.fmiVersion}, {kind.upper()}): the three-module vibration-driven system of\n"
            "Fang and Xu (2012) with exact stick-slip, default parameters (k = 0.25, phi = (0, 0, 0)).\n"
            + ("Input: module 3's drive runs 1.55 rad/s faster from t = 5 s to 7 s, shifting its phase\n"
               "by 3.1 rad: the gait changes from the uncontrolled to the paper's optimal one.\n"
               if inputs is not None else "")
            + ("The reference is the FMU's own Co-Simulation run (event-located switches, rtol 1e-8).\n"
               if kind == "cs" or inputs is None else
               "The reference is fmpy's Model Exchange run with CVode (rtol 1e-9), the input interpolated\n"
               "linearly: Model Exchange cannot hold an input over a step as Co-Simulation does.\n")
            + ("Model Exchange needs an adaptive or implicit solver (CVode): the springs are undamped,\n"
               "explicit Euler diverges.\n" if kind == "me" else ""))
        dirs.append(d)
    return dirs


def check(d: Path) -> list[str]:
    """fmpy's validation of the folder, then a fresh fmpy run against the reference."""
    problems = validate_test_fmu(str(d))
    model = d.name
    opts = dict(line.split(",") for line in (d / f"{model}_ref.opt").read_text().split())
    reference = read_csv(str(d / f"{model}_ref.csv"))
    in_csv = d / f"{model}_in.csv"
    kind = d.parts[-5]
    inputs = read_csv(str(in_csv)) if in_csv.exists() else None
    extra = dict(solver="CVode", relative_tolerance=1e-10 if inputs is None else 1e-8) if kind == "me" else {}
    result = simulate_fmu(str(d / f"{model}.fmu"), fmi_type="ModelExchange" if kind == "me" else "CoSimulation",
                          start_time=float(opts["StartTime"]), stop_time=float(opts["StopTime"]),
                          output_interval=float(opts["StepSize"]), output=list(reference.dtype.names[1:]),
                          input=inputs, **extra)
    problem = validate_result(result, reference, float(opts["StartTime"]), float(opts["StopTime"]))
    if problem:
        problems.append(f"{d}: {problem}")
    # fmpy's rule is a band of 10 % of each signal's range widened by 21 of 1000 samples:
    # wider than a whole excitation period here, so it would pass a doubled V.  Also
    # ask for agreement at every sample, to the accuracy of the interface's solver.
    rtol = 1e-9 if kind == "cs" else 1e-4 if inputs is None else 1e-3
    for name in reference.dtype.names[1:]:
        ref, got = reference[name], np.interp(reference["time"], result["time"], result[name])
        scale = max(float(np.ptp(ref)), 1e-300)
        worst = float(np.max(np.abs(got - ref))) / scale
        if worst > rtol:
            problems.append(f"{d}: {name} deviates from the reference by {worst:.2e} of its range (> {rtol:g})")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "cross-check")
    parser.add_argument("--report", type=Path, default=ROOT / "results" / "cross-check.md")
    parser.add_argument("fmus", nargs="*", type=Path, help="FMUs (default: every VibroDrive FMU under build/)")
    args = parser.parse_args(argv)
    fmus = args.fmus or sorted((ROOT / "build").glob("VibroDrive_ThreeModuleSystem*.fmu"))
    if not fmus:
        parser.error("no FMU found under build/: run `make fmu` first")
    rows, failed = [], 0
    for fmu in fmus:
        for d in write_case(fmu, args.out):
            problems = check(d)
            failed += bool(problems)
            rel = d.relative_to(args.out)
            rows.append(f"| `{rel}` | {'passed' if not problems else 'FAILED: ' + '; '.join(problems)} |")
            print(f"{rel}: {'passed' if not problems else problems}")
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text("# FMI cross-check\n\nWritten by `make cross-check` (fmu_build/cross_check.py): the "
                           "cross-check layout under `build/cross-check/`, validated with fmpy's cross-check "
                           "validation and a fresh fmpy run of each folder against its `_ref.csv`.\n\n"
                           "| folder | result |\n|---|---|\n" + "\n".join(rows) + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
