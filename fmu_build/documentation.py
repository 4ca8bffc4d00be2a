"""documentation/index.html inside each FMU: the model, every variable, and a plot.

    python fmu_build/documentation.py FMU [FMU ...]     (build.py calls add_documentation)

The page is written from the FMU's own modelDescription.xml, so it lists exactly
the variables the binary has; the plot comes from simulating that FMU with fmpy
(the centre position X(t) of the uncontrolled gait against the paper's optimal
phase shift), drawn as inline SVG so the build needs nothing beyond fmpy.
"""
from __future__ import annotations

import html
import sys
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

T_END = 30.0   # s, about 300 dimensionless time units: the gaits have separated clearly
# [N] is the last module: the paper's optimal shift of module 3 in a chain of any length
GAITS = {"uncontrolled, every phi0 = 0": {}, "optimal, phi0[N] = 3.1": {"phi0[N]": 3.1}}
COLOURS = ("#1f77b4", "#d62728")

MODEL = """
<p>{n} bodies of mass <i>M</i> on a rough line, neighbours joined by springs of stiffness
<i>c</i>; each body carries an internal mass <i>m</i> driven sinusoidally,
&xi;<sub>i</sub> = <i>b</i> sin(&omega;<i>t</i> + &phi;<sub>i0</sub>). Dry friction is
non-symmetric Coulomb friction, F<sub>+</sub> = (M+m) f<sub>+</sub> g forward and
F<sub>&minus;</sub> = (M+m) f<sub>&minus;</sub> g backward, with genuine stick&ndash;slip: each
module is <b>stuck</b> (v = 0 exactly) while its resultant F<sub>i</sub> stays within
[&minus;F<sub>&minus;</sub>, F<sub>+</sub>], and slides <b>forward</b> or <b>backward</b> otherwise.
This is the system of H.-B. Fang and J. Xu, <i>Multibody System Dynamics</i> 27 (2012) 455&ndash;485.</p>
<p>Inputs for coupling: <code>F_ext[i]</code> adds an external force to body i (it enters the stick
test); <code>delta_omega[i]</code> runs module i's drive at &omega; + &Delta;&omega;<sub>i</sub>, the drive
phase being a state, so a controller changes the gait by advancing one module's phase.</p>
<p>Numerics: Co-Simulation integrates with Dormand&ndash;Prince 5(4) on its own step grid and locates
every stick/slip switch by root finding on the dense output, so the communication step does not
change the trajectory. Model Exchange exposes the switching indicators as event indicators and
needs an adaptive or implicit solver (CVode): the springs are undamped, so explicit Euler diverges.</p>
"""


def _rows(md) -> str:
    out = []
    for v in md.modelVariables:
        unit = getattr(v, "unit", None) or (v.declaredType.unit if getattr(v, "declaredType", None) else "") or ""
        dims = f"[{', '.join(str(d.start) for d in v.dimensions)}]" if getattr(v, "dimensions", None) else ""
        cells = [v.name + dims, v.causality, v.variability, v.type, unit,
                 "" if v.start is None else str(v.start), v.description or ""]
        out.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    return "\n".join(out)


def variables_table(md) -> str:
    """The page's table of every variable of the modelDescription."""
    return ("<table><tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th>"
            f"<th>start</th>\n<th>description</th></tr>\n{_rows(md)}\n</table>")


