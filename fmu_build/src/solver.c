/* Dormand-Prince 5(4) with dense output and root-finding event location.
 *
 * Written here rather than taken from a library because the FMU must be
 * self-contained C99 with no dependencies; the coefficients are the published
 * ones of Dormand and Prince (1980) and the continuous extension of Hairer,
 * Norsett and Wanner, "Solving ODEs I", Sect. II.6. */
#include "solver.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#if defined(VIBRODRIVE_GLIBC_COMPAT) && defined(__GLIBC__) && defined(__x86_64__)
/* The default pow@GLIBC_2.29 would make the binary need glibc 2.29 or newer;
 * the older symbol is the same function (only its error reporting for domain
 * errors differs, and err > 0 here), so the FMU loads on glibc 2.17 and up.
 * build.py sets the flag (it links libm, which defines the old version); a
 * rebuild from sources/ on another machine binds that machine's own pow. */
__asm__(".symver pow,pow@GLIBC_2.2.5");
#endif

#define TWO_PI 6.283185307179586476925286766559
#define MAX_EVENTS_AT_INSTANT 1000
/* Events accumulating at distinct times (Zeno, chattering at a friction limit)
 * would pass the per-instant bound and make doStep crawl.  The window is the
 * fastest period of the model (drive or spring, 8 h_max): real stick-slip has a
 * handful of switches per module in it.  Overridable for the guard's test. */
#ifndef MAX_EVENTS_PER_PERIOD
#define MAX_EVENTS_PER_PERIOD 2000
#endif
#define ROOT_MAX_ITER 200
/* A switch grazes when the deceleration of an arriving module, or the rate of
 * the stick indicator of a leaving one, is below this share of the friction
 * scale: its saltation matrix is then unbounded and is not divided through. */
#define GRAZE_TOL 1e-7

static const double
    c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9,
    a21 = 1.0 / 5,
    a31 = 3.0 / 40, a32 = 9.0 / 40,
    a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9,
    a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729,
    a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
    a65 = -5103.0 / 18656,
    a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
    a76 = 11.0 / 84,
    e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
    e6 = 22.0 / 525, e7 = -1.0 / 40,
    d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
    d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
    d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

/* Keep steps below an eighth of the fastest period, so that each quarter
 * step that find_event examines holds at most one extremum of an indicator;
 * the drives run at omega + delta_omega, at both ends of the coming step. */
static double max_step(const Model *model, double t_end) {
    const Parameters *p = &model->p;
    double w = 2.0 * sqrt(p->c / (p->M + p->m));
    if (fabs(p->omega) > w) w = fabs(p->omega);
    for (int i = 0; i < N_MODULES; i++) {
        double w0 = fabs(p->omega + model_delta_omega(model, i, model->time));
        double w1 = fabs(p->omega + model_delta_omega(model, i, t_end));
        if (w0 > w) w = w0;
        if (w1 > w) w = w1;
    }
    return TWO_PI / w / 8.0;
}

/* ---- sensitivities (parameter sensitivities = 1) ------------------------- */

/* S1 = exp(A tau) S0 for the current modes' A (S1 may be S0): the Taylor series
 * of exp(A tau / 2^q) with ||A tau / 2^q|| <= 1/2, in Horner form over A's
 * nonzeros, to a remainder below 1e-17, then squared q times.  Exact to
 * round-off, not to the step tolerance. */
/* C = A B for N_SENS x N_SENS matrices (C may be A or B). */
static void sens_product(const double *A, const double *B, double *C) {
    double T[N_SENS * N_SENS];
    for (int r = 0; r < N_SENS; r++)
        for (int c = 0; c < N_SENS; c++) {
            double sum = 0.0;
            for (int m = 0; m < N_SENS; m++) sum += A[r * N_SENS + m] * B[m * N_SENS + c];
            T[r * N_SENS + c] = sum;
        }
    memcpy(C, T, sizeof T);
}

