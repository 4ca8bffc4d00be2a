"""The FMU's interface: every variable with its value reference, and the
modelDescription.xml written from that list.

Names, units, descriptions and start values are those of the flattened Modelica
model (modelica/VibroDrive); tests/test_interface.py checks them against rumoca's
flattening, and tests/test_fmu.py reads every variable through the binary.

This table is the one description of the layout: `c_header()` writes the C
header src/interface.h (value references, start values, state order, indicator
counts) from it, and build.py regenerates that header into every FMU's sources/.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

SRC = Path(__file__).resolve().parent / "src"
MODEL_NAME = "VibroDrive.ThreeModuleSystem"
MODEL_IDENTIFIER = "VibroDrive_ThreeModuleSystem"
SOURCE_FILES = ["model.c", "solver.c", "fmustate.c", "fmi2.c"]
HEADER_FILES = ["config.h", "interface.h", "model.h", "solver.h", "fmustate.h"]  # shared by FMI 2 and 3

# value-reference layout (written into src/interface.h by c_header())
VR_PHI0_BASE, VR_ETA_BASE, VR_MODULE_STRIDE = 1000, 2000, 10000
VR_F_EXT_BASE, VR_DELTA_OMEGA_BASE = 3000, 4000  # inputs F_ext[i], delta_omega[i]
# sensitivity[k], k = 1..(2N)^2: above every module field of the longest chain (99 modules)
VR_SENSITIVITY_BASE = 1_000_000
MODULE_FIELDS = {"x": 1, "v": 2, "mode": 3, "R": 4, "F": 5, "xi": 6, "time_stuck": 7,
                 "switches": 8, "P_friction": 9, "P_actuator": 10, "F_spring": 11,
                 "der(x)": 12, "der(v)": 13, "theta": 14, "der(theta)": 15}

# The continuous-state vector, block by block: (C index macro, variable name,
# one per module?).  A per-module block's macro takes the module index 0..N-1.
STATE_BLOCKS = [("IX", "module[{i}].x", True), ("IV", "module[{i}].v", True), ("IW", "W_actuator", False),
                ("ITH", "module[{i}].theta", True), ("IWE", "W_external", False)]
# Switching indicators per module used by the model and the co-simulation
# solver; Model Exchange exposes one more per module (the rate of the first).
MODEL_INDICATORS_PER_MODULE = 2
FMU_INDICATORS_PER_MODULE = 3

UNITS = {  # unit name -> SI base-unit exponents for <UnitDefinitions>
    "1": dict(), "kg": dict(kg=1), "m": dict(m=1), "s": dict(s=1), "m/s": dict(m=1, s=-1),
    "m/s2": dict(m=1, s=-2), "N": dict(kg=1, m=1, s=-2), "N/m": dict(kg=1, s=-2),
    "J": dict(kg=1, m=2, s=-2), "W": dict(kg=1, m=2, s=-3), "rad": dict(rad=1),
    "rad/s": dict(rad=1, s=-1), "1/s": dict(s=-1),
}


@dataclass
class Variable:
    name: str
    vr: int
    description: str
    type: str = "Real"            # Real or Integer
    causality: str = "local"
    variability: str = "continuous"
    initial: str | None = None
    start: float | int | None = None
    unit: str | None = None
    derivative_of: str | None = None  # name of the state this is the derivative of
    solver_only: bool = False         # of the co-simulation solver, not of the Modelica model


def read_config(name: str) -> str:
    text = (SRC / "config.h").read_text()
    match = re.search(rf'#define {name}\s+(.+)', text)
    if not match:
        raise RuntimeError(f"{name} not found in {SRC / 'config.h'}")
    return match.group(1).strip().strip('"')


def variables(n_modules: int) -> list[Variable]:
    """All variables of an n-module chain, in value-reference order."""
    def param(name, vr, start, unit, description):
        return Variable(name, vr, description, causality="parameter", variability="fixed",
                        initial="exact", start=start, unit=unit)

    def out(name, vr, description, unit=None, type="Real", variability="continuous"):
        return Variable(name, vr, description, type=type, causality="output",
                        variability=variability, initial="calculated", unit=unit)

    vs = [
        param("M", 1, 1.0, "kg", "mass of each module's body"),
        param("m", 2, 0.3, "kg", "internal mass of each module"),
        param("c", 3, 130.0, "N/m", "spring stiffness between neighbouring bodies"),
        param("b", 4, 1.0, "m", "amplitude of internal-mass motion"),
        param("omega", 5, 11.0, "rad/s", "excitation angular frequency"),
        param("f_plus", 6, 0.1, "1", "forward friction coefficient"),
        param("f_minus", 7, 0.4, "1", "backward friction coefficient"),
        param("g", 8, 10.0, "m/s2", "gravitational acceleration (10 reproduces the paper's eps = 0.0213)"),
        param("tolerance", 9, 1e-8, "1",
              "relative tolerance of the FMU's co-simulation solver; not used by Modelica tools"),
        param("v_eps", 10, 1e-10, "m/s", "velocity margin of the rest-arrival event indicators; unused in Modelica"),
        Variable("N", 11, "number of modules in the chain", type="Integer", causality="local",
                 variability="constant", initial="exact", start=n_modules),
        Variable("sensitivities", 12, "1: the co-simulation solver also computes sensitivity[] and "
                 "grazing_switches (0: off, the default); set to 1 at a communication point, it restarts "
                 "sensitivity[] there (not used by Model Exchange or Modelica tools)",
                 type="Integer", causality="parameter", variability="tunable", initial="exact", start=0,
                 solver_only=True),
    ]
    vs += [param(f"phi0[{i}]", VR_PHI0_BASE + i, 0.0, "rad", "initial phase of each internal mass")
           for i in range(1, n_modules + 1)]
    vs += [
        out("X", 30, "position of the centre of mass of the bodies", "m"),
        out("V", 31, "velocity of the centre of mass of the bodies", "m/s"),
        out("W_friction", 32, "cumulative friction dissipation", "J"),
        Variable("W_actuator", 33, "cumulative actuator work",
                 causality="output", initial="exact", start=0.0, unit="J"),
        Variable("der(W_actuator)", 34, "power of the drives on the internal masses", unit="W",
                 derivative_of="W_actuator"),
        Variable("W_external", 35, "cumulative work of the external forces F_ext",
                 causality="output", initial="exact", start=0.0, unit="J"),
        Variable("der(W_external)", 36, "power of the external forces F_ext", unit="W",
                 derivative_of="W_external"),
    ]
    vs += [Variable("grazing_switches", 37, "co-simulation with sensitivities = 1: switches since initialization "
                    "at which the saltation matrix is unbounded (grazing: zero deceleration or indicator rate)",
                    type="Integer", causality="output", variability="discrete", initial="calculated",
                    solver_only=True)]
    vs += [Variable(f"F_ext[{i}]", VR_F_EXT_BASE + i, "external force on each body (a load, a tether, a slope)",
                    causality="input", start=0.0, unit="N") for i in range(1, n_modules + 1)]
    vs += [Variable(f"delta_omega[{i}]", VR_DELTA_OMEGA_BASE + i,
                    "offset of each module's drive frequency: module i is driven at omega + delta_omega[i]",
                    causality="input", start=0.0, unit="rad/s") for i in range(1, n_modules + 1)]
    vs += [out(f"eta[{j}]", VR_ETA_BASE + j, "spring elongation, eta[j] = module[j+1].x - module[j].x", "m")
           for j in range(1, n_modules)]
    for i in range(1, n_modules + 1):
        p = f"module[{i}]."
        def vr(field):
            return VR_MODULE_STRIDE * i + MODULE_FIELDS[field]
        vs += [
            Variable(p + "x", vr("x"), "absolute position of the body", causality="output",
                     initial="exact", start=0.0, unit="m"),
            Variable(p + "v", vr("v"), "velocity of the body", causality="output",
                     initial="exact", start=0.0, unit="m/s"),
            out(p + "mode", vr("mode"), "friction mode: -1 sliding backward, 0 stuck, +1 sliding forward",
                type="Integer", variability="discrete"),
            out(p + "R", vr("R"), "friction force on the body", "N"),
            out(p + "F", vr("F"), "resultant of all forces on the module except friction", "N"),
            out(p + "xi", vr("xi"), "position of the internal mass relative to the body", "m"),
            out(p + "time_stuck", vr("time_stuck"), "cumulative time the module has been stuck", "s"),
            out(p + "switches", vr("switches"), "number of mode changes so far", type="Integer",
                variability="discrete"),
            out(p + "P_friction", vr("P_friction"), "power dissipated by friction, R*v", "W"),
            out(p + "P_actuator", vr("P_actuator"),
                "power the drive delivers to the internal mass relative to the body", "W"),
            out(p + "F_spring", vr("F_spring"), "resultant of the spring forces of the neighbouring bodies on this body", "N"),
            Variable(f"der({p}x)", vr("der(x)"), "derivative of the body position", unit="m/s",
                     derivative_of=p + "x"),
            Variable(f"der({p}v)", vr("der(v)"), "acceleration of the body", unit="m/s2",
                     derivative_of=p + "v"),
            Variable(p + "theta", vr("theta"), "phase of the drive, xi = b*sin(theta)", initial="calculated",
                     unit="rad"),
            Variable(f"der({p}theta)", vr("der(theta)"), "drive frequency, omega + delta_omega", unit="rad/s",
                     derivative_of=p + "theta"),
        ]
    n2 = 2 * n_modules
    # d x/d x and d v/d v are pure numbers, d x/d v is in s and d v/d x in 1/s
    units = {(False, False): "1", (False, True): "s", (True, False): "1/s", (True, True): "1"}
    vs += [Variable(f"sensitivity[{k}]", VR_SENSITIVITY_BASE + k,
                    "co-simulation with sensitivities = 1: d y(t) / d y(t_start) of y = (module[i].x, "
                    "module[i].v), row-major, t_start the end of initialization or the communication point "
                    "where sensitivities was last set to 1 (0 otherwise)", causality="output", initial="calculated",
                    unit=units[((k - 1) // n2 >= n_modules, (k - 1) % n2 >= n_modules)], solver_only=True)
           for k in range(1, n2 * n2 + 1)]
    return vs


def state_names(n_modules: int) -> list[str]:
    """States in the order of the FMU's continuous-state vector (STATE_BLOCKS)."""
    names = []
    for _, pattern, per_module in STATE_BLOCKS:
        names += [pattern.format(i=i) for i in range(1, n_modules + 1)] if per_module else [pattern]
    return names


