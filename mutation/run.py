"""Mutation campaign (issue 12, item 4): `make mutation` -> results/mutation.md.

Two parts, both on temporary copies of the project (the work tree is never touched):

1. planted mutants (mutation/planted.py): each applied to its own copy, the FMU
   rebuilt from the copy's C sources when a C file changed, the mutant's test subset
   run with the copy's FMU and Python package first on the path; killed when pytest
   fails (or the build fails: "stillborn").
2. mutmut (pinned in pyproject's `mutation` extra) on the library's core Python
   modules, in a copy laid out as mutmut expects (src/vibrodrive).

    python mutation/run.py [--jobs 2] [--only ID ...] [--skip-mutmut] [--skip-planted]
"""
from __future__ import annotations

import argparse
import fnmatch
import functools
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from planted import C_TESTS, MUTANTS, Mutant  # noqa: E402
from equivalent import EQUIVALENT, NOT_EQUIVALENT  # noqa: E402

FMU_REL = Path("build") / "VibroDrive_ThreeModuleSystem.fmu"
MUTMUT_MODULES = ["parameters", "rules", "theory/averaging", "analysis/stickslip", "fmu/simulation"]
# fast in-process tests only: mutmut runs the tests covering each mutated function, and the
# scipy-reference, RK4, CLI and subprocess tests would cost minutes per surviving mutant
# without seeing the mutated code (subprocesses import the unmutated package)
MUTMUT_TESTS = ["tests/test_parameters.py", "tests/test_rules.py", "tests/test_averaging.py",
                "tests/test_negative_cases.py", "tests/test_analysis.py", "tests/test_mutation_kills.py",
                "tests/test_independent_references.py", "tests/test_fmu.py", "tests/test_mutants_simulation.py",
                "tests/test_mutants_stickslip.py", "tests/test_averaging_points.py",
                "-k", "not rk4 and not scipy and not coupled and not fig17_optimum_from and not reference_solver "
                      "and not cli and not rebuilt and not chain_length and not model_exchange and not validate "
                      "and not schema and not misuse and not simultaneous_switches_are_counted and not guid"]
# the leaf modules (parameters; theory, which imports only parameters) are judged by their own
# fast tests: most tests of the package construct parameters or solve the averaging, so a
# surviving mutant there would run the whole selection (up to a minute each); a mutant only
# some far-off FMU test notices is a gap of the module's own tests
MUTMUT_TESTS_BY_MODULE = {
    "parameters": ["tests/test_parameters.py", "tests/test_mutation_kills.py", "tests/test_mutants_simulation.py"],
    "theory/averaging": ["tests/test_averaging.py", "tests/test_averaging_points.py", "tests/test_mutation_kills.py",
                         "tests/test_rules.py", "tests/test_mutants_averaging.py"],
}
IGNORE = shutil.ignore_patterns(".venv", ".git", "build", "mutants", "__pycache__", ".pytest_cache",
                                "figures", "sweeps", "*.egg-info")


class SnippetNotFound(RuntimeError):
    pass


def copy_project(dest: Path) -> None:
    shutil.copytree(ROOT, dest, ignore=IGNORE)
    (dest / "build").mkdir()
    shutil.copy2(ROOT / FMU_REL, dest / FMU_REL)


def apply(m: Mutant, tree: Path) -> None:
    path = tree / m.file
    text = path.read_text()
    n = text.count(m.original)
    if n != 1:
        raise SnippetNotFound(f"mutant {m.id}: the original snippet occurs {n} times in {m.file} "
                              f"(expected once): retarget it in mutation/planted.py\n  snippet: {m.original!r}")
    path.write_text(text.replace(m.original, m.replacement))


def env_for(tree: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree / "pytools") + os.pathsep + env.get("PYTHONPATH", "")
    env["VIBRODRIVE_FMU"] = str(tree / FMU_REL)
    env.pop("MUTANT_UNDER_TEST", None)
    return env


