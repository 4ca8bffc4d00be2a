/* FMI 3.0 API layer (Model Exchange and Co-Simulation): thin and generic, the
 * counterpart of fmi2.c over the same model, solver and FMU state.
 *
 * Arrays: phi0, eta, F_ext, delta_omega and event_indicators are FMI 3 array
 * variables; their value reference is the base of the scalar references the
 * model uses (element k is base + k).  Co-Simulation offers event mode and
 * early return: with both, doStep stops at a located stick/slip switch with
 * its exact time as lastSuccessfulTime, and the switch happens in
 * fmi3UpdateDiscreteStates. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmustate.h"
#include "model.h"
#include "solver.h"

#define VR_EVENT_INDICATORS 5000 /* FMI 3 only: the Model Exchange indicators as an array */
#define VR_TIME 0                /* FMI 3 only: the independent variable */

typedef enum {
    ST_INSTANTIATED, ST_INITIALIZATION, ST_EVENT, ST_CONTINUOUS, ST_STEP, ST_TERMINATED, ST_ERROR
} State;

static const char *const state_names[] = {
    "Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "StepMode", "Terminated", "Error",
};

typedef enum { ME, CS } Kind;

typedef struct {
    Core core;
    Kind kind;
    State state;
    char *name;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    bool logging;
    bool event_mode_used, early_return_allowed;
} Instance;

/* ---- which call is allowed in which state ------------------------------- */

#define S(x) (1u << ST_##x)
#define ALL (S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS) | S(STEP) | S(TERMINATED) | S(ERROR))
#define READ (S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS) | S(STEP) | S(TERMINATED) | S(ERROR))
#define SET (S(INSTANTIATED) | S(INITIALIZATION) | S(EVENT) | S(CONTINUOUS) | S(STEP))

typedef enum {
    F_SetDebugLogging, F_EnterInitializationMode, F_ExitInitializationMode, F_EnterEventMode, F_Terminate,
    F_Reset, F_Get, F_Set, F_GetFMUState, F_SetFMUState, F_FreeFMUState, F_SerializedFMUStateSize,
    F_SerializeFMUState, F_DeserializeFMUState, F_GetDirectionalDerivative, F_GetAdjointDerivative,
    F_UpdateDiscreteStates, F_EvaluateDiscreteStates, F_EnterContinuousTimeMode, F_CompletedIntegratorStep,
    F_SetTime, F_SetContinuousStates, F_GetContinuousStateDerivatives, F_GetEventIndicators,
    F_GetContinuousStates, F_GetNominalsOfContinuousStates, F_GetNumberOfEventIndicators,
    F_GetNumberOfContinuousStates, F_EnterStepMode, F_GetOutputDerivatives, F_DoStep, F_Unsupported,
    N_FUNCTIONS
} Function;

