/* FMI 2.0 API layer (Model Exchange and Co-Simulation) over model.h and solver.h.
 *
 * Holds the instance, the FMI state machine, value-reference access and the
 * logger; all physics lives in model.c and all integration in solver.c. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"
#include "solver.h"

typedef enum {
    ST_INSTANTIATED, ST_INITIALIZATION, ST_EVENT, ST_CONTINUOUS, ST_STEP_COMPLETE,
    ST_TERMINATED, ST_ERROR
} State;

typedef struct {
    Model model;
    Solver solver;
    fmi2Type type;
    State state;
    char *name;
    fmi2CallbackFunctions cb;
    bool logging;
    double start_time;
    bool tolerance_set; /* the parameter was set explicitly: setupExperiment must not override it */
} Instance;

/* Messages are formatted here and handed over with every '%' doubled, as a
 * format string without arguments.  An importer that formats the message gets
 * the same text as one that reads it verbatim, and none needs a process-global
 * vararg proxy (fmpy's addLoggerProxy keeps one logger per process, which mixes
 * up the messages of two instances and crashes once one of them is freed). */
static void emit(const fmi2CallbackFunctions *cb, fmi2String name, fmi2Status status,
                 const char *category, const char *fmt, va_list ap) {
    char buf[512], esc[1024];
    vsnprintf(buf, sizeof buf, fmt, ap);
    size_t j = 0;
    for (size_t i = 0; buf[i] && j + 2 < sizeof esc; i++) {
        if (buf[i] == '%') esc[j++] = '%';
        esc[j++] = buf[i];
    }
    esc[j] = '\0';
    cb->logger(cb->componentEnvironment, name, status, category, esc);
}

static void logcb(const fmi2CallbackFunctions *cb, fmi2String name, fmi2Status status,
                  const char *category, const char *fmt, ...) {
    if (!cb->logger) return;
    va_list ap;
    va_start(ap, fmt);
    emit(cb, name, status, category, fmt, ap);
    va_end(ap);
}

static void logmsg(Instance *inst, fmi2Status status, const char *category, const char *fmt, ...) {
    if (!inst->cb.logger) return;
    if (status == fmi2OK && !inst->logging) return;
    va_list ap;
    va_start(ap, fmt);
    emit(&inst->cb, inst->name, status, category, fmt, ap);
    va_end(ap);
}

static fmi2Status fail(Instance *inst, const char *fmt, const char *detail) {
    logmsg(inst, fmi2Error, "logStatusError", fmt, detail);
    return fmi2Error;
}

#define INSTANCE(c) Instance *inst = (Instance *)(c); if (!inst) return fmi2Error
/* Model Exchange calls on a Co-Simulation instance would move its clock under the solver. */
#define REQUIRE_ME(fn) REQUIRE(inst->type == fmi2ModelExchange, fn)
#define REQUIRE(cond, fn)                                                                  \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            logmsg(inst, fmi2Error, "logStatusError", "%s called in a state that does not allow it", fn); \
            return fmi2Error;                                                              \
        }                                                                                  \
    } while (0)

static void reset_instance(Instance *inst) {
    memset(&inst->model, 0, sizeof inst->model);
    model_default_parameters(&inst->model.p);
    inst->model.time = 0.0;
    inst->start_time = 0.0;
    inst->tolerance_set = false;
    inst->state = ST_INSTANTIATED;
}

