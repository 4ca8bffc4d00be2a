"""Pseudo-arclength continuation (issue 9 item 3): turning round folds, labelling
bifurcations, agreeing with natural-parameter continuation on the FMU, error paths."""
import json

import numpy as np
import pytest

from vibrodrive import cli
from vibrodrive.dynamics.continuation import (SmoothMap, arclength, follow, multiplier_labels,
                                              pseudo_arclength)
from vibrodrive.parameters import Dimensionless


def fold_map(z, lam):
    """Fixed points on the parabola lam = 1 - z1^2, z2 = z1/2: a fold at lam = 1, stable
    below it (z1 < 0, multiplier 1 + z1), unstable above."""
    return z + 0.5 * np.array([lam - 1.0 + z[0] ** 2, 0.5 * z[0] - z[1]])


def test_turns_round_a_known_fold_and_labels_it():
    res = pseudo_arclength(SmoothMap(fold_map, 2), np.array([-1.0, -0.5]), 0.0, (-0.5, 1.5), ds=0.1)
    lam = np.array([p.lam for p in res.points])
    z1 = np.array([p.z[0] for p in res.points])
    assert np.abs(lam - (1.0 - z1 ** 2)).max() < 1e-8          # every point on the curve
    folds = [(i, v) for i, v, kind, _ in res.labels if kind == "fold"]
    assert len(folds) == 1 and folds[0][1] == pytest.approx(1.0, abs=1e-7)
    fold = res.points[folds[0][0]]
    assert abs(fold.z[0]) < 1e-4 and np.abs(fold.multipliers - 1.0).min() < 1e-4
    # round the fold onto the unstable upper half, down to the lower bound
    assert lam[-1] == pytest.approx(-0.5) and z1[-1] == pytest.approx(np.sqrt(1.5))
    assert lam.max() <= 1.0 + 1e-9 and np.all(np.diff([p.s for p in res.points]) > 0)
    assert res.labels[-1][2] == "end" and "bound" in res.labels[-1][3]
    # no branch point is reported where the multiplier passes +1 at the fold
    assert not any(kind == "branch point" for _, _, kind, _ in res.labels)


def test_follows_an_s_curve_through_both_folds():
    """Hysteresis: fixed points on lam = z^3 - z, stable for |z| > 1/sqrt 3 (multiplier
    1 - 0.3 (3 z^2 - 1)), joined by an unstable middle part; folds at lam = -+2/(3 sqrt 3)."""
    P = lambda z, lam: z - 0.3 * (z ** 3 - z - lam)
    z0 = -1.3
    res = pseudo_arclength(SmoothMap(P, 1), np.array([z0]), z0 ** 3 - z0, (-1.0, 1.0), ds=0.05)
    folds = [v for _, v, kind, _ in res.labels if kind == "fold"]
    assert folds == pytest.approx([2 / (3 * np.sqrt(3)), -2 / (3 * np.sqrt(3))], abs=1e-7)
    z = np.array([p.z[0] for p in res.points])
    stable = np.array([np.abs(p.multipliers).max() < 1 for p in res.points])
    # stable exactly on the outer parts (the two fold points, |mu| = 1 to round-off, aside)
    assert np.sum(stable != (np.abs(z) > 1 / np.sqrt(3))) <= 2
    assert res.points[-1].lam == pytest.approx(1.0) and z[-1] > 1


@pytest.mark.parametrize("kind, P", [
    # z = 0 for every lam; multiplier 1 + lam through +1 without a turn: transcritical
    ("branch point", lambda z, lam: z + z * (lam - z)),
    # multiplier -(1 + lam) through -1 at lam = 0
    ("flip", lambda z, lam: -(1.0 + lam) * z + z ** 3),
    # a rotation by 1 rad scaled by 1 + lam: a complex pair through the circle at lam = 0
    ("Neimark-Sacker", lambda z, lam: (1.0 + lam) * np.array([[np.cos(1.0), -np.sin(1.0)],
                                                              [np.sin(1.0), np.cos(1.0)]]) @ z),
])
def test_labels_branch_point_flip_and_neimark_sacker(kind, P):
    n = 2 if kind == "Neimark-Sacker" else 1
    res = pseudo_arclength(SmoothMap(P, n), np.zeros(n), -0.3, (-0.3, 0.3), ds=0.05)
    got = [(v, k) for _, v, k, _ in res.labels if k != "end"]
    assert len(got) == 1 and got[0][1] == kind
    i = next(i for i, _, k, _ in res.labels if k == kind)
    assert res.points[i - 1].lam < 0.0 <= res.points[i].lam       # labelled at the crossing


def test_multiplier_labels_ignore_a_collision_outside_the_circle():
    # two real multipliers beyond +1 meet and become a complex pair: no bifurcation
    assert multiplier_labels(np.array([1.5, 1.3, 0.2]), np.array([1.4 + 0.1j, 1.4 - 0.1j, 0.2]), False) == []


