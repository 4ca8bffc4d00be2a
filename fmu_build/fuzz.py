"""Robustness campaign of the FMU's C code: API fuzzing under ASan/UBSan, a long
co-simulation run under valgrind, chattering/Zeno cases and long runs.

    python fmu_build/fuzz.py --sequences 10000 --out results/robustness.md

Every batch of fuzzed sequences runs in its own subprocess, so that a crash or a
sanitizer abort is a finding (with its seed, to replay it) and not the end of
the campaign.  The harnesses (fmu_build/fuzz/*.c) link the model sources
directly; the FMI headers come from fmpy, as for the FMU itself.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "fmu_build" / "src"
FUZZ = ROOT / "fmu_build" / "fuzz"
BUILD = ROOT / "build" / "fuzz"
MODEL_SOURCES = ["model.c", "solver.c", "fmustate.c"]
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]
# ASan's leak checker needs ptrace, which containers often forbid; leaks are valgrind's part
SAN_ENV = {"ASAN_OPTIONS": "detect_leaks=0:abort_on_error=1", "UBSAN_OPTIONS": "print_stacktrace=1"}


def fmi_headers() -> Path:
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def build_long_cs(out: Path, defines: list[str] = (), cc: str = "gcc") -> Path:
    """long_cs alone, e.g. with -DMAX_EVENTS_PER_PERIOD=... for the guard's test."""
    out.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([cc, "-std=c99", "-g", "-O2", "-Wall", "-Wextra", "-Werror", *defines, f"-I{fmi_headers()}",
                    f"-I{SRC}", *(str(SRC / f) for f in MODEL_SOURCES), str(SRC / "fmi2.c"),
                    str(FUZZ / "long_cs.c"), "-lm", "-o", str(out)], check=True)
    return out


def build(cc: str = "gcc") -> dict[str, Path]:
    """fuzz_api (sanitized, both API layers) and long_cs (plain -O2, for valgrind)."""
    BUILD.mkdir(parents=True, exist_ok=True)
    common = [cc, "-std=c99", "-g", "-Wall", "-Wextra", "-Werror", f"-I{fmi_headers()}", f"-I{SRC}"]
    model = [str(SRC / f) for f in MODEL_SOURCES]
    out = {"fuzz_api": BUILD / "fuzz_api", "long_cs": BUILD / "long_cs"}
    subprocess.run([*common, "-O1", *SANITIZE, *model, str(SRC / "fmi2.c"), str(SRC / "fmi3.c"),
                    str(FUZZ / "fuzz_api.c"), "-lm", "-o", str(out["fuzz_api"])], check=True)
    subprocess.run([*common, "-O2", *model, str(SRC / "fmi2.c"), str(FUZZ / "long_cs.c"), "-lm",
                    "-o", str(out["long_cs"])], check=True)
    return out


def run_batch(exe: Path, seed: int, count: int, calls: int, timeout: float) -> dict:
    """One subprocess: its counts, or a finding (crash, sanitizer report, hang)."""
    env = {**os.environ, **SAN_ENV}
    t0 = time.perf_counter()
    try:
        p = subprocess.run([str(exe), str(seed), str(count), str(calls)], capture_output=True, text=True,
                           timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"seed": seed, "finding": f"hang: batch did not finish in {timeout:g} s", "seconds": timeout}
    seconds = time.perf_counter() - t0
    if p.returncode != 0:
        lines = [ln for ln in p.stderr.splitlines() if "FINDING" in ln or "runtime error" in ln
                 or "ERROR: AddressSanitizer" in ln or "SUMMARY" in ln]
        return {"seed": seed, "finding": f"exit {p.returncode}: " + " | ".join(lines[:3] or p.stderr.splitlines()[-2:]),
                "seconds": seconds}
    fields = p.stdout.split()
    counts = {fields[i]: int(fields[i + 1]) for i in range(0, len(fields) - 1, 2)}
    return {"seed": seed, "counts": counts, "seconds": seconds}