/* ---- common functions --------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    INSTANCE(c);
    (void)n;
    (void)categories;
    inst->logging = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions) return NULL;
    if (!instanceName) instanceName = "";
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        logcb(functions, instanceName, fmi2Error, "logStatusError", "unknown fmuType %d", (int)fmuType);
        return NULL;
    }
    if (fmuGUID && strcmp(fmuGUID, MODEL_GUID) != 0) {
        logcb(functions, instanceName, fmi2Error, "logStatusError", "GUID %s does not match this binary's %s",
              fmuGUID, MODEL_GUID);
        return NULL;
    }
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = malloc(strlen(instanceName) + 1);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, instanceName);
    inst->cb = *functions;
    inst->type = fmuType;
    inst->logging = loggingOn;
    reset_instance(inst);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    INSTANCE(c);
    (void)stopTimeDefined;
    (void)stopTime;
    REQUIRE(inst->state == ST_INSTANTIATED, "fmi2SetupExperiment");
    if (!isfinite(startTime)) return fail(inst, "start time %s is not finite", "");
    if (toleranceDefined && inst->type == fmi2CoSimulation && !inst->tolerance_set) {
        if (!(tolerance > 0 && tolerance < 1)) {
            logmsg(inst, fmi2Error, "logStatusError", "invalid tolerance %g in fmi2SetupExperiment", tolerance);
            return fmi2Error;
        }
        inst->model.p.tolerance = tolerance;
    }
    inst->start_time = startTime;
    inst->model.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE(c);
    REQUIRE(inst->state == ST_INSTANTIATED, "fmi2EnterInitializationMode");
    inst->state = ST_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE(c);
    REQUIRE(inst->state == ST_INITIALIZATION, "fmi2ExitInitializationMode");
    char msg[256];
    if (!model_check_parameters(&inst->model.p, msg, sizeof msg)) {
        inst->state = ST_ERROR;
        return fail(inst, "%s", msg);
    }
    for (int i = 0; i < N_STATES; i++)
        if (!isfinite(inst->model.y[i])) {
            inst->state = ST_ERROR;
            return fail(inst, "%s", "non-finite start value of a state");
        }
    model_initialize(&inst->model, inst->start_time);
    if (inst->type == fmi2CoSimulation) {
        solver_start(&inst->solver, &inst->model, inst->start_time);
        inst->state = ST_STEP_COMPLETE;
    } else {
        inst->state = ST_EVENT;
    }
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE(c);
    inst->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE(c);
    reset_instance(inst);
    return fmi2OK;
}

/* ---- variable access ---------------------------------------------------- */

static bool before_init(const Instance *inst) {
    return inst->state == ST_INSTANTIATED || inst->state == ST_INITIALIZATION;
}

/* Address of a settable Real, or NULL; its name goes to buf (for messages). */
static double *parameter_address(Instance *inst, fmi2ValueReference vr, char *buf, size_t len) {
    Parameters *p = &inst->model.p;
    const char *fixed = NULL;
    double *addr = NULL;
    switch (vr) {
    case VR_M: fixed = "M"; addr = &p->M; break;
    case VR_m: fixed = "m"; addr = &p->m; break;
    case VR_c: fixed = "c"; addr = &p->c; break;
    case VR_b: fixed = "b"; addr = &p->b; break;
    case VR_omega: fixed = "omega"; addr = &p->omega; break;
    case VR_f_plus: fixed = "f_plus"; addr = &p->f_plus; break;
    case VR_f_minus: fixed = "f_minus"; addr = &p->f_minus; break;
    case VR_g: fixed = "g"; addr = &p->g; break;
    case VR_tolerance: fixed = "tolerance"; addr = &p->tolerance; break;
    case VR_v_eps: fixed = "v_eps"; addr = &p->v_eps; break;
    case VR_W_actuator: fixed = "W_actuator"; addr = &inst->model.y[IW]; break;
    default: break;
    }
    if (fixed) {
        snprintf(buf, len, "%s", fixed);
        return addr;
    }
    if (vr > VR_PHI0_BASE && vr <= VR_PHI0_BASE + N_MODULES) {
        snprintf(buf, len, "phi0[%u]", vr - VR_PHI0_BASE);
        return &p->phi0[vr - VR_PHI0_BASE - 1];
    }
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i >= 1 && i <= N_MODULES && (f == MF_x || f == MF_v)) {
        snprintf(buf, len, "module[%u].%s", i, f == MF_x ? "x" : "v");
        return &inst->model.y[f == MF_x ? IX(i - 1) : IV(i - 1)];
    }
    return NULL;
}