/* FMI 3.0 state machines (sections 3.2 and 4.2); a zero mask: not in this interface. */
static const struct { const char *name; unsigned me, cs; } calls[N_FUNCTIONS] = {
    [F_SetDebugLogging] = {"fmi3SetDebugLogging", ALL, ALL},
    [F_EnterInitializationMode] = {"fmi3EnterInitializationMode", S(INSTANTIATED), S(INSTANTIATED)},
    [F_ExitInitializationMode] = {"fmi3ExitInitializationMode", S(INITIALIZATION), S(INITIALIZATION)},
    [F_EnterEventMode] = {"fmi3EnterEventMode", S(EVENT) | S(CONTINUOUS), S(STEP)},
    [F_Terminate] = {"fmi3Terminate", S(EVENT) | S(CONTINUOUS), S(EVENT) | S(STEP)},
    [F_Reset] = {"fmi3Reset", ALL, ALL},
    [F_Get] = {"fmi3Get", READ, READ},
    [F_Set] = {"fmi3Set", SET, SET},
    [F_GetFMUState] = {"fmi3GetFMUState", ALL, ALL},
    [F_SetFMUState] = {"fmi3SetFMUState", ALL, ALL},
    [F_FreeFMUState] = {"fmi3FreeFMUState", ALL, ALL},
    [F_SerializedFMUStateSize] = {"fmi3SerializedFMUStateSize", ALL, ALL},
    [F_SerializeFMUState] = {"fmi3SerializeFMUState", ALL, ALL},
    [F_DeserializeFMUState] = {"fmi3DeserializeFMUState", ALL, ALL},
    [F_GetDirectionalDerivative] = {"fmi3GetDirectionalDerivative", READ, 0},
    [F_GetAdjointDerivative] = {"fmi3GetAdjointDerivative", 0, 0},
    [F_UpdateDiscreteStates] = {"fmi3UpdateDiscreteStates", S(EVENT), S(EVENT)},
    [F_EvaluateDiscreteStates] = {"fmi3EvaluateDiscreteStates", 0, 0},
    [F_EnterContinuousTimeMode] = {"fmi3EnterContinuousTimeMode", S(EVENT), 0},
    [F_CompletedIntegratorStep] = {"fmi3CompletedIntegratorStep", S(CONTINUOUS), 0},
    [F_SetTime] = {"fmi3SetTime", S(EVENT) | S(CONTINUOUS), 0},
    [F_SetContinuousStates] = {"fmi3SetContinuousStates", S(CONTINUOUS), 0},
    [F_GetContinuousStateDerivatives] = {"fmi3GetContinuousStateDerivatives", READ, 0},
    [F_GetEventIndicators] = {"fmi3GetEventIndicators", READ, 0},
    [F_GetContinuousStates] = {"fmi3GetContinuousStates", READ, 0},
    [F_GetNominalsOfContinuousStates] = {"fmi3GetNominalsOfContinuousStates", READ, 0},
    [F_GetNumberOfEventIndicators] = {"fmi3GetNumberOfEventIndicators", ALL, 0},
    [F_GetNumberOfContinuousStates] = {"fmi3GetNumberOfContinuousStates", ALL, 0},
    [F_EnterStepMode] = {"fmi3EnterStepMode", 0, S(EVENT)},
    [F_GetOutputDerivatives] = {"fmi3GetOutputDerivatives", 0, 0},
    [F_DoStep] = {"fmi3DoStep", 0, S(STEP)},
    [F_Unsupported] = {"this function", 0, 0},
};

static void logmsg(Instance *inst, fmi3Status status, const char *category, const char *fmt, ...) {
    if (!inst->log || (status == fmi3OK && !inst->logging)) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    inst->log(inst->env, status, category, buf);
}

static fmi3Status fail(Instance *inst, const char *fn, const char *fmt, ...) {
    if (inst->log) {
        char buf[448];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        logmsg(inst, fmi3Error, "logStatusError", "%s: %s", fn, buf);
    }
    return fmi3Error;
}

static bool allowed(Instance *inst, Function f) {
    unsigned mask = inst->kind == ME ? calls[f].me : calls[f].cs;
    if (mask & (1u << inst->state)) return true;
    if (!mask) fail(inst, calls[f].name, "not supported in %s", inst->kind == ME ? "Model Exchange" : "Co-Simulation");
    else fail(inst, calls[f].name, "not allowed in state %s", state_names[inst->state]);
    return false;
}

#define ENTER(fn)                                 \
    Instance *inst = (Instance *)instance;        \
    if (!inst) return fmi3Error;                  \
    if (!allowed(inst, fn)) return fmi3Error;     \
    const char *const fname = calls[fn].name;     \
    (void)fname