def pytest_cmd(tests) -> list[str]:
    return [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:randomly", *tests]


def first_failure(output: str) -> str:
    for line in output.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line.split(" - ")[0].split(" ", 1)[1]
    return "?"


SMOKE_TESTS = ["tests/test_independent_references.py", "-k", "closed_form_default or grazing"]
SMOKE_TIMEOUT = 120.0  # the unmutated smoke run takes about 5 s
BUILD_TIMEOUT = 180.0  # the unmutated build (both FMUs, documentation) takes about 10 s


@dataclass
class PlantedResult:
    mutant: Mutant
    status: str        # killed, survived, stillborn, timeout
    detail: str
    seconds: float


def run_planted(m: Mutant, timeout: float) -> PlantedResult:
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"mut-{m.id}-") as tmp:
        tree = Path(tmp) / "project"
        copy_project(tree)
        apply(m, tree)
        env = env_for(tree)
        if m.is_c:
            # the build simulates each FMU once for its documentation: a mutant that makes
            # the FMU crawl hangs there, and is caught as a timeout like in the smoke run
            try:
                b = subprocess.run([sys.executable, "fmu_build/build.py", "--out", str(tree / FMU_REL)], cwd=tree,
                                   env=env, capture_output=True, text=True, timeout=BUILD_TIMEOUT)
            except subprocess.TimeoutExpired:
                return PlantedResult(m, "timeout", f"build (its documentation run) over {BUILD_TIMEOUT:.0f} s",
                                     time.perf_counter() - t)
            if b.returncode != 0:
                last = (b.stderr or b.stdout).strip().splitlines()[-1][:200]
                # compiled, but the FMU failed the build's own documentation run: caught
                ran = "FMICallException" in (b.stderr + b.stdout)
                return PlantedResult(m, "killed" if ran else "stillborn",
                                     ("build's documentation run: " if ran else "") + last, time.perf_counter() - t)
        # a mutant that makes the FMU crawl (tiny steps, endless events) is caught by a
        # short smoke run first, instead of by the long timeout of the whole subset
        stages = [(SMOKE_TESTS, SMOKE_TIMEOUT)] if m.is_c else []
        for tests, limit in stages + [(m.tests, timeout)]:
            try:
                r = subprocess.run(pytest_cmd(tests), cwd=tree, env=env, capture_output=True, text=True,
                                   timeout=limit)
            except subprocess.TimeoutExpired:
                return PlantedResult(m, "timeout", f"{' '.join(tests)[:60]}... ran over {limit:.0f} s",
                                     time.perf_counter() - t)
            if r.returncode != 0:
                break
        status = "survived" if r.returncode == 0 else "killed"
        detail = first_failure(r.stdout) if status == "killed" else r.stdout.strip().splitlines()[-1]
        return PlantedResult(m, status, detail, time.perf_counter() - t)


def baseline(tests, timeout: float) -> None:
    """The unmutated copy must pass the tests the mutants are judged by."""
    with tempfile.TemporaryDirectory(prefix="mut-baseline-") as tmp:
        tree = Path(tmp) / "project"
        copy_project(tree)
        r = subprocess.run(pytest_cmd(tests), cwd=tree, env=env_for(tree), capture_output=True, text=True,
                           timeout=timeout)
        if r.returncode != 0:
            raise SystemExit("baseline (no mutant) fails its tests:\n" + r.stdout[-3000:])


# ── mutmut ──────────────────────────────────────────────────────────────────
MUTMUT_PYPROJECT = """[tool.mutmut]
source_paths = ["src"]
only_mutate = [{modules}]
also_copy = ["build", "results"]
pytest_add_cli_args_test_selection = [{tests}]
pytest_add_cli_args = ["-p", "no:cacheprovider"]

[tool.pytest.ini_options]
testpaths = ["tests"]
markers = ["slow: longer runs (still part of make test)"]
"""


@dataclass
class MutmutResult:
    modules: list           # the mutated modules
    counts: dict            # module -> {status: n}
    survivors: list         # (name, status, diff)
    seconds: float
    log_tail: str
    tests: list = field(default_factory=list)   # the test selection of the run(s)
    runs: list = field(default_factory=list)    # RUNS_LOG entries of the kept folder(s)


RUNS_LOG = "campaign-runs.json"   # in a kept folder: one entry per mutmut run (what, seconds, rate)


