/* The VibroDrive model: N bodies on a rough line, joined by springs, each shaking
 * an internal mass; non-symmetric Coulomb friction with an exact stuck/forward/
 * backward automaton per module (SPEC sections 1 and 3).
 *
 * This file knows nothing about FMI: the FMI 2.0 layer (fmi2.c) and the
 * co-simulation solver (solver.c) are written against this interface only. */
#ifndef VIBRODRIVE_MODEL_H
#define VIBRODRIVE_MODEL_H

#include <stdbool.h>
#include <stddef.h>

#include "config.h"
#include "interface.h"

/* Value references, start values, the state order (IX, IV, IW, N_STATES) and
 * the indicator counts come from the interface table in
 * fmu_build/model_description.py, through the generated interface.h.
 *
 * N_EVENT_INDICATORS switching indicators per chain (two per module, see
 * model_event_indicators).  Model Exchange exposes one more per module
 * (N_FMU_EVENT_INDICATORS), the rate of the first: an importer that compares
 * signs at step ends then stops at every extremum, so between two events each
 * indicator is monotone and a brief crossing cannot hide inside a step.  The
 * co-simulation solver finds those extrema itself. */
/* The first N_MECHANICAL_STATES states (x, v, W_actuator) are those of the
 * paper's model; the rest (drive phases, W_external) are driven by the inputs
 * only and stay exactly 0 while the inputs are 0 (the solver measures their
 * error separately, so that zero inputs leave its step sequence unchanged).
 *
 * In co-simulation y[ITH(i)] holds the drive phase's advance over the nominal
 * drive, theta_i - omega t - phi0_i: exactly 0 without inputs, and the phase
 * itself stays reduced modulo 2 pi at the time base.  In Model Exchange the
 * importer integrates the FMU's state module[i].theta, theta_i itself
 * (Model.absolute_phase). */
#define N_MECHANICAL_STATES (2 * N_MODULES + 1)
#if IW != N_MECHANICAL_STATES - 1 || ITH(0) != N_MECHANICAL_STATES
#error "state order: x, v, W_actuator first, then the input-driven states"
#endif

/* Sensitivities (co-simulation with the parameter sensitivities = 1) are those of
 * the first N_SENS states, the positions and velocities: within one mode
 * combination their homogeneous dynamics is linear with a constant matrix. */
#define N_SENS (2 * N_MODULES)
#if IX(0) != 0 || IV(0) != N_MODULES
#error "state order: positions, then velocities (the sensitivity block)"
#endif

typedef enum { MODE_BACKWARD = -1, MODE_STUCK = 0, MODE_FORWARD = 1 } Mode;

typedef struct {
    double M, m, c, b, omega, phi0[N_MODULES];
    double f_plus, f_minus, g;
    double tolerance; /* relative tolerance of the co-simulation solver */
    double v_eps;     /* velocity margin of the rest-arrival indicators */
    int sensitivities; /* 1: the co-simulation solver carries d y / d y(t_start) (solver.h) */
    bool tolerance_set; /* set explicitly: the experiment's tolerance must not override it */
} Parameters;

