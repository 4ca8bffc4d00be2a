/* Equations and mode logic of the VibroDrive chain; see model.h. */
#include "model.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define TWO_PI 6.283185307179586476925286766559

void model_default_parameters(Parameters *p) {
    p->M = START_M;
    p->m = START_m;
    p->c = START_c;
    p->b = START_b;
    p->omega = START_omega;
    for (int i = 0; i < N_MODULES; i++) p->phi0[i] = START_phi0;
    p->f_plus = START_f_plus;
    p->f_minus = START_f_minus;
    p->g = START_g;
    p->tolerance = START_tolerance;
    p->v_eps = START_v_eps;
    p->sensitivities = START_sensitivities;
    p->tolerance_set = false;
}

static bool bad(char *msg, size_t len, const char *name, double value, const char *rule) {
    snprintf(msg, len, "invalid parameter %s = %g: %s", name, value, rule);
    return false;
}

bool model_check_parameters(const Parameters *p, char *msg, size_t len) {
    const struct { const char *name; double value; } all[] = {
        {"M", p->M}, {"m", p->m}, {"c", p->c}, {"b", p->b}, {"omega", p->omega},
        {"f_plus", p->f_plus}, {"f_minus", p->f_minus}, {"g", p->g},
        {"tolerance", p->tolerance}, {"v_eps", p->v_eps},
    };
    for (size_t k = 0; k < sizeof all / sizeof all[0]; k++)
        if (!isfinite(all[k].value)) return bad(msg, len, all[k].name, all[k].value, "must be finite");
    for (int i = 0; i < N_MODULES; i++) {
        if (!isfinite(p->phi0[i])) {
            char name[32];
            snprintf(name, sizeof name, "phi0[%d]", i + 1);
            return bad(msg, len, name, p->phi0[i], "must be finite");
        }
    }
    if (!(p->M > 0)) return bad(msg, len, "M", p->M, "must be > 0");
    /* m = 0 is a body without drive: legal, if dull. */
    if (!(p->m >= 0)) return bad(msg, len, "m", p->m, "must be >= 0");
    if (!(p->c > 0)) return bad(msg, len, "c", p->c, "must be > 0");
    /* b = 0 is a drive that does not move (legal); a negative amplitude is a
     * phase shift of pi in disguise and is refused, as is a drive that does
     * not turn forward (omega <= 0; omega + delta_omega[i] may be anything) */
    if (!(p->b >= 0)) return bad(msg, len, "b", p->b, "must be >= 0 (shift phi0 by pi instead)");
    if (!(p->omega > 0)) return bad(msg, len, "omega", p->omega, "must be > 0");
    if (!(p->f_plus >= 0)) return bad(msg, len, "f_plus", p->f_plus, "must be >= 0");
    if (!(p->f_minus >= 0)) return bad(msg, len, "f_minus", p->f_minus, "must be >= 0");
    if (!(p->g > 0)) return bad(msg, len, "g", p->g, "must be > 0");
    if (!(p->tolerance > 0 && p->tolerance < 1))
        return bad(msg, len, "tolerance", p->tolerance, "must be in (0, 1)");
    if (!(p->v_eps > 0)) return bad(msg, len, "v_eps", p->v_eps, "must be > 0");
    if (p->sensitivities != 0 && p->sensitivities != 1)
        return bad(msg, len, "sensitivities", p->sensitivities, "must be 0 or 1");
    /* f_plus = f_minus = 0 is a frictionless plane: legal (the modules never stick
     * unless F is exactly 0) */
    return true;
}

void model_set_time_base(Model *model, double t) {
    model->t_base = t;
    for (int i = 0; i < N_MODULES; i++) {
        double phase = fmod(model->p.omega * t + model->p.phi0[i], TWO_PI);
        model->cos_phase[i] = cos(phase);
        model->sin_phase[i] = sin(phase);
    }
}

double model_F_plus(const Parameters *p) { return (p->M + p->m) * p->f_plus * p->g; }
double model_F_minus(const Parameters *p) { return (p->M + p->m) * p->f_minus * p->g; }

double model_delta_omega(const Model *model, int i, double t) {
    return model->delta_omega[i] + model->ddelta_omega[i] * (t - model->u_t0);
}

double model_F_ext(const Model *model, int i, double t) {
    return model->F_ext[i] + model->dF_ext[i] * (t - model->u_t0);
}

bool model_inputs_zero(const Model *model) { return model->inputs_zero; }

/* Recompute the cached flag after any change of an input or its derivative. */
static void update_inputs_zero(Model *model) {
    model->inputs_zero = false;
    if (model->absolute_phase) return; /* Model Exchange: theta itself moves */
    for (int i = 0; i < N_MODULES; i++)
        if (model->F_ext[i] != 0.0 || model->delta_omega[i] != 0.0 || model->dF_ext[i] != 0.0
            || model->ddelta_omega[i] != 0.0)
            return;
    model->inputs_zero = true;
}