def run_mutmut(jobs: int, modules, timeout: float, keep: Path | None = None) -> MutmutResult:
    """mutmut in a fresh temporary copy (kept at `keep` if given, so an interrupted run can
    be resumed with --mutmut-resume)."""
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mutmut-") as tmp:
        tree = Path(keep) if keep else Path(tmp)
        if keep and tree.exists():
            shutil.rmtree(tree)
        tree.mkdir(parents=True, exist_ok=True)
        shutil.copytree(ROOT / "pytools" / "vibrodrive", tree / "src" / "vibrodrive", ignore=IGNORE)
        shutil.copytree(ROOT / "tests", tree / "tests", ignore=IGNORE)
        (tree / "build").mkdir()
        shutil.copy2(ROOT / FMU_REL, tree / FMU_REL)
        (tree / "results").mkdir()
        shutil.copy2(ROOT / "results" / "REPORT.md", tree / "results" / "REPORT.md")
        q = lambda xs: ", ".join(f'"{x}"' for x in xs)  # noqa: E731
        (tree / "pyproject.toml").write_text(MUTMUT_PYPROJECT.format(
            modules=q(f"src/vibrodrive/{m}.py" for m in modules), tests=q(selection(modules))))
        return resume_mutmut(tree, jobs, timeout, t)


def selection(modules) -> list:
    """The tests a run on `modules` is judged by: a module's own list when it is run alone."""
    return MUTMUT_TESTS_BY_MODULE.get(modules[0], MUTMUT_TESTS) if len(modules) == 1 else MUTMUT_TESTS


def _mutmut_env(tree: Path):
    mutmut = Path(sys.executable).parent / "mutmut"
    env = dict(os.environ, VIBRODRIVE_FMU=str(tree / FMU_REL))
    env.pop("PYTHONPATH", None)
    return mutmut, env


def resume_mutmut(tree: Path, jobs: int, timeout: float, t: float | None = None) -> MutmutResult:
    """Run (or continue: mutmut keeps every verdict in mutants/) mutmut in `tree`, then
    collect its verdicts."""
    t = time.perf_counter() if t is None else t
    mutmut, env = _mutmut_env(tree)
    if timeout <= 0:  # collect only
        log = "(verdicts collected from an earlier run, see the campaign notes)"
    else:
        log = _run_mutmut(mutmut, tree, env, jobs, timeout, what="run")
    return collect_mutmut(mutmut, tree, env, log, t)


def rerun_mutmut(tree: Path, jobs: int, timeout: float, only=()) -> MutmutResult:
    """Re-judge every mutant of the kept folder `tree` that is neither killed nor argued
    equivalent against the project's current tests and test selection (`selection`):
    the tests are copied in afresh and mutmut reruns the mutants it is given by name.
    A changed selection makes mutmut forget every verdict; those of the mutants not
    rerun are restored (a kill stays a kill when tests are added)."""
    t = time.perf_counter()
    mutmut, env = _mutmut_env(tree)
    names = [name for name, status in _statuses(mutmut, tree, env)
             if status not in ("killed", "timeout", "not checked") and name not in EQUIVALENT
             and (not only or any(fnmatch.fnmatch(name, pat) for pat in only))]
    shutil.rmtree(tree / "tests")
    shutil.copytree(ROOT / "tests", tree / "tests", ignore=IGNORE)
    if not names:
        return collect_mutmut(mutmut, tree, env, "(nothing to rerun: every checked mutant is killed or equivalent)", t)
    import tomllib
    text = (tree / "pyproject.toml").read_text()
    modules = [m[len("src/vibrodrive/"):-3] for m in tomllib.loads(text)["tool"]["mutmut"]["only_mutate"]]
    q = lambda xs: ", ".join(f'"{x}"' for x in xs)  # noqa: E731
    (tree / "pyproject.toml").write_text(MUTMUT_PYPROJECT.format(
        modules=q(f"src/vibrodrive/{m}.py" for m in modules), tests=q(selection(modules))))
    metas = {m: m.read_text() for m in (tree / "mutants" / "src").rglob("*.py.meta")}
    print(f"  rerunning {len(names)} mutants in {tree}", flush=True)
    log = _run_mutmut(mutmut, tree, env, jobs, timeout, what=f"rerun of {len(names)}", names=names)
    for path, old in metas.items():   # verdicts of the mutants not rerun
        before, now = json.loads(old), json.loads(path.read_text())
        for key, code in before["exit_code_by_key"].items():
            if key not in names and now["exit_code_by_key"].get(key) is None:
                now["exit_code_by_key"][key] = code
        path.write_text(json.dumps(now))
    return collect_mutmut(mutmut, tree, env, log, t)