def fuzz(exe: Path, sequences: int, batch: int = 200, calls: int = 60, first_seed: int = 1, jobs: int = 2,
         timeout: float = 120.0) -> dict:
    seeds = range(first_seed, first_seed + (sequences + batch - 1) // batch)
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(lambda s: run_batch(exe, s, batch, calls, timeout), seeds))
    total: dict[str, int] = {}
    for r in results:
        for k, v in r.get("counts", {}).items():
            total[k] = total.get(k, 0) + v
    return {"batches": len(results), "batch": batch, "calls_per_sequence": calls, "counts": total,
            "findings": [r for r in results if "finding" in r], "seconds": sum(r["seconds"] for r in results)}


def long_cs(exe: Path, t_end: float, step: float, every: int, params: dict[int, float] | None = None,
            valgrind: bool = False, timeout: float = 3600.0) -> dict:
    cmd = [str(exe), repr(t_end), repr(step), str(every), *(f"{vr}={v!r}" for vr, v in (params or {}).items())]
    if valgrind:
        cmd = ["valgrind", "--leak-check=full", "--show-leak-kinds=definite", "--errors-for-leak-kinds=definite",
               "--error-exitcode=99", *cmd]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - t0
    rss = [(float(t), int(pages)) for t, pages in re.findall(r"^rss (\S+) (\S+)$", p.stdout, re.M)]
    final = re.search(r"^final (.*)$", p.stdout, re.M)
    values = [float(x) for x in final.group(1).split()] if final else []
    sw = re.search(r"^switches (.*)$", p.stdout, re.M)
    out = {"returncode": p.returncode, "seconds": seconds, "rss": rss, "final": values, "stderr": p.stderr,
           "switches": sw.group(1) if sw else ""}
    if valgrind:
        m = re.search(r"ERROR SUMMARY: (\d+) errors", p.stderr)
        d = re.search(r"definitely lost: ([\d,]+) bytes", p.stderr)
        out["valgrind_errors"] = int(m.group(1)) if m else None
        out["definitely_lost"] = int(d.group(1).replace(",", "")) if d else 0  # no line: no leak at all
        out["all_freed"] = "All heap blocks were freed" in p.stderr
    return out


