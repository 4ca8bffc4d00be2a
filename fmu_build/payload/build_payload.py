"""Build build/TowedPayload.fmu (FMI 2.0 Co-Simulation): the sledge of payload.c.

    python fmu_build/payload/build_payload.py [--out PATH]
"""
from __future__ import annotations

import argparse
import html
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import fmpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from build import pack_fmu  # noqa: E402
from documentation import _plot, add_documentation, variables_table  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
MODEL_IDENTIFIER = "TowedPayload"
GUID = "{5b1d2f3e-7c44-4a8e-9f0b-payload00001}"   # the same string is in payload.c
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror", "-fvisibility=hidden"]

# name, value reference, causality, variability, initial, start, unit, description
VARIABLES = [
    ("m_s", 1, "parameter", "fixed", "exact", 1.0, "kg", "mass of the sledge"),
    ("mu_s", 2, "parameter", "fixed", "exact", 0.3, "1", "Coulomb friction coefficient of the sledge"),
    ("k_t", 3, "parameter", "fixed", "exact", 5.0, "N/m", "tether stiffness"),
    ("d_t", 4, "parameter", "fixed", "exact", 0.5, "N.s/m", "tether damping (underdamped: d_t < 2 sqrt(k_t m_s))"),
    ("g", 5, "parameter", "fixed", "exact", 10.0, "m/s2", "gravitational acceleration"),
    ("x_in", 6, "input", "continuous", None, 0.0, "m", "position of the towing point (the last module)"),
    ("v_in", 7, "input", "continuous", None, 0.0, "m/s", "velocity of the towing point"),
    ("x_s", 8, "output", "continuous", "exact", 0.0, "m", "position of the sledge"),
    ("v_s", 9, "output", "continuous", "exact", 0.0, "m/s", "velocity of the sledge"),
    ("F_tether", 10, "output", "continuous", "calculated", None, "N",
     "tether force on the towing body, -(k_t (x_in - x_s) + d_t (v_in - v_s)): its F_ext"),
    ("mode", 11, "output", "discrete", "calculated", None, "1", "sledge mode: -1 backward, 0 stuck, +1 forward"),
    ("x_s0", 12, "parameter", "fixed", "exact", 0.0, "m", "initial position of the sledge (tether slack at x_in = x_s0)"),
]


def model_description() -> str:
    rows, outputs, initial = [], [], []
    for k, (name, vr, caus, var, init, start, unit, desc) in enumerate(VARIABLES, start=1):
        attrs = f'name="{name}" valueReference="{vr}" causality="{caus}" variability="{var}"'
        if init and caus != "input":
            attrs += f' initial="{init}"'
        real = f'unit="{unit}"' + (f' start="{start!r}"' if start is not None else "")
        rows.append(f'    <ScalarVariable {attrs} description="{html.escape(desc)}">\n      <Real {real}/>\n    </ScalarVariable>')
        if caus == "output":
            outputs.append(f'      <Unknown index="{k}"/>')
            if init == "calculated":
                initial.append(f'      <Unknown index="{k}"/>')
    units = sorted({v[6] for v in VARIABLES})
    unit_defs = "\n".join(f'    <Unit name="{u}"/>' for u in units)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{GUID}"
  description="A sledge with Coulomb friction (stick-slip) towed by a spring-damper tether; exact piecewise solution with located stops"
  generationTool="VibroDrive fmu_build/payload/build_payload.py" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
{unit_defs}
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{chr(10).join(outputs)}
    </Outputs>
    <InitialUnknowns>
{chr(10).join(initial)}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def documentation(fmu: Path) -> str:
    """documentation/index.html: the model, every variable, and the sledge towed at 0.5 m/s."""
    md = fmpy.read_model_description(str(fmu))
    t_end, v = 10.0, 0.5
    signal = np.array([(0.0, 0.0, v), (t_end, v * t_end, v)], dtype=[("time", float), ("x_in", float), ("v_in", float)])
    r = fmpy.simulate_fmu(str(fmu), input=signal, stop_time=t_end, output_interval=0.005, output=["x_s", "mode"])
    t = np.asarray(r["time"])
    stuck = float(np.mean(np.asarray(r["mode"]) == 0))
    curves = {"towing point x_in = 0.5 t": (t, v * t), "sledge x_s": (t, np.asarray(r["x_s"]))}
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:2px 6px;font-size:90%}}th{{background:#eee}}</style></head><body>
<h1>{MODEL_IDENTIFIER}</h1>
<p>FMI {md.fmiVersion}; Co-Simulation. {html.escape(md.description)}.</p>
<h2>The model</h2>
<p>A sledge of mass m_s on a rough floor, Coulomb friction coefficient mu_s (stick&ndash;slip: the
sledge stays at rest while the tether force T stays within &plusmn;mu_s m_s g), tethered by a
spring&ndash;damper to a towing point at x_in moving at v_in (the last module of VibroDrive):
T = k_t (x_in &minus; x_s) + d_t (v_in &minus; v_s), m_s a_s = T &minus; mu_s m_s g sign(v_s).
The output F_tether = &minus;T is the reaction on the towing body, its F_ext.</p>
<p>Numerics: the inputs are held over a communication step, so in each mode the sledge is a damped
linear oscillator: its solution is closed form, and every stop (v_s = 0) is located analytically
as a zero of a damped cosine. The result does not depend on the communication step for held
inputs. The tether must be underdamped, d_t &lt; 2 sqrt(k_t m_s) (refused otherwise).</p>
<h2>Towed at 0.5 m/s from rest</h2>
<p>Default parameters, inputs from fmpy's input table; the sledge is stuck {100 * stuck:.0f}% of the time.</p>
{_plot(curves)}
<h2>Variables</h2>
{variables_table(md)}
</body></html>
"""


def build(out: Path, cc: str = "gcc") -> Path:
    headers = Path(fmpy.__file__).parent / "c-code"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "binaries" / "linux64").mkdir(parents=True)
        (tmp / "sources").mkdir()
        shutil.copy(HERE / "payload.c", tmp / "sources" / "payload.c")
        (tmp / "modelDescription.xml").write_text(model_description())
        subprocess.run([cc, *CFLAGS, f"-I{headers}", "-o", str(tmp / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so"),
                        str(tmp / "sources" / "payload.c"), "-lm"], check=True)
        pack_fmu(tmp, out)
    add_documentation(out, documentation)
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "build" / f"{MODEL_IDENTIFIER}.fmu")
    parser.add_argument("--cc", default="gcc")
    args = parser.parse_args()
    print(build(args.out, args.cc))
    sys.exit(0)
