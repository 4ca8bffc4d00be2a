/* Fuzz harness of the FMU's C API (FMI 2.0 and 3.0, ME and CS, FMU state).
 *
 * Linked directly with the model sources (both API layers in one program) and
 * built with -fsanitize=address,undefined, so that a memory error or undefined
 * behaviour aborts the batch: fmu_build/fuzz.py runs batches as subprocesses
 * and counts such an abort as a finding.
 *
 * Each sequence instantiates one interface and makes random calls, in legal and
 * illegal order, with random value references and values from a pool of
 * extremes (NaN, +-inf, +-1e308, subnormals, 0, -0, negative step sizes).  A
 * shadow of the FMI state machine, written from the standard and not from the
 * FMU's tables, tells which calls are illegal: it holds the set of states the
 * FMU may be in (after an error the standard allows state Error as well), and
 * a call counts as illegal when it is illegal in each of them.  Checked on
 * every call:
 *   - the status is one of the standard's values;
 *   - a call the shadow knows to be illegal returns Error (or worse);
 *   - every Error comes with a log message of that status during the call.
 *
 * Usage: fuzz_api SEED COUNT [CALLS]  ->  one summary line on stdout, exit 0;
 * a failed check prints "FINDING ..." and aborts. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "interface.h"

/* ---- random numbers (xorshift64*, reproducible from the seed) ------------- */

static uint64_t rng_state;
static uint64_t rnd(void) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ull;
}
static unsigned below(unsigned n) { return (unsigned)(rnd() % n); }
static double uniform(double a, double b) { return a + (b - a) * (double)(rnd() >> 11) / 9007199254740992.0; }

static double extreme(void) {
    static const double pool[] = {0.0, -0.0, 1.0, -1.0, 1e308, -1e308, DBL_MAX, 4.9406564584124654e-324,
                                  -4.9406564584124654e-324, DBL_MIN, 1e-300, 0.5, 2.0, 1e-6, 1e4};
    switch (below(4)) {
    case 0: return NAN;
    case 1: return below(2) ? INFINITY : -INFINITY;
    case 2: return pool[below(sizeof pool / sizeof pool[0])];
    default: return uniform(-20.0, 20.0);
    }
}

/* Value references: every one of the interface, near misses, and random ones. */
static unsigned random_vr(void) {
    switch (below(7)) {
    case 0: return 1 + below(12);                                   /* parameters, sensitivities */
    case 1: return 30 + below(8);                                   /* scalar outputs, W, grazing */
    case 2: return (1 + below(4)) * 1000 + below(N_MODULES + 2);   /* phi0, eta, F_ext, delta_omega, +-1 */
    case 3: return VR_MODULE_STRIDE * below(N_MODULES + 2) + below(17); /* module fields */
    case 4: return below(2) ? 0u : 5000u;                          /* FMI 3: time, indicators */
    case 5: /* sensitivity[k] (FMI 3: the array at the base), +-1 */
        return VR_SENSITIVITY_BASE + below(4 * N_MODULES * N_MODULES + 2);
    default: return (unsigned)rnd();
    }
}

/* Inputs and parameters with values that might make sense. */
static unsigned settable_vr(void) {
    switch (below(3)) {
    case 0: return 1 + below(10);
    case 1: return VR_F_EXT_BASE + 1 + below(N_MODULES);
    default: return VR_DELTA_OMEGA_BASE + 1 + below(N_MODULES);
    }
}

static double step_size(void) {
    static const double legal[] = {0.0, 1e-6, 1e-3, 0.01, 0.1, 0.37, 1.0, 3.0};
    static const double bad[] = {-1.0, -1e-300, -0.0, -INFINITY, INFINITY, 1e308, DBL_MAX};
    if (below(5)) return legal[below(sizeof legal / sizeof legal[0])];
    double h = bad[below(sizeof bad / sizeof bad[0])];
    return below(8) ? h : NAN;
}

/* ---- logging: what the FMU said during the current call ------------------- */

static int log_count, log_worst;
static void note(int status, const char *message) {
    log_count++;
    if (status > log_worst) log_worst = status;
    if (!message) {
        fprintf(stderr, "FINDING: log message is NULL\n");
        abort();
    }
}
static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                    fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    note((int)status, message);
}
static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env; (void)category;
    note((int)status, message);
}

/* ---- the shadow state machine --------------------------------------------- */

typedef enum { S_INST, S_INIT, S_EVENT, S_CONT, S_STEP, S_TERM, S_ERR } Shadow;
static const char *const shadow_names[] = {"Instantiated", "Initialization", "Event", "Continuous", "Step",
                                           "Terminated", "Error"};