def report(f: dict, valgrind_run: dict | None, soak: dict | None, extra: str = "") -> str:
    c = f["counts"]
    lines = [
        "# Robustness of the FMU's C code",
        "",
        "Generated by `make fuzz` (`fmu_build/fuzz.py`); `make test` runs short versions",
        "(tests/test_robustness.py).",
        "",
        "## API fuzzing under AddressSanitizer + UndefinedBehaviorSanitizer",
        "",
        "Harness `fmu_build/fuzz/fuzz_api.c`: both API layers (FMI 2.0 and 3.0, ME and CS, FMU state",
        "get/set/serialize/deserialize with corrupted buffers) linked with the model sources and built with",
        "`-fsanitize=address,undefined -fno-sanitize-recover=all`; random call order, random value",
        "references, values NaN, ±inf, ±1e308, DBL_MAX, subnormals, 0, -0, negative/zero/NaN step sizes.",
        "Checked on every call: a valid status; Error for every call a shadow of the standard's state",
        "machine knows to be illegal; a log message of that status with every Error.",
        "",
        f"- batches (subprocesses): {f['batches']} of {f['batch']} sequences, up to {f['calls_per_sequence']} calls each",
        f"- sequences: {c.get('sequences', 0)} (FMI 2 ME {c.get('fmi2_me', 0)}, FMI 2 CS {c.get('fmi2_cs', 0)}, "
        f"FMI 3 ME {c.get('fmi3_me', 0)}, FMI 3 CS {c.get('fmi3_cs', 0)})",
        f"- API calls: {c.get('calls', 0)}; returned Error: {c.get('errors', 0)}; illegal calls checked to return "
        f"Error: {c.get('illegal_checked', 0)}; successful doSteps: {c.get('steps_ok', 0)}",
        f"- non-finite values returned with status OK: {c.get('nonfinite_ok', 0)} (not fixed: outputs such as",
        "  der(W_actuator), R or P_friction overflow after a parameter or input near DBL_MAX, e.g. c = 1e308 in",
        "  Model Exchange or delta_omega = 1e308; in co-simulation the next doStep then fails with a message,",
        "  test `test_overflowing_input_fails_the_next_step_not_silently`; `FUZZ_VERBOSE=1` names each)",
        f"- CPU time: {f['seconds']:.1f} s",
        f"- findings in this run: {len(f['findings'])}",
    ]
    for r in f["findings"]:
        lines.append(f"  - seed {r['seed']}: {r['finding']}")
    lines += ["", "Findings of the campaign, each fixed with a regression test:", "",
              "1. `doStep(h = 1e308)` (or any t_end whose steps fall below the time's resolution) hung the",
              "   importer: ~1e14 steps before the step-size floor stopped it. Now refused at once",
              "   (solver.c `advance`). Test: `test_huge_step_is_refused_at_once`.",
              "2. A serialized FMU state with a valid header and a corrupted payload was accepted: a bool",
              "   byte other than 0/1 (UBSan: invalid load of _Bool), and modes or the dense-output count out",
              "   of range would index out of bounds. Now every flag, mode, count and value is checked",
              "   (fmustate.c `payload_valid`). Tests: `test_corrupted_payload_is_refused`, seeds 6, 10, 14",
              "   of `test_fuzz_seeds_that_found_bugs`.",
              ""]
    if valgrind_run:
        v = valgrind_run
        lines += ["## Long co-simulation run under valgrind (memcheck)", "",
                  f"`valgrind --leak-check=full build/fuzz/long_cs {v['args']}` (FMI 2 CS, FMU state taken,",
                  "serialized, deserialized, set and freed along the way):",
                  f"exit {v['returncode']}, {v['valgrind_errors']} errors, {v['definitely_lost']} bytes definitely lost, "
                  f"all heap blocks freed: {v['all_freed']}; {v['seconds']:.1f} s.", ""]
    if soak:
        lines += [soak["text"], ""]
    lines += ["## Legal extremes", "",
              "tests/test_robustness.py (in `make test`): k = 1.5 and k = 1, springs stiff against the drive",
              "(Omega = 0.2, beta = 200; Omega = 0.1, beta = 800) and beta = 1e-9 match the scipy reference",
              "(vibrodrive.solvers.reference) to 2e-6 in every position at t = 20, 40, 60; m = 0 and b = 0 stay",
              "exactly at rest; the frictionless chain (f+ = f- = 0) follows its closed form to 1e-8.",
              "beta = 0 exactly is checked against the reference too: `simulate_reference` once did not return",
              "there (more than 120 s for t_end = 30: its extremum indicators dF_i are identically 0 and solve_ivp",
              "took the standing zero for a crossing at every step); it now returns the exact solution, rest.", ""]
    if extra:
        lines += [extra, ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sequences", type=int, default=10000)
    ap.add_argument("--batch", type=int, default=200)
    ap.add_argument("--calls", type=int, default=60)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--valgrind-t", type=float, default=2000.0, help="end time of the valgrind CS run")
    ap.add_argument("--soak-t", type=float, default=1e5, help="end time of the long run (0: none)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "robustness.md")
    args = ap.parse_args(argv)
    exes = build()
    f = fuzz(exes["fuzz_api"], args.sequences, args.batch, args.calls, jobs=args.jobs)
    print(f"fuzz: {f['counts']} findings {len(f['findings'])}", flush=True)
    v = None
    if shutil.which("valgrind") and args.valgrind_t > 0:
        v = long_cs(exes["long_cs"], args.valgrind_t, 1.0, 100, valgrind=True)
        v["args"] = f"{args.valgrind_t:g} 1 100"
        print(f"valgrind: {v['valgrind_errors']} errors, {v['definitely_lost']} bytes lost, {v['seconds']:.0f} s", flush=True)
    soak = None
    if args.soak_t > 0:
        from soak import soak_report  # fmu_build/soak.py: long runs and Zeno cases
        soak = {"text": soak_report(exes["long_cs"], args.soak_t)}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(report(f, v, soak))
    print(f"wrote {args.out}")
    bad = f["findings"] or (v and (v["returncode"] != 0 or v["valgrind_errors"] or v["definitely_lost"]))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