def test_arclength_agrees_with_natural_continuation_on_the_fmu(fmu):
    """A short stretch without folds: the same orbits as `follow` at the same Omega."""
    base = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    br = arclength(base, "Omega", (1.1, 1.14), ds=0.05, fmu=fmu)
    assert br.method == "arclength" and br.values[-1] == pytest.approx(1.14, abs=1e-12)
    assert np.all(np.diff(br.values) > 0) and len(br.values) >= 3
    assert not any(k == "fold" for _, _, k, _ in br.labels)
    nat = follow(base, "Omega", br.values, fmu=fmu)
    assert np.abs(br.V - nat.V).max() < 1e-8
    d = br.to_dict()
    assert d["method"] == "arclength" and len(d["arclength"]) == len(d["points"])


@pytest.mark.parametrize("name, bounds, ds, match", [
    ("beta", (1.0, 1.2), 0.02, "cannot continue in 'beta'"),
    ("Omega", (1.0, 1.2), 0.0, "ds must be > 0"),
    ("Omega", (1.2, 1.0), 0.02, "lower < upper"),
    ("Omega", (1.0, float("nan")), 0.02, "finite"),
    ("Omega", (1.2, 1.5), 0.02, "outside the bounds"),
])
def test_arclength_error_paths(name, bounds, ds, match):
    with pytest.raises(ValueError, match=match):
        arclength(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1)), name, bounds, ds=ds)


def test_pseudo_arclength_error_paths():
    m = SmoothMap(fold_map, 2)
    with pytest.raises(ValueError, match="ds must be > 0"):
        pseudo_arclength(m, np.array([-1.0, -0.5]), 0.0, (-0.5, 1.5), ds=-0.1)
    with pytest.raises(ValueError, match="lower < upper"):
        pseudo_arclength(m, np.array([-1.0, -0.5]), 0.0, (1.0, 1.0))
    with pytest.raises(ValueError, match="parameter_scale"):
        pseudo_arclength(m, np.array([-1.0, -0.5]), 0.0, (-0.5, 1.5), parameter_scale=0.0)
    # no fixed point near the start (lam = 2 is beyond the fold): said, not raised
    res = pseudo_arclength(m, np.array([-1.0, -0.5]), 2.0, (-0.5, 2.5))
    assert not res.points and "no fixed point" in res.message


def test_cli_continue_method_arclength_and_natural(fmu_path, capsys):
    base = ["continue", "--k", "0.25", "--phi", "0", "0", "3.1", "--parameter", "Omega", "--stop", "1.12",
            "--step", "0.05", "--json", "--fmu", str(fmu_path)]
    assert cli.main(base + ["--method", "arclength"]) == 0
    arc = json.loads(capsys.readouterr().out)
    assert arc["method"] == "arclength" and arc["points"][-1]["value"] == pytest.approx(1.12)
    # weighting Omega 10:1 against the state: shorter steps in Omega, more points
    assert cli.main(base + ["--parameter-scale", "0.1"]) == 0
    assert len(json.loads(capsys.readouterr().out)["points"]) > len(arc["points"])
    assert arc["labels"][-1]["kind"] == "end"
    assert cli.main(base + ["--bounds", "1.2", "1.0"]) == 2
    err = capsys.readouterr().err
    assert "lower < upper" in err and "Traceback" not in err
    assert cli.main(base + ["--method", "natural"]) == 0
    nat = json.loads(capsys.readouterr().out)
    assert nat["method"] == "natural" and nat["points"][-1]["V"] == pytest.approx(arc["points"][-1]["V"], abs=1e-8)


def test_arclength_labels_the_onset_of_sticking_along_a_phase(fmu):
    """The sliding bifurcation of tests/test_continuation.py (module 2 starts to stick near
    |phi10 - phi30| = pi at k = 0.75), seen by pseudo-arclength: labelled, and the orbit
    at its end is the one natural continuation finds."""
    base = Dimensionless(k=0.75, phi=(5.6, 0.0, 3.0))
    br = arclength(base, "phi1", (5.6, 5.7), ds=0.05, fmu=fmu)
    stuck2 = [o.stuck_fraction[1] > 0 for o in br.orbits]
    assert stuck2[-1] and not stuck2[0]
    onset = [i for i, _, kind, _ in br.labels if kind == "pattern" and stuck2[i - 1] != stuck2[i]]
    # located by bisection: the points either side of it lie within 1e-4 * ds in arclength
    assert len(onset) == 1 and 0 < br.values[onset[0]] - br.values[onset[0] - 1] < 1e-5
    assert 5.655 < br.values[onset[0]] < 5.66          # natural continuation on a 0.005 grid
    assert br.values[-1] == pytest.approx(5.7, abs=1e-12) and np.all(np.diff(br.values) > 0)
    nat = follow(base, "phi1", [br.values[-1]], fmu=fmu)        # shot from its own starts
    assert abs(nat.V[0] - br.V[-1]) < 1e-8