#define NEED(ptr, n)                                                         \
    do {                                                                     \
        if ((n) > 0 && !(ptr)) return fail(inst, fname, "%s is NULL", #ptr); \
    } while (0)

#define NEED_COUNT(n, expected)                                                                          \
    do {                                                                                                 \
        if ((n) != (size_t)(expected))                                                                   \
            return fail(inst, fname, "%s = %zu, the FMU has %d", #n, (size_t)(n), (int)(expected));      \
    } while (0)

static void reset_instance(Instance *inst) {
    memset(&inst->core, 0, sizeof inst->core);
    model_default_parameters(&inst->core.model.p);
    inst->state = ST_INSTANTIATED;
}

static Instance *instantiate(fmi3String name, fmi3String token, Kind kind, fmi3Boolean loggingOn,
                             fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (!name) name = "";
    if (token && strcmp(token, MODEL_GUID) != 0) {
        if (log) {
            char buf[256];
            snprintf(buf, sizeof buf, "instantiation token %s does not match this binary's %s", token, MODEL_GUID);
            log(env, fmi3Error, "logStatusError", buf);
        }
        return NULL;
    }
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = malloc(strlen(name) + 1);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, name);
    inst->kind = kind;
    inst->env = env;
    inst->log = log;
    inst->logging = loggingOn;
    reset_instance(inst);
    return inst;
}

/* ---- common functions --------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    ENTER(F_SetDebugLogging);
    NEED(categories, nCategories);
    inst->logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath;
    (void)visible;
    return instantiate(instanceName, instantiationToken, ME, loggingOn, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath;
    (void)visible;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate; /* no intermediate updates are offered */
    Instance *inst = instantiate(instanceName, instantiationToken, CS, loggingOn, instanceEnvironment, logMessage);
    if (inst) {
        inst->event_mode_used = eventModeUsed;
        inst->early_return_allowed = earlyReturnAllowed;
    }
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError", "Scheduled Execution is not supported");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    ENTER(F_EnterInitializationMode);
    (void)stopTimeDefined;
    (void)stopTime;
    if (!isfinite(startTime)) return fail(inst, fname, "start time %g is not finite", startTime);
    char msg[256];
    if (toleranceDefined && inst->kind == CS && !model_setup_tolerance(&inst->core.model, tolerance, msg, sizeof msg))
        return fail(inst, fname, "%s", msg);
    inst->core.start_time = startTime;
    inst->core.model.time = startTime;
    inst->state = ST_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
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
    core->model.absolute_phase = inst->kind == ME;
    model_initialize(&core->model, core->start_time);
    if (inst->kind == CS) {
        solver_start(&core->solver, &core->model, core->start_time);
        inst->state = inst->event_mode_used ? ST_EVENT : ST_STEP;
    } else {
        inst->state = ST_EVENT;
    }
    core->initialized = true;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    ENTER(F_EnterEventMode);
    if (inst->kind == CS && !inst->event_mode_used) return fail(inst, fname, "event mode was not requested at instantiation");
    inst->state = ST_EVENT;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    ENTER(F_Terminate);
    inst->state = ST_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    ENTER(F_Reset);
    reset_instance(inst);
    return fmi3OK;
}

/* ---- variable access ------------------------------------------------------ */

/* Elements of an FMI 3 array variable: (base, count); count 0 for a scalar. */
static int array_size(fmi3ValueReference vr) {
    switch (vr) {
    case VR_PHI0_BASE: return N_MODULES;
    case VR_ETA_BASE: return N_MODULES - 1;
    case VR_F_EXT_BASE: return N_MODULES;
    case VR_DELTA_OMEGA_BASE: return N_MODULES;
    case VR_EVENT_INDICATORS: return N_FMU_EVENT_INDICATORS;
    case VR_SENSITIVITY_BASE: return N_SENS * N_SENS;
    default: return 0;
    }
}