/* The drive of every module at t_base + tau: sin and cos of its phase theta_i,
 * its frequency w_i = omega + delta_omega_i and rate dw_i, and the external
 * force.  Co-simulation: one sincos pair rotates the phases reduced at the
 * base, and a nonzero phase advance rotates once more. */
typedef struct {
    double s[N_MODULES], co[N_MODULES], w[N_MODULES], dw[N_MODULES], F_ext[N_MODULES], dF_ext[N_MODULES];
    bool plain;   /* every input 0: the paper's drive, computed as the paper's; */
    double omega; /* then w = omega and w, dw, F_ext, dF_ext are not filled */
} Drive;

static inline double drive_w(const Drive *d, int i) { return d->plain ? d->omega : d->w[i]; }

static void drive_at(const Model *model, double tau, const double *y, Drive *d) {
    const double t = model->t_base + tau;
    if (model->absolute_phase) {
        for (int i = 0; i < N_MODULES; i++) {
            d->s[i] = sin(y[ITH(i)]);
            d->co[i] = cos(y[ITH(i)]);
        }
    } else {
        double a = model->p.omega * tau, sa = sin(a), ca = cos(a);
        for (int i = 0; i < N_MODULES; i++) {
            d->s[i] = sa * model->cos_phase[i] + ca * model->sin_phase[i];
            d->co[i] = ca * model->cos_phase[i] - sa * model->sin_phase[i];
            double th = y[ITH(i)];
            if (th != 0.0) {
                double st = sin(th), ct = cos(th), s0 = d->s[i];
                d->s[i] = s0 * ct + d->co[i] * st;
                d->co[i] = d->co[i] * ct - s0 * st;
            }
        }
    }
    d->plain = model->inputs_zero;
    if (d->plain) { /* the paper's model: w = omega, no rates, no loads (the arrays stay unset) */
        d->omega = model->p.omega;
        return;
    }
    for (int i = 0; i < N_MODULES; i++) {
        d->w[i] = model->p.omega + model_delta_omega(model, i, t);
        d->dw[i] = model->ddelta_omega[i];
        d->F_ext[i] = model_F_ext(model, i, t);
        d->dF_ext[i] = model->dF_ext[i];
    }
}

/* Inertia force of the internal mass, -m xi'' = m b (w^2 sin theta - w' cos theta). */
static inline double drive_force(const Parameters *p, const Drive *d, int i) {
    double w = drive_w(d, i), drive = p->m * p->b * w * w;
    if (d->plain) return drive * d->s[i];
    return drive * d->s[i] - p->m * p->b * d->dw[i] * d->co[i];
}

static inline double xi_dot(const Parameters *p, const Drive *d, int i) { return p->b * drive_w(d, i) * d->co[i]; }

static inline double xi_ddot(const Parameters *p, const Drive *d, int i) {
    double w = drive_w(d, i);
    if (d->plain) return -p->b * w * w * d->s[i];
    return -p->b * w * w * d->s[i] + p->b * d->dw[i] * d->co[i];
}

static void spring_forces(const Parameters *p, const double *y, double *Fs) {
    for (int i = 0; i < N_MODULES; i++) {
        double f = 0.0;
        if (i + 1 < N_MODULES) f += p->c * (y[IX(i + 1)] - y[IX(i)]);
        if (i > 0) f -= p->c * (y[IX(i)] - y[IX(i - 1)]);
        Fs[i] = f;
    }
}

void model_forces(const Model *model, double tau, const double *y, double *F) {
    const Parameters *p = &model->p;
    Drive d;
    drive_at(model, tau, y, &d);
    spring_forces(p, y, F);
    for (int i = 0; i < N_MODULES; i++) {
        F[i] += drive_force(p, &d, i);
        if (!d.plain) F[i] += d.F_ext[i];
    }
}

static double friction(const Model *model, int i, double F) {
    switch (model->mode[i]) {
    case MODE_FORWARD: return model_F_plus(&model->p);
    case MODE_BACKWARD: return -model_F_minus(&model->p);
    default: return F; /* stuck: friction balances everything else */
    }
}