#define B(x) (1u << (x))
#define ANY 0x7Fu

typedef struct {
    int fmi;          /* 2 or 3 */
    int cs;           /* co-simulation */
    int event_mode;   /* FMI 3 CS: eventModeUsed */
    unsigned possible; /* the states the FMU may be in (a set: after an error, Error or unchanged) */
    int t_known;       /* t is the FMU's time (CS) */
    double t;
} Sim;

typedef struct {
    long sequences, calls, illegal_checked, errors, legal_errors, nonfinite_ok, steps_ok;
    long by_interface[4];
} Counts;

static Counts counts;
static unsigned long long cur_seed;
static long cur_seq, cur_call;
static const char *cur_name;

static void finding(const char *fmt, ...) {
    va_list ap;
    fprintf(stderr, "FINDING seed=%llu sequence=%ld call=%ld %s: ", cur_seed, cur_seq, cur_call, cur_name);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    abort();
}

/* Before a call: legal (1), illegal (0) or the standard leaves it open (-1). */
static int legality;
static void before(const char *name, const Sim *sim, unsigned legal, unsigned open) {
    cur_name = name;
    cur_call++;
    counts.calls++;
    log_count = 0;
    log_worst = -1;
    if ((sim->possible & legal) == sim->possible) legality = 1;
    else if ((sim->possible & (legal | open)) == 0) legality = 0;
    else legality = -1;
}

/* After it: the checks; returns the status. Error and Fatal are 3 and 4 in both versions. */
static int after(Sim *sim, int status) {
    if (status < 0 || status > 4) finding("status %d is not an FMI status", status);
    if (status >= 3) {
        counts.errors++;
        if (log_count == 0 || log_worst < status) finding("status %d without a log message of that status", status);
    }
    if (legality == 0) {
        counts.illegal_checked++;
        if (status < 3) {
            char names[128] = "";
            for (int k = 0; k <= S_ERR; k++)
                if (sim->possible & B(k)) strcat(strcat(names, " "), shadow_names[k]);
            finding("illegal in state {%s }, but returned %d", names, status);
        }
    } else if (status >= 3) {
        /* after an error the standard lets the FMU be in state Error */
        if (legality == 1) counts.legal_errors++;
        sim->possible |= B(S_ERR);
    }
    return status;
}

/* A non-finite value read with status OK is counted (FUZZ_VERBOSE=1 names it). */
static void nonfinite(unsigned vr, double value) {
    if (isfinite(value)) return;
    counts.nonfinite_ok++;
    if (getenv("FUZZ_VERBOSE"))
        fprintf(stderr, "non-finite %g from value reference %u (seed %llu sequence %ld call %ld)\n", value, vr,
                cur_seed, cur_seq, cur_call);
}

/* ---- FMU state slots, shared by both versions ------------------------------ */

#define SLOTS 3
static void *slots[SLOTS];
static double slot_t[SLOTS];
static int slot_ok[SLOTS];      /* taken after initialization, time known */
static unsigned char *blob;     /* a serialized state */
static size_t blob_len;
static double blob_t;
static int blob_ok;
static unsigned char foreign[256]; /* not an FMU state: the FMU must see that */

/* After a successful set of FMU state k: its time, if known; a terminated or
 * failed instance may have come back to life. */
static void restored(Sim *sim, int k) {
    if (k < SLOTS && slot_ok[k]) sim->t = slot_t[k], sim->t_known = 1;
    else sim->t_known = 0;
    if (sim->possible & (B(S_TERM) | B(S_ERR))) sim->possible |= sim->cs ? B(S_STEP) | B(S_EVENT) : B(S_EVENT) | B(S_CONT);
}

static void *state_arg(int *which) {
    unsigned k = below(SLOTS + 2);
    *which = (int)k;
    if (k < SLOTS) return slots[k];
    return k == SLOTS ? NULL : (void *)foreign;
}

/* Corrupt the serialized state (a bit flip, a truncation, random bytes). */
static unsigned char *mangled(size_t *len) {
    unsigned char *b;
    if (!blob || below(4) == 0) {
        *len = below(600);
        b = malloc(*len + 1);
        for (size_t i = 0; i < *len; i++) b[i] = (unsigned char)rnd();
        return b;
    }
    *len = blob_len;
    b = malloc(blob_len);
    memcpy(b, blob, blob_len);
    switch (below(3)) {
    case 0: *len = below((unsigned)blob_len); break; /* truncated */
    case 1: b[below((unsigned)blob_len)] ^= (unsigned char)(1u << below(8)); break;
    default: /* a whole word of the payload replaced */
        for (int i = 0, at = 84 + (int)below((unsigned)blob_len - 92); i < 8; i++) b[at + i] = (unsigned char)rnd();
    }
    return b;
}

