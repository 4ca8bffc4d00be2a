"""Tests of vibrodrive.analysis.compare: the paper's Figs. 2(a) and 5(a) (Examples 1 and 3:
phi20 = 0, phi30 = 3, phi10 over [0, 2 pi], 64 points), averaging (SPEC's constant-V
ansatz) against the FMU, with the mechanism labels of Sect. 5.  Margins measured with
the defaults (t_settle = 1500, 20 periods) are quoted in the docstrings."""
import json
import math

import numpy as np
import pytest

from vibrodrive.theory import averaging as av
from vibrodrive.analysis.compare import compare_line, compare_point, format_table
from vibrodrive.parameters import Dimensionless, ParameterError

P = Dimensionless()
PHI10 = np.linspace(0, 2 * math.pi, 64)


def geometry(df):
    """|sin((phi10 - phi30)/2)| and the distance of |phi10 - phi30| (wrapped) from pi."""
    d = np.angle(np.exp(1j * (df["phi10"] - df["phi30"]).to_numpy()))
    return np.abs(np.sin(d / 2)), math.pi - np.abs(d), np.abs(d)


@pytest.fixture(scope="module")
def line25(fmu):
    return compare_line(P.with_(k=0.25, phi=(0, 0, 3)), "phi10", PHI10, fmu=fmu)


@pytest.fixture(scope="module")
def line75(fmu):
    return compare_line(P.with_(k=0.75, phi=(0, 0, 3)), "phi10", PHI10, fmu=fmu)


def test_lines_converged(line25, line75):
    for df in (line25, line75):
        assert df["converged"].all() and df["exact"].all() and (df["n_stable"] >= 1).all()


def test_example_1_agreement_away_from_A(line25):
    """k = 0.25: within 2.5 % where |sin((phi10-phi30)/2)| >= 0.7 (measured max 1.88 %,
    margin 0.62 points; averaging is 1.1-1.9 % high everywhere there) and within 5 % where
    it is >= 0.4 (max 3.83 % at phi10 = 2.09, margin 1.17 points)."""
    s, _, _ = geometry(line25)
    err = line25["rel_error"].abs().to_numpy()
    assert err[s >= 0.7].max() <= 0.025
    assert err[s >= 0.4].max() <= 0.05
    assert (line25["mechanism"][s >= 0.4] == "none").all()


def test_example_1_regions_A(line25):
    """Near phi10 = phi30 (|phi10 - phi30| <= 0.3, six points: A1, A2) the label is
    mechanism 1 (5 points) or averaging invalid (phi10 = 3.19: no stick, (21) fails) and
    the error reaches +366 % (phi10 = 2.99); errors above 20 % occur only there.
    What the paper's "the error grows towards phi10 = phi30" does NOT cover: in the band
    0.15 <= |sin| < 0.4 (phi10 = 2.39-2.59 and 3.49-3.59) averaging is 7-16 % LOW
    (max 15.65 % at phi10 = 2.49) with no stick and (21) satisfied, labelled "none"; the
    error is not monotone (it passes +2 % at phi10 = 2.69).  That band's error is the
    constant-V ansatz: with cm_oscillation it is below 6 %, see the test below."""
    s, _, ad = geometry(line25)
    err = line25["rel_error"].to_numpy(float)
    near = ad <= 0.3
    assert near.sum() == 6
    assert set(line25["mechanism"][near]) <= {"mechanism 1", "averaging invalid"}
    assert (line25["mechanism"][near] == "mechanism 1").sum() >= 4
    assert np.nanmax(np.abs(err[near])) > 3.0
    assert np.abs(err[~near]).max() < 0.2
    band = (s >= 0.15) & (s < 0.4)
    assert 0.1 < np.abs(err[band]).max() < 0.2      # the unexplained band, pinned


def test_example_3_region_C(line75):
    """k = 0.75, |phi10 - phi30| within 0.3 of pi (7 points): averaging exceeds the
    simulation by 112-220 % (needed > 50 %), module 2 is stuck 11.4-33.3 % of every
    period (least period 11.36 %, needed >= 5 %), label mechanism 2."""
    _, dpi, _ = geometry(line75)
    c = dpi <= 0.3
    assert c.sum() == 7
    over = ((line75["V_avg"] - line75["V_sim"]) / line75["V_sim"])[c]
    assert (over > 0.5).all() and over.min() > 1.0
    assert (line75["stuck_min2"][c] >= 0.05).all()
    assert (line75["mechanism"][c] == "mechanism 2").all()


