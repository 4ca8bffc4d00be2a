"""`vibrodrive optimize` and vibrodrive.design.optimize: the search finds what a brute-force
scan finds, respects its constraints, resumes from its cache, runs in parallel with the
same answer, and the CLI speaks JSON and refuses bad input.

Short windows (t_settle = 600, 4 periods; settled along these lines) keep this fast; the optimiser and the scan use
the same window, so the comparisons are exact."""
import json
import math

import numpy as np
import pytest

from vibrodrive.cli import main
from vibrodrive.design.evaluate import evaluate
from vibrodrive.design.optimize import Constraints, Evaluator, optimize, parse_free, score, with_values
from vibrodrive.parameters import Dimensionless

WINDOW = {"t_settle": 600.0, "periods": 4}
FAST = ["--t-settle", "600", "--periods", "4"]
BASE = Dimensionless(k=0.25)


def test_parse_free():
    assert parse_free("phi10,phi30") == [("phi10", 0.0, 2 * math.pi), ("phi30", 0.0, 2 * math.pi)]
    assert parse_free("Omega=0.9:1.3") == [("Omega", 0.9, 1.3)]
    assert parse_free("k=0.1:2") == [("k", 0.1, 2.0)]
    for bad, match in [("eps", "cannot free"), ("Omega=1.3:0.9", "LOW < HIGH"), ("Omega=1", "LOW:HIGH"),
                       ("k=0:1", "> 0")]:
        with pytest.raises(ValueError, match=match):
            parse_free(bad)
    p = with_values(BASE, ["phi30", "Omega"], [3.0, 1.2])
    assert p.phi == (0.0, 0.0, 3.0) and p.Omega == 1.2 and p.k == 0.25


def test_feasibility_rule():
    c = Constraints(max_stretch=0.5, max_drive_force=0.2)
    ok = {"V": 0.3, "max_stretch": 0.4, "drive_force": 0.1, "converged": True}
    assert score(ok, c) == -0.3
    over = dict(ok, max_stretch=0.6)
    worse = dict(ok, max_stretch=0.9, V=0.9)
    assert score(ok, c) < score(over, c) < score(worse, c)
    assert score(dict(ok, converged=False), c) > score(ok, c) > -1
    assert c.violation(dict(ok, drive_force=0.3)) == pytest.approx(0.5)
    assert c.violation({"error": "FMUError: x"}) > 1


def test_evaluate_matches_steady_state_and_balances_energy(fmu):
    from vibrodrive.fmu.simulation import steady_state
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    e = evaluate(p, fmu=fmu)   # the default window: settled, so the stored energy no longer changes
    assert e.V == pytest.approx(steady_state(p, fmu=fmu).V, rel=1e-12)
    assert e.P_drive == pytest.approx(e.P_friction, rel=0.02) and e.P_drive > 0
    assert 0.5 < e.max_stretch < 1.2
    # all three in phase: the chain moves as one body, the springs never stretch
    assert evaluate(Dimensionless(k=0.25), fmu=fmu, **WINDOW).max_stretch < 1e-9


@pytest.fixture(scope="module")
def scan(fmu_path):
    """V_s along phi30 (phi10 = phi20 = 0) on 16 points, the brute-force reference."""
    with Evaluator(fmu_path=fmu_path, **WINDOW) as ev:
        grid = np.linspace(0, 2 * math.pi, 16, endpoint=False)
        return grid, ev([with_values(BASE, ["phi30"], [x]) for x in grid])


def test_optimum_beats_a_brute_force_scan(fmu_path, scan):
    grid, evals = scan
    with Evaluator(fmu_path=fmu_path, **WINDOW) as ev:
        r = optimize(BASE, parse_free("phi30"), evaluator=ev, popsize=5, maxiter=6, polish_evaluations=15)
    assert r.feasible and r.evaluations == ev.evaluations <= 5 * 7 + 15 + 1
    assert r.V >= max(e["V"] for e in evals) - 1e-6
    assert r.params.phi[:2] == (0.0, 0.0) and r.params.k == 0.25


def test_stretch_bound_is_respected_and_costs_speed(fmu_path, scan):
    grid, evals = scan
    best = max(evals, key=lambda e: e["V"])
    bound = 0.6 * best["max_stretch"]
    with Evaluator(fmu_path=fmu_path, **WINDOW) as ev:
        r = optimize(BASE, parse_free("phi30"), Constraints(max_stretch=bound), evaluator=ev,
                     popsize=5, maxiter=6, polish_evaluations=15)
    assert r.feasible and r.constraints["max_stretch"] == {"value": pytest.approx(r.evaluation["max_stretch"]),
                                                           "bound": bound}
    assert r.evaluation["max_stretch"] <= bound
    assert r.V < best["V"]
    feasible = [e["V"] for e in evals if e["max_stretch"] <= bound]
    # the optimum sits on the bound, which the scan's best feasible point only approaches
    assert r.V >= max(feasible) - 1e-3


def test_impossible_bound_reports_infeasible(fmu_path):
    with Evaluator(fmu_path=fmu_path, **WINDOW) as ev:
        r = optimize(BASE, parse_free("Omega=1.2:1.3"), Constraints(max_drive_force=0.01), evaluator=ev,
                     popsize=3, maxiter=1, polish_evaluations=0)
    assert not r.feasible and r.constraints["drive_force"]["value"] > 0.01


def test_cli_json_resume_and_workers(fmu_path, tmp_path, capsys):
    args = ["optimize", "--k", "0.25", "--free", "phi10,phi30", "--max-stretch", "0.7", *FAST,
            "--popsize", "3", "--maxiter", "2", "--polish", "4", "--fmu", str(fmu_path), "--json"]
    out = tmp_path / "opt.json"
    assert main([*args, "--out", str(out)]) == 0
    first = json.loads(capsys.readouterr().out)
    assert {"V", "params", "constraints", "evaluations"} <= set(first)
    assert set(first["params"]) == {"eps", "beta", "Omega", "k", "phi"} and len(first["params"]["phi"]) == 3
    assert first["constraints"]["max_stretch"]["bound"] == 0.7
    assert first["constraints"]["max_stretch"]["value"] <= 0.7
    assert first["evaluations_computed"] == first["evaluations"] > 10
    assert json.loads(out.read_text()) == first
    # a rerun takes every simulation from the cache and lands on the same optimum
    assert main([*args, "--out", str(out)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["evaluations_computed"] == 0 and again["evaluations_reused"] == first["evaluations"]
    assert again["V"] == first["V"] and again["params"] == first["params"]
    # a killed run leaves a half-written last line: it is skipped, the rest reused
    cache = tmp_path / "opt.json.evaluations.jsonl"
    lines = cache.read_text().splitlines()
    cache.write_text("\n".join(lines[:5]) + "\n" + lines[5][:40])
    assert main([*args, "--out", str(out), "--workers", "2"]) == 0
    par = json.loads(capsys.readouterr().out)
    assert par["evaluations_reused"] == 5 and par["V"] == first["V"] and par["params"] == first["params"]


@pytest.mark.parametrize("argv, message", [
    (["--free", "eps"], "--free: cannot free"),
    ([], "--free: free at least one"),
    (["--free", "phi10", "--free", "phi10,phi30"], "phi10 given twice"),
    (["--free", "phi10", "--max-stretch", "-1"], "--max-stretch"),
    (["--free", "phi10", "--fmu", "/nonexistent.fmu"], "--fmu"),
])
def test_cli_bad_input(argv, message, capsys):
    assert main(["optimize", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