/* ---- FMI 2.0 -------------------------------------------------------------- */

#define ME2 (sim->cs ? 0u : ANY)
#define CS2 (sim->cs ? ANY : 0u)

static void call_fmi2(Sim *sim, fmi2Component c) {
    const unsigned READ = sim->cs ? B(S_INIT) | B(S_STEP) | B(S_TERM) | B(S_ERR)
                                  : B(S_INIT) | B(S_EVENT) | B(S_CONT) | B(S_TERM) | B(S_ERR);
    fmi2ValueReference vr[4];
    fmi2Real r[4];
    fmi2Integer ints[4];
    int st;
    size_t n = below(4);
    for (size_t k = 0; k < 4; k++) vr[k] = below(3) ? random_vr() : settable_vr();
    switch (below(22)) {
    case 0:
        before("fmi2SetupExperiment", sim, B(S_INST), 0);
        st = after(sim, fmi2SetupExperiment(c, below(2), below(2) ? 1e-8 : extreme(), below(3) ? 0.0 : extreme(),
                                            below(2), extreme()));
        (void)st; /* a start time other than 0 makes t unknown */
        sim->t_known = 0;
        break;
    case 1:
        before("fmi2EnterInitializationMode", sim, B(S_INST), 0);
        if (after(sim, fmi2EnterInitializationMode(c)) == fmi2OK) sim->possible = B(S_INIT);
        break;
    case 2:
        before("fmi2ExitInitializationMode", sim, B(S_INIT), 0);
        if (after(sim, fmi2ExitInitializationMode(c)) == fmi2OK) sim->possible = B(sim->cs ? S_STEP : S_EVENT);
        break;
    case 3:
        before("fmi2Terminate", sim, sim->cs ? B(S_STEP) : B(S_EVENT) | B(S_CONT), B(S_ERR));
        if (after(sim, fmi2Terminate(c)) == fmi2OK) sim->possible = B(S_TERM);
        break;
    case 4:
        if (below(4)) { n = 0; goto get_real; } /* resets are rarer than the rest */
        before("fmi2Reset", sim, ANY, 0);
        if (after(sim, fmi2Reset(c)) == fmi2OK) {
            sim->possible = B(S_INST);
            sim->t_known = 1;
            sim->t = 0;
        }
        break;
    case 5:
    get_real:
        before("fmi2GetReal", sim, READ, B(S_INST));
        st = after(sim, fmi2GetReal(c, vr, n, r));
        if (st == fmi2OK)
            for (size_t k = 0; k < n; k++) nonfinite(vr[k], r[k]);
        break;
    case 6:
        before("fmi2GetInteger", sim, READ, B(S_INST));
        after(sim, fmi2GetInteger(c, vr, n, ints));
        break;
    case 7: case 8:
        for (size_t k = 0; k < 4; k++) r[k] = below(2) ? extreme() : uniform(0, 2);
        before("fmi2SetReal", sim, sim->cs ? B(S_INST) | B(S_INIT) | B(S_STEP) : B(S_INST) | B(S_INIT) | B(S_EVENT) | B(S_CONT),
               B(S_ERR));
        after(sim, fmi2SetReal(c, vr, n, r));
        break;
    case 9: {
        ints[0] = (fmi2Integer)rnd();
        if (below(2)) { /* the one settable Integer, sensitivities: mostly legal values */
            vr[0] = VR_sensitivities;
            ints[0] = (fmi2Integer)below(3);
        }
        before("fmi2SetInteger", sim, 0, ANY); /* settable only sometimes: any status, but checked logs */
        after(sim, fmi2SetInteger(c, vr, n, ints));
        break;
    }
    case 10: {
        int k = (int)below(SLOTS);
        before("fmi2GetFMUstate", sim, ANY, 0);
        if (after(sim, fmi2GetFMUstate(c, &slots[k])) == fmi2OK) {
            slot_ok[k] = sim->t_known && !(sim->possible & (B(S_INST) | B(S_INIT)));
            slot_t[k] = sim->t;
        }
        break;
    }
    case 11: {
        int k;
        void *s = state_arg(&k);
        before("fmi2SetFMUstate", sim, 0, ANY);
        if (after(sim, fmi2SetFMUstate(c, s)) == fmi2OK) {
            restored(sim, k);
        }
        break;
    }
    case 12: {
        int k = (int)below(SLOTS);
        before("fmi2FreeFMUstate", sim, ANY, 0);
        after(sim, fmi2FreeFMUstate(c, &slots[k]));
        if (slots[k] == NULL) slot_ok[k] = 0;
        break;
    }
    case 13: {
        int k;
        void *s = state_arg(&k);
        size_t size = 0;
        before("fmi2SerializedFMUstateSize", sim, 0, ANY);
        if (after(sim, fmi2SerializedFMUstateSize(c, s, &size)) != fmi2OK) break;
        size_t len = below(5) ? size : below((unsigned)size + 16);
        unsigned char *b = malloc(len ? len : 1); /* exact size: an overrun is an ASan finding */
        before("fmi2SerializeFMUstate", sim, 0, ANY);
        if (after(sim, fmi2SerializeFMUstate(c, s, (fmi2Byte *)b, len)) == fmi2OK) {
            free(blob);
            blob = b;
            blob_len = len;
            blob_ok = k < SLOTS && slot_ok[k];
            blob_t = k < SLOTS ? slot_t[k] : 0;
        } else {
            free(b);
        }
        break;
    }
    case 14: {
        int k = (int)below(SLOTS);
        size_t len;
        int good = blob && below(2);
        unsigned char *b = good ? NULL : mangled(&len);
        before("fmi2DeSerializeFMUstate", sim, 0, ANY);
        st = after(sim, fmi2DeSerializeFMUstate(c, (const fmi2Byte *)(good ? blob : b), good ? blob_len : len, &slots[k]));
        if (st == fmi2OK) {
            slot_ok[k] = good && blob_ok;
            slot_t[k] = blob_t;
        }
        free(b);
        break;
    }
    case 15: {
        double t0 = below(4) ? sim->t : extreme();
        double h = step_size();
        before("fmi2DoStep", sim, sim->cs ? B(S_STEP) : 0, B(S_ERR));
        st = after(sim, fmi2DoStep(c, t0, h, below(2)));
        if (st == fmi2OK && sim->t_known) {
            if (!(h >= 0) || !isfinite(h) || !isfinite(t0)) finding("step %g from %g accepted", h, t0);
            sim->t += h;
            counts.steps_ok++;
        }
        break;
    }
    case 16: {
        fmi2Integer order[4] = {1, 1, (fmi2Integer)below(4), 1};
        for (size_t k = 0; k < 4; k++) r[k] = extreme();
        before("fmi2SetRealInputDerivatives", sim, sim->cs ? B(S_INST) | B(S_INIT) | B(S_STEP) : 0, sim->cs ? B(S_ERR) : 0);
        after(sim, fmi2SetRealInputDerivatives(c, vr, n, order, r));
        break;
    }
    case 17: {
        fmi2Real x[3 * N_MODULES + 2 + 2], z[3 * N_MODULES + 2];
        size_t nx = below(4) ? N_STATES : below(N_STATES + 3);
        size_t which = below(6);
        for (size_t k = 0; k < N_STATES + 2; k++) x[k] = below(6) ? uniform(-1, 1) : extreme();
        if (which == 0) {
            before("fmi2SetContinuousStates", sim, ME2 & B(S_CONT), ME2 & B(S_EVENT));
            after(sim, fmi2SetContinuousStates(c, x, nx));
        } else if (which == 1) {
            before("fmi2GetDerivatives", sim, ME2 & (B(S_EVENT) | B(S_CONT)), ME2 & (B(S_INIT) | B(S_TERM) | B(S_ERR)));
            after(sim, fmi2GetDerivatives(c, x, nx));
        } else if (which == 2) {
            size_t nz = below(4) ? N_FMU_EVENT_INDICATORS : below(N_FMU_EVENT_INDICATORS + 1);
            before("fmi2GetEventIndicators", sim, ME2 & (B(S_EVENT) | B(S_CONT)), ME2 & (B(S_INIT) | B(S_TERM) | B(S_ERR)));
            after(sim, fmi2GetEventIndicators(c, z, nz));
        } else if (which == 3) {
            before("fmi2GetContinuousStates", sim, ME2 & (B(S_EVENT) | B(S_CONT)), ME2 & (B(S_INIT) | B(S_TERM) | B(S_ERR)));
            after(sim, fmi2GetContinuousStates(c, x, nx));
        } else if (which == 4) {
            before("fmi2SetTime", sim, ME2 & (B(S_EVENT) | B(S_CONT)), 0);
            after(sim, fmi2SetTime(c, below(3) ? uniform(0, 5) : extreme()));
        } else {
            fmi2ValueReference known[2] = {vr[0], vr[1]}, unknown[2] = {vr[2], vr[3]};
            before("fmi2GetDirectionalDerivative", sim, 0, ME2 & ANY);
            after(sim, fmi2GetDirectionalDerivative(c, unknown, below(3), known, below(3), r, x));
        }
        break;
    }
    case 18: {
        fmi2EventInfo info;
        before("fmi2NewDiscreteStates", sim, ME2 & B(S_EVENT), 0);
        after(sim, fmi2NewDiscreteStates(c, &info));
        break;
    }
    case 19:
        before("fmi2EnterContinuousTimeMode", sim, ME2 & B(S_EVENT), 0);
        if (after(sim, fmi2EnterContinuousTimeMode(c)) == fmi2OK) sim->possible = B(S_CONT);
        break;
    case 20:
        before("fmi2EnterEventMode", sim, ME2 & (B(S_EVENT) | B(S_CONT)), 0);
        if (after(sim, fmi2EnterEventMode(c)) == fmi2OK) sim->possible = B(S_EVENT);
        break;
    default: {
        fmi2Boolean enter, term;
        fmi2Status status;
        fmi2Real value;
        if (below(2)) {
            before("fmi2CompletedIntegratorStep", sim, ME2 & B(S_CONT), 0);
            after(sim, fmi2CompletedIntegratorStep(c, below(2), &enter, &term));
        } else if (below(2)) {
            before("fmi2GetStatus", sim, 0, CS2 & ANY);
            after(sim, fmi2GetStatus(c, fmi2DoStepStatus, &status));
        } else {
            before("fmi2GetRealStatus", sim, 0, CS2 & ANY);
            after(sim, fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &value));
        }
    }
    }
}

