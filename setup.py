"""Build hook: a wheel carries the FMU (compiled from fmu_build/ with the C
compiler of the machine that builds the wheel) and the Modelica package, so an
installed ``vibrodrive`` works outside the checkout.  Everything else about the
package is declared in pyproject.toml."""
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
FMU_NAME = "VibroDrive_ThreeModuleSystem.fmu"


class BuildWithFMU(build_py):
    def run(self):
        super().run()
        if self.editable_mode:  # a checkout uses build/ (make fmu), see vibrodrive.resources
            return
        data = Path(self.build_lib) / "vibrodrive" / "data"
        data.mkdir(parents=True, exist_ok=True)
        # the same build script as `make fmu`, in a subprocess so the hook needs
        # nothing of it but its command line
        subprocess.run([sys.executable, str(HERE / "fmu_build" / "build.py"), "--out", str(data / FMU_NAME)],
                       check=True)
        shutil.copytree(HERE / "modelica" / "VibroDrive", data / "modelica" / "VibroDrive", dirs_exist_ok=True)


class BinaryDistribution(Distribution):
    """The wheel holds a compiled shared library inside the FMU: tag it for the platform."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": BuildWithFMU}, distclass=BinaryDistribution)