void model_derivatives(const Model *model, double tau, const double *y, double *dy) {
    const Parameters *p = &model->p;
    double Fs[N_MODULES];
    Drive d;
    drive_at(model, tau, y, &d);
    spring_forces(p, y, Fs);
    double Mt = p->M + p->m;
    double power = 0.0, power_ext = 0.0;
    for (int i = 0; i < N_MODULES; i++) {
        double a = 0.0;
        if (model->mode[i] != MODE_STUCK) {
            double F = Fs[i] + drive_force(p, &d, i);
            if (!d.plain) F += d.F_ext[i];
            a = (F - friction(model, i, 0.0)) / Mt;
        }
        dy[IX(i)] = model->mode[i] == MODE_STUCK ? 0.0 : y[IV(i)];
        dy[IV(i)] = a;
        /* force of the drive on the internal mass times its relative velocity */
        power += p->m * (a + xi_ddot(p, &d, i)) * xi_dot(p, &d, i);
        if (d.plain) {
            dy[ITH(i)] = 0.0;
        } else {
            power_ext += d.F_ext[i] * dy[IX(i)];
            dy[ITH(i)] = model->absolute_phase ? d.w[i] : d.w[i] - p->omega;
        }
    }
    dy[IW] = power;
    dy[IWE] = power_ext;
}

void model_event_indicators(const Model *model, double tau, const double *y, double *z) {
    const Parameters *p = &model->p;
    double F[N_MODULES];
    model_forces(model, tau, y, F);
    double Fp = model_F_plus(p), Fm = model_F_minus(p);
    for (int i = 0; i < N_MODULES; i++) {
        switch (model->mode[i]) {
        case MODE_STUCK:
            z[2 * i] = F[i] - Fp;
            z[2 * i + 1] = F[i] + Fm;
            break;
        case MODE_FORWARD:
            z[2 * i] = y[IV(i)] + p->v_eps;
            z[2 * i + 1] = 1.0;
            break;
        default:
            z[2 * i] = y[IV(i)] - p->v_eps;
            z[2 * i + 1] = -1.0;
            break;
        }
    }
}

void model_event_indicator_rates(const Model *model, double tau, const double *y, double *dz) {
    const Parameters *p = &model->p;
    double dy[N_STATES];
    Drive d;
    drive_at(model, tau, y, &d);
    model_derivatives(model, tau, y, dy);
    for (int i = 0; i < N_MODULES; i++) {
        if (model->mode[i] == MODE_STUCK) {
            /* dF_i/dt: the drive (w' constant), the load, and the springs, which
             * see the neighbours' velocities */
            double w = drive_w(&d, i), drive_rate = p->m * p->b * w * w * w;
            double dF = drive_rate * d.co[i];
            if (!d.plain) dF += 3.0 * p->m * p->b * w * d.dw[i] * d.s[i] + d.dF_ext[i];
            if (i + 1 < N_MODULES) dF += p->c * (dy[IX(i + 1)] - dy[IX(i)]);
            if (i > 0) dF -= p->c * (dy[IX(i)] - dy[IX(i - 1)]);
            dz[2 * i] = dz[2 * i + 1] = dF;
        } else {
            dz[2 * i] = dy[IV(i)];
            dz[2 * i + 1] = 0.0;
        }
    }
}

/* Mode of a module at rest (stuck, or a slide that has just ended) under force F.
 * The stuck domain is open, -F- < F < F+, as the stick test of update_modes and
 * modes_consistent have it: a module at rest exactly on a limit slides.  With a
 * closed domain here (F > F+ to slide) a module that the root finder left with
 * F == F+ to the last bit went stuck -> forward (F - F+ >= 0) -> stuck (rest
 * rule) forever at one instant (k = 0.95, phi = (2 pi, 0, 3.1), f- = 0.8). */
static int rest_mode(const Parameters *p, double F) {
    if (F >= model_F_plus(p)) return MODE_FORWARD;
    if (F <= -model_F_minus(p)) return MODE_BACKWARD;
    return MODE_STUCK;
}

/* Bookkeeping of a mode change of module i at time t (stuck time, exact dissipation). */
static void record_switch(Model *model, int i, int mode, double t, const double *y) {
    int old = model->mode[i];
    model->switches[i]++;
    if (old == MODE_STUCK) {
        model->time_stuck_done[i] += t - model->stuck_since[i];
    } else {
        model->W_friction_done[i] += friction(model, i, 0.0) * (y[IX(i)] - model->slide_x0[i]);
    }
    if (mode == MODE_STUCK) model->stuck_since[i] = t;
    else model->slide_x0[i] = y[IX(i)];
    model->mode[i] = mode;
}

void model_initialize(Model *model, double t0) {
    model_set_time_base(model, t0);
    model->u_t0 = t0;
    for (int i = 0; i < N_MODULES; i++) {
        model->delta_omega_applied[i] = model->delta_omega[i];
        /* the drive phase starts at omega t0 + phi0 (its advance at 0) */
        model->y[ITH(i)] = model->absolute_phase ? model->p.omega * t0 + model->p.phi0[i] : 0.0;
    }
    model->inputs_changed = false;
    model->grazing_switches = 0;
    model->sensitivities_restart = false;
    update_inputs_zero(model);
    double F[N_MODULES];
    model_forces(model, 0.0, model->y, F);
    for (int i = 0; i < N_MODULES; i++) {
        double v = model->y[IV(i)];
        model->mode[i] = v > 0 ? MODE_FORWARD : v < 0 ? MODE_BACKWARD : rest_mode(&model->p, F[i]);
        model->switches[i] = 0;
        model->stuck_since[i] = t0;
        model->time_stuck_done[i] = 0.0;
        model->slide_x0[i] = model->y[IX(i)];
        model->W_friction_done[i] = 0.0;
    }
}