def _run_mutmut(mutmut, tree, env, jobs, timeout, what="run", names=()) -> str:
    t = time.perf_counter()
    try:
        run = subprocess.run([str(mutmut), "run", "--max-children", str(jobs), *names], cwd=tree, env=env,
                             capture_output=True, text=True, timeout=timeout)
        log = run.stdout + run.stderr
        if run.returncode != 0:
            raise SystemExit("mutmut run failed:\n" + _clean(log)[-3000:])
    except subprocess.TimeoutExpired as e:
        log = f"mutmut run stopped after {timeout:.0f} s (results so far are reported)\n" + str(e.stdout or "")[-2000:]
    rate = re.findall(r"([\d.]+) mutations/second", log)
    entry = {"what": what, "tests": " ".join(_selection(tree)), "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(time.time() - (time.perf_counter() - t))),
             "seconds": round(time.perf_counter() - t, 1), "jobs": jobs,
             "mutations_per_second": float(rate[-1]) if rate else None}
    runs = json.loads((tree / RUNS_LOG).read_text()) if (tree / RUNS_LOG).exists() else []
    (tree / RUNS_LOG).write_text(json.dumps(runs + [entry], indent=1))
    return log


def _statuses(mutmut, tree, env) -> list[tuple[str, str]]:
    res = subprocess.run([str(mutmut), "results", "--all", "true"], cwd=tree, env=env,
                         capture_output=True, text=True)
    out = []
    for line in res.stdout.splitlines():
        m = re.match(r"\s*(vibrodrive\.\S+): (.+)$", line)
        if m and _module_of(m.group(1)):
            out.append((m.group(1), m.group(2).strip()))
    return out


def _selection(tree: Path) -> list:
    """The test selection written into a kept folder's pyproject.toml."""
    import tomllib
    cfg = tomllib.loads((tree / "pyproject.toml").read_text())
    return cfg["tool"]["mutmut"]["pytest_add_cli_args_test_selection"]


def collect_mutmut(mutmut, tree, env, log, t) -> MutmutResult:
    counts, survivors = {}, []
    for name, status in _statuses(mutmut, tree, env):
        module = _module_of(name)
        counts.setdefault(module, {}).setdefault(status, 0)
        counts[module][status] += 1
        if status not in ("killed", "not checked", "timeout"):
            survivors.append((name, status, mutant_diff(tree, name)))
    runs = json.loads((tree / RUNS_LOG).read_text()) if (tree / RUNS_LOG).exists() else []
    return MutmutResult(sorted(counts), counts, survivors, time.perf_counter() - t, _clean(log)[-1500:],
                        _selection(tree), [dict(r, folder=tree.name) for r in runs])


def merge(results: list[MutmutResult]) -> MutmutResult:
    """One result of several kept folders (one per module)."""
    counts, survivors, runs, tests = {}, [], [], []
    for r in results:
        counts.update(r.counts)
        survivors += r.survivors
        runs += r.runs
        if r.tests not in tests:
            tests.append(r.tests)
    return MutmutResult(sorted(counts), counts, survivors, sum(r.seconds for r in results),
                        "\n".join(dict.fromkeys(r.log_tail for r in results)), tests[0] if len(tests) == 1 else tests, runs)


def _module_of(name: str) -> str | None:
    """The mutated module (as in MUTMUT_MODULES, e.g. theory/averaging) of a mutmut name
    vibrodrive.theory.averaging.x_solve__mutmut_3."""
    for mod in sorted(MUTMUT_MODULES, key=len, reverse=True):
        if name.startswith("vibrodrive." + mod.replace("/", ".") + "."):
            return mod
    return None


