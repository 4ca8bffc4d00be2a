"""Maximise V_s over the parameters a designer frees (phases, Omega, k = f+/f-), evaluated
with the FMU, under the design constraints (issue 10, item 2):

- max |eta_i| <= max_stretch: neighbouring modules must not collide (nor overstretch);
- eps beta Omega^2 <= max_drive_force: the drive force amplitude m b omega^2 (in the units
  of eqs. (10)-(13); it grows as Omega^2 when Omega is free);
- the steady state must be converged (the two halves of the window agree): near the
  primary resonance a V_s that has not settled is no design.

Method: scipy's differential evolution (global; deferred updating, so each generation is
one batch that runs in parallel), then Nelder-Mead from its best point (local polish).
Constraints enter by the feasibility rule: an infeasible point scores PENALTY + its
relative violation, worse than every feasible one (-V_s), and better the less it violates.

Resumable: every evaluation is appended to a JSON-lines cache (one line per point, with
the FMU's hash) as soon as it is done; with the same seed the optimiser proposes the same
points again, so a rerun of a killed optimisation reuses everything it had computed.
"""
from __future__ import annotations

import hashlib
import json
import math
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from scipy.optimize import differential_evolution, minimize

from ..fmu import FMUDriver, default_fmu_path
from ..parameters import Dimensionless, ParameterError
from .chain import Chain, evaluate_chain
from .evaluate import STRETCH_SAMPLES, Evaluation, evaluate

PENALTY = 1e3
FREE_DEFAULTS = {"phi10": (0.0, 2 * math.pi), "phi20": (0.0, 2 * math.pi), "phi30": (0.0, 2 * math.pi),
                 "Omega": (0.9, 1.3), "k": (0.05, 0.95)}