def test_example_3_trends_coincide(line75):
    """More than 0.7 from pi and |sin| >= 0.4 (32 points): within 20 % (measured max
    16.1 % at phi10 = 1.70-1.80, averaging low; margin 3.9 points)."""
    s, dpi, _ = geometry(line75)
    far = (dpi > 0.7) & (s >= 0.4)
    assert far.sum() >= 30
    assert line75["rel_error"][far].abs().max() <= 0.2


def test_example_3_regions_B(line75):
    """|phi10 - phi30| <= 0.3 (B1, B2): module 1 and/or 3 sticks at every point, module 2
    never, label mechanism 1; both stick on the phi10 < phi30 side (2.79-2.99: 22-53 % and
    4-26 %), only module 3 on the other (3.09-3.29: 53-100 %; at 3.19 module 3 never
    moves and V_sim = 0, so rel_error is None).  V_avg is 135 % or more too high."""
    _, _, ad = geometry(line75)
    near = ad <= 0.3
    b = line75[near]
    assert ((b["stuck1"] > 0.01) | (b["stuck3"] > 0.01)).all() and (b["stuck2"] == 0).all()
    assert (b["mechanism"] == "mechanism 1").all()
    left = b[b["phi10"] < b["phi30"]]
    assert len(left) == 3 and ((left["stuck1"] > 0.01) & (left["stuck3"] > 0.01)).all()
    assert (b["V_avg"] > 2.0 * b["V_sim"]).all()


def test_cm_oscillation_explains_most_of_C(line25, line75):
    """Not a paper claim but what the numbers say: with the forced ripple of V
    (cm_oscillation=True) the region-C error at k = 0.75 drops from 112-220 % to at most
    9.35 % although module 2 still sticks 11-33 % - the stick of mechanism 2 is not the
    main cause of region C's error.  At k = 0.25 the 0.15 <= |sin| band drops from
    15.7 % to 5.7 % (max), and |sin| >= 0.4 from 3.8 % to 0.74 %."""
    for df, k in ((line25, 0.25), (line75, 0.75)):
        res = av.solve_line(P.eps, P.beta, P.Omega, k, df[["phi10", "phi20", "phi30"]].to_numpy(),
                            cm_oscillation=True)
        V = np.array([min((x.V for x in r.stable_solutions()), key=lambda v: abs(v - vs), default=np.nan)
                      for r, vs in zip(res, df["V_sim"])])
        err = np.abs(V - df["V_sim"]) / df["V_sim"].abs()
        s, dpi, _ = geometry(df)
        if k == 0.75:
            assert err[dpi <= 0.3].max() < 0.10
        else:
            assert err[s >= 0.15].max() < 0.06 and err[s >= 0.4].max() < 0.01


def test_point_is_json_and_table(fmu):
    d = compare_point(P.with_(k=0.75, phi=(0, 0, 3)), fmu=fmu, samples_per_period=64)
    json.dumps(d, allow_nan=False)
    assert d["mechanism"] == "mechanism 2" and d["pattern2"] == "F B S" and d["valid"]
    assert d["rel_error"] == pytest.approx((d["V_avg"] - d["V_sim"]) / d["V_sim"])
    text = format_table(d)
    assert "mechanism 2" in text and "V_sim" in text


def test_line_table_and_names(fmu):
    df = compare_line(P.with_(phi=(1, 0, 3)), "k", [0.25, 0.75], fmu=fmu, samples_per_period=32, periods=4)
    assert list(df["value"]) == [0.25, 0.75] and list(df["k"]) == [0.25, 0.75]
    lines = format_table(df).splitlines()
    assert len(lines) == 4 and lines[0].split()[0] == "k"
    with pytest.raises(ParameterError):
        compare_line(P, "phi4", [0.0], fmu=fmu)


def test_cli_compare_and_average_json():
    import json
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "compare", "--k", "0.75", "--phi", "0", "0", "3",
                           "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert d["mechanism"] == "mechanism 2" and d["stuck2"] > 0.05 and d["V_avg"] > 1.5 * d["V_sim"]
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "compare", "--phi", "0", "0", "3",
                           "--line", "phi10=0:6.2832:3", "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert len(json.loads(proc.stdout)["points"]) == 3
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "average", "--k", "0.25", "--phi", "0", "0", "3.1",
                           "--json"], capture_output=True, text=True, timeout=60)
    d = json.loads(proc.stdout)
    assert d["valid"] and any(s["stable"] and abs(s["V"] - 0.454) < 0.01 for s in d["solutions"])
    assert all(len(e) == 2 for s in d["solutions"] for e in s["eigenvalues"])
    proc = subprocess.run([sys.executable, "-m", "vibrodrive.cli", "compare", "--line", "k=1:2"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--line" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