def _clean(log: str) -> str:
    """mutmut's output without its spinner frames."""
    lines = log.replace("\r", "\n").splitlines()
    return "\n".join(x for x in lines if x.strip() and not any(c in x for c in "⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏"))


@functools.lru_cache(maxsize=None)
def _mutated_module(path: Path):
    import ast
    text = path.read_text()
    lines = text.splitlines()
    # every function with its signature (a mutated default shows there), its name replaced
    # by "f" in the def line (the names of a mutant and the original differ)
    defs = {}
    for n in ast.walk(ast.parse(text)):
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
            body = lines[n.lineno - 1:n.end_lineno]
            body[0] = body[0].replace(f"def {n.name}(", "def f(", 1)
            defs[n.name] = body
    return text, defs


def mutant_diff(tree: Path, name: str) -> str:
    """Diff of one mutmut mutant against the original function, read from the mutated
    module mutmut writes (mutants/src/...), as `mutmut show` does but without a process
    per mutant."""
    import difflib
    module = _module_of(name)
    func = name[len("vibrodrive.") + len(module) + 1:]
    text, defs = _mutated_module(tree / "mutants" / "src" / "vibrodrive" / f"{module}.py")
    base = func.rsplit("__mutmut_", 1)[0]
    if func not in defs or base + "__mutmut_orig" not in defs:
        return ""
    return "\n".join(difflib.unified_diff(defs[base + "__mutmut_orig"], defs[func], lineterm="", n=0))


def changed_lines(diff: str) -> tuple[str, str]:
    minus = [x[1:].strip() for x in diff.splitlines() if x.startswith("-") and not x.startswith("---")]
    plus = [x[1:].strip() for x in diff.splitlines() if x.startswith("+") and not x.startswith("+++")]
    return " / ".join(minus), " / ".join(plus)


# ── report ──────────────────────────────────────────────────────────────────
def write_report(path: Path, planted: list[PlantedResult], mm: MutmutResult | None, wall: float, jobs: int,
                 command: str = "", planted_text: str = "") -> None:
    """planted_text: the planted part of an earlier report, kept verbatim when this run
    skipped it (--keep-planted)."""
    runs = f"; the mutmut runs it collects took {sum(r['seconds'] for r in mm.runs) / 60:.0f} min" if mm and mm.runs else ""
    L = ["# Mutation testing", "",
         f"Generated by `{command or f'python mutation/run.py --jobs {jobs}'}` on "
         f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {wall / 60:.1f} min wall on "
         f"{os.cpu_count()} cores{runs} (`make mutation` runs both parts). Every mutant runs on a temporary "
         "copy of the project.", ""]
    if planted:
        killed = sum(r.status in ("killed", "timeout") for r in planted)
        stillborn = sum(r.status == "stillborn" for r in planted)
        live = len(planted) - stillborn
        equiv = sum(r.status == "survived" and r.mutant.id in EQUIVALENT for r in planted)
        L += ["## Planted mutants (mutation/planted.py)", "",
              f"**{killed} of {live} killed ({100 * killed / max(live, 1):.0f}%)**; {equiv} of the survivors "
              f"argued equivalent below, so {killed} of the {live - equiv} non-equivalent mutants are killed"
              + (f"; {stillborn} did not build" if stillborn else "") + ". A timeout counts as killed (the "
              "mutant made the FMU crawl). Each is an exact snippet "
              "replaced in one file; C mutants rebuild the FMU; the test subset runs with `-x`.", "",
              "| id | file | planted bug | origin | result | first failing test | s |", "|---|---|---|---|---|---|---|"]
        for r in planted:
            eq = EQUIVALENT.get(r.mutant.id)
            res = r.status + (f" (equivalent: {eq})" if eq and r.status == "survived" else "")
            L.append(f"| {r.mutant.id} | `{r.mutant.file.split('/')[-1]}` | {r.mutant.what} | {r.mutant.source} | "
                     f"**{res}** | `{r.detail}` | {r.seconds:.0f} |")
        L.append("")
    elif planted_text:
        L += [planted_text.rstrip(), ""]
    if mm:
        L += mutmut_section(mm)
    path.write_text("\n".join(L))


COLUMNS = ("killed", "equivalent", "survived", "no tests", "not checked")