bool model_modes_consistent(const Model *model, const double *z) {
    for (int i = 0; i < N_MODULES; i++) {
        switch (model->mode[i]) {
        case MODE_STUCK:
            if (!(z[2 * i] < 0 && z[2 * i + 1] > 0)) return false;
            break;
        case MODE_FORWARD:
            if (!(z[2 * i] > 0)) return false;
            break;
        default:
            if (!(z[2 * i] < 0)) return false;
            break;
        }
    }
    return true;
}

int model_update_modes(Model *model, double tau, double *y, bool *y_changed) {
    const Parameters *p = &model->p;
    const double t = model->t_base + tau;
    double F[N_MODULES], z[N_EVENT_INDICATORS];
    model_forces(model, tau, y, F);
    model_event_indicators(model, tau, y, z);
    int changed = 0;
    *y_changed = false;
    for (int i = 0; i < N_MODULES; i++) {
        int old = model->mode[i], mode = old;
        double v = y[IV(i)];
        if (old == MODE_STUCK) {
            if (z[2 * i] >= 0) mode = MODE_FORWARD;
            else if (z[2 * i + 1] <= 0) mode = MODE_BACKWARD;
        } else if (old * v <= p->v_eps) {
            /* A sliding module whose velocity has reached rest from its own side
             * is at rest now (SPEC section 3); this is what guarantees progress. */
            mode = rest_mode(p, F[i]);
            if (mode == old && old * v < 0) {
                /* still driven the same way but past rest: restart the slide at rest */
                y[IV(i)] = 0.0;
                *y_changed = true;
            }
        }
        if (mode == old) continue;
        changed++;
        record_switch(model, i, mode, t, y);
        if (v != 0.0) {
            y[IV(i)] = 0.0;
            *y_changed = true;
        }
    }
    return changed;
}

bool model_apply_input_jumps(Model *model, double t, double *y) {
    const Parameters *p = &model->p;
    const double Mt = p->M + p->m;
    bool changed = false;
    Drive d;
    double F[N_MODULES];
    model_set_time_base(model, t);
    drive_at(model, 0.0, y, &d);
    for (int i = 0; i < N_MODULES; i++) {
        double jump = model_delta_omega(model, i, t) - model->delta_omega_applied[i];
        model->delta_omega_applied[i] += jump;
        if (jump == 0.0) continue;
        double u0 = p->b * (drive_w(&d, i) - jump) * d.co[i], u1 = xi_dot(p, &d, i); /* xi_dot before, after */
        double v0 = y[IV(i)], v1 = v0 - p->m * (u1 - u0) / Mt;              /* momentum kept */
        double ke0 = 0.5 * p->M * v0 * v0 + 0.5 * p->m * (v0 + u0) * (v0 + u0);
        double ke1 = 0.5 * p->M * v1 * v1 + 0.5 * p->m * (v1 + u1) * (v1 + u1);
        y[IV(i)] = v1;
        y[IW] += ke1 - ke0;
        changed = true;
        model_forces(model, 0.0, y, F);
        int mode = v1 > 0 ? MODE_FORWARD : v1 < 0 ? MODE_BACKWARD : rest_mode(p, F[i]);
        if (mode != model->mode[i]) record_switch(model, i, mode, t, y);
    }
    return changed;
}

void model_hold_inputs(Model *model, double t) {
    for (int i = 0; i < N_MODULES; i++) {
        if (model->dF_ext[i] != 0.0 || model->ddelta_omega[i] != 0.0) {
            /* the solver has integrated past t with these slopes: it restarts at t */
            model->inputs_changed = true;
            model->F_ext[i] = model_F_ext(model, i, t);
            model->delta_omega[i] = model_delta_omega(model, i, t);
            model->delta_omega_applied[i] = model->delta_omega[i];
            model->dF_ext[i] = model->ddelta_omega[i] = 0.0;
        }
    }
    model->u_t0 = t;
    update_inputs_zero(model);
}