typedef struct {
    Parameters p;

    /* Time is split into a base and an offset tau: the excitation phases are
     * reduced modulo 2 pi at the base, so events close together stay resolvable
     * in tau even when t itself is large (SPEC section 3). */
    double t_base;
    double cos_phase[N_MODULES], sin_phase[N_MODULES];

    /* The state the outside world sees (ME: set by the importer; CS: the
     * solver's state interpolated at the communication point). */
    double time;
    double y[N_STATES];

    /* Discrete state of the automaton and bookkeeping for exact outputs. */
    int mode[N_MODULES];
    int switches[N_MODULES];
    int grazing_switches;              /* counted by the co-simulation solver (sensitivities) */
    double stuck_since[N_MODULES];     /* time the current stuck phase began */
    double time_stuck_done[N_MODULES]; /* stuck time of finished phases      */
    double slide_x0[N_MODULES];        /* position where the current slide began */
    double W_friction_done[N_MODULES]; /* dissipation of finished slides     */

    /* Inputs (SPEC section 8): values at time u_t0 and first derivatives, so
     * u(t) = u + du (t - u_t0); du is nonzero only where a co-simulation master
     * gave input derivatives for the current step. */
    double F_ext[N_MODULES], delta_omega[N_MODULES];
    double dF_ext[N_MODULES], ddelta_omega[N_MODULES];
    double u_t0;
    /* delta_omega the velocities currently belong to: where the input differs
     * at a communication point (or an event), its jump is applied first. */
    double delta_omega_applied[N_MODULES];
    bool inputs_changed; /* since the solver last started: it must restart */
    bool absolute_phase; /* y[ITH(i)] is theta_i (Model Exchange), else its advance */
    bool inputs_zero;    /* every input and derivative is 0 (cached; false in Model Exchange) */
    bool sensitivities_restart; /* sensitivities set at a communication point: S = I there (or 0) */
} Model;

/* Parameters of the paper's example (SPEC section 1, g = 10). */
void model_default_parameters(Parameters *p);

/* Writes a message naming the first bad parameter into msg and returns false. */
bool model_check_parameters(const Parameters *p, char *msg, size_t len);

/* Reduce the excitation phases at absolute time t; later calls take tau = t_abs - t. */
void model_set_time_base(Model *model, double t);

/* Friction limits F+ = (M+m) f+ g and F- = (M+m) f- g. */
double model_F_plus(const Parameters *p);
double model_F_minus(const Parameters *p);

/* Resultant force without friction, F_i (SPEC eq. (7)), at t_base + tau. */
void model_forces(const Model *model, double tau, const double *y, double *F);

/* dy/dt at t_base + tau for the current modes. */
void model_derivatives(const Model *model, double tau, const double *y, double *dy);

/* Continuous indicators, nonzero away from every switching surface:
 * stuck:    F_i - F+ and F_i + F-;
 * forward:  v_i + v_eps and 1;   backward: v_i - v_eps and -1. */
void model_event_indicators(const Model *model, double tau, const double *y, double *z);

/* Time derivatives of the indicators at t_base + tau; the co-simulation solver
 * uses them to find an indicator's extremum inside a step, where a brief
 * crossing and return would be invisible to a sign test at sample points. */
void model_event_indicator_rates(const Model *model, double tau, const double *y, double *dz);

/* Input values at absolute time t. */
double model_delta_omega(const Model *model, int i, double t);
double model_F_ext(const Model *model, int i, double t);

/* True when every input and input derivative is 0 (co-simulation): then the
 * input-driven states have derivative exactly 0. */
bool model_inputs_zero(const Model *model);

/* A jump of delta_omega at absolute time t (SPEC section 8): xi stays, xi_dot
 * jumps by b (delta omega) cos(theta), and module i's momentum
 * (M+m) v + m xi_dot is kept, so v jumps by -m b (delta omega) cos(theta)/(M+m);
 * W_actuator takes the jump of the kinetic energy (the drive's impulsive work).
 * A stuck module that gets a velocity starts to slide; modes follow the new
 * velocities.  Returns true when y changed. */
bool model_apply_input_jumps(Model *model, double t, double *y);

/* After a communication step that ended at t: the inputs are held at their
 * (extrapolated) values there and input derivatives are cleared. */
void model_hold_inputs(Model *model, double t);

/* Start of a run: modes of modules at rest chosen from F_i(t0) by the rest rule. */
void model_initialize(Model *model, double t0);

/* True when every module is strictly inside the domain of its mode, as told by
 * the indicators z: stuck needs z0 < 0 < z1, forward z0 > 0, backward z0 < 0. */
bool model_modes_consistent(const Model *model, const double *z);