static void sens_exp(const Model *model, double tau, const double *S0, double *S1) {
    double A[N_SENS * N_SENS], E[N_SENS * N_SENS], T[N_SENS * N_SENS], x = 0.0;
    model_sensitivity_jacobian(model, A);
    for (int c = 0; c < N_SENS; c++) {
        double col = 0.0;
        for (int r = 0; r < N_SENS; r++) col += fabs(A[r * N_SENS + c]);
        if (col > x) x = col;
    }
    x *= fabs(tau);
    if (!(x > 0.0)) {
        memmove(S1, S0, sizeof E);
        return;
    }
    int q = 0;
    while (x > 0.5 && q < 2000) {
        x *= 0.5;
        tau *= 0.5;
        q++;
    }
    int n = 0;
    for (double bound = 1.0; bound > 1e-17 && n < 40;) {
        n++;
        bound *= x / n;
    }
    /* E = I + (A tau / n)(I + (A tau / (n - 1))(...)) */
    for (int k = 0; k < N_SENS * N_SENS; k++) E[k] = k % (N_SENS + 1) == 0 ? 1.0 : 0.0;
    for (int j = n; j >= 1; j--) {
        double f = tau / j;
        for (int r = 0; r < N_SENS; r++) {
            double *tr = T + r * N_SENS;
            for (int c = 0; c < N_SENS; c++) tr[c] = r == c ? 1.0 : 0.0;
            for (int m = 0; m < N_SENS; m++) {
                double a = A[r * N_SENS + m];
                if (a == 0.0) continue;
                a *= f;
                const double *em = E + m * N_SENS;
                for (int c = 0; c < N_SENS; c++) tr[c] += a * em[c];
            }
        }
        memcpy(E, T, sizeof E);
    }
    for (int k = 0; k < q; k++) sens_product(E, E, E);
    sens_product(E, S0, S1);
}

/* S at time t of the current segment (modes unchanged since t_seg). */
static void sens_at(const Solver *s, const Model *model, double t, double *S) {
    sens_exp(model, t - s->t_seg, s->S_seg, S);
}

/* S = I at the end of initialization, except that a module stuck there forgets
 * a perturbation of its v_i at once (it slides a moment and sticks again). */
static void sens_start(Solver *s, const Model *model, double t0) {
    for (int r = 0; r < N_SENS; r++)
        for (int c = 0; c < N_SENS; c++) s->S_seg[r * N_SENS + c] = r == c ? 1.0 : 0.0;
    for (int i = 0; i < N_MODULES; i++)
        if (model->mode[i] == MODE_STUCK) s->S_seg[IV(i) * N_SENS + IV(i)] = 0.0;
    s->t_seg = t0;
    memcpy(s->S_out, s->S_seg, sizeof s->S_out);
}

/* What a switch's saltation needs from before it: modes, derivatives (the
 * accelerations a-), indicator rates and velocities at the event state. */
typedef struct {
    int mode[N_MODULES];
    double f[N_STATES], dz[N_EVENT_INDICATORS];
} SensEvent;

static void sens_before(Solver *s, const Model *model, double tau, const double *y, SensEvent *e) {
    sens_at(s, model, model->t_base + tau, s->S_seg); /* S just before the switch */
    memcpy(e->mode, model->mode, sizeof e->mode);
    model_derivatives(model, tau, y, e->f);
    model_event_indicator_rates(model, tau, y, e->dz);
}

/* The saltation matrices of SPEC section 9, module by module (simultaneous
 * switches of different modules act on different rows): stuck -> sliding I;
 * sliding -> stuck I - e e^T on v_i; a direct reversal I + (a+/a- - 1) e e^T.
 * Each grazing switch is counted; a reversal that grazes is not divided by a-. */