void model_derivatives_directional(const Model *model_in, const double *dy, const double *dF_ext,
                                   const double *ddelta_omega, double *ddy) {
    Model copy = *model_in; /* its own time base */
    Model *model = &copy;
    const Parameters *p = &model->p;
    const double *y = model->y;
    Drive d;
    model_set_time_base(model, model->time);
    drive_at(model, 0.0, y, &d);
    double f[N_STATES], Fs[N_MODULES], dFs[N_MODULES];
    model_derivatives(model, 0.0, y, f);
    spring_forces(p, y, Fs);
    spring_forces(p, dy, dFs); /* linear: the springs' derivative is the springs of the seed */
    const double Mt = p->M + p->m;
    double dP = 0.0, dP_ext = 0.0;
    for (int i = 0; i < N_MODULES; i++) {
        double s = d.s[i], co = d.co[i], w = drive_w(&d, i), dw = d.plain ? 0.0 : d.dw[i], th = dy[ITH(i)], om = ddelta_omega[i];
        bool sliding = model->mode[i] != MODE_STUCK;
        /* drive force m b (w^2 sin - w' cos), its phase and frequency derivatives */
        double dD = p->m * p->b * ((w * w * co + dw * s) * th + 2.0 * w * s * om);
        double da = sliding ? (dFs[i] + dD + dF_ext[i]) / Mt : 0.0;
        ddy[IX(i)] = sliding ? dy[IV(i)] : 0.0;
        ddy[IV(i)] = da;
        ddy[ITH(i)] = om;
        double xd = p->b * w * co, xdd = -p->b * w * w * s + p->b * dw * co;
        double dxd = -p->b * w * s * th + p->b * co * om;
        double dxdd = (-p->b * w * w * co - p->b * dw * s) * th - 2.0 * p->b * w * s * om;
        dP += p->m * ((da + dxdd) * xd + (f[IV(i)] + xdd) * dxd);
        dP_ext += dF_ext[i] * f[IX(i)] + (d.plain ? 0.0 : d.F_ext[i]) * ddy[IX(i)];
    }
    ddy[IW] = dP;
    ddy[IWE] = dP_ext;
}

void model_sensitivity_jacobian(const Model *model, double *A) {
    const Parameters *p = &model->p;
    const double Mt = p->M + p->m;
    double seed[N_STATES] = {0}, Fs[N_MODULES];
    memset(A, 0, sizeof(double) * N_SENS * N_SENS);
    for (int j = 0; j < N_MODULES; j++) {
        /* the springs are linear: the forces of a unit seed in x_j are their column j */
        seed[IX(j)] = 1.0;
        spring_forces(p, seed, Fs);
        seed[IX(j)] = 0.0;
        for (int i = 0; i < N_MODULES; i++)
            if (model->mode[i] != MODE_STUCK) A[IV(i) * N_SENS + IX(j)] = Fs[i] / Mt;
    }
    for (int i = 0; i < N_MODULES; i++)
        if (model->mode[i] != MODE_STUCK) A[IX(i) * N_SENS + IV(i)] = 1.0;
}

int model_state_index(unsigned vr, bool derivative) {
    if (vr == (derivative ? VR_der_W_actuator : VR_W_actuator)) return IW;
    if (vr == (derivative ? VR_der_W_external : VR_W_external)) return IWE;
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i < 1 || i > N_MODULES) return -1;
    int k = (int)i - 1;
    if (f == (derivative ? MF_der_x : MF_x)) return IX(k);
    if (f == (derivative ? MF_der_v : MF_v)) return IV(k);
    if (f == (derivative ? MF_der_theta : MF_theta)) return ITH(k);
    return -1;
}

int model_input_index(unsigned vr, bool *is_delta_omega) {
    *is_delta_omega = vr > VR_DELTA_OMEGA_BASE && vr <= VR_DELTA_OMEGA_BASE + N_MODULES;
    if (*is_delta_omega) return (int)(vr - VR_DELTA_OMEGA_BASE - 1);
    if (vr > VR_F_EXT_BASE && vr <= VR_F_EXT_BASE + N_MODULES) return (int)(vr - VR_F_EXT_BASE - 1);
    return -1;
}

void model_outputs(const Model *model_in, Outputs *out) {
    /* a copy with its own time base: reading outputs must not change the model */
    Model copy = *model_in;
    Model *model = &copy;
    const Parameters *p = &model->p;
    const double *y = model->y;
    Drive d;
    model_set_time_base(model, model->time);
    drive_at(model, 0.0, y, &d);
    spring_forces(p, y, out->F_spring);
    double dy[N_STATES];
    model_derivatives(model, 0.0, y, dy);
    out->X = out->V = out->W_friction = 0.0;
    for (int i = 0; i < N_MODULES; i++) {
        out->F[i] = out->F_spring[i] + drive_force(p, &d, i);
        if (!d.plain) out->F[i] += d.F_ext[i];
        out->R[i] = friction(model, i, out->F[i]);
        out->xi[i] = p->b * d.s[i];
        out->dx[i] = dy[IX(i)];
        out->dv[i] = dy[IV(i)];
        out->theta[i] = model->absolute_phase ? y[ITH(i)] : p->omega * model->time + p->phi0[i] + y[ITH(i)];
        out->dtheta[i] = drive_w(&d, i);
        out->time_stuck[i] = model->time_stuck_done[i]
            + (model->mode[i] == MODE_STUCK ? model->time - model->stuck_since[i] : 0.0);
        out->P_friction[i] = out->R[i] * y[IV(i)];
        out->P_actuator[i] = p->m * (dy[IV(i)] + xi_ddot(p, &d, i)) * xi_dot(p, &d, i);
        double W = model->W_friction_done[i];
        if (model->mode[i] != MODE_STUCK) W += out->R[i] * (y[IX(i)] - model->slide_x0[i]);
        out->W_friction += W;
        out->X += y[IX(i)] / N_MODULES;
        out->V += y[IV(i)] / N_MODULES;
        if (i + 1 < N_MODULES) out->eta[i] = y[IX(i + 1)] - y[IX(i)];
    }
    out->dW_actuator = dy[IW];
    out->dW_external = dy[IWE];
}