def test_lands_on_a_bound_at_the_edge_of_the_parameter_domain():
    """A map undefined below lam = 0 (like k < 0): the predictor may step outside, and the
    branch still ends exactly on the bound 0."""
    def P(z, lam):
        if lam < 0:
            raise ValueError("lam must be >= 0")
        return 0.5 * z + lam
    res = pseudo_arclength(SmoothMap(P, 1, h=1e-7), np.array([1.0]), 0.5, (0.0, 1.0), ds=0.3, direction=-1.0)
    assert res.points[-1].lam == 0.0 and abs(res.points[-1].z[0]) < 1e-9
    assert "bound 0" in res.labels[-1][3]


def test_passes_a_grazing_point_with_the_fmu_jacobian(fmu):
    """At k = 0.25, phi = (0, 0, 3), Omega = 0.872788 module 2 stops sticking through a
    grazing point (the stick phase shrinks like a square root).  With the FMU's
    sensitivities the corrector goes straight through: the pattern change is located
    there, the stuck fraction falls to 0 continuously, no gap step, no fold."""
    br = arclength(Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0), Omega=0.8727), "Omega", (0.8727, 0.875),
                   ds=0.002, fmu=fmu, parameter_scale=0.1)
    assert not any(k in ("gap", "fold") for _, _, k, _ in br.labels)
    ends = [i for i, _, kind, d in br.labels if kind == "pattern" and "sticking modules [2] -> []" in d]
    assert len(ends) == 1
    i = ends[0]
    assert 0.87278 < br.values[i - 1] < br.values[i] < 0.87280
    assert 0 < br.orbits[i - 1].stuck_fraction[1] < 1e-4 and br.orbits[i].stuck_fraction[1] == 0
    assert abs(br.V[i] - br.V[i - 1]) < 1e-5
    assert br.values[-1] == pytest.approx(0.875)


def test_linear_flow_jacobian_gives_the_same_branch_over_the_grazing_point(fmu):
    """The same stretch with dP/dz from the exact LinearFlow (sensitivities=False: an FMU
    without them): the same points, to the map's tolerance, and the same located end of
    sticking."""
    base = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.0), Omega=0.8727)
    a = arclength(base, "Omega", (0.8727, 0.875), ds=0.002, fmu=fmu, parameter_scale=0.1)
    b = arclength(base, "Omega", (0.8727, 0.875), ds=0.002, fmu=fmu, parameter_scale=0.1, sensitivities=False)
    ends = [[v for _, v, kind, d in br.labels if kind == "pattern" and "[2] -> []" in d] for br in (a, b)]
    assert len(ends[0]) == len(ends[1]) == 1 and ends[0][0] == pytest.approx(ends[1][0], abs=1e-6)
    assert b.values[-1] == pytest.approx(0.875) and not any(k in ("gap", "fold") for _, _, k, _ in b.labels)
    assert np.interp(a.values, b.values, b.V) == pytest.approx(a.V, abs=1e-6)


def test_steps_over_a_point_the_corrector_cannot_pass_and_labels_the_gap():
    """Where no step of the corrector converges while the branch moves in lam (a
    non-smooth point; here the map itself fails on a short interval of lam, as the FMU
    map does where Newton cannot confirm an orbit), the continuation takes a
    natural-parameter step across, labels it "gap", and goes on with its normal step."""
    def P(z, lam):
        if 0.2 < lam < 0.205:
            raise RuntimeError("no orbit confirmed")
        return z - 0.5 * (z - np.array([lam, lam ** 2]))       # fixed points z = (lam, lam^2)
    kw = dict(ds=0.004, ds_max=0.004)                          # steps shorter than the interval
    res = pseudo_arclength(SmoothMap(P, 2), np.zeros(2), 0.0, (0.0, 0.3), **kw)
    gaps = [(i, v) for i, v, kind, _ in res.labels if kind == "gap"]
    assert len(gaps) == 1
    i, after = gaps[0]
    before = res.points[i - 1].lam
    # from just before the interval: the jump of 1e-3 fails inside it, that of 1e-2 passes
    assert 0.2 - 1e-4 < before <= 0.2 and after == pytest.approx(before + 1e-2, abs=1e-12)
    assert res.points[i].lam == after
    lam = np.array([p.lam for p in res.points])
    z = np.array([p.z for p in res.points])
    assert np.abs(z - np.column_stack([lam, lam ** 2])).max() < 1e-8      # all on the branch
    assert np.all(np.diff(lam) > 0) and lam[-1] == pytest.approx(0.3)
    steps = np.diff(lam[i:])
    assert steps[-3:].min() > 0.002               # the normal step again after the gap
    # without jumps it ends at the stalling point and says so
    stuck = pseudo_arclength(SmoothMap(P, 2), np.zeros(2), 0.0, (0.0, 0.3), jumps=(), **kw)
    assert stuck.points[-1].lam <= 0.2 and "corrector failed" in stuck.labels[-1][3]