static const fmi2CallbackFunctions callbacks2 = {logger2, calloc, free, NULL, NULL};

static void sequence_fmi2(int cs, int ncalls) {
    Sim sim = {2, cs, 0, B(S_INST), 1, 0.0};
    cur_name = "fmi2Instantiate";
    fmi2Component c = fmi2Instantiate(below(8) ? "fuzz" : NULL, cs ? fmi2CoSimulation : fmi2ModelExchange,
                                      below(10) ? MODEL_GUID : "{wrong}", NULL, &callbacks2, 0, below(2));
    if (!c) return; /* a wrong GUID: refused, as it must be */
    for (int k = 0; k < ncalls; k++) {
        /* now and then the legal path, so that the runs get somewhere */
        if (below(3) == 0) {
            if (sim.possible == B(S_INST)) { before("fmi2EnterInitializationMode", &sim, B(S_INST), 0); if (after(&sim, fmi2EnterInitializationMode(c)) == 0) sim.possible = B(S_INIT); continue; }
            if (sim.possible == B(S_INIT)) { before("fmi2ExitInitializationMode", &sim, B(S_INIT), 0); if (after(&sim, fmi2ExitInitializationMode(c)) == 0) sim.possible = B(cs ? S_STEP : S_EVENT); continue; }
            if (cs && sim.possible == B(S_STEP) && sim.t_known) {
                double h = uniform(0, 0.5);
                before("fmi2DoStep", &sim, B(S_STEP), 0);
                if (after(&sim, fmi2DoStep(c, sim.t, h, 0)) == 0) sim.t += h, counts.steps_ok++;
                continue;
            }
        }
        call_fmi2(&sim, c);
    }
    for (int k = 0; k < SLOTS; k++) {
        before("fmi2FreeFMUstate", &sim, ANY, 0);
        legality = -1;
        after(&sim, fmi2FreeFMUstate(c, &slots[k]));
        if (slots[k]) free(slots[k]), slots[k] = NULL; /* refused: leak check must stay clean */
        slot_ok[k] = 0;
    }
    fmi2FreeInstance(c);
}