/* ---- variables by value reference ---------------------------------------- */

static const char *const module_field_names[] = {
    [MF_x] = "x", [MF_v] = "v", [MF_mode] = "mode", [MF_R] = "R", [MF_F] = "F", [MF_xi] = "xi",
    [MF_time_stuck] = "time_stuck", [MF_switches] = "switches", [MF_P_friction] = "P_friction",
    [MF_P_actuator] = "P_actuator", [MF_F_spring] = "F_spring", [MF_der_x] = "der_x", [MF_der_v] = "der_v",
    [MF_theta] = "theta", [MF_der_theta] = "der_theta",
};
#define N_MODULE_FIELDS (sizeof module_field_names / sizeof module_field_names[0])

/* Address of a settable Real (a parameter or a state's start value) and its
 * name, or NULL. */
static double *settable(Model *model, unsigned vr, const char **name) {
    Parameters *p = &model->p;
    switch (vr) {
    case VR_M: *name = "M"; return &p->M;
    case VR_m: *name = "m"; return &p->m;
    case VR_c: *name = "c"; return &p->c;
    case VR_b: *name = "b"; return &p->b;
    case VR_omega: *name = "omega"; return &p->omega;
    case VR_f_plus: *name = "f_plus"; return &p->f_plus;
    case VR_f_minus: *name = "f_minus"; return &p->f_minus;
    case VR_g: *name = "g"; return &p->g;
    case VR_tolerance: *name = "tolerance"; return &p->tolerance;
    case VR_v_eps: *name = "v_eps"; return &p->v_eps;
    case VR_W_actuator: *name = "W_actuator"; return &model->y[IW];
    case VR_W_external: *name = "W_external"; return &model->y[IWE];
    default: break;
    }
    *name = NULL;
    if (vr > VR_PHI0_BASE && vr <= VR_PHI0_BASE + N_MODULES) return &p->phi0[vr - VR_PHI0_BASE - 1];
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i >= 1 && i <= N_MODULES && f == MF_x) return &model->y[IX(i - 1)];
    if (i >= 1 && i <= N_MODULES && f == MF_v) return &model->y[IV(i - 1)];
    return NULL;
}

bool model_variable_name(unsigned vr, char *buf, size_t len) {
    static const struct { unsigned vr; const char *name; } scalars[] = {
        {VR_M, "M"}, {VR_m, "m"}, {VR_c, "c"}, {VR_b, "b"}, {VR_omega, "omega"}, {VR_f_plus, "f_plus"},
        {VR_f_minus, "f_minus"}, {VR_g, "g"}, {VR_tolerance, "tolerance"}, {VR_v_eps, "v_eps"}, {VR_N, "N"},
        {VR_X, "X"}, {VR_V, "V"}, {VR_W_friction, "W_friction"}, {VR_W_actuator, "W_actuator"},
        {VR_der_W_actuator, "der(W_actuator)"}, {VR_W_external, "W_external"},
        {VR_der_W_external, "der(W_external)"}, {VR_sensitivities, "sensitivities"},
        {VR_grazing_switches, "grazing_switches"},
    };
    for (size_t k = 0; k < sizeof scalars / sizeof scalars[0]; k++)
        if (scalars[k].vr == vr) {
            snprintf(buf, len, "%s", scalars[k].name);
            return true;
        }
    if (vr > VR_PHI0_BASE && vr <= VR_PHI0_BASE + N_MODULES) {
        snprintf(buf, len, "phi0[%u]", vr - VR_PHI0_BASE);
        return true;
    }
    if (vr > VR_ETA_BASE && vr < VR_ETA_BASE + N_MODULES) {
        snprintf(buf, len, "eta[%u]", vr - VR_ETA_BASE);
        return true;
    }
    if (vr > VR_F_EXT_BASE && vr <= VR_F_EXT_BASE + N_MODULES) {
        snprintf(buf, len, "F_ext[%u]", vr - VR_F_EXT_BASE);
        return true;
    }
    if (vr > VR_DELTA_OMEGA_BASE && vr <= VR_DELTA_OMEGA_BASE + N_MODULES) {
        snprintf(buf, len, "delta_omega[%u]", vr - VR_DELTA_OMEGA_BASE);
        return true;
    }
    if (vr > VR_SENSITIVITY_BASE && vr <= VR_SENSITIVITY_BASE + N_SENS * N_SENS) {
        snprintf(buf, len, "sensitivity[%u]", vr - VR_SENSITIVITY_BASE);
        return true;
    }
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i >= 1 && i <= N_MODULES && f >= 1 && f < N_MODULE_FIELDS && module_field_names[f]) {
        if (f == MF_der_x || f == MF_der_v || f == MF_der_theta)
            snprintf(buf, len, "der(module[%u].%s)", i, f == MF_der_x ? "x" : f == MF_der_v ? "v" : "theta");
        else snprintf(buf, len, "module[%u].%s", i, module_field_names[f]);
        return true;
    }
    return false;
}