def _c_name(name: str) -> str:
    return re.sub(r"\W", "_", name.replace("[1]", "").replace("(", "_").replace(")", "")).strip("_")


def c_header() -> str:
    """src/interface.h: the layout of variables() for C, for any N_MODULES."""
    vs = variables(1)
    out = ["/* GENERATED by fmu_build/model_description.py (c_header) from its variable",
           " * table, which also writes the modelDescription: do not edit by hand.",
           " * tests/test_fmu_interface.py checks that this file is up to date. */",
           "#ifndef VIBRODRIVE_INTERFACE_H", "#define VIBRODRIVE_INTERFACE_H", "",
           '#include "config.h"', "", "/* value references of the scalar variables */"]
    for v in vs:
        if "[" not in v.name:
            out.append(f"#define VR_{_c_name(v.name)} {v.vr}")
    out += ["", "/* indexed variables: phi0[i] = VR_PHI0_BASE + i, eta[j] = VR_ETA_BASE + j,",
            " * module[i].field = VR_MODULE_STRIDE * i + MF_field (i, j from 1) */",
            f"#define VR_PHI0_BASE {VR_PHI0_BASE}", f"#define VR_ETA_BASE {VR_ETA_BASE}",
            f"#define VR_MODULE_STRIDE {VR_MODULE_STRIDE}",
            f"#define VR_F_EXT_BASE {VR_F_EXT_BASE}", f"#define VR_DELTA_OMEGA_BASE {VR_DELTA_OMEGA_BASE}",
            f"#define VR_SENSITIVITY_BASE {VR_SENSITIVITY_BASE} /* sensitivity[k] = base + k */"]
    out += [f"#define MF_{_c_name(f)} {k}" for f, k in MODULE_FIELDS.items()]
    out += ["", "/* start values of the parameters */"]
    out += [f"#define START_{_c_name(v.name)} {_fmt(v.start)}" for v in vs
            if v.causality == "parameter" and v.start is not None]
    out += ["", "/* continuous-state vector, in this order */"]
    per, scalar = 0, 0
    for macro, _, per_module in STATE_BLOCKS:
        if per_module:
            out.append(f"#define {macro}(i) ({per} * N_MODULES + {scalar} + (i))")
            per += 1
        else:
            out.append(f"#define {macro} ({per} * N_MODULES + {scalar})")
            scalar += 1
    out.append(f"#define N_STATES ({per} * N_MODULES + {scalar})")
    out += ["", f"#define N_EVENT_INDICATORS ({MODEL_INDICATORS_PER_MODULE} * N_MODULES)",
            f"#define N_FMU_EVENT_INDICATORS ({FMU_INDICATORS_PER_MODULE} * N_MODULES)", "", "#endif", ""]
    return "\n".join(out)