static void sens_switch(Solver *s, Model *model, double tau, const SensEvent *e, const double *y_before) {
    s->t_seg = model->t_base + tau;
    const Parameters *p = &model->p;
    const double Mt = p->M + p->m, F_scale = fmax(model_F_plus(p), model_F_minus(p));
    const double a_tol = GRAZE_TOL * F_scale / Mt, rate_tol = GRAZE_TOL * F_scale * sqrt(p->c / Mt);
    double f1[N_STATES];
    model_derivatives(model, tau, s->y, f1);
    for (int i = 0; i < N_MODULES; i++) {
        int old = e->mode[i], now = model->mode[i];
        double *row = s->S_seg + IV(i) * N_SENS;
        if (old == now) {
            /* a slide restarted at rest, past it but driven the same way: only at grazing */
            if (old != MODE_STUCK && old * y_before[IV(i)] < 0) model->grazing_switches++;
            continue;
        }
        if (old == MODE_STUCK) {
            if (!(fabs(e->dz[2 * i]) > rate_tol)) model->grazing_switches++;
            continue;
        }
        double a_minus = e->f[IV(i)];
        bool grazing = !(fabs(a_minus) > a_tol);
        if (grazing) model->grazing_switches++;
        if (now == MODE_STUCK) {
            for (int c = 0; c < N_SENS; c++) row[c] = 0.0;
        } else if (!grazing) {
            double ratio = f1[IV(i)] / a_minus;
            for (int c = 0; c < N_SENS; c++) row[c] *= ratio;
        }
    }
}

bool solver_get_real(const Solver *s, unsigned vr, double *value) {
    if (!(vr > VR_SENSITIVITY_BASE && vr <= VR_SENSITIVITY_BASE + N_SENS * N_SENS)) return false;
    *value = s->S_out[vr - VR_SENSITIVITY_BASE - 1];
    return true;
}

void solver_start(Solver *s, Model *model, double t0) {
    memset(s, 0, sizeof *s);
    s->t = t0;
    memcpy(s->y, model->y, sizeof s->y);
    s->h_max = max_step(model, t0);
    s->h = s->h_max * 1e-2;
    s->last_event_t = -INFINITY;
    s->window_t0 = t0;
    if (model->p.sensitivities) sens_start(s, model, t0);
}

/* New inputs at the communication point model->time: the trajectory the
 * solver may already hold beyond it is void.  Restart there, from the state
 * served at that point, after the jumps a changed drive frequency causes. */
static void restart(Solver *s, Model *model) {
    memcpy(s->y, model->y, sizeof s->y);
    model_apply_input_jumps(model, model->time, s->y);
    memcpy(model->y, s->y, sizeof s->y);
    memcpy(s->S_seg, s->S_out, sizeof s->S_seg); /* S at the point served (input jumps keep it) */
    s->t_seg = model->time;
    s->t = s->t_prev = model->time;
    s->k1_valid = false;
    s->dense_valid = false;
    s->event_pending = false;
    model->inputs_changed = false;
}

static void dense(const Solver *s, double theta, double *y) {
    double t1 = 1.0 - theta;
    int i;
    for (i = 0; i < s->n_dense; i++)
        y[i] = s->rc[0][i] + theta * (s->rc[1][i] + t1 * (s->rc[2][i] + theta * (s->rc[3][i] + t1 * s->rc[4][i])));
    for (; i < N_STATES; i++) y[i] = s->rc[0][i]; /* constant over the step (inputs 0) */
}

/* An indicator has crossed when it left the sign it had at the start of the
 * step; reaching zero counts, so the located time is on the switched side. */
static bool crossed(double z0, double z) {
    return (z0 > 0 && z <= 0) || (z0 < 0 && z >= 0);
}

/* Illinois variant of regula falsi for a root of g in [a, b], where g(a) has the
 * sign of ref and g(b) has crossed; returns a point on the crossed side within
 * tol of the root.  g is indicator j (rate = false) or its rate (rate = true). */
static double illinois(const Solver *s, const Model *model, int j, bool rate, double ref,
                       double a, double fa, double b, double fb, double tol) {
    double y[N_STATES], z[N_EVENT_INDICATORS];
    int side = 0;
    for (int it = 0; it < ROOT_MAX_ITER && b - a > tol; it++) {
        double m = (fb != fa) ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
        if (!(m > a && m < b)) m = 0.5 * (a + b);
        dense(s, m, y);
        if (rate) model_event_indicator_rates(model, m * s->h_dense, y, z);
        else model_event_indicators(model, m * s->h_dense, y, z);
        if (crossed(ref, z[j])) {
            b = m; fb = z[j];
            if (side == -1) fa *= 0.5;
            side = -1;
        } else {
            a = m; fa = z[j];
            if (side == 1) fb *= 0.5;
            side = 1;
        }
    }
    return b;
}