/* ---- FMI 3.0 -------------------------------------------------------------- */

#define ME3 (sim->cs ? 0u : ANY)
#define CS3 (sim->cs ? ANY : 0u)

static void call_fmi3(Sim *sim, fmi3Instance c) {
    const unsigned READ = B(S_INIT) | B(S_EVENT) | B(S_CONT) | B(S_STEP) | B(S_TERM) | B(S_ERR);
    fmi3ValueReference vr[4];
    fmi3Float64 r[16];
    fmi3Int32 ints[16];
    int st;
    size_t n = below(4), nv = below(4) ? n + below(2) * (N_MODULES - 1) : below(16);
    for (size_t k = 0; k < 4; k++) {
        vr[k] = below(3) ? random_vr() : settable_vr();
        if (below(5) == 0) vr[k] = (1 + below(4)) * 1000; /* the arrays */
    }
    switch (below(20)) {
    case 0:
        before("fmi3EnterInitializationMode", sim, B(S_INST), 0);
        if (after(sim, fmi3EnterInitializationMode(c, below(2), below(2) ? 1e-8 : extreme(), 0.0, below(2), extreme())) == fmi3OK) {
            sim->possible = B(S_INIT);
            sim->t = 0;
        }
        break;
    case 1:
        before("fmi3ExitInitializationMode", sim, B(S_INIT), 0);
        if (after(sim, fmi3ExitInitializationMode(c)) == fmi3OK)
            sim->possible = B(sim->cs && !sim->event_mode ? S_STEP : S_EVENT);
        break;
    case 2: {
        unsigned legal = sim->cs ? (sim->event_mode ? B(S_STEP) : 0u) : B(S_EVENT) | B(S_CONT);
        before("fmi3EnterEventMode", sim, legal, 0);
        if (after(sim, fmi3EnterEventMode(c)) == fmi3OK) sim->possible = B(S_EVENT);
        break;
    }
    case 3:
        before("fmi3Terminate", sim, sim->cs ? B(S_STEP) | B(S_EVENT) : B(S_EVENT) | B(S_CONT), B(S_ERR));
        if (after(sim, fmi3Terminate(c)) == fmi3OK) sim->possible = B(S_TERM);
        break;
    case 4:
        if (below(4)) { n = 0; goto get_float; }
        before("fmi3Reset", sim, ANY, 0);
        if (after(sim, fmi3Reset(c)) == fmi3OK) {
            sim->possible = B(S_INST);
            sim->t_known = 1;
            sim->t = 0;
        }
        break;
    case 5:
    get_float:
        before("fmi3GetFloat64", sim, READ, B(S_INST));
        st = after(sim, fmi3GetFloat64(c, vr, n, r, nv));
        if (st == fmi3OK)
            for (size_t k = 0; k < nv; k++) nonfinite(k < n ? vr[k] : 0, r[k]);
        break;
    case 6:
        before("fmi3GetInt32", sim, READ, B(S_INST));
        after(sim, fmi3GetInt32(c, vr, n, ints, nv));
        break;
    case 7: case 8:
        for (size_t k = 0; k < 16; k++) r[k] = below(2) ? extreme() : uniform(0, 2);
        before("fmi3SetFloat64", sim, B(S_INST) | B(S_INIT) | B(S_EVENT) | B(S_CONT) | B(S_STEP), B(S_ERR));
        after(sim, fmi3SetFloat64(c, vr, n, r, nv));
        break;
    case 9: {
        int k = (int)below(SLOTS);
        before("fmi3GetFMUState", sim, ANY, 0);
        if (after(sim, fmi3GetFMUState(c, &slots[k])) == fmi3OK) {
            slot_ok[k] = sim->t_known && !(sim->possible & (B(S_INST) | B(S_INIT)));
            slot_t[k] = sim->t;
        }
        break;
    }
    case 10: {
        int k;
        void *s = state_arg(&k);
        before("fmi3SetFMUState", sim, 0, ANY);
        if (after(sim, fmi3SetFMUState(c, s)) == fmi3OK) {
            restored(sim, k);
        }
        break;
    }
    case 11: {
        int k = (int)below(SLOTS);
        before("fmi3FreeFMUState", sim, ANY, 0);
        after(sim, fmi3FreeFMUState(c, &slots[k]));
        if (slots[k] == NULL) slot_ok[k] = 0;
        break;
    }
    case 12: {
        int k;
        void *s = state_arg(&k);
        size_t size = 0;
        before("fmi3SerializedFMUStateSize", sim, 0, ANY);
        if (after(sim, fmi3SerializedFMUStateSize(c, s, &size)) != fmi3OK) break;
        size_t len = below(5) ? size : below((unsigned)size + 16);
        unsigned char *b = malloc(len ? len : 1);
        before("fmi3SerializeFMUState", sim, 0, ANY);
        if (after(sim, fmi3SerializeFMUState(c, s, b, len)) == fmi3OK) {
            free(blob);
            blob = b;
            blob_len = len;
            blob_ok = k < SLOTS && slot_ok[k];
            blob_t = k < SLOTS ? slot_t[k] : 0;
        } else {
            free(b);
        }
        break;
    }
    case 13: {
        int k = (int)below(SLOTS);
        size_t len;
        int good = blob && below(2);
        unsigned char *b = good ? NULL : mangled(&len);
        before("fmi3DeserializeFMUState", sim, 0, ANY);
        st = after(sim, fmi3DeserializeFMUState(c, good ? blob : b, good ? blob_len : len, &slots[k]));
        if (st == fmi3OK) {
            slot_ok[k] = good && blob_ok;
            slot_t[k] = blob_t;
        }
        free(b);
        break;
    }
    case 14: {
        double t0 = below(4) ? sim->t : extreme();
        double h = step_size();
        fmi3Boolean handling, term, early;
        fmi3Float64 last;
        before("fmi3DoStep", sim, sim->cs ? B(S_STEP) : 0, B(S_ERR));
        st = after(sim, fmi3DoStep(c, t0, h, below(2), &handling, &term, &early, &last));
        if (st == fmi3OK && sim->t_known) {
            if (!(h >= 0) || !isfinite(h) || !isfinite(t0)) finding("step %g from %g accepted", h, t0);
            if (!(last >= sim->t && last <= sim->t + h)) finding("lastSuccessfulTime %g outside [%g, %g]", last, sim->t, sim->t + h);
            sim->t = last;
            counts.steps_ok++;
        }
        break;
    }
    case 15: {
        fmi3Boolean a, b2, c2, d;
        fmi3Float64 next;
        before("fmi3UpdateDiscreteStates", sim, B(S_EVENT), 0);
        after(sim, fmi3UpdateDiscreteStates(c, &a, &b2, &c2, &d, &a, &next));
        break;
    }
    case 16:
        if (sim->cs) {
            before("fmi3EnterStepMode", sim, B(S_EVENT), 0);
            if (after(sim, fmi3EnterStepMode(c)) == fmi3OK) sim->possible = B(S_STEP);
        } else {
            before("fmi3EnterContinuousTimeMode", sim, B(S_EVENT), 0);
            if (after(sim, fmi3EnterContinuousTimeMode(c)) == fmi3OK) sim->possible = B(S_CONT);
        }
        break;
    case 17: {
        fmi3Float64 x[3 * N_MODULES + 4], z[3 * N_MODULES + 2];
        size_t nx = below(4) ? N_STATES : below(N_STATES + 3);
        size_t which = below(6);
        for (size_t k = 0; k < N_STATES + 2; k++) x[k] = below(6) ? uniform(-1, 1) : extreme();
        if (which == 0) {
            before("fmi3SetContinuousStates", sim, ME3 & B(S_CONT), 0);
            after(sim, fmi3SetContinuousStates(c, x, nx));
        } else if (which == 1) {
            before("fmi3GetContinuousStateDerivatives", sim, ME3 & (B(S_EVENT) | B(S_CONT)), ME3 & (B(S_INIT) | B(S_TERM) | B(S_ERR)));
            after(sim, fmi3GetContinuousStateDerivatives(c, x, nx));
        } else if (which == 2) {
            size_t nz = below(4) ? N_FMU_EVENT_INDICATORS : below(N_FMU_EVENT_INDICATORS + 1);
            before("fmi3GetEventIndicators", sim, ME3 & (B(S_EVENT) | B(S_CONT)), ME3 & (B(S_INIT) | B(S_TERM) | B(S_ERR)));
            after(sim, fmi3GetEventIndicators(c, z, nz));
        } else if (which == 3) {
            before("fmi3SetTime", sim, ME3 & (B(S_EVENT) | B(S_CONT)), 0);
            after(sim, fmi3SetTime(c, below(3) ? uniform(0, 5) : extreme()));
        } else if (which == 4) {
            fmi3Boolean enter, term;
            before("fmi3CompletedIntegratorStep", sim, ME3 & B(S_CONT), 0);
            after(sim, fmi3CompletedIntegratorStep(c, below(2), &enter, &term));
        } else {
            fmi3ValueReference known[2] = {vr[0], vr[1]}, unknown[2] = {vr[2], vr[3]};
            before("fmi3GetDirectionalDerivative", sim, 0, ME3 & ANY);
            after(sim, fmi3GetDirectionalDerivative(c, unknown, below(3), known, below(3), r, below(4), x, below(4)));
        }
        break;
    }
    case 18: {
        fmi3Boolean bools[4] = {0};
        before("fmi3GetBoolean", sim, 0, ANY);
        after(sim, fmi3GetBoolean(c, vr, n, bools, n));
        break;
    }
    default: {
        size_t count;
        before("fmi3GetNumberOfContinuousStates", sim, ME3 & ANY, CS3 & ANY);
        st = after(sim, fmi3GetNumberOfContinuousStates(c, &count));
        if (st == fmi3OK && !sim->cs && count != N_STATES) finding("%zu continuous states", count);
    }
    }
}