VarStatus model_get_real(const Model *model, const Outputs *o, unsigned vr, double *value) {
    const char *name;
    const double *addr = settable((Model *)model, vr, &name);
    if (addr) {
        *value = *addr;
        return VAR_OK;
    }
    switch (vr) {
    case VR_X: *value = o->X; return VAR_OK;
    case VR_V: *value = o->V; return VAR_OK;
    case VR_W_friction: *value = o->W_friction; return VAR_OK;
    case VR_der_W_actuator: *value = o->dW_actuator; return VAR_OK;
    case VR_der_W_external: *value = o->dW_external; return VAR_OK;
    default: break;
    }
    if (vr > VR_F_EXT_BASE && vr <= VR_F_EXT_BASE + N_MODULES) {
        *value = model_F_ext(model, (int)(vr - VR_F_EXT_BASE - 1), model->time);
        return VAR_OK;
    }
    if (vr > VR_DELTA_OMEGA_BASE && vr <= VR_DELTA_OMEGA_BASE + N_MODULES) {
        *value = model_delta_omega(model, (int)(vr - VR_DELTA_OMEGA_BASE - 1), model->time);
        return VAR_OK;
    }
    if (vr > VR_ETA_BASE && vr < VR_ETA_BASE + N_MODULES) {
        *value = o->eta[vr - VR_ETA_BASE - 1];
        return VAR_OK;
    }
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (i < 1 || i > N_MODULES) return VAR_UNKNOWN;
    i--;
    switch (f) {
    case MF_R: *value = o->R[i]; return VAR_OK;
    case MF_F: *value = o->F[i]; return VAR_OK;
    case MF_xi: *value = o->xi[i]; return VAR_OK;
    case MF_time_stuck: *value = o->time_stuck[i]; return VAR_OK;
    case MF_P_friction: *value = o->P_friction[i]; return VAR_OK;
    case MF_P_actuator: *value = o->P_actuator[i]; return VAR_OK;
    case MF_F_spring: *value = o->F_spring[i]; return VAR_OK;
    case MF_der_x: *value = o->dx[i]; return VAR_OK;
    case MF_der_v: *value = o->dv[i]; return VAR_OK;
    case MF_theta: *value = o->theta[i]; return VAR_OK;
    case MF_der_theta: *value = o->dtheta[i]; return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

VarStatus model_get_integer(const Model *model, unsigned vr, int *value) {
    unsigned i = vr / VR_MODULE_STRIDE, f = vr % VR_MODULE_STRIDE;
    if (vr == VR_N) *value = N_MODULES;
    else if (vr == VR_sensitivities) *value = model->p.sensitivities;
    else if (vr == VR_grazing_switches) *value = model->grazing_switches;
    else if (i >= 1 && i <= N_MODULES && f == MF_mode) *value = model->mode[i - 1];
    else if (i >= 1 && i <= N_MODULES && f == MF_switches) *value = model->switches[i - 1];
    else return VAR_UNKNOWN;
    return VAR_OK;
}

/* Address of input vr (value and derivative), or NULL. */
static double *input(Model *model, unsigned vr, double **derivative, int *module) {
    if (vr > VR_F_EXT_BASE && vr <= VR_F_EXT_BASE + N_MODULES) {
        *module = (int)(vr - VR_F_EXT_BASE - 1);
        *derivative = &model->dF_ext[*module];
        return &model->F_ext[*module];
    }
    if (vr > VR_DELTA_OMEGA_BASE && vr <= VR_DELTA_OMEGA_BASE + N_MODULES) {
        *module = (int)(vr - VR_DELTA_OMEGA_BASE - 1);
        *derivative = &model->ddelta_omega[*module];
        return &model->delta_omega[*module];
    }
    return NULL;
}

VarStatus model_set_real(Model *model, unsigned vr, double value, SetPhase phase, char *msg, size_t len) {
    const char *fixed;
    char name[48];
    double *derivative;
    int i;
    double *in = input(model, vr, &derivative, &i);
    if (in) {
        model_variable_name(vr, name, sizeof name);
        if (!isfinite(value)) {
            snprintf(msg, len, "invalid value %g for input %s: must be finite", value, name);
            return VAR_INVALID;
        }
        /* the value holds from now on; a slope given earlier ends here */
        double now = in == &model->F_ext[i] ? model_F_ext(model, i, model->time) : model_delta_omega(model, i, model->time);
        if (value != now) model->inputs_changed = true;
        *in = value;
        update_inputs_zero(model);
        /* only at an event or a communication point does a drive change jump */
        if (in == &model->delta_omega[i] && phase != SET_AT_EVENT) model->delta_omega_applied[i] = value;
        return VAR_OK;
    }
    double *addr = settable(model, vr, &fixed);
    if (!addr) {
        double dummy;
        Outputs o;
        if (!model_variable_name(vr, name, sizeof name)) return VAR_UNKNOWN;
        memset(&o, 0, sizeof o);
        bool sensitivity = vr > VR_SENSITIVITY_BASE && vr <= VR_SENSITIVITY_BASE + N_SENS * N_SENS;
        if (!sensitivity && model_get_real(model, &o, vr, &dummy) != VAR_OK) return VAR_UNKNOWN; /* not a Real */
        snprintf(msg, len, "%s is not settable: it is computed by the FMU%s", name, sensitivity ? "'s solver" : "");
        return VAR_NOT_SETTABLE;
    }
    model_variable_name(vr, name, sizeof name);
    if (phase != SET_BEFORE_INIT) {
        snprintf(msg, len, "%s can only be set before initialization", name);
        return VAR_NOT_SETTABLE;
    }
    if (!isfinite(value)) {
        snprintf(msg, len, "invalid value %g for %s: must be finite", value, name);
        return VAR_INVALID;
    }
    double old = *addr;
    *addr = value;
    if (!model_check_parameters(&model->p, msg, len)) {
        *addr = old; /* keep the instance usable */
        return VAR_INVALID;
    }
    if (vr == VR_tolerance) model->p.tolerance_set = true;
    return VAR_OK;
}

VarStatus model_set_integer(Model *model, unsigned vr, int value, SetPhase phase, char *msg, size_t len) {
    char name[48];
    if (vr != VR_sensitivities) {
        int dummy;
        if (model_get_integer(model, vr, &dummy) != VAR_OK) return VAR_UNKNOWN;
        model_variable_name(vr, name, sizeof name);
        snprintf(msg, len, "%s is not settable", name);
        return VAR_NOT_SETTABLE;
    }
    if (phase == SET_CONTINUOUS) {
        snprintf(msg, len, "sensitivities can only be set before initialization or at a communication point");
        return VAR_NOT_SETTABLE;
    }
    if (value != 0 && value != 1) {
        snprintf(msg, len, "invalid value %d for sensitivities: must be 0 or 1", value);
        return VAR_INVALID;
    }
    model->p.sensitivities = value;
    /* tunable: at the solver's next advance S restarts (= I) at this point, or is cleared */
    if (phase == SET_AT_EVENT) model->sensitivities_restart = true;
    return VAR_OK;
}

VarStatus model_set_input_derivative(Model *model, unsigned vr, int order, double value, char *msg, size_t len) {
    char name[48];
    double *derivative;
    int i;
    if (!input(model, vr, &derivative, &i)) {
        if (!model_variable_name(vr, name, sizeof name)) return VAR_UNKNOWN;
        snprintf(msg, len, "%s is not an input", name);
        return VAR_NOT_SETTABLE;
    }
    model_variable_name(vr, name, sizeof name);
    if (order != 1) {
        snprintf(msg, len, "derivative of order %d for %s: this FMU interpolates inputs linearly (order 1)", order, name);
        return VAR_INVALID;
    }
    if (!isfinite(value)) {
        snprintf(msg, len, "invalid derivative %g for input %s: must be finite", value, name);
        return VAR_INVALID;
    }
    /* the slope starts at the communication point (u_t0 is the FMU's time there) */
    *derivative = value;
    model->inputs_changed = true;
    update_inputs_zero(model);
    return VAR_OK;
}

bool model_setup_tolerance(Model *model, double tolerance, char *msg, size_t len) {
    if (model->p.tolerance_set) return true;
    if (!(tolerance > 0 && tolerance < 1)) {
        snprintf(msg, len, "invalid tolerance %g in the experiment set-up: must be in (0, 1)", tolerance);
        return false;
    }
    model->p.tolerance = tolerance;
    return true;
}