static void event_indicators(Model *model, double *z) {
    double dz[N_EVENT_INDICATORS];
    model_set_time_base(model, model->time);
    model_event_indicators(model, 0.0, model->y, z);
    model_event_indicator_rates(model, 0.0, model->y, dz);
    for (int i = 0; i < N_MODULES; i++) z[N_EVENT_INDICATORS + i] = dz[2 * i];
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues) {
    ENTER(F_Get);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    Outputs out;
    model_outputs(&inst->core.model, &out);
    size_t k = 0;
    for (size_t j = 0; j < nValueReferences; j++) {
        fmi3ValueReference vr = valueReferences[j];
        int n = array_size(vr);
        if (k + (n ? (size_t)n : 1) > nValues) return fail(inst, fname, "nValues = %zu is too small", nValues);
        if (vr == VR_TIME) {
            values[k++] = inst->core.model.time;
            continue;
        }
        if (vr == VR_EVENT_INDICATORS) {
            event_indicators(&inst->core.model, &values[k]);
            k += (size_t)n;
            continue;
        }
        for (int e = n ? 1 : 0; e <= n; e++) {
            if (model_get_real(&inst->core.model, &out, vr + (unsigned)e, &values[k]) != VAR_OK
                && !solver_get_real(&inst->core.solver, vr + (unsigned)e, &values[k]))
                return fail(inst, fname, "no Float64 variable has value reference %u", vr);
            k++;
        }
    }
    if (k != nValues) return fail(inst, fname, "nValues = %zu, the variables have %zu values", nValues, k);
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues) {
    ENTER(F_Set);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    SetPhase phase = !inst->core.initialized ? SET_BEFORE_INIT : inst->state == ST_CONTINUOUS ? SET_CONTINUOUS : SET_AT_EVENT;
    size_t k = 0;
    for (size_t j = 0; j < nValueReferences; j++) {
        fmi3ValueReference vr = valueReferences[j];
        int n = array_size(vr);
        if (vr == VR_EVENT_INDICATORS) return fail(inst, fname, "event indicators cannot be set");
        if (k + (n ? (size_t)n : 1) > nValues) return fail(inst, fname, "nValues = %zu is too small", nValues);
        for (int e = n ? 1 : 0; e <= n; e++) {
            char msg[256] = "";
            VarStatus st = model_set_real(&inst->core.model, vr + (unsigned)e, values[k], phase, msg, sizeof msg);
            if (st == VAR_UNKNOWN) return fail(inst, fname, "no Float64 variable has value reference %u", vr);
            if (st != VAR_OK) return fail(inst, fname, "%s", msg);
            k++;
        }
    }
    if (k != nValues) return fail(inst, fname, "nValues = %zu, the variables have %zu values", nValues, k);
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues) {
    ENTER(F_Get);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    NEED_COUNT(nValues, nValueReferences);
    for (size_t k = 0; k < nValueReferences; k++) {
        int v;
        if (model_get_integer(&inst->core.model, valueReferences[k], &v) != VAR_OK)
            return fail(inst, fname, "no Int32 variable has value reference %u", valueReferences[k]);
        values[k] = v;
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues) {
    ENTER(F_Set);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    NEED_COUNT(nValues, nValueReferences);
    for (size_t k = 0; k < nValueReferences; k++) {
        char msg[256] = "";
        VarStatus st = model_set_integer(&inst->core.model, valueReferences[k], values[k],
                                         inst->core.initialized ? SET_AT_EVENT : SET_BEFORE_INIT, msg, sizeof msg);
        if (st == VAR_UNKNOWN) return fail(inst, fname, "no Int32 variable has value reference %u", valueReferences[k]);
        if (st != VAR_OK) return fail(inst, fname, "%s", msg);
    }
    return fmi3OK;
}

/* The FMU has no variables of the other types. */
#define NO_VARIABLES(fn, type, constness, which)                                                            \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                  constness type values[], size_t nValues) {                                                \
        ENTER(which);                                                                                        \
        NEED(valueReferences, nValueReferences);                                                             \
        NEED(values, nValues);                                                                               \
        if (nValueReferences == 0) return fmi3OK;                                                            \
        return fail(inst, #fn, "no variable of this type has value reference %u", valueReferences[0]);      \
    }
#define CONST_ const
#define NOCONST_
NO_VARIABLES(fmi3GetFloat32, fmi3Float32, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetInt8, fmi3Int8, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetInt16, fmi3Int16, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetInt64, fmi3Int64, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetBoolean, fmi3Boolean, NOCONST_, F_Get)
NO_VARIABLES(fmi3GetString, fmi3String, NOCONST_, F_Get)
NO_VARIABLES(fmi3SetFloat32, fmi3Float32, CONST_, F_Set)
NO_VARIABLES(fmi3SetInt8, fmi3Int8, CONST_, F_Set)
NO_VARIABLES(fmi3SetUInt8, fmi3UInt8, CONST_, F_Set)
NO_VARIABLES(fmi3SetInt16, fmi3Int16, CONST_, F_Set)
NO_VARIABLES(fmi3SetUInt16, fmi3UInt16, CONST_, F_Set)
NO_VARIABLES(fmi3SetUInt32, fmi3UInt32, CONST_, F_Set)
NO_VARIABLES(fmi3SetInt64, fmi3Int64, CONST_, F_Set)
NO_VARIABLES(fmi3SetUInt64, fmi3UInt64, CONST_, F_Set)
NO_VARIABLES(fmi3SetBoolean, fmi3Boolean, CONST_, F_Set)
NO_VARIABLES(fmi3SetString, fmi3String, CONST_, F_Set)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    (void)valueSizes;
    ENTER(F_Get);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    if (nValueReferences == 0) return fmi3OK;
    return fail(inst, fname, "no Binary variable has value reference %u", valueReferences[0]);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    (void)valueSizes;
    ENTER(F_Set);
    NEED(valueReferences, nValueReferences);
    NEED(values, nValues);
    if (nValueReferences == 0) return fmi3OK;
    return fail(inst, fname, "no Binary variable has value reference %u", valueReferences[0]);
}