def parse_free(text: str) -> list[tuple[str, float, float]]:
    """'phi10,phi30' or 'Omega=0.9:1.3' (or both, comma-separated) -> [(name, lo, hi)]."""
    out = []
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        name, sep, spec = item.partition("=")
        name = name.strip()
        if name not in FREE_DEFAULTS:
            raise ValueError(f"cannot free {name!r} (choose from {', '.join(FREE_DEFAULTS)})")
        lo, hi = FREE_DEFAULTS[name]
        if sep:
            parts = spec.split(":")
            try:
                lo, hi = (float(x) for x in parts)
            except ValueError:
                raise ValueError(f"expected {name}=LOW:HIGH, got {item!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"{name}: need finite LOW < HIGH, got {item!r}")
            if name in ("Omega", "k") and lo <= 0:
                raise ValueError(f"{name}: LOW must be > 0, got {lo:g}")
        out.append((name, lo, hi))
    return out


def _phase_index(name: str) -> int | None:
    """phi10 -> 0, phi20 -> 1, ... (any chain length); None for other names."""
    if name.startswith("phi") and name.endswith("0") and name[3:-1].isdigit():
        return int(name[3:-1]) - 1
    return None


def with_values(base, names, x):
    """base (Dimensionless, or a design.chain.Chain) with the free parameters set to x."""
    phi = list(base.phi)
    other = {}
    for name, v in zip(names, x):
        i = _phase_index(name)
        if i is not None:
            phi[i] = float(v)
        else:
            other[name] = float(v)
    return replace(base, phi=tuple(phi), **other)


def describe(p: Dimensionless) -> dict:
    return {"eps": p.eps, "beta": p.beta, "Omega": p.Omega, "k": p.k, "phi": list(p.phi)}


# ---- evaluation with cache, serial or in worker processes ----

_WORKER_DRIVER = None


def _worker_init(fmu_path):
    global _WORKER_DRIVER
    _WORKER_DRIVER = FMUDriver(fmu_path)


def _worker_eval(values, window):
    try:
        if len(values) == 7:
            p = Dimensionless(eps=values[0], beta=values[1], Omega=values[2], k=values[3], phi=values[4:7])
            return evaluate(p, fmu=_WORKER_DRIVER, **window).to_dict()
        return evaluate_chain(Chain(eps=values[0], beta=values[1], Omega=values[2], k=values[3],
                                    phi=values[4:]), _WORKER_DRIVER, **window)
    except Exception as e:   # a point the FMU refuses is a result, not a crash of the search
        return {"error": f"{type(e).__name__}: {e}"}


def _values(p) -> tuple:
    return (p.eps, p.beta, p.Omega, p.k, *p.phi)


class Evaluator:
    """Evaluations of points, each computed once: cached in memory and (with `cache`)
    appended to a JSON-lines file; batches run on `workers` processes."""

    def __init__(self, cache=None, workers: int = 1, fmu_path=None, t_settle: float = 1500.0,
                 periods: int = 20, samples_per_period: int = STRETCH_SAMPLES, progress=None):
        self.fmu_path = str(fmu_path or default_fmu_path())
        if not os.path.exists(self.fmu_path):
            raise FileNotFoundError(f"FMU not found: {self.fmu_path} (build it with `make fmu`)")
        with open(self.fmu_path, "rb") as f:
            self.sha = hashlib.sha256(f.read()).hexdigest()
        self.window = {"t_settle": float(t_settle), "periods": int(periods),
                       "samples_per_period": int(samples_per_period)}
        self.cache = Path(cache) if cache else None
        self.workers, self.progress = max(1, int(workers)), progress
        self.known: dict = {}
        self.computed = self.reused = 0
        self.used: set = set()
        self._pool = self._driver = None
        if self.cache and self.cache.exists():
            self._load()

    def _key(self, values) -> str:
        return json.dumps([repr(float(v)) for v in values] + [self.window[k] for k in sorted(self.window)])

    def _load(self):
        for line in self.cache.read_text().splitlines():
            try:
                rec = json.loads(line)
            except ValueError:   # the line being written when a run was killed
                continue
            if rec.get("fmu") == self.sha:
                self.known[rec["key"]] = rec["result"]

    def close(self):
        if self._pool:
            self._pool.shutdown()
            self._pool = None
        if self._driver:
            self._driver.close()
            self._driver = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _compute(self, todo: list) -> list:
        if self.workers > 1 and len(todo) > 1:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(self.workers, multiprocessing.get_context("spawn"),
                                                 initializer=_worker_init, initargs=(self.fmu_path,))
            futures = [self._pool.submit(_worker_eval, v, self.window) for v in todo]
            for f in futures:
                yield f.result()
            return
        global _WORKER_DRIVER
        if self._driver is None:
                    self._driver = FMUDriver(self.fmu_path)
        _WORKER_DRIVER = self._driver
        for v in todo:
            yield _worker_eval(v, self.window)

    def __call__(self, points: list[Dimensionless]) -> list[dict]:
        """Evaluation dicts (or {"error": ...}) for the points, in order."""
        keys = [self._key(_values(p)) for p in points]
        todo, seen = [], set()
        for k, p in zip(keys, points):
            if k not in self.known and k not in seen:
                seen.add(k)
                todo.append((k, _values(p)))
        fresh = [k for k in set(keys) if k not in seen and k not in self.used]
        self.reused += len(fresh)
        self.used.update(keys)
        if self.progress is not None:
            self.progress.update(len(fresh))
        if todo:
            out = open(self.cache, "a") if self.cache else None
            try:
                for (k, v), result in zip(todo, self._compute([v for _, v in todo])):
                    self.known[k] = result
                    self.computed += 1
                    if out:
                        out.write(json.dumps({"key": k, "fmu": self.sha, "result": result}) + "\n")
                        out.flush()
                    if self.progress is not None:
                        self.progress.update(1)
            finally:
                if out:
                    out.close()
        return [self.known[k] for k in keys]

    @property
    def evaluations(self) -> int:
        return len(self.used)

    def reset_counts(self) -> None:
        """Count the next optimisation's evaluations from zero (the cache stays)."""
        self.used, self.computed, self.reused = set(), 0, 0


# ---- the optimisation ----

@dataclass
class Constraints:
    max_stretch: float | None = None
    max_drive_force: float | None = None

    def violation(self, e: dict) -> float:
        """0 when feasible, else the sum of the relative violations (+1 when not converged)."""
        if "error" in e or not math.isfinite(e["V"]):
            return 10.0
        v = 0.0 if e["converged"] else 1.0
        if self.max_stretch is not None:
            v += max(0.0, e["max_stretch"] / self.max_stretch - 1.0)
        if self.max_drive_force is not None:
            v += max(0.0, e["drive_force"] / self.max_drive_force - 1.0)
        return v

    def report(self, e: dict) -> dict:
        return {"max_stretch": {"value": e.get("max_stretch"), "bound": self.max_stretch},
                "drive_force": {"value": e.get("drive_force"), "bound": self.max_drive_force},
                "converged": e.get("converged")}


def score(e: dict, constraints: Constraints) -> float:
    """What the optimiser minimises: -V_s when feasible, PENALTY + violation otherwise."""
    v = constraints.violation(e)
    return -e["V"] if v == 0 else PENALTY + v


@dataclass
class Result:
    V: float
    params: Dimensionless
    evaluation: dict
    constraints: dict
    feasible: bool
    evaluations: int
    computed: int
    reused: int
    free: list = field(default_factory=list)

    def to_dict(self) -> dict:
        e = self.evaluation
        return {"V": self.V, "params": describe(self.params), "feasible": self.feasible,
                "constraints": self.constraints, "evaluations": self.evaluations,
                "evaluations_computed": self.computed, "evaluations_reused": self.reused,
                "free": [{"name": n, "low": lo, "high": hi} for n, lo, hi in self.free],
                "stuck_fraction": e.get("stuck_fraction"), "P_drive": e.get("P_drive"),
                "P_friction": e.get("P_friction"), "converged": e.get("converged")}


def optimize(base: Dimensionless, free, constraints: Constraints | None = None, *, evaluator: Evaluator,
             seed: int = 1, popsize: int = 12, maxiter: int = 30, tol: float = 1e-3,
             polish_evaluations: int = 60) -> Result:
    """Maximise V_s over the free parameters [(name, low, high)] around `base`."""
    constraints = constraints or Constraints()
    if not free:
        raise ValueError("nothing to optimise: free at least one parameter")
    names = [n for n, _, _ in free]
    if len(set(names)) != len(names):
        raise ValueError("a parameter is freed twice")
    bounds = [(lo, hi) for _, lo, hi in free]
    evaluator.reset_counts()

    def batch(X):   # X: (ndim, S), deferred updating hands over whole generations
        X = np.atleast_2d(X)
        points = [with_values(base, names, x) for x in X.T]
        return np.array([score(e, constraints) for e in evaluator(points)])

    de = differential_evolution(batch, bounds, vectorized=True, updating="deferred", seed=seed,
                                popsize=popsize, maxiter=maxiter, tol=tol, polish=False, init="latinhypercube")
    x = de.x
    if polish_evaluations:
        local = minimize(lambda y: float(batch(np.asarray(y)[:, None])[0]), x, method="Nelder-Mead",
                         bounds=bounds, options={"maxfev": polish_evaluations, "xatol": 1e-4, "fatol": 1e-7})
        if local.fun <= de.fun:
            x = local.x
    best = with_values(base, names, x)
    e = evaluator([best])[0]
    feasible = constraints.violation(e) == 0
    return Result(V=float(e.get("V", math.nan)), params=best, evaluation=e, constraints=constraints.report(e),
                  feasible=feasible, evaluations=evaluator.evaluations, computed=evaluator.computed,
                  reused=evaluator.reused, free=list(free))