def _attrs(**kw) -> str:
    return " ".join(f"{k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None)


def _fmt(v) -> str:
    return repr(float(v)) if isinstance(v, float) else str(v)


GUID_PLACEHOLDER = "{GUID}"
# stepSize: a communication step for masters that need one (any step gives the
# same trajectory: the solver keeps its own grid and locates every switch)
DEFAULT_EXPERIMENT = '<DefaultExperiment startTime="0.0" stopTime="200.0" tolerance="1e-08" stepSize="0.01"/>'


def guid_for(text: str) -> str:
    """A GUID that changes whenever the interface does: derived from the
    modelDescription itself (written with the placeholder in its place)."""
    import uuid
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "vibrodrive:" + text)) + "}"


def model_description(n_modules: int) -> str:
    """modelDescription.xml of an n-module chain, with its GUID filled in."""
    text = _model_description(n_modules, GUID_PLACEHOLDER)
    return text.replace(f'guid="{GUID_PLACEHOLDER}"', f'guid="{guid_for(text)}"', 1)


def read_guid(text: str) -> str:
    match = re.search(r'guid="([^"]+)"', text)
    if not match:
        raise RuntimeError("modelDescription without a guid")
    return match.group(1)


def _model_description(n_modules: int, guid: str) -> str:
    vs = variables(n_modules)
    index = {v.name: k + 1 for k, v in enumerate(vs)}  # 1-based ScalarVariable index
    sources = "".join(f'      <File name="{f}"/>\n' for f in SOURCE_FILES)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<fmiModelDescription " + _attrs(
            fmiVersion="2.0", modelName=MODEL_NAME, guid=guid,
            description=f"Fang and Xu (2012) vibration-driven chain of {n_modules} modules with "
                        "non-symmetric Coulomb friction and exact stick-slip",
            generationTool="VibroDrive fmu_build", variableNamingConvention="structured",
            numberOfEventIndicators=FMU_INDICATORS_PER_MODULE * n_modules) + ">",
        f'  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" canNotUseMemoryManagementFunctions="true"'
        ' canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true">',
        f"    <SourceFiles>\n{sources}    </SourceFiles>",
        "  </ModelExchange>",
        f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true"'
        ' canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true">',
        f"    <SourceFiles>\n{sources}    </SourceFiles>",
        "  </CoSimulation>",
        "  <UnitDefinitions>",
    ]
    for unit, base in UNITS.items():
        lines.append(f'    <Unit name="{unit}"><BaseUnit {_attrs(**base)}/></Unit>' if base
                     else f'    <Unit name="{unit}"/>')
    lines += ["  </UnitDefinitions>",
              f"  {DEFAULT_EXPERIMENT}",
              "  <ModelVariables>"]
    for k, v in enumerate(vs, start=1):
        lines.append(f"    <!-- {k} -->")
        lines.append("    <ScalarVariable " + _attrs(
            name=v.name, valueReference=v.vr, description=v.description, causality=v.causality,
            variability=v.variability, initial=v.initial) + ">")
        inner = _attrs(unit=v.unit if v.type == "Real" else None,
                       start=_fmt(v.start) if v.start is not None else None,
                       derivative=index[v.derivative_of] if v.derivative_of else None)
        lines.append(f"      <{v.type} {inner}/>" if inner else f"      <{v.type}/>")
        lines.append("    </ScalarVariable>")
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    outputs = [v for v in vs if v.causality == "output"]
    lines += [f'      <Unknown index="{index[v.name]}"/>' for v in outputs]
    lines += ["    </Outputs>", "    <Derivatives>"]
    derivatives = {v.derivative_of: v for v in vs if v.derivative_of}
    lines += [f'      <Unknown index="{index[derivatives[s].name]}"/>' for s in state_names(n_modules)]
    lines += ["    </Derivatives>", "    <InitialUnknowns>"]
    initial = [v for v in vs if (v.causality == "output" and v.initial == "calculated") or v.derivative_of
               or (v.name in state_names(n_modules) and v.initial == "calculated")]
    lines += [f'      <Unknown index="{index[v.name]}"/>' for v in sorted(initial, key=lambda v: index[v.name])]
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