/* Earliest crossing in (0, 1] of the last step (in units of the step), or -1.
 * Each quarter of the step is tested for a sign change of every indicator and,
 * where the indicator turns back toward zero inside the quarter, at its
 * extremum too: a brief excursion across a surface is a real switch. */
static double find_event(const Solver *s, const Model *model, const double *z0) {
    static const double samples[] = {0.25, 0.5, 0.75, 1.0};
    double y[N_STATES], z[N_EVENT_INDICATORS], za[N_EVENT_INDICATORS];
    double dz[N_EVENT_INDICATORS], dza[N_EVENT_INDICATORS];
    double tol = fmax(2 * DBL_EPSILON * fabs(s->t_prev), 1e-15 * s->h_dense) / s->h_dense;
    double lo = 0.0;
    memcpy(za, z0, sizeof za);
    dense(s, 0.0, y);
    model_event_indicator_rates(model, 0.0, y, dza);
    for (size_t k = 0; k < sizeof samples / sizeof samples[0]; k++) {
        double hi = samples[k];
        dense(s, hi, y);
        model_event_indicators(model, hi * s->h_dense, y, z);
        model_event_indicator_rates(model, hi * s->h_dense, y, dz);
        double best = -1.0;
        for (int j = 0; j < N_EVENT_INDICATORS; j++) {
            double b = -1.0;
            if (crossed(z0[j], z[j])) {
                b = illinois(s, model, j, false, z0[j], lo, za[j], hi, z[j], tol);
            } else if ((z0[j] > 0 && dza[j] < 0 && dz[j] > 0) || (z0[j] < 0 && dza[j] > 0 && dz[j] < 0)) {
                /* an extremum toward zero lies inside: find it, look whether it crossed */
                double e = illinois(s, model, j, true, dza[j], lo, dza[j], hi, dz[j], tol);
                double ye[N_STATES], ze[N_EVENT_INDICATORS];
                dense(s, e, ye);
                model_event_indicators(model, e * s->h_dense, ye, ze);
                if (crossed(z0[j], ze[j])) b = illinois(s, model, j, false, z0[j], lo, za[j], e, ze[j], tol);
            }
            if (b >= 0 && (best < 0 || b < best)) best = b;
        }
        if (best >= 0) return best;
        lo = hi;
        memcpy(za, z, sizeof za);
        memcpy(dza, dz, sizeof dza);
    }
    return -1.0;
}

/* Switch modes at base + tau, evaluated exactly as the root finder evaluated
 * the crossing (same base, same offset), so that a located crossing switches. */
static bool handle_event(Solver *s, Model *model, double base, double tau, char *msg, size_t len) {
    bool y_changed;
    model_set_time_base(model, base);
    SensEvent before;
    double y_before[N_STATES];
    if (model->p.sensitivities) {
        sens_before(s, model, tau, s->y, &before);
        memcpy(y_before, s->y, sizeof y_before);
    }
    model_update_modes(model, tau, s->y, &y_changed);
    if (model->p.sensitivities) sens_switch(s, model, tau, &before, y_before);
    s->event_pending = false;
    s->k1_valid = false;
    s->events++;
    if (s->t - s->last_event_t <= 4 * DBL_EPSILON * fmax(1.0, fabs(s->t))) {
        if (++s->events_at_instant > MAX_EVENTS_AT_INSTANT) {
            snprintf(msg, len, "more than %d events at t = %.17g: the mode logic is chattering",
                     MAX_EVENTS_AT_INSTANT, s->t);
            return false;
        }
    } else {
        s->events_at_instant = 1;
    }
    s->last_event_t = s->t;
    /* at most 2 MAX_EVENTS_PER_PERIOD in any fastest period (fixed windows) */
    double period = 8.0 * s->h_max;
    if (!(s->t - s->window_t0 <= period)) {
        s->window_t0 = s->t;
        s->window_events = 0;
        memcpy(s->window_switches, model->switches, sizeof s->window_switches);
    }
    if (++s->window_events > MAX_EVENTS_PER_PERIOD) {
        int worst = 0;
        for (int i = 1; i < N_MODULES; i++)
            if (model->switches[i] - s->window_switches[i] > model->switches[worst] - s->window_switches[worst])
                worst = i;
        snprintf(msg, len, "more than %d events in one period of the fastest oscillation (%g) before t = %.17g, most of them (%d) of module %d: "
                 "the switches accumulate (chattering or Zeno)", MAX_EVENTS_PER_PERIOD, period, s->t,
                 model->switches[worst] - s->window_switches[worst], worst + 1);
        return false;
    }
    return true;
}