def _plot(curves: dict, width=640, height=320, pad=48) -> str:
    """Inline SVG of X(t) for each curve: {label: (t, X)}."""
    t_max = max(float(t[-1]) for t, _ in curves.values())
    x_min = min(float(x.min()) for _, x in curves.values())
    x_max = max(float(x.max()) for _, x in curves.values()) or 1.0
    sx = lambda t: pad + (width - 2 * pad) * t / t_max                      # noqa: E731
    sy = lambda x: height - pad - (height - 2 * pad) * (x - x_min) / (x_max - x_min or 1)  # noqa: E731
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'font-family="sans-serif" font-size="12">',
             f'<rect x="{pad}" y="{pad}" width="{width - 2 * pad}" height="{height - 2 * pad}" '
             'fill="none" stroke="#444"/>']
    for frac in np.linspace(0, 1, 5):
        t, x = frac * t_max, x_min + frac * (x_max - x_min)
        parts.append(f'<text x="{sx(t):.1f}" y="{height - pad + 16}" text-anchor="middle">{t:g}</text>')
        parts.append(f'<text x="{pad - 6}" y="{sy(x) + 4:.1f}" text-anchor="end">{x:.2g}</text>')
    parts.append(f'<text x="{width / 2}" y="{height - 8}" text-anchor="middle">t (s)</text>')
    parts.append(f'<text x="14" y="{height / 2}" transform="rotate(-90 14 {height / 2})" '
                 'text-anchor="middle">X (m)</text>')
    for k, (label, (t, x)) in enumerate(curves.items()):
        step = max(1, len(t) // 600)
        points = " ".join(f"{sx(a):.1f},{sy(b):.1f}" for a, b in zip(t[::step], x[::step]))
        parts.append(f'<polyline fill="none" stroke="{COLOURS[k % 2]}" stroke-width="1.5" points="{points}"/>')
        parts.append(f'<text x="{pad + 8}" y="{pad + 16 + 16 * k}" fill="{COLOURS[k % 2]}">{html.escape(label)}</text>')
    parts.append("</svg>")
    return "\n".join(parts)


def _start_values(md, values: dict) -> dict:
    """Start values by scalar name (phi0[3]) for this FMU: FMI 3 has phi0 as one array,
    whose elements are not variables (a filter by name would drop them silently)."""
    variables = {v.name: v for v in md.modelVariables}
    out = {}
    for name, value in values.items():
        base = name.split("[")[0]
        if name in variables:
            out[name] = value
        elif base in variables and variables[base].dimensions:
            if base not in out:
                out[base] = [float(x) for x in str(variables[base].start).split()]
            out[base][int(name[len(base) + 1:-1]) - 1] = value
        else:
            raise KeyError(f"{name} is not a variable of {md.modelName}")
    return out


def _interfaces(md) -> str:
    return " and ".join(n for n, i in (("Model Exchange", md.modelExchange), ("Co-Simulation", md.coSimulation)) if i)


def page(fmu: Path) -> str:
    md = read_model_description(str(fmu))
    n_modules = next(int(v.start) for v in md.modelVariables if v.name == "N")
    curves = {}
    for label, start in GAITS.items():
        start = {k.replace("[N]", f"[{n_modules}]"): v for k, v in start.items()}
        r = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_values=_start_values(md, start),
                         stop_time=T_END, output_interval=0.01, output=["X"])
        curves[label] = (np.asarray(r["time"]), np.asarray(r["X"]))
    speeds = ", ".join(f"{label}: X({T_END:g} s) = {x[-1]:.3f} m" for label, (_, x) in curves.items())
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(md.modelName)}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:2px 6px;font-size:90%}}th{{background:#eee}}</style></head><body>
<h1>{html.escape(md.modelName)}</h1>
<p>FMI {md.fmiVersion}; {_interfaces(md)}; generated by {html.escape(md.generationTool or '')}.
{html.escape(md.description or '')}</p>
<h2>The model</h2>{MODEL.format(n={3: "Three"}.get(n_modules, str(n_modules)))}
<h2>The two gaits of the paper's Fig. 17</h2>
<p>Centre position X(t) from this FMU with its default parameters (k = 0.25), and with the phase of the last
module shifted by 3.1 rad (for three modules the paper's optimal gait (0, 0, 3.1)). {html.escape(speeds)}.</p>
{_plot(curves)}
<h2>Variables</h2>
{variables_table(md)}
</body></html>
"""


def add_documentation(fmu: Path, make_page=page) -> Path:
    """Write documentation/index.html, make_page(fmu), into the FMU (replacing an earlier one)."""
    text = make_page(fmu)
    partial = fmu.with_suffix(".fmu.doc")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if not item.filename.startswith("documentation/"):
                dst.writestr(item, src.read(item.filename))
        dst.writestr("documentation/index.html", text)
    partial.replace(fmu)
    return fmu


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        print(add_documentation(Path(arg)))