static fmi3Status unsupported(fmi3Instance instance, const char *fn) {
    Instance *inst = (Instance *)instance;
    if (!inst) return fmi3Error;
    return fail(inst, fn, "not supported by this FMU");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
    (void)valueReferences; (void)nValueReferences; (void)values;
    return unsupported(instance, "fmi3GetClock");
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
    (void)valueReferences; (void)nValueReferences; (void)values;
    return unsupported(instance, "fmi3SetClock");
}
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies");
}

/* ---- FMU state ------------------------------------------------------------ */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    ENTER(F_GetFMUState);
    NEED(FMUState, 1);
    if (*FMUState && snapshot_valid((Snapshot *)*FMUState)) {
        ((Snapshot *)*FMUState)->core = inst->core;
        return fmi3OK;
    }
    Snapshot *s = snapshot_new(&inst->core);
    if (!s) return fail(inst, fname, "out of memory");
    *FMUState = s;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    ENTER(F_SetFMUState);
    if (!snapshot_valid((const Snapshot *)FMUState)) return fail(inst, fname, "not an FMU state of this FMU");
    const Core *core = &((const Snapshot *)FMUState)->core;
    bool running = !(inst->state == ST_INSTANTIATED || inst->state == ST_INITIALIZATION);
    if (core->initialized != running)
        return fail(inst, fname, "the state was taken %s initialization, the instance is %s it",
                    core->initialized ? "after" : "before", running ? "past" : "before");
    inst->core = *core;
    if (inst->state == ST_ERROR || inst->state == ST_TERMINATED) inst->state = inst->kind == CS ? ST_STEP : ST_EVENT;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    ENTER(F_FreeFMUState);
    if (!FMUState || !*FMUState) return fmi3OK;
    if (!snapshot_valid((Snapshot *)*FMUState)) return fail(inst, fname, "not an FMU state of this FMU");
    snapshot_free((Snapshot *)*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    ENTER(F_SerializedFMUStateSize);
    NEED(size, 1);
    if (!snapshot_valid((const Snapshot *)FMUState)) return fail(inst, fname, "not an FMU state of this FMU");
    *size = fmustate_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    ENTER(F_SerializeFMUState);
    NEED(serializedState, 1);
    if (!snapshot_valid((const Snapshot *)FMUState)) return fail(inst, fname, "not an FMU state of this FMU");
    char msg[256];
    if (!fmustate_serialize(&((const Snapshot *)FMUState)->core, serializedState, size, msg, sizeof msg))
        return fail(inst, fname, "%s", msg);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    ENTER(F_DeserializeFMUState);
    NEED(serializedState, size);
    NEED(FMUState, 1);
    Core core;
    char msg[256];
    if (!fmustate_deserialize(&core, serializedState, size, msg, sizeof msg)) return fail(inst, fname, "%s", msg);
    if (*FMUState && snapshot_valid((Snapshot *)*FMUState)) {
        ((Snapshot *)*FMUState)->core = core;
        return fmi3OK;
    }
    Snapshot *s = snapshot_new(&core);
    if (!s) return fail(inst, fname, "out of memory");
    *FMUState = s;
    return fmi3OK;
}

