/* Towed payload: a sledge of mass m_s on a rough floor (Coulomb friction mu_s, stick-slip),
 * tethered by a spring-damper (k_t, d_t) to a point that the master moves (the last
 * module of VibroDrive).  FMI 2.0 Co-Simulation.
 *
 *   tether force on the sledge  T = k_t (x_in - x_s) + d_t (v_in - v_s)
 *   sliding (mode s = +-1):      m_s a_s = T - s mu_s m_s g
 *   stuck (mode 0, v_s = 0):     while |T| <= mu_s m_s g
 *   output F_tether = -T, the reaction on the towing body (its F_ext).
 *
 * Why exact: the inputs are held over a communication step, so in each mode the sledge
 * is a damped linear oscillator about a fixed point; its solution is closed form and the
 * stop events (v_s = 0) are the zeros of a damped cosine, located analytically.  A stuck
 * sledge sees a constant T over the step, so it either stays stuck or breaks free at the
 * step's start.  The tether must be underdamped (d_t < 2 sqrt(k_t m_s)), which is refused
 * otherwise, so that one closed form covers every case.
 */
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#if defined(__GLIBC__) && defined(__x86_64__)
/* exp@GLIBC_2.29 would make the binary need glibc 2.29; the old symbol is the same function */
__asm__(".symver exp,exp@GLIBC_2.2.5");
#endif

#define PAYLOAD_GUID "{5b1d2f3e-7c44-4a8e-9f0b-payload00001}"

enum { VR_M_S = 1, VR_MU_S, VR_K_T, VR_D_T, VR_G, VR_X_IN, VR_V_IN, VR_X_S, VR_V_S, VR_F_TETHER,
       VR_MODE, VR_X_S0, N_VR };

typedef struct {
    double r[N_VR];      /* real variables by value reference (VR_MODE unused here) */
    int mode;            /* -1 backward, 0 stuck, +1 forward */
    double time;
    int initialized;
    char name[128];
    fmi2CallbackFunctions cb;
} Sledge;

static void logf_(Sledge *s, fmi2Status st, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (s->cb.logger) s->cb.logger(s->cb.componentEnvironment, s->name, st, "logAll", "%s", buf);
}

static double tether(const Sledge *s) {
    return s->r[VR_K_T] * (s->r[VR_X_IN] - s->r[VR_X_S]) + s->r[VR_D_T] * (s->r[VR_V_IN] - s->r[VR_V_S]);
}

static double friction_limit(const Sledge *s) { return s->r[VR_MU_S] * s->r[VR_M_S] * s->r[VR_G]; }

/* mode of a sledge at rest under the (constant) tether force */
static int rest_mode(const Sledge *s) {
    double T = tether(s), Fs = friction_limit(s);
    return T > Fs ? 1 : (T < -Fs ? -1 : 0);
}

/* Slide in mode sg for at most h; returns the time used (< h at a stop, where v_s = 0). */
static double slide(Sledge *s, int sg, double h) {
    double m = s->r[VR_M_S], k = s->r[VR_K_T], d = s->r[VR_D_T];
    double x_eq = s->r[VR_X_IN] + (d * s->r[VR_V_IN] - sg * friction_limit(s)) / k;
    double u0 = s->r[VR_X_S] - x_eq, w0 = s->r[VR_V_S];
    double a = d / (2 * m), wd = sqrt(k / m - a * a);
    /* u = e^{-a t} (u0 cos wd t + B sin wd t), B = (w0 + a u0) / wd;
       u' = e^{-a t} (w0 cos wd t + D sin wd t),  D = -(wd u0 + a B)  = R cos(wd t - psi) e^{-at} */
    double B = (w0 + a * u0) / wd, D = -(wd * u0 + a * B);
    double psi = atan2(D, w0);
    /* zeros of cos(wd t - psi): wd t = psi + pi/2 + n pi; the first one after t = 0
       (a zero at t = 0 itself is the rest the sledge is just leaving) */
    double t_stop = (psi + M_PI / 2) / wd;
    double tiny = 1e-12 / wd;
    while (t_stop <= tiny) t_stop += M_PI / wd;
    while (t_stop - M_PI / wd > tiny) t_stop -= M_PI / wd;
    double t = t_stop < h ? t_stop : h;
    double e = exp(-a * t), c = cos(wd * t), sn = sin(wd * t);
    s->r[VR_X_S] = x_eq + e * (u0 * c + B * sn);
    s->r[VR_V_S] = t_stop < h ? 0.0 : e * (w0 * c + D * sn);
    return t;
}

