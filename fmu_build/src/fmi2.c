/* FMI 2.0 API layer (Model Exchange and Co-Simulation): thin and generic.
 *
 * Every function checks its instance and its arguments, then the one table
 * below of which call is allowed in which instance state, and hands over to the
 * model (model.c: equations, mode logic and every variable by value reference),
 * the co-simulation solver (solver.c) or the FMU state (fmustate.c). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmustate.h"
#include "model.h"
#include "solver.h"

typedef enum {
    ST_INSTANTIATED, ST_INITIALIZATION, ST_EVENT, ST_CONTINUOUS, ST_STEP_COMPLETE,
    ST_TERMINATED, ST_ERROR
} State;

static const char *const state_names[] = {
    "Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "StepComplete",
    "Terminated", "Error",
};

typedef struct {
    Core core;
    fmi2Type type;
    State state;
    char *name;
    fmi2CallbackFunctions cb;
    bool logging;
} Instance;

/* ---- which call is allowed in which state ------------------------------- */

#define S(x) (1u << ST_##x)
#define ALL (S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS) | S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR))
#define ME_READ (S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS) | S(TERMINATED) | S(ERROR))
#define CS_READ (S(INITIALIZATION) | S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR))

typedef enum {
    F_SetDebugLogging, F_SetupExperiment, F_EnterInitializationMode, F_ExitInitializationMode,
    F_Terminate, F_Reset, F_GetReal, F_GetInteger, F_GetBoolean, F_GetString, F_SetReal, F_SetInteger,
    F_SetBoolean, F_SetString, F_GetFMUstate, F_SetFMUstate, F_FreeFMUstate, F_SerializedFMUstateSize,
    F_SerializeFMUstate, F_DeSerializeFMUstate, F_GetDirectionalDerivative, F_EnterEventMode,
    F_NewDiscreteStates, F_EnterContinuousTimeMode, F_CompletedIntegratorStep, F_SetTime,
    F_SetContinuousStates, F_GetDerivatives, F_GetEventIndicators, F_GetContinuousStates,
    F_GetNominalsOfContinuousStates, F_SetRealInputDerivatives, F_GetRealOutputDerivatives, F_DoStep,
    F_CancelStep, F_GetStatus, F_GetRealStatus, F_GetIntegerStatus, F_GetBooleanStatus, F_GetStringStatus,
    N_FUNCTIONS
} Function;

