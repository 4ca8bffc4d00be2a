/* Co-simulation solver: Dormand-Prince 5(4) with its continuous extension, and
 * state events located by root finding on that dense output.
 *
 * The integrator keeps its own step grid, independent of the communication
 * points: a communication point inside a step is served by interpolation, so
 * the trajectory does not depend on the communication step size. */
#ifndef VIBRODRIVE_SOLVER_H
#define VIBRODRIVE_SOLVER_H

#include <stdbool.h>

#include "model.h"

typedef struct {
    double t;              /* time of y */
    double y[N_STATES];
    double k1[N_STATES];   /* f(t, y), valid unless an event just changed the modes */
    bool k1_valid;
    double h;              /* proposed next step */
    double h_max;

    /* dense output of the last accepted step, valid on [t_prev, t] */
    double t_prev, h_dense;
    double rc[5][N_STATES];
    int n_dense;           /* states that move over it; the rest are constant */
    bool dense_valid;

    bool event_pending;    /* an indicator crossed at t: switch before moving on */
    double event_tau;      /* t - t_prev of that crossing, as the root finder saw it */
    double last_event_t;
    int events_at_instant;
    /* event-rate guard: events since window_t0, the start of the current window
     * (one period of the fastest oscillation), and each module's switch count there */
    double window_t0;
    int window_events;
    int window_switches[N_MODULES];

    long steps, rejected, events;

    /* Sensitivities, with the parameter sensitivities = 1 (SPEC section 9): the
     * matrix S = d y(t) / d y(t_start) of the positions and velocities (N_SENS,
     * row-major), t_start the end of initialization.  Between two switches the
     * modes are fixed and S' = A S with A constant, so S(t) = exp(A (t - t_seg))
     * S(t_seg) exactly, t_seg the last switch; each switch multiplies S by its
     * saltation matrix.  The trajectory (steps, events, y) is the same bit for
     * bit with or without them. */
    double S_seg[N_SENS * N_SENS];  /* at t_seg, after its switch */
    double t_seg;
    double S_out[N_SENS * N_SENS];  /* at the communication point model->time */
} Solver;

void solver_start(Solver *s, Model *model, double t0);

/* Advance to t_end and leave the state at t_end in model->time/model->y.
 * Returns false with a message on failure. */
bool solver_advance(Solver *s, Model *model, double t_end, char *msg, size_t len);

/* The same, but stopping at the first located mode switch before t_end: then
 * *event is true and model->time/model->y are the switching instant and the
 * state there, before the switch (FMI 3 early return). */
bool solver_advance_to_event(Solver *s, Model *model, double t_end, bool *event, char *msg, size_t len);

/* sensitivity[k] (value reference VR_SENSITIVITY_BASE + k) at the communication
 * point: S_out; 0 unless sensitivities = 1 in co-simulation.  False if vr is not one. */
bool solver_get_real(const Solver *s, unsigned vr, double *value);

/* Apply the switch an early return stopped at (FMI 3 event mode). */
bool solver_handle_pending(Solver *s, Model *model, bool *y_changed, char *msg, size_t len);

#endif