static bool get_real(Instance *inst, fmi2ValueReference vr, const Outputs *o, double *value) {
    char name[48];
    double *addr = parameter_address(inst, vr, name, sizeof name);
    if (addr) {
        *value = *addr;
        return true;
    }
    switch (vr) {
    case VR_X: *value = o->X; return true;
    case VR_V: *value = o->V; return true;
    case VR_W_friction: *value = o->W_friction; return true;
    case VR_der_W_actuator: *value = o->dW_actuator; return true;
    default: break;
    }
    if (vr > VR_ETA_BASE && vr < VR_ETA_BASE + N_MODULES) {
        *value = o->eta[vr - VR_ETA_BASE - 1];
        return true;
    }
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i < 1 || i > N_MODULES) return false;
    i--;
    switch (f) {
    case MF_R: *value = o->R[i]; return true;
    case MF_F: *value = o->F[i]; return true;
    case MF_xi: *value = o->xi[i]; return true;
    case MF_time_stuck: *value = o->time_stuck[i]; return true;
    case MF_P_friction: *value = o->P_friction[i]; return true;
    case MF_P_actuator: *value = o->P_actuator[i]; return true;
    case MF_F_spring: *value = o->F_spring[i]; return true;
    case MF_der_x: *value = o->dx[i]; return true;
    case MF_der_v: *value = o->dv[i]; return true;
    default: return false;
    }
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    INSTANCE(c);
    if (nvr > 0 && (!vr || !value)) return fail(inst, "%s", "fmi2GetReal: null array");
    Outputs out;
    model_outputs(&inst->model, &out);
    for (size_t k = 0; k < nvr; k++) {
        if (!get_real(inst, vr[k], &out, &value[k])) {
            logmsg(inst, fmi2Error, "logStatusError", "fmi2GetReal: unknown value reference %u", vr[k]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    INSTANCE(c);
    if (nvr > 0 && (!vr || !value)) return fail(inst, "%s", "fmi2SetReal: null array");
    for (size_t k = 0; k < nvr; k++) {
        char name[48];
        double *addr = parameter_address(inst, vr[k], name, sizeof name);
        if (!addr) {
            logmsg(inst, fmi2Error, "logStatusError", "fmi2SetReal: value reference %u is not settable", vr[k]);
            return fmi2Error;
        }
        if (!before_init(inst)) {
            logmsg(inst, fmi2Error, "logStatusError", "fmi2SetReal: %s can only be set before initialization", name);
            return fmi2Error;
        }
        if (!isfinite(value[k])) {
            logmsg(inst, fmi2Error, "logStatusError", "invalid value %g for %s: must be finite", value[k], name);
            return fmi2Error;
        }
        double old = *addr;
        *addr = value[k];
        char msg[256];
        if (!model_check_parameters(&inst->model.p, msg, sizeof msg)) {
            *addr = old; /* keep the instance usable */
            return fail(inst, "%s", msg);
        }
        if (vr[k] == VR_tolerance) inst->tolerance_set = true;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    INSTANCE(c);
    if (nvr > 0 && (!vr || !value)) return fail(inst, "%s", "fmi2GetInteger: null array");
    for (size_t k = 0; k < nvr; k++) {
        unsigned i = vr[k] / VR_MODULE_STRIDE, f = vr[k] % VR_MODULE_STRIDE;
        if (vr[k] == VR_N) value[k] = N_MODULES;
        else if (i >= 1 && i <= N_MODULES && f == MF_mode) value[k] = inst->model.mode[i - 1];
        else if (i >= 1 && i <= N_MODULES && f == MF_switches) value[k] = inst->model.switches[i - 1];
        else {
            logmsg(inst, fmi2Error, "logStatusError", "fmi2GetInteger: unknown value reference %u", vr[k]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* The FMU has no settable Integers and no Boolean or String variables at all. */
static fmi2Status no_such_variables(fmi2Component c, const char *fn, const fmi2ValueReference vr[], size_t nvr) {
    INSTANCE(c);
    if (nvr == 0) return fmi2OK;
    logmsg(inst, fmi2Error, "logStatusError", "%s: value reference %u is not available", fn, vr ? vr[0] : 0);
    return fmi2Error;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    (void)value;
    return no_such_variables(c, "fmi2SetInteger", vr, nvr);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)value;
    return no_such_variables(c, "fmi2GetBoolean", vr, nvr);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)value;
    return no_such_variables(c, "fmi2SetBoolean", vr, nvr);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    return no_such_variables(c, "fmi2GetString", vr, nvr);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    return no_such_variables(c, "fmi2SetString", vr, nvr);
}

/* ---- optional features this FMU does not offer ------------------------------ */

static fmi2Status unsupported(fmi2Component c, const char *fn) {
    INSTANCE(c);
    logmsg(inst, fmi2Error, "logStatusError", "%s is not supported by this FMU", fn);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

/* ---- Model Exchange ----------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    INSTANCE(c);
    REQUIRE(inst->type == fmi2ModelExchange && (inst->state == ST_EVENT || inst->state == ST_CONTINUOUS),
            "fmi2EnterEventMode");
    inst->state = ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    INSTANCE(c);
    REQUIRE(inst->type == fmi2ModelExchange && inst->state == ST_EVENT, "fmi2NewDiscreteStates");
    if (!info) return fail(inst, "%s", "fmi2NewDiscreteStates: null event info");
    bool y_changed;
    model_set_time_base(&inst->model, inst->model.time);
    model_update_modes(&inst->model, 0.0, inst->model.y, &y_changed);
    /* One pass reaches a fixed point: every module ends inside its new mode's
     * domain (a new slide starts at v = 0, inside v + v_eps > 0). */
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = y_changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    INSTANCE(c);
    REQUIRE(inst->type == fmi2ModelExchange && inst->state == ST_EVENT, "fmi2EnterContinuousTimeMode");
    inst->state = ST_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    REQUIRE_ME("fmi2CompletedIntegratorStep");
    if (!enterEventMode || !terminateSimulation)
        return fail(inst, "%s", "fmi2CompletedIntegratorStep: null argument");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    INSTANCE(c);
    REQUIRE_ME("fmi2SetTime");
    if (!isfinite(time)) return fail(inst, "%s", "fmi2SetTime: time is not finite");
    inst->model.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    INSTANCE(c);
    REQUIRE_ME("fmi2SetContinuousStates");
    if (nx != N_STATES || !x) return fail(inst, "%s", "fmi2SetContinuousStates: wrong number of states");
    for (size_t i = 0; i < nx; i++)
        if (!isfinite(x[i])) return fail(inst, "%s", "fmi2SetContinuousStates: non-finite state");
    memcpy(inst->model.y, x, sizeof inst->model.y);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    INSTANCE(c);
    REQUIRE_ME("fmi2GetDerivatives");
    if (nx != N_STATES || !derivatives) return fail(inst, "%s", "fmi2GetDerivatives: wrong number of states");
    model_set_time_base(&inst->model, inst->model.time);
    model_derivatives(&inst->model, 0.0, inst->model.y, derivatives);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    INSTANCE(c);
    REQUIRE_ME("fmi2GetEventIndicators");
    if (nz != N_FMU_EVENT_INDICATORS || !z) return fail(inst, "%s", "fmi2GetEventIndicators: wrong number");
    double dz[N_EVENT_INDICATORS];
    model_set_time_base(&inst->model, inst->model.time);
    model_event_indicators(&inst->model, 0.0, inst->model.y, z);
    model_event_indicator_rates(&inst->model, 0.0, inst->model.y, dz);
    for (int i = 0; i < N_MODULES; i++) z[N_EVENT_INDICATORS + i] = dz[2 * i];
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    INSTANCE(c);
    REQUIRE_ME("fmi2GetContinuousStates");
    if (nx != N_STATES || !x) return fail(inst, "%s", "fmi2GetContinuousStates: wrong number of states");
    memcpy(x, inst->model.y, sizeof inst->model.y);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    INSTANCE(c);
    REQUIRE_ME("fmi2GetNominalsOfContinuousStates");
    if (nx != N_STATES || !x_nominal) return fail(inst, "%s", "fmi2GetNominalsOfContinuousStates: wrong number");
    for (size_t i = 0; i < nx; i++) x_nominal[i] = 1.0;
    return fmi2OK;
}

/* ---- Co-Simulation ------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives (the FMU has no inputs)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    REQUIRE(inst->type == fmi2CoSimulation && inst->state == ST_STEP_COMPLETE, "fmi2DoStep");
    if (!(communicationStepSize >= 0) || !isfinite(communicationStepSize))
        return fail(inst, "%s", "fmi2DoStep: communication step size must be finite and >= 0");
    if (fabs(currentCommunicationPoint - inst->model.time) > 1e-9 * fmax(1.0, fabs(inst->model.time))) {
        logmsg(inst, fmi2Error, "logStatusError", "fmi2DoStep: communication point %.17g is not the FMU's time %.17g",
               currentCommunicationPoint, inst->model.time);
        return fmi2Error;
    }
    char msg[256];
    /* step from the FMU's own time: the tolerance above must not let t_end fall behind it */
    if (!solver_advance(&inst->solver, &inst->model, inst->model.time + communicationStepSize, msg, sizeof msg)) {
        inst->state = ST_ERROR;
        return fail(inst, "%s", msg);
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

static fmi2Status no_status(fmi2Component c, const char *fn) {
    INSTANCE(c);
    logmsg(inst, fmi2Discard, "logStatusDiscard", "%s: doStep never runs asynchronously", fn);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    INSTANCE(c);
    if (!value) return fail(inst, "%s", "fmi2GetRealStatus: null argument");
    if (s == fmi2LastSuccessfulTime) {
        *value = inst->model.time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}