def mutmut_section(mm: MutmutResult) -> list[str]:
    """Per module: killed (timeouts included), equivalent (not killed, argued in
    equivalent.py), survived and no tests (the gaps), not checked; then every mutant not
    killed with its reason."""
    rows = {}
    for mod, c in mm.counts.items():
        row = dict.fromkeys(COLUMNS, 0)
        row["killed"] = c.get("killed", 0) + c.get("timeout", 0)
        row["not checked"] = c.get("not checked", 0)
        for name, status, _ in mm.survivors:
            if _module_of(name) == mod:
                key = "equivalent" if name in EQUIVALENT else status if status in COLUMNS else "survived"
                row[key] += 1
        rows[mod] = row
    tot = {k: sum(r[k] for r in rows.values()) for k in COLUMNS}
    n_all = sum(tot.values())
    n = n_all - tot["not checked"]
    gaps = tot["survived"] + tot["no tests"]
    practically = sum(EQUIVALENT.get(name, "").startswith("practically") for name, _, _ in mm.survivors)
    L = ["## mutmut on the core Python modules", "",
         f"mutmut {mutmut_version()} on {', '.join(f'`{m}.py`' for m in mm.modules)}, one kept folder per module "
         "(`--mutmut-keep`, then `--mutmut-rerun` of the survivors not argued equivalent after tests were "
         "added); the test selection of each run is in the runs table. For each mutant mutmut runs only the "
         "selected tests that call the mutated function, fastest first, stopping at the first failure.", "",
         f"**{n_all} mutants, {n} checked: {tot['killed']} killed, {tot['equivalent']} equivalent (argued below"
         + (f"; {practically} of them only practically: they differ on a coincidence the argument names"
            if practically else "") + "), "
         f"{gaps} not killed and not argued equivalent**"
         + (f"; {tot['not checked']} not checked (listed by module below)" if tot["not checked"] else "")
         + f". Kill rate {_percent(tot['killed'], n)}% of the checked, "
         f"{_percent(tot['killed'] + tot['equivalent'], n)}% counting the equivalent ones as killed.", "",
         "| module | " + " | ".join(COLUMNS) + " |", "|---|" + "---|" * len(COLUMNS)]
    for mod in sorted(rows):
        L.append(f"| {mod} | " + " | ".join(str(rows[mod][k]) for k in COLUMNS) + " |")
    L.append("| **all** | " + " | ".join(f"**{tot[k]}**" for k in COLUMNS) + " |")
    if mm.runs:
        sels = []
        for r in mm.runs:
            if r.get("tests") and r["tests"] not in sels:
                sels.append(r["tests"])
        L += ["", "Runs (wall time on the shared 2-core machine, two folders at a time; `mutations/s` as mutmut "
              "reports it; the test selections are listed below the table):", "",
              "| folder | run | started | jobs | wall s | mutations/s | tests |", "|---|---|---|---|---|---|---|"]
        for r in mm.runs:
            rate = r.get("mutations_per_second")
            sel = f"S{sels.index(r['tests']) + 1}" if r.get("tests") in sels else ""
            L.append(f"| {r['folder']} | {r['what']} | {r['started']} | {r['jobs']} | {r['seconds']:.0f} | "
                     f"{'' if rate is None else f'{rate:.2f}'} | {sel} |")
        L += [""] + [f"* S{i + 1}: `{x}`" for i, x in enumerate(sels)]
    L += ["", "### Not killed", "",
          "Status as mutmut reports it; `equivalent` gives the argument (mutation/equivalent.py) why no input "
          "makes the mutant's result differ; a row without one is a gap in the tests.", "",
          "| mutant | status | original | mutated | equivalent? |", "|---|---|---|---|---|"]
    cell = lambda s: s.replace("|", "\\|")[:160]  # noqa: E731
    for name, status, diff in sorted(mm.survivors, key=lambda s: (s[0] not in EQUIVALENT, s[0])):
        a, b = changed_lines(diff)
        why = EQUIVALENT.get(name) or f"**no: a gap**{': ' + NOT_EQUIVALENT[name] if name in NOT_EQUIVALENT else ''}"
        L.append(f"| `{name}` | {status} | `{cell(a)}` | `{cell(b)}` | {why} |")
    L += ["", "mutmut's last lines:", "", "```", mm.log_tail, "```", ""]
    return L