/* Exact, Model Exchange: the state derivatives with respect to states and
 * inputs (knowns and unknowns are scalars here). */
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    ENTER(F_GetDirectionalDerivative);
    NEED(unknowns, nUnknowns);
    NEED(knowns, nKnowns);
    NEED(seed, nSeed);
    NEED(sensitivity, nSensitivity);
    NEED_COUNT(nSeed, nKnowns);
    NEED_COUNT(nSensitivity, nUnknowns);
    double dy[N_STATES] = {0}, dF[N_MODULES] = {0}, dw[N_MODULES] = {0}, ddy[N_STATES];
    for (size_t k = 0; k < nKnowns; k++) {
        bool is_w;
        int j = model_state_index(knowns[k], false), m = model_input_index(knowns[k], &is_w);
        if (j >= 0) dy[j] += seed[k];
        else if (m >= 0) (is_w ? dw : dF)[m] += seed[k];
        else return fail(inst, fname, "value reference %u is not a state or an input element", knowns[k]);
    }
    model_derivatives_directional(&inst->core.model, dy, dF, dw, ddy);
    for (size_t k = 0; k < nUnknowns; k++) {
        int j = model_state_index(unknowns[k], true);
        if (j < 0) return fail(inst, fname, "value reference %u is not a state derivative", unknowns[k]);
        sensitivity[k] = ddy[j];
    }
    return fmi3OK;
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative");
}