/* One accepted step from s->t (retrying smaller steps on rejection). */
static bool step(Solver *s, Model *model, char *msg, size_t len) {
    const double rtol = model->p.tolerance, atol = model->p.tolerance;
    double k2[N_STATES], k3[N_STATES], k4[N_STATES], k5[N_STATES], k6[N_STATES], k7[N_STATES];
    double yt[N_STATES], y1[N_STATES], z0[N_EVENT_INDICATORS];
    const double *y = s->y, *k1 = s->k1;

    model_set_time_base(model, s->t);
    model_event_indicators(model, 0.0, s->y, z0);
    /* Re-reducing the phase at the new base can move an indicator that sat
     * within rounding of zero to the other side; switch such a module now, so
     * that every step starts with each module inside its mode's domain. */
    while (!model_modes_consistent(model, z0)) {
        if (!handle_event(s, model, s->t, 0.0, msg, len)) return false;
        model_event_indicators(model, 0.0, s->y, z0);
    }
    if (!s->k1_valid) {
        model_derivatives(model, 0.0, s->y, s->k1);
        s->k1_valid = true;
    }

    /* With every input 0 the input-driven states have derivative exactly 0:
     * leave them out of the stages (they keep their values; the result is the
     * same bit for bit, at the cost of the paper's model alone). */
    const int n = model_inputs_zero(model) ? N_MECHANICAL_STATES : N_STATES;
    memcpy(yt, y, sizeof yt);
    memcpy(y1, y, sizeof y1);
    for (;;) {
        double h = fmin(s->h, s->h_max);
        if (h < 1e-14 * fmax(1.0, fabs(s->t))) {
            snprintf(msg, len, "step size %g too small at t = %.17g", h, s->t);
            return false;
        }
        int i;
        for (i = 0; i < n; i++) yt[i] = y[i] + h * a21 * k1[i];
        model_derivatives(model, c2 * h, yt, k2);
        for (i = 0; i < n; i++) yt[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
        model_derivatives(model, c3 * h, yt, k3);
        for (i = 0; i < n; i++) yt[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
        model_derivatives(model, c4 * h, yt, k4);
        for (i = 0; i < n; i++)
            yt[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
        model_derivatives(model, c5 * h, yt, k5);
        for (i = 0; i < n; i++)
            yt[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
        model_derivatives(model, h, yt, k6);
        for (i = 0; i < n; i++)
            y1[i] = y[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
        model_derivatives(model, h, y1, k7);

        /* RMS error of the mechanical states and, separately, of the
         * input-driven ones (exactly 0 while the inputs are 0); the larger counts */
        double err = 0.0, err_in = 0.0;
        for (i = 0; i < n; i++) {
            double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
            double sc = atol + rtol * fmax(fabs(y[i]), fabs(y1[i]));
            if (i < N_MECHANICAL_STATES) err += (e / sc) * (e / sc);
            else err_in += (e / sc) * (e / sc);
        }
        err = sqrt(err / N_MECHANICAL_STATES);
        err_in = sqrt(err_in / (N_STATES - N_MECHANICAL_STATES));
        if (!(err_in <= err)) err = err_in; /* NaN propagates */
        if (!isfinite(err)) {
            snprintf(msg, len, "non-finite state at t = %.17g", s->t);
            return false;
        }
        double fac = err > 0 ? 0.9 * pow(err, -0.2) : 5.0;
        if (err > 1.0) {
            s->rejected++;
            s->h = h * fmax(0.2, fmin(1.0, fac));
            continue;
        }

        for (i = n; i < N_STATES; i++) {
            s->rc[0][i] = y[i];
            s->rc[1][i] = s->rc[2][i] = s->rc[3][i] = s->rc[4][i] = 0.0;
            k7[i] = 0.0;
        }
        for (i = 0; i < n; i++) {
            double dy = y1[i] - y[i], bspl = h * k1[i] - dy;
            s->rc[0][i] = y[i];
            s->rc[1][i] = dy;
            s->rc[2][i] = bspl;
            s->rc[3][i] = dy - h * k7[i] - bspl;
            s->rc[4][i] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
        }
        s->n_dense = n;
        s->t_prev = s->t;
        s->h_dense = h;
        s->dense_valid = true;
        s->steps++;
        s->h = h * fmax(0.2, fmin(5.0, fac));

        double theta = find_event(s, model, z0);
        if (theta >= 0) {
            dense(s, theta, s->y);
            s->event_tau = theta * h;
            s->t = s->t_prev + s->event_tau;
            s->k1_valid = false;
            s->event_pending = true;
        } else {
            memcpy(s->y, y1, sizeof y1);
            memcpy(s->k1, k7, sizeof k7); /* first same as last */
            s->t = s->t_prev + h;
        }
        return true;
    }
}

static bool advance(Solver *s, Model *model, double t_end, bool stop_at_event, bool *stopped, char *msg,
                    size_t len) {
    if (model->inputs_changed) restart(s, model);
    if (model->sensitivities_restart) {
        /* sensitivities set here: 1, S = d y / d y(now) from now on; 0, no S */
        model->sensitivities_restart = false;
        if (model->p.sensitivities) sens_start(s, model, model->time);
        else memset(s->S_out, 0, sizeof s->S_out);
    }
    s->h_max = max_step(model, t_end);
    *stopped = false;
    /* Steps below 1e-14 |t| fail (see step()); a t_end where even the largest
     * step is that small would only be reached after ~1e14 steps: refuse it now
     * rather than hang the importer (found by the API fuzzer: doStep(1e308)). */
    if (!(s->h_max >= 1e-14 * fmax(1.0, fabs(t_end)))) {
        snprintf(msg, len, "t = %.17g is beyond the time the solver resolves (largest step %g)", t_end, s->h_max);
        return false;
    }
    for (;;) {
        if (s->t > t_end) break;
        if (s->event_pending) {
            if (stop_at_event) {
                /* return early: the importer switches the modes in its event mode */
                memcpy(model->y, s->y, sizeof s->y);
                if (model->p.sensitivities) sens_at(s, model, s->t, s->S_out);
                model->time = s->t;
                model_hold_inputs(model, s->t);
                *stopped = true;
                return true;
            }
            if (!handle_event(s, model, s->t_prev, s->event_tau, msg, len)) return false;
        }
        if (s->t >= t_end) break;
        if (!step(s, model, msg, len)) return false;
    }
    if (s->t == t_end) {
        memcpy(model->y, s->y, sizeof s->y);
    } else if (!s->dense_valid || t_end < s->t_prev) {
        snprintf(msg, len, "t = %.17g lies outside the last step [%.17g, %.17g]", t_end, s->t_prev, s->t);
        return false;
    } else {
        /* t_prev <= t_end < t: serve the communication point from the dense output */
        dense(s, (t_end - s->t_prev) / s->h_dense, model->y);
    }
    if (model->p.sensitivities) sens_at(s, model, t_end, s->S_out);
    model->time = t_end;
    model_hold_inputs(model, t_end);
    return true;
}

bool solver_advance(Solver *s, Model *model, double t_end, char *msg, size_t len) {
    bool stopped;
    return advance(s, model, t_end, false, &stopped, msg, len);
}

bool solver_advance_to_event(Solver *s, Model *model, double t_end, bool *event, char *msg, size_t len) {
    return advance(s, model, t_end, true, event, msg, len);
}

bool solver_handle_pending(Solver *s, Model *model, bool *y_changed, char *msg, size_t len) {
    *y_changed = false;
    if (!s->event_pending || s->t != model->time) return true;
    double y0[N_STATES];
    memcpy(y0, s->y, sizeof y0);
    if (!handle_event(s, model, s->t_prev, s->event_tau, msg, len)) return false;
    *y_changed = memcmp(y0, s->y, sizeof y0) != 0;
    memcpy(model->y, s->y, sizeof s->y);
    if (model->p.sensitivities) memcpy(s->S_out, s->S_seg, sizeof s->S_out);
    return true;
}
