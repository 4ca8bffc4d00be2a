"""Where the FMU and the Modelica package are, in a checkout and when installed.

A wheel carries both inside the package (``vibrodrive/data/``, written by the
build backend from ``fmu_build/`` and ``modelica/``).  In a source checkout the
FMU that ``make fmu`` just built under ``build/`` wins, so a developer never
runs a stale packaged copy.  Environment variables override both.
"""
from __future__ import annotations

import os
from pathlib import Path

FMU_NAME = "VibroDrive_ThreeModuleSystem.fmu"
DATA = Path(__file__).resolve().parent / "data"


def checkout_root() -> Path | None:
    """The source tree this package runs from, or None for an installed package."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "fmu_build" / "build.py").is_file() and (parent / "pytools").is_dir():
            return parent
    return None


def fmu_path(name: str = FMU_NAME) -> Path:
    """$VIBRODRIVE_FMU, else the checkout's build/NAME, else the packaged copy."""
    env = os.environ.get("VIBRODRIVE_FMU")
    if env and name == FMU_NAME:
        return Path(env)
    root = checkout_root()
    if root is not None:
        return root / "build" / name
    return DATA / name


def modelica_root() -> Path:
    """$VIBRODRIVE_MODELICA_PATH, else the checkout's modelica/, else the packaged copy."""
    env = os.environ.get("VIBRODRIVE_MODELICA_PATH")
    if env:
        return Path(env)
    root = checkout_root()
    return root / "modelica" if root is not None else DATA / "modelica"