# ---- FMI 3.0 --------------------------------------------------------------

SOURCE_FILES_FMI3 = ["model.c", "solver.c", "fmustate.c", "fmi3.c"]
VR_TIME = 0  # FMI 3 only: the independent variable
VR_EVENT_INDICATORS = 5000  # FMI 3 only: the Model Exchange indicators as one array variable
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32"}


def _fmi3_variables(n_modules: int) -> list[tuple[Variable, list]]:
    """variables() with the top-level indexed ones (phi0, eta, F_ext, delta_omega)
    folded into FMI 3 arrays: (variable, start values or [] for a scalar)."""
    out, arrays = [], {}
    for v in variables(n_modules):
        m = re.fullmatch(r"(\w+)\[(\d+)\]", v.name)
        if not m:
            out.append((v, []))
            continue
        base = m.group(1)
        if base not in arrays:
            first = int(m.group(2))
            array = Variable(base, v.vr - first, v.description, v.type, v.causality, v.variability,
                             v.initial, None, v.unit)
            arrays[base] = (array, [])
            out.append(arrays[base])
        arrays[base][1].append(v.start)
        if v.unit != arrays[base][0].unit:
            arrays[base][0].unit = None   # an array has one unit: none where its elements differ (sensitivity)
    return out


def model_description3(n_modules: int) -> str:
    """FMI 3.0 modelDescription.xml of an n-module chain, with its instantiation token."""
    text = _model_description3(n_modules, GUID_PLACEHOLDER)
    return text.replace(f'instantiationToken="{GUID_PLACEHOLDER}"', f'instantiationToken="{guid_for(text)}"', 1)


