"""Sweeps by shooting (issue 9): steady_point's rule, the method and fallback columns, and the
method as part of a sweep file's identity."""
import pyarrow.parquet as pq
import pytest

from vibrodrive import sweep
from vibrodrive.cli.sweep import main as sweep_main
from vibrodrive.fmu.driver import FMUDriver
from vibrodrive.fmu.simulation import steady_state
from vibrodrive.parameters import Dimensionless, ParameterError


@pytest.mark.parametrize("k, phi", [(0.25, (0.0, 0.0, 3.1)),     # the optimum: settling at 1500 is not converged
                                    (0.25, (4.5, 0.0, 3.0)),     # Fig. 2(a)
                                    (0.75, (2.95, 0.0, 3.0))])   # Fig. 5(a), module 1 sticks
def test_shooting_is_trusted_on_the_lines_and_agrees_with_long_settling(fmu, k, phi):
    p = Dimensionless(k=k, phi=phi)
    s = sweep.steady_point(p, method="shooting", fmu=fmu)
    assert s.method == "shooting" and "the run from rest approaches it" in s.message, s.message
    # measured on the 128-point lines (benchmarks/sweep_methods.py): at most 1.5e-8 from 6000 units
    assert abs(s.V - steady_state(p, t_settle=6000.0, fmu=fmu).V) < 1e-6


def test_an_orbit_the_run_from_rest_does_not_approach_is_refused(fmu):
    p = Dimensionless(k=0.25, phi=(2.5, 0.0, 3.0))
    orbit = sweep.steady_point(p, method="shooting", fmu=fmu).orbit
    n, why = sweep.approaches_from_rest(p, orbit, 300.0, fmu)
    assert why is None and n % sweep.CHECK_WINDOW == 0 and n < 300.0 / p.period
    # the same orbit displaced (as another attractor would be): the distance does not shrink
    moved = dict(orbit, z=[z + 0.3 for z in orbit["z"]])
    n, why = sweep.approaches_from_rest(p, moved, 300.0, fmu)
    assert n == 52 and "did not approach" in why     # every period up to t = 300
    # the true orbit, but another switching pattern: not the orbit's neighbourhood
    assert sweep.approaches_from_rest(p, dict(orbit, switches=[s + 1 for s in orbit["switches"]]), 300.0, fmu)[1]


def test_too_short_a_run_to_confirm_the_orbit_falls_back_to_settling(fmu):
    """At the optimum the distance shrinks by ~0.6 per 16 periods: t_settle = 100 cannot confirm."""
    p = Dimensionless(k=0.25, phi=(0.0, 0.0, 3.1))
    s = sweep.steady_point(p, t_settle=100.0, periods=4, method="shooting", fmu=fmu)
    assert s.method == "settling" and s.message.startswith("shooting not trusted")
    assert s.V == steady_state(p, t_settle=100.0, periods=4, fmu=fmu).V
    with pytest.raises(ParameterError, match="method must be one of"):
        sweep.steady_point(p, method="newton", fmu=fmu)


def test_method_columns_and_identity_of_the_output(tmp_path, fmu_path):
    out = tmp_path / "line.parquet"
    # t_settle = 200: the point at phi10 = 0 cannot be confirmed, the one at 3 is (contraction ~0.03 per window)
    table = sweep.grid({"k": 0.25, "phi20": 0.0, "phi30": 3.0, "t_settle": 200.0, "periods": 4.0},
                       {"phi10": [0.0, 3.0]})
    shot = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path, method="shooting")
    assert shot["method"].tolist() == ["settling", "shooting"]
    assert shot["fallback"].iloc[0].startswith("shooting not trusted") and shot["fallback"].isna().iloc[1]
    assert pq.read_schema(out).metadata[b"vibrodrive.method"] == b"shooting"
    again = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path, method="shooting")
    assert again.attrs["computed"] == 0 and again["method"].equals(shot["method"])
    # the same out with the other method: no row reused, none mixed in
    with pytest.warns(UserWarning, match="different FMU, method"):
        other = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert other.attrs["computed"] == 2 and (other["method"] == "settling").all() and other["fallback"].isna().all()
    assert pq.read_schema(out).metadata[b"vibrodrive.method"] == b"settling"
    # switches of an orbit are counted over a window as long as settling's (4 periods)
    assert shot["switches"].iloc[1] == other["switches"].iloc[1]
    assert abs(shot["V"].iloc[1] - other["V"].iloc[1]) < 1e-5 and shot["V"].iloc[0] == other["V"].iloc[0]
    with pytest.raises(ValueError, match="method must be one of"):
        sweep.run_sweep(table, executor="serial", quiet=True, fmu_path=fmu_path, method="newton")


def test_cli_method_option(capsys, tmp_path, fmu_path):
    out = tmp_path / "cli.parquet"
    argv = ["sweep", "--set", "k=0.25", "--set", "phi30=3", "--set", "t_settle=200", "--set", "periods=4",
            "--grid", "phi10=0:3:2", "--out", str(out), "--serial", "--quiet", "--fmu", str(fmu_path)]
    assert sweep_main(argv + ["--method", "shooting"]) == 0
    assert "2 points (2 computed, 0 reused from earlier runs), 0 failed, 1 settled instead" in capsys.readouterr().out
    assert sweep_main(argv + ["--method", "newton"]) == 2
    assert "invalid choice: 'newton'" in capsys.readouterr().err


def test_shooting_that_breaks_down_is_a_fallback_not_an_error(fmu, monkeypatch):
    def broken(*a, **kw):
        raise IndexError("index 0 is out of bounds")   # as LinearFlow once raised at k = 0.05
    monkeypatch.setattr(sweep, "steady_state_by", broken)
    p = Dimensionless(k=0.25, phi=(3.0, 0.0, 3.0))
    s = sweep.steady_point(p, t_settle=100.0, periods=4, method="shooting", fmu=fmu)
    assert s.method == "settling" and s.message.startswith("shooting failed (IndexError")


def test_shooting_on_another_chain_settles_and_says_why(five_module_fmu):
    with FMUDriver(five_module_fmu) as five:
        s = sweep.steady_point(Dimensionless(k=0.25, phi=(0.0,) * 5), t_settle=10.0, periods=2,
                               method="shooting", fmu=five)
    assert s.method == "settling" and "three modules, this FMU has 5" in s.message


def test_a_file_written_before_methods_existed_is_reused_as_settled(tmp_path, fmu_path):
    out = tmp_path / "old.parquet"
    table = sweep.grid({"k": 0.25, "phi30": 3.0, "t_settle": 50.0, "periods": 2.0}, {"phi10": [0.0, 1.0]})
    first = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    # the layout of before: no method columns, no method in the metadata, a digest of the rest
    old = first.drop(columns=["method", "fallback"])
    sweep._write(old, out, sweep._fmu_file(fmu_path)[2], "settling")
    t = pq.read_table(out)
    pq.write_table(t.replace_schema_metadata({k: v for k, v in t.schema.metadata.items()
                                              if k != b"vibrodrive.method"}), out)
    again = sweep.run_sweep(table, out=out, executor="serial", quiet=True, fmu_path=fmu_path)
    assert again.attrs["reused"] == 2 and (again["method"] == "settling").all()
    assert again.drop(columns="seconds").equals(first.drop(columns="seconds"))