/* FMI 2.0 state tables (sections 3.2.3 and 4.2.4); a zero mask: not in this interface. */
static const struct { const char *name; unsigned me, cs; } calls[N_FUNCTIONS] = {
    [F_SetDebugLogging] = {"fmi2SetDebugLogging", ALL, ALL},
    [F_SetupExperiment] = {"fmi2SetupExperiment", S(INSTANTIATED), S(INSTANTIATED)},
    [F_EnterInitializationMode] = {"fmi2EnterInitializationMode", S(INSTANTIATED), S(INSTANTIATED)},
    [F_ExitInitializationMode] = {"fmi2ExitInitializationMode", S(INITIALIZATION), S(INITIALIZATION)},
    [F_Terminate] = {"fmi2Terminate", S(EVENT) | S(CONTINUOUS), S(STEP_COMPLETE)},
    [F_Reset] = {"fmi2Reset", ALL, ALL},
    [F_GetReal] = {"fmi2GetReal", ME_READ, CS_READ},
    [F_GetInteger] = {"fmi2GetInteger", ME_READ, CS_READ},
    [F_GetBoolean] = {"fmi2GetBoolean", ME_READ, CS_READ},
    [F_GetString] = {"fmi2GetString", ME_READ, CS_READ},
    [F_SetReal] = {"fmi2SetReal", S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS),
                   S(INSTANTIATED) | S(INITIALIZATION) | S(STEP_COMPLETE)},
    [F_SetInteger] = {"fmi2SetInteger", S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT),
                      S(INSTANTIATED) | S(INITIALIZATION) | S(STEP_COMPLETE)},
    [F_SetBoolean] = {"fmi2SetBoolean", S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT),
                      S(INSTANTIATED) | S(INITIALIZATION) | S(STEP_COMPLETE)},
    [F_SetString] = {"fmi2SetString", S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT),
                     S(INSTANTIATED) | S(INITIALIZATION) | S(STEP_COMPLETE)},
    [F_GetFMUstate] = {"fmi2GetFMUstate", ALL, ALL},
    [F_SetFMUstate] = {"fmi2SetFMUstate", ALL, ALL},
    [F_FreeFMUstate] = {"fmi2FreeFMUstate", ALL, ALL},
    [F_SerializedFMUstateSize] = {"fmi2SerializedFMUstateSize", ALL, ALL},
    [F_SerializeFMUstate] = {"fmi2SerializeFMUstate", ALL, ALL},
    [F_DeSerializeFMUstate] = {"fmi2DeSerializeFMUstate", ALL, ALL},
    [F_GetDirectionalDerivative] = {"fmi2GetDirectionalDerivative", ME_READ, 0},
    [F_EnterEventMode] = {"fmi2EnterEventMode", S(EVENT) | S(CONTINUOUS), 0},
    [F_NewDiscreteStates] = {"fmi2NewDiscreteStates", S(EVENT), 0},
    [F_EnterContinuousTimeMode] = {"fmi2EnterContinuousTimeMode", S(EVENT), 0},
    [F_CompletedIntegratorStep] = {"fmi2CompletedIntegratorStep", S(CONTINUOUS), 0},
    [F_SetTime] = {"fmi2SetTime", S(EVENT) | S(CONTINUOUS), 0},
    [F_SetContinuousStates] = {"fmi2SetContinuousStates", S(CONTINUOUS), 0},
    [F_GetDerivatives] = {"fmi2GetDerivatives", ME_READ, 0},
    [F_GetEventIndicators] = {"fmi2GetEventIndicators", ME_READ, 0},
    [F_GetContinuousStates] = {"fmi2GetContinuousStates", ME_READ, 0},
    [F_GetNominalsOfContinuousStates] = {"fmi2GetNominalsOfContinuousStates", ME_READ, 0},
    [F_SetRealInputDerivatives] = {"fmi2SetRealInputDerivatives", 0,
                                   S(INSTANTIATED) | S(INITIALIZATION) | S(STEP_COMPLETE)},
    [F_GetRealOutputDerivatives] = {"fmi2GetRealOutputDerivatives", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
    [F_DoStep] = {"fmi2DoStep", 0, S(STEP_COMPLETE)},
    [F_CancelStep] = {"fmi2CancelStep", 0, 0}, /* doStep never runs asynchronously */
    [F_GetStatus] = {"fmi2GetStatus", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
    [F_GetRealStatus] = {"fmi2GetRealStatus", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
    [F_GetIntegerStatus] = {"fmi2GetIntegerStatus", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
    [F_GetBooleanStatus] = {"fmi2GetBooleanStatus", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
    [F_GetStringStatus] = {"fmi2GetStringStatus", 0, S(STEP_COMPLETE) | S(TERMINATED) | S(ERROR)},
};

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

static fmi2Status fail(Instance *inst, const char *fn, const char *fmt, ...) {
    if (inst->cb.logger) {
        char buf[448];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        logmsg(inst, fmi2Error, "logStatusError", "%s: %s", fn, buf);
    }
    return fmi2Error;
}

static bool allowed(Instance *inst, Function f) {
    unsigned mask = inst->type == fmi2ModelExchange ? calls[f].me : calls[f].cs;
    if (mask & (1u << inst->state)) return true;
    if (!mask)
        fail(inst, calls[f].name, "not available in %s", inst->type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation");
    else
        fail(inst, calls[f].name, "not allowed in state %s", state_names[inst->state]);
    return false;
}

/* Every API function starts with this: a live instance and a call its state allows. */
#define ENTER(fn)                                     \
    Instance *inst = (Instance *)c;                   \
    if (!inst) return fmi2Error;                      \
    if (!allowed(inst, fn)) return fmi2Error;         \
    const char *const fname = calls[fn].name;         \
    (void)fname

/* Array arguments: NULL only with a count of 0. */
#define NEED(ptr, n)                                                      \
    do {                                                                  \
        if ((n) > 0 && !(ptr)) return fail(inst, fname, "%s is NULL", #ptr); \
    } while (0)

static void reset_instance(Instance *inst) {
    memset(&inst->core, 0, sizeof inst->core);
    model_default_parameters(&inst->core.model.p);
    inst->state = ST_INSTANTIATED;
}

/* ---- common functions --------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    ENTER(F_SetDebugLogging);
    NEED(categories, n);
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
    ENTER(F_SetupExperiment);
    (void)stopTimeDefined;
    (void)stopTime;
    if (!isfinite(startTime)) return fail(inst, fname, "start time %g is not finite", startTime);
    char msg[256];
    /* Model Exchange: the importer's integrator has the tolerance, not the FMU */
    if (toleranceDefined && inst->type == fmi2CoSimulation && !model_setup_tolerance(&inst->core.model, tolerance, msg, sizeof msg))
        return fail(inst, fname, "%s", msg);
    inst->core.start_time = startTime;
    inst->core.model.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER(F_EnterInitializationMode);
    inst->state = ST_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER(F_ExitInitializationMode);
    Core *core = &inst->core;
    char msg[256];
    if (!model_check_parameters(&core->model.p, msg, sizeof msg)) {
        inst->state = ST_ERROR;
        return fail(inst, fname, "%s", msg);
    }
    for (int i = 0; i < N_STATES; i++)
        if (!isfinite(core->model.y[i])) {
            inst->state = ST_ERROR;
            return fail(inst, fname, "non-finite start value of a state");
        }
    /* ME: the importer integrates the drive phase theta itself */
    core->model.absolute_phase = inst->type == fmi2ModelExchange;
    model_initialize(&core->model, core->start_time);
    if (inst->type == fmi2CoSimulation) {
        solver_start(&core->solver, &core->model, core->start_time);
        inst->state = ST_STEP_COMPLETE;
    } else {
        inst->state = ST_EVENT;
    }
    core->initialized = true;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(F_Terminate);
    inst->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    ENTER(F_Reset);
    reset_instance(inst);
    return fmi2OK;
}

/* ---- variable access: the model holds the variables ---------------------- */

static fmi2Status var_error(Instance *inst, const char *fn, VarStatus st, fmi2ValueReference vr, const char *msg) {
    if (st == VAR_UNKNOWN) return fail(inst, fn, "no variable of this type has value reference %u", vr);
    return fail(inst, fn, "%s", msg);
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER(F_GetReal);
    NEED(vr, nvr);
    NEED(value, nvr);
    Outputs out;
    model_outputs(&inst->core.model, &out);
    for (size_t k = 0; k < nvr; k++) {
        VarStatus st = model_get_real(&inst->core.model, &out, vr[k], &value[k]);
        if (st == VAR_UNKNOWN && solver_get_real(&inst->core.solver, vr[k], &value[k])) st = VAR_OK;
        if (st != VAR_OK) return var_error(inst, fname, st, vr[k], "");
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER(F_GetInteger);
    NEED(vr, nvr);
    NEED(value, nvr);
    for (size_t k = 0; k < nvr; k++) {
        int v;
        VarStatus st = model_get_integer(&inst->core.model, vr[k], &v);
        if (st != VAR_OK) return var_error(inst, fname, st, vr[k], "");
        value[k] = v;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    ENTER(F_SetReal);
    NEED(vr, nvr);
    NEED(value, nvr);
    for (size_t k = 0; k < nvr; k++) {
        char msg[256] = "";
        SetPhase phase = !inst->core.initialized ? SET_BEFORE_INIT
                         : inst->state == ST_CONTINUOUS ? SET_CONTINUOUS : SET_AT_EVENT;
        VarStatus st = model_set_real(&inst->core.model, vr[k], value[k], phase, msg, sizeof msg);
        if (st != VAR_OK) return var_error(inst, fname, st, vr[k], msg);
    }
    return fmi2OK;
}

/* The FMU has no Boolean or String variables at all. */
static fmi2Status no_such_variables(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t nvr) {
    if (nvr == 0) return fmi2OK;
    return fail(inst, fn, "value reference %u is not available", vr[0]);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER(F_SetInteger);
    NEED(vr, nvr);
    NEED(value, nvr);
    for (size_t k = 0; k < nvr; k++) {
        char msg[256] = "";
        VarStatus st = model_set_integer(&inst->core.model, vr[k], value[k],
                                         inst->core.initialized ? SET_AT_EVENT : SET_BEFORE_INIT, msg, sizeof msg);
        if (st != VAR_OK) return var_error(inst, fname, st, vr[k], msg);
    }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER(F_GetBoolean);
    NEED(vr, nvr);
    NEED(value, nvr);
    return no_such_variables(inst, fname, vr, nvr);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER(F_SetBoolean);
    NEED(vr, nvr);
    NEED(value, nvr);
    return no_such_variables(inst, fname, vr, nvr);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER(F_GetString);
    NEED(vr, nvr);
    NEED(value, nvr);
    return no_such_variables(inst, fname, vr, nvr);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER(F_SetString);
    NEED(vr, nvr);
    NEED(value, nvr);
    return no_such_variables(inst, fname, vr, nvr);
}

/* ---- FMU state ------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ENTER(F_GetFMUstate);
    NEED(state, 1);
    if (*state && snapshot_valid((Snapshot *)*state)) { /* reuse the importer's earlier state */
        ((Snapshot *)*state)->core = inst->core;
        return fmi2OK;
    }
    Snapshot *s = snapshot_new(&inst->core);
    if (!s) return fail(inst, fname, "out of memory");
    *state = s;
    return fmi2OK;
}

static fmi2Status set_core(Instance *inst, const char *fn, const Core *core) {
    bool running = !(inst->state == ST_INSTANTIATED || inst->state == ST_INITIALIZATION);
    if (core->initialized != running)
        return fail(inst, fn, "the state was taken %s initialization, the instance is %s it",
                    core->initialized ? "after" : "before", running ? "past" : "before");
    inst->core = *core;
    if (inst->state == ST_ERROR || inst->state == ST_TERMINATED)
        inst->state = inst->type == fmi2CoSimulation ? ST_STEP_COMPLETE : ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    ENTER(F_SetFMUstate);
    if (!snapshot_valid((const Snapshot *)state)) return fail(inst, fname, "not an FMU state of this FMU");
    return set_core(inst, fname, &((const Snapshot *)state)->core);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ENTER(F_FreeFMUstate);
    if (!state || !*state) return fmi2OK;
    if (!snapshot_valid((Snapshot *)*state)) return fail(inst, fname, "not an FMU state of this FMU");
    snapshot_free((Snapshot *)*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    ENTER(F_SerializedFMUstateSize);
    NEED(size, 1);
    if (!snapshot_valid((const Snapshot *)state)) return fail(inst, fname, "not an FMU state of this FMU");
    *size = fmustate_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    ENTER(F_SerializeFMUstate);
    NEED(bytes, 1);
    if (!snapshot_valid((const Snapshot *)state)) return fail(inst, fname, "not an FMU state of this FMU");
    char msg[256];
    if (!fmustate_serialize(&((const Snapshot *)state)->core, (unsigned char *)bytes, size, msg, sizeof msg))
        return fail(inst, fname, "%s", msg);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    ENTER(F_DeSerializeFMUstate);
    NEED(bytes, size);
    NEED(state, 1);
    Core core;
    char msg[256];
    if (!fmustate_deserialize(&core, (const unsigned char *)bytes, size, msg, sizeof msg))
        return fail(inst, fname, "%s", msg);
    if (*state && snapshot_valid((Snapshot *)*state)) {
        ((Snapshot *)*state)->core = core;
        return fmi2OK;
    }
    Snapshot *s = snapshot_new(&core);
    if (!s) return fail(inst, fname, "out of memory");
    *state = s;
    return fmi2OK;
}

/* Exact: of the state derivatives with respect to states and inputs (the
 * model is linear in positions and velocities, sin/cos in the drive phases). */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER(F_GetDirectionalDerivative);
    NEED(vUnknown_ref, nUnknown);
    NEED(dvUnknown, nUnknown);
    NEED(vKnown_ref, nKnown);
    NEED(dvKnown, nKnown);
    double dy[N_STATES] = {0}, dF[N_MODULES] = {0}, dw[N_MODULES] = {0}, ddy[N_STATES];
    for (size_t k = 0; k < nKnown; k++) {
        bool is_w;
        int j = model_state_index(vKnown_ref[k], false), m = model_input_index(vKnown_ref[k], &is_w);
        if (j >= 0) dy[j] += dvKnown[k];
        else if (m >= 0) (is_w ? dw : dF)[m] += dvKnown[k];
        else return fail(inst, fname, "value reference %u is not a state or an input", vKnown_ref[k]);
    }
    model_derivatives_directional(&inst->core.model, dy, dF, dw, ddy);
    for (size_t k = 0; k < nUnknown; k++) {
        int j = model_state_index(vUnknown_ref[k], true);
        if (j < 0) return fail(inst, fname, "value reference %u is not a state derivative", vUnknown_ref[k]);
        dvUnknown[k] = ddy[j];
    }
    return fmi2OK;
}

/* ---- Model Exchange ----------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ENTER(F_EnterEventMode);
    inst->state = ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    ENTER(F_NewDiscreteStates);
    NEED(info, 1);
    Model *model = &inst->core.model;
    bool y_changed, jumped;
    /* a drive frequency changed in Event Mode jumps first (momentum kept) */
    jumped = model_apply_input_jumps(model, model->time, model->y);
    model_set_time_base(model, model->time);
    model_update_modes(model, 0.0, model->y, &y_changed);
    y_changed = y_changed || jumped;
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
    ENTER(F_EnterContinuousTimeMode);
    inst->state = ST_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    ENTER(F_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(enterEventMode, 1);
    NEED(terminateSimulation, 1);
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ENTER(F_SetTime);
    if (!isfinite(time)) return fail(inst, fname, "time %g is not finite", time);
    inst->core.model.time = time;
    return fmi2OK;
}

#define NEED_COUNT(n, expected)                                                                   \
    do {                                                                                          \
        if ((n) != (expected)) return fail(inst, fname, "%s = %zu, the FMU has %d", #n, (size_t)(n), (int)(expected)); \
    } while (0)

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    ENTER(F_SetContinuousStates);
    NEED_COUNT(nx, N_STATES);
    NEED(x, nx);
    for (size_t i = 0; i < nx; i++)
        if (!isfinite(x[i])) return fail(inst, fname, "state %zu is not finite", i);
    memcpy(inst->core.model.y, x, sizeof inst->core.model.y);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    ENTER(F_GetDerivatives);
    NEED_COUNT(nx, N_STATES);
    NEED(derivatives, nx);
    Model *model = &inst->core.model;
    model_set_time_base(model, model->time);
    model_derivatives(model, 0.0, model->y, derivatives);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    ENTER(F_GetEventIndicators);
    NEED_COUNT(nz, N_FMU_EVENT_INDICATORS);
    NEED(z, nz);
    Model *model = &inst->core.model;
    double dz[N_EVENT_INDICATORS];
    model_set_time_base(model, model->time);
    model_event_indicators(model, 0.0, model->y, z);
    model_event_indicator_rates(model, 0.0, model->y, dz);
    for (int i = 0; i < N_MODULES; i++) z[N_EVENT_INDICATORS + i] = dz[2 * i];
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    ENTER(F_GetContinuousStates);
    NEED_COUNT(nx, N_STATES);
    NEED(x, nx);
    memcpy(x, inst->core.model.y, sizeof inst->core.model.y);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    ENTER(F_GetNominalsOfContinuousStates);
    NEED_COUNT(nx, N_STATES);
    NEED(x_nominal, nx);
    for (size_t i = 0; i < nx; i++) x_nominal[i] = 1.0;
    return fmi2OK;
}

/* ---- Co-Simulation ------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    ENTER(F_SetRealInputDerivatives);
    NEED(vr, nvr);
    NEED(order, nvr);
    NEED(value, nvr);
    for (size_t k = 0; k < nvr; k++) {
        char msg[256] = "";
        VarStatus st = model_set_input_derivative(&inst->core.model, vr[k], order[k], value[k], msg, sizeof msg);
        if (st != VAR_OK) return var_error(inst, fname, st, vr[k], msg);
    }
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    ENTER(F_GetRealOutputDerivatives);
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(inst, fname, "not supported by this FMU");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER(F_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    Model *model = &inst->core.model;
    if (!isfinite(currentCommunicationPoint))
        return fail(inst, fname, "communication point %g is not finite", currentCommunicationPoint);
    if (!(communicationStepSize >= 0) || !isfinite(communicationStepSize))
        return fail(inst, fname, "communication step size %g must be finite and >= 0", communicationStepSize);
    if (fabs(currentCommunicationPoint - model->time) > 1e-9 * fmax(1.0, fabs(model->time)))
        return fail(inst, fname, "communication point %.17g is not the FMU's time %.17g", currentCommunicationPoint,
                    model->time);
    char msg[256];
    /* step from the FMU's own time: the tolerance above must not let t_end fall behind it */
    if (!solver_advance(&inst->core.solver, model, model->time + communicationStepSize, msg, sizeof msg)) {
        inst->state = ST_ERROR;
        return fail(inst, fname, "%s", msg);
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    ENTER(F_CancelStep);
    return fmi2Error;
}

static fmi2Status no_status(Instance *inst, const char *fn) {
    logmsg(inst, fmi2Discard, "logStatusDiscard", "%s: doStep never runs asynchronously", fn);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    ENTER(F_GetStatus);
    (void)s;
    NEED(value, 1);
    return no_status(inst, fname);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    ENTER(F_GetRealStatus);
    NEED(value, 1);
    if (s == fmi2LastSuccessfulTime) {
        *value = inst->core.model.time;
        return fmi2OK;
    }
    return no_status(inst, fname);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    ENTER(F_GetIntegerStatus);
    (void)s;
    NEED(value, 1);
    return no_status(inst, fname);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    ENTER(F_GetBooleanStatus);
    (void)s;
    NEED(value, 1);
    return no_status(inst, fname);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    ENTER(F_GetStringStatus);
    (void)s;
    NEED(value, 1);
    return no_status(inst, fname);
}