/* ---- clocks and configuration: not offered -------------------------------- */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { return unsupported(instance, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { return unsupported(instance, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    return unsupported(instance, "fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    return unsupported(instance, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences; (void)nValueReferences; (void)intervals;
    return unsupported(instance, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    return unsupported(instance, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    return unsupported(instance, "fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    return unsupported(instance, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { return unsupported(instance, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference; (void)activationTime;
    return unsupported(instance, "fmi3ActivateModelPartition");
}

/* ---- event mode (both interfaces) ------------------------------------------ */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    ENTER(F_UpdateDiscreteStates);
    Model *model = &inst->core.model;
    bool y_changed = false;
    if (inst->kind == ME) {
        bool jumped = model_apply_input_jumps(model, model->time, model->y);
        model_set_time_base(model, model->time);
        model_update_modes(model, 0.0, model->y, &y_changed);
        y_changed = y_changed || jumped;
    } else {
        /* the switch doStep returned early at (changed inputs jump at the next doStep) */
        char msg[256];
        if (!solver_handle_pending(&inst->core.solver, model, &y_changed, msg, sizeof msg)) {
            inst->state = ST_ERROR;
            return fail(inst, fname, "%s", msg);
        }
    }
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = y_changed ? fmi3True : fmi3False;
    if (nextEventTimeDefined) *nextEventTimeDefined = fmi3False;
    if (nextEventTime) *nextEventTime = 0.0;
    return fmi3OK;
}

/* ---- Model Exchange ----------------------------------------------------- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    ENTER(F_EnterContinuousTimeMode);
    inst->state = ST_CONTINUOUS;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    ENTER(F_CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(enterEventMode, 1);
    NEED(terminateSimulation, 1);
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    ENTER(F_SetTime);
    if (!isfinite(time)) return fail(inst, fname, "time %g is not finite", time);
    inst->core.model.time = time;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    ENTER(F_SetContinuousStates);
    NEED_COUNT(nContinuousStates, N_STATES);
    NEED(continuousStates, nContinuousStates);
    for (size_t i = 0; i < nContinuousStates; i++)
        if (!isfinite(continuousStates[i])) return fail(inst, fname, "state %zu is not finite", i);
    memcpy(inst->core.model.y, continuousStates, sizeof inst->core.model.y);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    ENTER(F_GetContinuousStateDerivatives);
    NEED_COUNT(nContinuousStates, N_STATES);
    NEED(derivatives, nContinuousStates);
    Model *model = &inst->core.model;
    model_set_time_base(model, model->time);
    model_derivatives(model, 0.0, model->y, derivatives);
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    ENTER(F_GetEventIndicators);
    NEED_COUNT(nEventIndicators, N_FMU_EVENT_INDICATORS);
    NEED(eventIndicators, nEventIndicators);
    event_indicators(&inst->core.model, eventIndicators);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    ENTER(F_GetContinuousStates);
    NEED_COUNT(nContinuousStates, N_STATES);
    NEED(continuousStates, nContinuousStates);
    memcpy(continuousStates, inst->core.model.y, sizeof inst->core.model.y);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    ENTER(F_GetNominalsOfContinuousStates);
    NEED_COUNT(nContinuousStates, N_STATES);
    NEED(nominals, nContinuousStates);
    for (size_t i = 0; i < nContinuousStates; i++) nominals[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    ENTER(F_GetNumberOfEventIndicators);
    NEED(nEventIndicators, 1);
    *nEventIndicators = N_FMU_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    ENTER(F_GetNumberOfContinuousStates);
    NEED(nContinuousStates, 1);
    *nContinuousStates = N_STATES;
    return fmi3OK;
}

/* ---- Co-Simulation ------------------------------------------------------ */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    ENTER(F_EnterStepMode);
    inst->state = ST_STEP;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues;
    return unsupported(instance, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    ENTER(F_DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED(eventHandlingNeeded, 1);
    NEED(terminateSimulation, 1);
    NEED(earlyReturn, 1);
    NEED(lastSuccessfulTime, 1);
    Model *model = &inst->core.model;
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    *lastSuccessfulTime = model->time;
    if (!isfinite(currentCommunicationPoint))
        return fail(inst, fname, "communication point %g is not finite", currentCommunicationPoint);
    if (!(communicationStepSize >= 0) || !isfinite(communicationStepSize))
        return fail(inst, fname, "communication step size %g must be finite and >= 0", communicationStepSize);
    if (fabs(currentCommunicationPoint - model->time) > 1e-9 * fmax(1.0, fabs(model->time)))
        return fail(inst, fname, "communication point %.17g is not the FMU's time %.17g", currentCommunicationPoint,
                    model->time);
    char msg[256];
    double t_end = model->time + communicationStepSize;
    bool ok, stopped = false;
    if (inst->event_mode_used && inst->early_return_allowed)
        ok = solver_advance_to_event(&inst->core.solver, model, t_end, &stopped, msg, sizeof msg);
    else
        ok = solver_advance(&inst->core.solver, model, t_end, msg, sizeof msg);
    if (!ok) {
        inst->state = ST_ERROR;
        return fail(inst, fname, "%s", msg);
    }
    *lastSuccessfulTime = model->time;
    if (stopped) {
        *earlyReturn = fmi3True;
        *eventHandlingNeeded = fmi3True;
    }
    return fmi3OK;
}