def read_token(text: str) -> str:
    match = re.search(r'instantiationToken="([^"]+)"', text)
    if not match:
        raise RuntimeError("FMI 3 modelDescription without an instantiationToken")
    return match.group(1)


def build_description3() -> str:
    files = "".join(f'      <SourceFile name="{f}"/>\n' for f in SOURCE_FILES_FMI3)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{MODEL_IDENTIFIER}">\n'
            f'    <SourceFileSet language="C99">\n{files}    </SourceFileSet>\n'
            "  </BuildConfiguration>\n</fmiBuildDescription>\n")


def _model_description3(n_modules: int, token: str) -> str:
    vs = _fmi3_variables(n_modules)
    vr_of = {v.name: v.vr for v, _ in vs}
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<fmiModelDescription " + _attrs(
            fmiVersion="3.0", modelName=MODEL_NAME, instantiationToken=token,
            description=f"Fang and Xu (2012) vibration-driven chain of {n_modules} modules with "
                        "non-symmetric Coulomb friction and exact stick-slip",
            generationTool="VibroDrive fmu_build", variableNamingConvention="structured") + ">",
        "  <ModelExchange " + _attrs(modelIdentifier=MODEL_IDENTIFIER, canGetAndSetFMUState="true",
                                     canSerializeFMUState="true", providesDirectionalDerivatives="true") + "/>",
        "  <CoSimulation " + _attrs(modelIdentifier=MODEL_IDENTIFIER, canHandleVariableCommunicationStepSize="true",
                                    canGetAndSetFMUState="true", canSerializeFMUState="true", hasEventMode="true",
                                    mightReturnEarlyFromDoStep="true") + "/>",
        "  <UnitDefinitions>",
    ]
    for unit, base in UNITS.items():
        lines.append(f'    <Unit name="{unit}"><BaseUnit {_attrs(**base)}/></Unit>' if base
                     else f'    <Unit name="{unit}"/>')
    lines += ["  </UnitDefinitions>", f"  {DEFAULT_EXPERIMENT}", "  <ModelVariables>",
              f'    <Float64 name="time" valueReference="{VR_TIME}" causality="independent" variability="continuous"'
              ' description="simulation time" unit="s"/>']
    for v, starts in vs:
        t = FMI3_TYPES[v.type]
        start = (" ".join(_fmt(s) for s in starts) if starts[0] is not None else None) if starts \
            else (_fmt(v.start) if v.start is not None else None)
        attrs = _attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality,
                       variability=v.variability, initial=v.initial if v.variability != "constant" else None,
                       unit=v.unit if v.type == "Real" else None, start=start,
                       derivative=vr_of[v.derivative_of] if v.derivative_of else None)
        lines.append(f"    <{t} {attrs}><Dimension start=\"{len(starts)}\"/></{t}>" if starts else f"    <{t} {attrs}/>")
    nz = FMU_INDICATORS_PER_MODULE * n_modules
    lines.append(f'    <Float64 name="event_indicators" valueReference="{VR_EVENT_INDICATORS}" '
                 'description="switching indicators of the stick/slip automaton (Model Exchange)" '
                 f'causality="local" variability="continuous"><Dimension start="{nz}"/></Float64>')
    lines += ["  </ModelVariables>", "  <ModelStructure>"]
    lines += [f'    <Output valueReference="{v.vr}"/>' for v, _ in vs if v.causality == "output"]
    derivatives = {v.derivative_of: v for v, _ in vs if v.derivative_of}
    lines += [f'    <ContinuousStateDerivative valueReference="{derivatives[s].vr}"/>' for s in state_names(n_modules)]
    states = set(state_names(n_modules))
    initial = [v for v, _ in vs if (v.causality == "output" and v.initial == "calculated") or v.derivative_of
               or (v.name in states and v.initial == "calculated")]
    lines += [f'    <InitialUnknown valueReference="{v.vr}"/>' for v in sorted(initial, key=lambda v: v.vr)]
    lines += [f'    <EventIndicator valueReference="{VR_EVENT_INDICATORS}"/>']
    lines += ["  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)
