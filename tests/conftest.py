"""Shared fixtures: the built FMU and one driver instance for the whole session."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FMU_PATH = ROOT / "build" / "VibroDrive_ThreeModuleSystem.fmu"


@pytest.fixture(scope="session")
def fmu_path():
    if not FMU_PATH.exists():
        pytest.fail(f"{FMU_PATH} is missing: run `make fmu` (make test builds it)")
    return FMU_PATH


@pytest.fixture(scope="session")
def fmu3_path():
    path = FMU_PATH.with_name(FMU_PATH.stem + "-fmi3.fmu")
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make fmu` (make test builds it)")
    return path


@pytest.fixture(scope="session")
def fmu(fmu_path):
    from vibrodrive.fmu import FMUDriver
    with FMUDriver(fmu_path) as driver:
        yield driver


@pytest.fixture(scope="session")
def five_module_fmu(tmp_path_factory):
    """The FMU built for a five-module chain (`build.py --modules 5`)."""
    import subprocess
    import sys
    out = tmp_path_factory.mktemp("five") / "five.fmu"
    subprocess.run([sys.executable, str(ROOT / "fmu_build" / "build.py"), "--modules", "5", "--out", str(out)],
                   check=True, capture_output=True, timeout=300)
    return out