static fmi2Status advance(Sledge *s, double h) {
    int guard = 0;
    while (h > 0) {
        if (++guard > 100000) {
            logf_(s, fmi2Error, "more than 100000 stick/slip switches in one step at t = %g", s->time);
            return fmi2Error;
        }
        if (s->mode == 0) {
            s->mode = rest_mode(s);
            if (s->mode == 0) break;            /* T constant over the step: stuck throughout */
        }
        h -= slide(s, s->mode, h);
        if (h > 0) s->mode = 0;        /* stopped inside the step (v_s = 0): re-test the rest */
    }
    return fmi2OK;
}

static int is_parameter(fmi2ValueReference vr) {
    return vr == VR_M_S || vr == VR_MU_S || vr == VR_K_T || vr == VR_D_T || vr == VR_G || vr == VR_X_S0;
}

/* ---------------------------------------------------------------- FMI 2 API */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, PAYLOAD_GUID) != 0) return NULL;
    Sledge *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    if (cb) s->cb = *cb;
    snprintf(s->name, sizeof s->name, "%s", name ? name : "payload");
    s->r[VR_M_S] = 1.0; s->r[VR_MU_S] = 0.3; s->r[VR_K_T] = 5.0; s->r[VR_D_T] = 0.5; s->r[VR_G] = 10.0;
    return s;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat; return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stop_defined, fmi2Real t_stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)t_stop;
    ((Sledge *)c)->time = t0;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Sledge *s = c;
    double m = s->r[VR_M_S], k = s->r[VR_K_T], d = s->r[VR_D_T];
    if (!(m > 0) || !(k > 0) || !(d >= 0) || !(s->r[VR_MU_S] >= 0) || !(s->r[VR_G] >= 0)) {
        logf_(s, fmi2Error, "need m_s > 0, k_t > 0, d_t >= 0, mu_s >= 0, g >= 0");
        return fmi2Error;
    }
    if (d * d >= 4 * k * m) {
        logf_(s, fmi2Error, "d_t = %g: the tether must be underdamped, d_t < 2 sqrt(k_t m_s) = %g",
              d, 2 * sqrt(k * m));
        return fmi2Error;
    }
    s->r[VR_X_S] = s->r[VR_X_S0];
    s->r[VR_V_S] = 0.0;
    s->mode = 0;
    s->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Sledge *s = c;
    s->initialized = 0; s->mode = 0; s->r[VR_X_S] = s->r[VR_V_S] = 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Sledge *s = c;
    if (n && (!vr || !value)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_F_TETHER) value[i] = -tether(s);       /* direct feedthrough of the inputs */
        else if (vr[i] == VR_MODE) value[i] = s->mode;
        else if (vr[i] >= VR_M_S && vr[i] < N_VR) value[i] = s->r[vr[i]];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Sledge *s = c;
    if (n && (!vr || !value)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_X_IN || vr[i] == VR_V_IN || (is_parameter(vr[i]) && !s->initialized)) {
            if (!isfinite(value[i])) {
                logf_(s, fmi2Error, "non-finite value for value reference %u", vr[i]);
                return fmi2Error;
            }
            s->r[vr[i]] = value[i];
        } else {
            logf_(s, fmi2Error, "value reference %u cannot be set now", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Sledge *s = c;
    (void)no_prior;
    if (!s->initialized || !isfinite(t) || !isfinite(h) || h < 0) return fmi2Error;
    fmi2Status st = advance(s, h);
    s->time = t + h;
    return st;
}

/* ---------------------------------------------------------------- unsupported */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *st) { (void)c; (void)st; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate st) { (void)c; (void)st; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *st) { (void)c; (void)st; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate st, size_t *n) {
    (void)c; (void)st; (void)n; return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate st, fmi2Byte b[], size_t n) {
    (void)c; (void)st; (void)b; (void)n; return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *st) {
    (void)c; (void)st; (void)b; (void)n; return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference a[], size_t na,
                                        const fmi2ValueReference b[], size_t nb, const fmi2Real x[], fmi2Real y[]) {
    (void)c; (void)a; (void)na; (void)b; (void)nb; (void)x; (void)y; return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v; return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v; return fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    Sledge *s = c;
    if (k == fmi2LastSuccessfulTime) { *v = s->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
