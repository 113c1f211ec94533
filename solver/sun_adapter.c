/*
 * Shared plumbing of the SUNDIALS adapters; see sun_adapter.h.
 */
#include "solver/sun_adapter.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Tolerances used when the settings leave them at 0. */
#define DEFAULT_RTOL 1e-6
#define DEFAULT_ATOL 1e-9

static int check_inputs(const char *solver_name, const lb_ode *ode, const lb_solver_settings *set,
                        const double *x0, char *msg, size_t msg_size)
{
    if (ode == NULL || set == NULL || ode->n < 0 || ode->n_roots < 0 ||
        (ode->n > 0 && (ode->rhs == NULL || x0 == NULL)) ||
        (ode->n_roots > 0 && ode->roots == NULL)) {
        snprintf(msg, msg_size, "%s: invalid ODE description", solver_name);
        return -1;
    }
    if (!(set->rtol >= 0.0) || !(set->atol >= 0.0) || !(set->h >= 0.0) || !(set->max_step >= 0.0) ||
        set->max_steps < 0) {
        snprintf(msg, msg_size,
                 "%s: invalid settings (rtol = %g, atol = %g, h = %g, max_step = %g, "
                 "max_steps = %ld; none may be negative)",
                 solver_name, set->rtol, set->atol, set->h, set->max_step, set->max_steps);
        return -1;
    }
    return 0;
}

int lb__sun_base_init(lb__sun_base *b, const char *solver_name, const char *module,
                      const lb_ode *ode, const lb_solver_settings *set, double t0, const double *x0,
                      char *msg, size_t msg_size)
{
    memset(b, 0, sizeof *b);
    if (check_inputs(solver_name, ode, set, x0, msg, msg_size) != 0) {
        return -1;
    }
    b->alloc = lb__solver_allocator(set->alloc);
    b->solver_name = solver_name;
    b->module = module;
    b->ode = *ode;
    b->n_sun = ode->n > 0 ? ode->n : 1;
    b->jump = ode->n == 0 && ode->n_roots == 0;
    b->rtol = set->rtol > 0.0 ? set->rtol : DEFAULT_RTOL;
    b->atol = set->atol > 0.0 ? set->atol : DEFAULT_ATOL;
    b->x = lb__solver_alloc(&b->alloc, (size_t)b->n_sun * sizeof *b->x);
    b->root_flags = lb__solver_alloc(&b->alloc, (size_t)(ode->n_roots > 0 ? ode->n_roots : 1) *
                                                    sizeof *b->root_flags);
    if (b->x == NULL || b->root_flags == NULL) {
        goto nomem;
    }
    lb__sun_set_state(b, t0, x0);
    if (b->jump) {
        return 0;
    }
    if (SUNContext_Create(NULL, &b->ctx) != 0) {
        goto nomem;
    }
    b->y = N_VMake_Serial(b->n_sun, b->x, b->ctx);
    b->dky = N_VMake_Serial(b->n_sun, b->x, b->ctx);
    if (b->y == NULL || b->dky == NULL) {
        goto nomem;
    }
    return 0;

nomem:
    snprintf(msg, msg_size, "%s: out of memory", solver_name);
    lb__sun_base_free(b);
    return -1;
}

void lb__sun_base_free(lb__sun_base *b)
{
    if (b->dky != NULL) {
        N_VDestroy(b->dky);
    }
    if (b->y != NULL) {
        N_VDestroy(b->y);
    }
    if (b->ctx != NULL) {
        SUNContext_Free(&b->ctx);
    }
    lb__solver_free(&b->alloc, b->x);
    lb__solver_free(&b->alloc, b->root_flags);
    b->dky = b->y = NULL;
    b->x = NULL;
    b->root_flags = NULL;
}

int lb__sun_rhs(double t, N_Vector y, N_Vector ydot, void *data)
{
    lb__sun_base *b = data;
    if (b->ode.n == 0) {
        NV_Ith_S(ydot, 0) = 0.0; /* the dummy state that keeps root finding alive */
        return 0;
    }
    b->rhs_evals++;
    return b->ode.rhs(b->ode.user, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

int lb__sun_roots(double t, N_Vector y, double *g, void *data)
{
    lb__sun_base *b = data;
    b->root_evals++;
    return b->ode.roots(b->ode.user, t, N_VGetArrayPointer(y), g);
}

void lb__sun_error(int code, const char *module, const char *function, char *text, void *data)
{
    lb__sun_base *b = data;
    /* Warnings (positive codes, e.g. "t + h = t") are dropped: the engine has no channel for
     * them here and hot loops must not print. */
    if (code > 0) {
        return;
    }
    (void)module;
    snprintf(b->sun_msg, sizeof b->sun_msg, "%s says: %s", function, text);
}

int lb__sun_check_limit(lb__sun_base *b, double t_limit)
{
    if (t_limit > b->t) {
        return 0;
    }
    snprintf(b->msg, sizeof b->msg,
             "%s: step requested up to t = %.17g, which is not after the current t = %.17g",
             b->solver_name, t_limit, b->t);
    return -1;
}

void lb__sun_fail(lb__sun_base *b, const lb__sun_flag *table, int flag, double t)
{
    char unknown[48];
    const char *name = NULL, *text = "unexpected return flag";
    int i;
    for (i = 0; table[i].name != NULL; i++) {
        if (table[i].flag == flag) {
            name = table[i].name;
            text = table[i].text;
            break;
        }
    }
    if (name == NULL) {
        snprintf(unknown, sizeof unknown, "flag %d", flag);
        name = unknown;
    }
    /* SUNDIALS' own sentence (kept by lb__sun_error) adds the step size and similar detail. */
    snprintf(b->msg, sizeof b->msg, "%s failed at t = %.9g: %s (%s)%s%s", b->module, t, text, name,
             b->sun_msg[0] != '\0' ? ". " : "", b->sun_msg);
}

int lb__sun_dense_check(lb__sun_base *b, double t, double *x)
{
    const double fuzz = 1e-12 * (fabs(b->t) + fabs(b->t - b->t_prev));
    if (t < b->t_prev - fuzz || t > b->t + fuzz) {
        snprintf(b->msg, sizeof b->msg,
                 "%s: dense output requested at t = %.17g outside the last step [%.17g, %.17g]",
                 b->solver_name, t, b->t_prev, b->t);
        return -1;
    }
    if (b->ode.n == 0) {
        return 1;
    }
    if (t == b->t) {
        memcpy(x, b->x, (size_t)b->ode.n * sizeof *x);
        return 1;
    }
    return 0;
}

void lb__sun_roots_copy(const lb__sun_base *b, int *flags)
{
    int i;
    for (i = 0; i < b->ode.n_roots; i++) {
        flags[i] = b->root_flags[i];
    }
}

lb_step_result lb__sun_jump(lb__sun_base *b, double t_limit, double *t_out)
{
    lb__sun_advanced(b, t_limit);
    b->steps_before++;
    *t_out = t_limit;
    return LB_STEP_OK;
}

void lb__sun_advanced(lb__sun_base *b, double t_new)
{
    int i;
    b->t_prev = b->t;
    b->t = t_new;
    for (i = 0; i < b->ode.n_roots; i++) {
        b->root_flags[i] = 0;
    }
}

void lb__sun_set_state(lb__sun_base *b, double t, const double *x)
{
    if (b->ode.n > 0 && x != b->x) {
        memcpy(b->x, x, (size_t)b->ode.n * sizeof *x);
    } else if (b->ode.n == 0) {
        b->x[0] = 0.0;
    }
    b->t = b->t_prev = t;
    b->after_root = 0;
}