/* The automaton's transitions at t_base + tau for state y (which it may change:
 * a module coming to rest gets v = 0 exactly).  Decisions use the event
 * indicators evaluated exactly as the caller evaluated them when it located the
 * event (same base, same tau), so a located crossing always switches.  Applies
 * every module's transition at once: simultaneous switches are one event.
 * Returns the number of modules that changed mode; *y_changed tells whether y
 * was modified. */
int model_update_modes(Model *model, double tau, double *y, bool *y_changed);

/* Exact directional derivative of model_derivatives at (model->time, model->y)
 * for the current modes: ddy = J_y dy + J_F dF_ext + J_w ddelta_omega (each
 * seed N_STATES or N_MODULES long).  Positions and velocities enter linearly,
 * the drive phases through sin and cos. */
void model_derivatives_directional(const Model *model, const double *dy, const double *dF_ext,
                                   const double *ddelta_omega, double *ddy);

/* d f / d y of the positions and velocities (rows and columns 0..N_SENS-1,
 * row-major) for the current modes: constant within a mode combination, since
 * springs, drive and loads enter the accelerations linearly or not through y.
 * A stuck module's rows are 0 (x_i and v_i do not move). */
void model_sensitivity_jacobian(const Model *model, double *A);

/* Index in the state vector of the state with value reference vr (or of the
 * state whose derivative has value reference vr, with derivative = true); -1 if none. */
int model_state_index(unsigned vr, bool derivative);
/* Module (0-based) of input vr, and whether it is a delta_omega; -1 if no input. */
int model_input_index(unsigned vr, bool *is_delta_omega);

/* Outputs computed from the visible state (model->time, model->y). */
typedef struct {
    double R[N_MODULES], F[N_MODULES], F_spring[N_MODULES], xi[N_MODULES];
    double dx[N_MODULES], dv[N_MODULES], theta[N_MODULES], dtheta[N_MODULES];
    double time_stuck[N_MODULES], P_friction[N_MODULES], P_actuator[N_MODULES];
    double X, V, eta[N_MODULES], W_friction, dW_actuator, dW_external;
} Outputs;

void model_outputs(const Model *model, Outputs *out);

/* ---- variables by value reference (the API layers hold no variable list) ---- */

typedef enum {
    VAR_OK = 0,
    VAR_UNKNOWN,      /* no variable of this type has this value reference */
    VAR_NOT_SETTABLE, /* exists, but cannot be set (now) */
    VAR_INVALID       /* the value was refused; msg says why */
} VarStatus;

/* Name of the variable with value reference vr into buf; false if there is none. */
bool model_variable_name(unsigned vr, char *buf, size_t len);

/* Real variable vr; out holds model_outputs() of the same model. */
VarStatus model_get_real(const Model *model, const Outputs *out, unsigned vr, double *value);
VarStatus model_get_integer(const Model *model, unsigned vr, int *value);

/* When a Real is set: before initialization (parameters, start values and
 * inputs), at an event or communication point (inputs: a jump of delta_omega
 * is applied there), or in continuous time (ME: inputs follow without jumps). */
typedef enum { SET_BEFORE_INIT, SET_AT_EVENT, SET_CONTINUOUS } SetPhase;

/* Set Real variable vr.  Parameters and start values only before
 * initialization, inputs always.  A refused value leaves the model unchanged
 * and explains itself in msg. */
VarStatus model_set_real(Model *model, unsigned vr, double value, SetPhase phase, char *msg, size_t len);

/* Set Integer parameter vr (sensitivities: before initialization, or at a
 * communication point, where setting it to 1 restarts the sensitivities). */
VarStatus model_set_integer(Model *model, unsigned vr, int value, SetPhase phase, char *msg, size_t len);

/* First time derivative of an input for the next communication step (order 1 only). */
VarStatus model_set_input_derivative(Model *model, unsigned vr, int order, double value, char *msg, size_t len);

/* The experiment's tolerance, unless the parameter was set explicitly. */
bool model_setup_tolerance(Model *model, double tolerance, char *msg, size_t len);

#endif