static void sequence_fmi3(int cs, int ncalls) {
    Sim sim = {3, cs, 0, B(S_INST), 1, 0.0};
    const char *token = below(10) ? MODEL_GUID : "{wrong}";
    fmi3Instance c;
    cur_name = cs ? "fmi3InstantiateCoSimulation" : "fmi3InstantiateModelExchange";
    if (cs) {
        sim.event_mode = (int)below(2);
        c = fmi3InstantiateCoSimulation("fuzz", token, NULL, 0, below(2), sim.event_mode, below(2), NULL, 0, NULL,
                                        logger3, NULL);
    } else {
        c = fmi3InstantiateModelExchange(below(8) ? "fuzz" : NULL, token, NULL, 0, below(2), NULL, logger3);
    }
    if (!c) return;
    for (int k = 0; k < ncalls; k++) {
        if (below(3) == 0) {
            if (sim.possible == B(S_INST)) {
                before("fmi3EnterInitializationMode", &sim, B(S_INST), 0);
                if (after(&sim, fmi3EnterInitializationMode(c, 0, 0, 0.0, 0, 0)) == 0) sim.possible = B(S_INIT);
                continue;
            }
            if (sim.possible == B(S_INIT)) {
                before("fmi3ExitInitializationMode", &sim, B(S_INIT), 0);
                if (after(&sim, fmi3ExitInitializationMode(c)) == 0) sim.possible = B(cs && !sim.event_mode ? S_STEP : S_EVENT);
                continue;
            }
            if (cs && sim.possible == B(S_STEP) && sim.t_known) {
                double h = uniform(0, 0.5);
                fmi3Boolean handling, term, early;
                fmi3Float64 last;
                before("fmi3DoStep", &sim, B(S_STEP), 0);
                if (after(&sim, fmi3DoStep(c, sim.t, h, 0, &handling, &term, &early, &last)) == 0) {
                    if (!(last >= sim.t && last <= sim.t + h)) finding("lastSuccessfulTime %g outside [%g, %g]", last, sim.t, sim.t + h);
                    sim.t = last, counts.steps_ok++;
                    if (early && sim.event_mode && below(2)) {
                        before("fmi3EnterEventMode", &sim, B(S_STEP), 0);
                        if (after(&sim, fmi3EnterEventMode(c)) == 0) sim.possible = B(S_EVENT);
                    }
                }
                continue;
            }
            if (cs && sim.possible == B(S_EVENT)) {
                before("fmi3EnterStepMode", &sim, B(S_EVENT), 0);
                if (after(&sim, fmi3EnterStepMode(c)) == 0) sim.possible = B(S_STEP);
                continue;
            }
        }
        call_fmi3(&sim, c);
    }
    for (int k = 0; k < SLOTS; k++) {
        before("fmi3FreeFMUState", &sim, ANY, 0);
        legality = -1;
        after(&sim, fmi3FreeFMUState(c, &slots[k]));
        if (slots[k]) free(slots[k]), slots[k] = NULL;
        slot_ok[k] = 0;
    }
    fmi3FreeInstance(c);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s SEED COUNT [CALLS]\n", argv[0]);
        return 2;
    }
    unsigned long long seed = strtoull(argv[1], NULL, 10);
    long count = atol(argv[2]);
    int ncalls = argc > 3 ? atoi(argv[3]) : 60;
    for (long s = 0; s < count; s++) {
        cur_seed = seed;
        cur_seq = s;
        cur_call = 0;
        rng_state = (seed * 1000003ull + (unsigned long long)s) * 0x9E3779B97F4A7C15ull + 1;
        int which = (int)below(4);
        counts.by_interface[which]++;
        switch (which) {
        case 0: sequence_fmi2(0, ncalls); break;
        case 1: sequence_fmi2(1, ncalls); break;
        case 2: sequence_fmi3(0, ncalls); break;
        default: sequence_fmi3(1, ncalls); break;
        }
        counts.sequences++;
    }
    free(blob);
    printf("sequences %ld calls %ld illegal_checked %ld errors %ld legal_errors %ld nonfinite_ok %ld "
           "steps_ok %ld fmi2_me %ld fmi2_cs %ld fmi3_me %ld fmi3_cs %ld\n",
           counts.sequences, counts.calls, counts.illegal_checked, counts.errors, counts.legal_errors,
           counts.nonfinite_ok, counts.steps_ok, counts.by_interface[0], counts.by_interface[1], counts.by_interface[2],
           counts.by_interface[3]);
    return 0;
}
