"""Packaging as a Python user meets it: `python -m build` gives an sdist and a
wheel; the wheel carries the FMU and the Modelica package, and installed into a
fresh virtual environment it runs from any directory, with no checkout in sight.

To stay within make test's budget the fresh environment borrows the already
installed dependencies (numpy, fmpy, ...) through a .pth file instead of
downloading them again; `make dist-check` does the full install from the index.
"""
import json
import os
import subprocess
import sys
import sysconfig
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FMU_NAME = "VibroDrive_ThreeModuleSystem.fmu"


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    proc = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(ROOT)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    wheels, sdists = list(out.glob("*.whl")), list(out.glob("*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1, list(out.iterdir())
    return wheels[0], sdists[0]


def test_sdist_can_rebuild_the_fmu(dist):
    _, sdist = dist
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for needed in ("setup.py", "pyproject.toml", "fmu_build/build.py", "fmu_build/src/model.c",
                   "modelica/VibroDrive/package.mo", "pytools/vibrodrive/__init__.py"):
        assert needed in names


def test_wheel_is_platform_specific_and_carries_fmu_and_modelica(dist):
    wheel, _ = dist
    assert "linux" in wheel.name and "none-any" not in wheel.name  # it holds a compiled binary
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        assert f"vibrodrive/data/{FMU_NAME}" in names
        assert "vibrodrive/data/modelica/VibroDrive/package.mo" in names
        with z.open(f"vibrodrive/data/{FMU_NAME}") as f:
            with zipfile.ZipFile(f) as fmu:
                assert "modelDescription.xml" in fmu.namelist()
                assert any(n.startswith("binaries/linux64/") and n.endswith(".so") for n in fmu.namelist())


def test_installed_wheel_runs_outside_the_checkout(dist, tmp_path):
    wheel, _ = dist
    env_dir = tmp_path / "fresh"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # dependencies only: a plain path entry, so the checkout's editable finder is not loaded
    Path(site, "borrowed_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheel)],
                   check=True, timeout=120)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("VIBRODRIVE_")}
    where = subprocess.run([str(py), "-c", "import vibrodrive, vibrodrive.resources as r; "
                            "print(vibrodrive.__file__); print(r.fmu_path()); print(r.modelica_root())"],
                           cwd=work, env=env, capture_output=True, text=True, check=True).stdout.split()
    assert all(str(env_dir) in w for w in where), where
    proc = subprocess.run([str(env_dir / "bin" / "vibrodrive"), "steady", "--k", "0.25", "--phi", "0", "0", "3.1",
                           "--json"], cwd=work, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["V"] == pytest.approx(0.4491, abs=5e-4)  # the paper's optimum, 0.45