def _percent(part: int, whole: int) -> str:
    """part/whole in per cent to one decimal, rounded down: 2891 of 2892 is 99.9, not 100.0."""
    return f"{math.floor(1000 * part / max(whole, 1)) / 10:.1f}"


def planted_section(path: Path) -> str:
    """The planted part (campaign notes and planted table) of an existing report."""
    if not path.exists():
        return ""
    text = path.read_text()
    start = text.find("\n## ")
    end = text.find("\n## mutmut")
    return text[start + 1:end if end > 0 else len(text)] if start >= 0 else ""


def mutmut_version() -> str:
    from importlib.metadata import version
    return version("mutmut")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*", help="planted mutant ids to run (default all)")
    ap.add_argument("--skip-planted", action="store_true")
    ap.add_argument("--skip-mutmut", action="store_true")
    ap.add_argument("--timeout", type=float, default=600, help="seconds per planted mutant's tests")
    ap.add_argument("--mutmut-timeout", type=float, default=3600, help="seconds for the whole mutmut run")
    ap.add_argument("--mutmut-modules", nargs="*", default=MUTMUT_MODULES,
                    help="modules to mutate (default: %(default)s)")
    ap.add_argument("--mutmut-keep", type=Path, help="run mutmut in this folder and keep it (default: a temporary one)")
    ap.add_argument("--mutmut-resume", type=Path, help="continue the mutmut run kept in this folder")
    ap.add_argument("--mutmut-collect", type=Path, nargs="+",
                    help="only report the verdicts of the mutmut runs kept in these folders (merged)")
    ap.add_argument("--mutmut-rerun", type=Path, nargs="+",
                    help="in these kept folders, re-judge every mutant not killed against the current tests")
    ap.add_argument("--mutmut-only", nargs="+", default=(),
                    help="with --mutmut-rerun: only the survivors whose names match these patterns (fnmatch)")
    ap.add_argument("--keep-planted", action="store_true",
                    help="with --skip-planted: keep the planted part of the existing report (--out) verbatim")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "mutation.md")
    args = ap.parse_args(argv)
    t = time.perf_counter()
    planted = []
    if not args.skip_planted:
        chosen = [m for m in MUTANTS if not args.only or m.id in args.only]
        for m in chosen:  # every snippet checked before anything runs
            n = (ROOT / m.file).read_text().count(m.original)
            if n != 1:
                raise SnippetNotFound(f"mutant {m.id}: the original snippet occurs {n} times in {m.file} "
                                      "(expected once): retarget it in mutation/planted.py")
        print("baseline: unmutated copy against the C mutants' tests ...", flush=True)
        baseline(C_TESTS, args.timeout)
        with ThreadPoolExecutor(args.jobs) as pool:
            for r in pool.map(lambda m: run_planted(m, args.timeout), chosen):
                print(f"  {r.mutant.id:32s} {r.status:9s} {r.seconds:5.0f}s  {r.detail}", flush=True)
                planted.append(r)
    mm = None
    if not args.skip_mutmut:
        print("mutmut ...", flush=True)
        if args.mutmut_collect:
            mm = merge([resume_mutmut(d, args.jobs, 0) for d in args.mutmut_collect])
        elif args.mutmut_rerun:
            mm = merge([rerun_mutmut(d, args.jobs, args.mutmut_timeout, args.mutmut_only) for d in args.mutmut_rerun])
        elif args.mutmut_resume:
            mm = resume_mutmut(args.mutmut_resume, args.jobs, args.mutmut_timeout)
        else:
            mm = run_mutmut(args.jobs, args.mutmut_modules, args.mutmut_timeout, args.mutmut_keep)
        print({k: v for k, v in mm.counts.items()}, flush=True)
    kept = planted_section(args.out) if args.skip_planted and args.keep_planted else ""
    command = "python mutation/run.py " + " ".join(argv if argv is not None else sys.argv[1:])
    write_report(args.out, planted, mm, time.perf_counter() - t, args.jobs, command, kept)
    print(f"-> {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
