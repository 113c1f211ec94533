/*
 * What the ARKODE and CVODE adapters share (internal to solver/): the solver-owned state array
 * wrapped as an N_Vector, one SUNContext per solver (no globals), the rhs/root trampolines that
 * turn N_Vectors back into plain arrays, an error handler that keeps SUNDIALS' text instead of
 * printing it, and the bookkeeping for the last step, statistics and failure messages.
 *
 * n == 0: SUNDIALS cannot integrate zero states. Without roots the adapter simply jumps to
 * t_limit ("jump" mode, no SUNDIALS object at all). With roots it integrates one dummy state
 * x' = 0 so that SUNDIALS' root finding still works on time-only root functions; the caller never
 * sees the dummy state.
 */
#ifndef LIMBER_SUN_ADAPTER_H
#define LIMBER_SUN_ADAPTER_H

#include "solver/solver.h"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

/* Describes one SUNDIALS return flag: its symbolic name and a phrase for messages. */
typedef struct lb__sun_flag {
    int flag;
    const char *name;
    const char *text;
} lb__sun_flag;

typedef struct lb__sun_base {
    const char *solver_name; /* "dopri5", "bdf", ... */
    const char *module;      /* "ARKODE" or "CVODE", for messages */
    lb_ode ode;
    int n_sun;      /* states SUNDIALS integrates: max(n, 1) */
    int jump;       /* n == 0 and no roots: no SUNDIALS object, step jumps to t_limit */
    int after_root; /* last step returned a root: SUNDIALS' internal time is past b->t */
    double t;       /* time of the state in x (end of the last step) */
    double t_prev;  /* start of the last step */
    double *x;      /* n_sun values, wrapped by y */
    int *root_flags;
    lb_allocator alloc; /* of x and root_flags (and the solver struct around the base) */
    SUNContext ctx;
    N_Vector y;   /* wraps x */
    N_Vector dky; /* array pointer re-aimed at the caller's buffer by dense output */
    long rhs_evals, root_evals;
    long steps_before, rejected_before; /* counters of SUNDIALS objects dropped by ReInit */
    double rtol, atol;
    char sun_msg[256]; /* last error text SUNDIALS reported */
    char msg[512];
} lb__sun_base;

/* Validate, copy x0 and allocate the arrays, context and vectors. Returns 0, or -1 with a message
 * in msg (the base is then already released). */
int lb__sun_base_init(lb__sun_base *b, const char *solver_name, const char *module,
                      const lb_ode *ode, const lb_solver_settings *set, double t0, const double *x0,
                      char *msg, size_t msg_size);
/* Release what lb__sun_base_init allocated; safe on a zeroed base. */
void lb__sun_base_free(lb__sun_base *b);

/* Trampolines with the ARKRhsFn/CVRhsFn and ARKRootFn/CVRootFn signature; user data is the base. */
int lb__sun_rhs(double t, N_Vector y, N_Vector ydot, void *data);
int lb__sun_roots(double t, N_Vector y, double *g, void *data);
/* Error handler with the ARKErrHandlerFn/CVErrHandlerFn signature: stores, never prints. */
void lb__sun_error(int code, const char *module, const char *function, char *text, void *data);

/* Check t_limit before a step; returns 0 or -1 with the message set. */
int lb__sun_check_limit(lb__sun_base *b, double t_limit);
/* Format "<MODULE> failed at t = ...: <text> (<NAME>)" plus SUNDIALS' own words. */
void lb__sun_fail(lb__sun_base *b, const lb__sun_flag *table, int flag, double t);
/* Check t for dense output against the last step; 1 when x is the answer (t is the step end or
 * n == 0, already handled), 0 to go on interpolating, -1 out of range (message set). */
int lb__sun_dense_check(lb__sun_base *b, double t, double *x);
void lb__sun_roots_copy(const lb__sun_base *b, int *flags);
/* Jump mode: advance time to t_limit; no state to integrate. */
lb_step_result lb__sun_jump(lb__sun_base *b, double t_limit, double *t_out);
/* Record a successful step that ended at t_new. */
void lb__sun_advanced(lb__sun_base *b, double t_new);
/* Copy x into the state at time t (reset), restoring the dummy state when n == 0. */
void lb__sun_set_state(lb__sun_base *b, double t, const double *x);

#endif /* LIMBER_SUN_ADAPTER_H */
