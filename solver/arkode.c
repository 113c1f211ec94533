/*
 * dopri5: ARKODE's explicit stepper (ERKStep) with the Dormand-Prince 5(4) table, scalar
 * tolerances, one internal step per call, SUNDIALS' stop time so no step passes t_limit, the
 * ARKODE Hermite interpolant for dense output and ARKODE root finding.
 */
#include "solver/solver.h"
#include "solver/solver_ops.h"
#include "solver/sun_adapter.h"

#include <arkode/arkode.h>
#include <arkode/arkode_erkstep.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Default for settings.max_steps == 0. */
#define DEFAULT_MAX_STEPS 1000000L
/* ERKStep cannot retry a step the rhs discarded (it returns ARK_UNREC_RHSFUNC_ERR), so the
 * adapter restarts the step with a quarter of the step size, up to this many times; CVODE does
 * the same internally (factor 0.25, 10 tries). */
#define MAX_DISCARD_RETRIES 10
/* Hermite interpolant degree. Measured on test_solver's oscillator at rtol 1e-8: degree 3 (no
 * extra rhs) left dense errors 20-35x the step-end error; degree 4 keeps them within 2x at the
 * price of one rhs evaluation per dense call; degree 5 gave the same numbers as 4. */
#define DENSE_DEGREE 4

typedef struct ark_solver {
    lb__sun_base base;
    void *mem;
    double h_hint;   /* settings.h: the initial step hint restored after a retry */
    double *x_start; /* state at the start of the step being tried, for retries */
} ark_solver;

static const lb__sun_flag ark_flags[] = {
    {ARK_TOO_MUCH_WORK, "ARK_TOO_MUCH_WORK", "too many internal steps"},
    {ARK_TOO_MUCH_ACC, "ARK_TOO_MUCH_ACC", "the requested accuracy could not be reached"},
    {ARK_ERR_FAILURE, "ARK_ERR_FAILURE",
     "the error test failed repeatedly or with the minimum step size"},
    {ARK_CONV_FAILURE, "ARK_CONV_FAILURE", "the solver convergence failed repeatedly"},
    {ARK_RHSFUNC_FAIL, "ARK_RHSFUNC_FAIL", "the right-hand side failed unrecoverably"},
    {ARK_FIRST_RHSFUNC_ERR, "ARK_FIRST_RHSFUNC_ERR",
     "the right-hand side failed at the first call"},
    {ARK_REPTD_RHSFUNC_ERR, "ARK_REPTD_RHSFUNC_ERR", "the right-hand side kept discarding steps"},
    {ARK_UNREC_RHSFUNC_ERR, "ARK_UNREC_RHSFUNC_ERR",
     "the right-hand side discarded a step that could not be retried"},
    {ARK_RTFUNC_FAIL, "ARK_RTFUNC_FAIL", "a root function failed"},
    {ARK_MEM_FAIL, "ARK_MEM_FAIL", "out of memory"},
    {ARK_MEM_NULL, "ARK_MEM_NULL", "no solver memory"},
    {ARK_ILL_INPUT, "ARK_ILL_INPUT", "an input was illegal"},
    {ARK_NO_MALLOC, "ARK_NO_MALLOC", "the solver was not allocated"},
    {ARK_BAD_K, "ARK_BAD_K", "bad derivative order for dense output"},
    {ARK_BAD_T, "ARK_BAD_T", "time outside the last step for dense output"},
    {ARK_BAD_DKY, "ARK_BAD_DKY", "no dense output vector"},
    {ARK_TOO_CLOSE, "ARK_TOO_CLOSE", "the stop time is too close to the current time"},
    {ARK_VECTOROP_ERR, "ARK_VECTOROP_ERR", "a vector operation failed"},
    {ARK_INTERP_FAIL, "ARK_INTERP_FAIL", "the interpolation module failed"},
    {0, NULL, NULL},
};

static ark_solver *ark_of(lb_solver *s)
{
    return (ark_solver *)s;
}

static const ark_solver *ark_of_const(const lb_solver *s)
{
    return (const ark_solver *)s;
}

/* Options that ERKStepCreate needs once; ReInit keeps them. */
static int ark_configure(ark_solver *a, const lb_solver_settings *set)
{
    lb__sun_base *b = &a->base;
    void *m = a->mem;
    int rc = ERKStepSetErrHandlerFn(m, lb__sun_error, b);
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetUserData(m, b);
    }
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetTableNum(m, ARKODE_DORMAND_PRINCE_7_4_5);
    }
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSStolerances(m, b->rtol, b->atol);
    }
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetMaxNumSteps(m, set->max_steps > 0 ? set->max_steps : DEFAULT_MAX_STEPS);
    }
    if (rc == ARK_SUCCESS && set->max_step > 0.0) {
        rc = ERKStepSetMaxStep(m, set->max_step);
    }
    if (rc == ARK_SUCCESS && set->h > 0.0) {
        rc = ERKStepSetInitStep(m, set->h);
    }
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetInterpolantType(m, ARK_INTERP_HERMITE);
    }
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetInterpolantDegree(m, DENSE_DEGREE);
    }
    if (rc == ARK_SUCCESS && b->ode.n_roots > 0) {
        rc = ERKStepRootInit(m, b->ode.n_roots, lb__sun_roots);
        if (rc == ARK_SUCCESS) {
            rc = ERKStepSetNoInactiveRootWarn(m);
        }
    }
    return rc;
}

static void ark_destroy(lb_solver *s)
{
    ark_solver *a = ark_of(s);
    lb_allocator al;
    if (a == NULL) {
        return;
    }
    al = a->base.alloc;
    if (a->mem != NULL) {
        ERKStepFree(&a->mem);
    }
    lb__sun_base_free(&a->base);
    lb__solver_free(&al, a->x_start);
    lb__solver_free(&al, a);
}

static lb_solver *ark_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                             const double *x0, char *msg, size_t msg_size)
{
    lb_allocator al = lb__solver_allocator(set ? set->alloc : NULL);
    ark_solver *a = lb__solver_alloc(&al, sizeof *a);
    int rc;
    if (a == NULL) {
        snprintf(msg, msg_size, "dopri5: out of memory");
        return NULL;
    }
    if (lb__sun_base_init(&a->base, "dopri5", "ARKODE", ode, set, t0, x0, msg, msg_size) != 0) {
        lb__solver_free(&al, a);
        return NULL;
    }
    if (a->base.jump) {
        return (lb_solver *)a;
    }
    a->h_hint = set->h;
    a->x_start = lb__solver_alloc(&al, (size_t)a->base.n_sun * sizeof *a->x_start);
    if (a->x_start == NULL) {
        snprintf(msg, msg_size, "dopri5: out of memory");
        goto fail;
    }
    a->mem = ERKStepCreate(lb__sun_rhs, t0, a->base.y, a->base.ctx);
    if (a->mem == NULL) {
        snprintf(msg, msg_size, "dopri5: ERKStepCreate failed (out of memory?)");
        goto fail;
    }
    rc = ark_configure(a, set);
    if (rc != ARK_SUCCESS) {
        lb__sun_fail(&a->base, ark_flags, rc, t0);
        snprintf(msg, msg_size, "dopri5: setup: %s", a->base.msg);
        goto fail;
    }
    return (lb_solver *)a;

fail:
    ark_destroy((lb_solver *)a);
    return NULL;
}

static int ark_evolve(ark_solver *a, double t_limit, double *tret)
{
    int rc = ERKStepSetStopTime(a->mem, t_limit);
    if (rc == ARK_SUCCESS) {
        rc = ERKStepEvolve(a->mem, t_limit, a->base.y, tret, ARK_ONE_STEP);
    }
    return rc;
}

/* Restart the step from (b->t, x_start) with a quarter of the step that was discarded. */
static int ark_retry(ark_solver *a, double t_limit, double *tret)
{
    lb__sun_base *b = &a->base;
    double h = 0.0;
    int rc;
    ERKStepGetCurrentStep(a->mem, &h);
    h = fabs(h);
    if (!(h > 0.0) || h > t_limit - b->t) {
        h = t_limit - b->t;
    }
    memcpy(b->x, a->x_start, (size_t)b->n_sun * sizeof *b->x);
    b->sun_msg[0] = '\0';
    rc = ERKStepReset(a->mem, b->t, b->y);
    if (rc == ARK_SUCCESS) {
        rc = ERKStepSetInitStep(a->mem, 0.25 * h);
    }
    if (rc == ARK_SUCCESS) {
        rc = ark_evolve(a, t_limit, tret);
    }
    return rc;
}

static int ark_reset(lb_solver *s, double t, const double *x);

/* After a root SUNDIALS has already integrated past it. A t_limit behind that internal time
 * cannot become a stop time, so restart at the root, which is on the trajectory: only the work
 * of the rest of that step is lost. */
static int ark_catch_up(ark_solver *a, double t_limit)
{
    lb__sun_base *b = &a->base;
    double t_internal = b->t;
    if (!b->after_root) {
        return 0;
    }
    b->after_root = 0;
    ERKStepGetCurrentTime(a->mem, &t_internal);
    if (t_limit >= t_internal) {
        return 0;
    }
    return ark_reset((lb_solver *)a, b->t, b->x);
}

static lb_step_result ark_step(lb_solver *s, double t_limit, double *t_out)
{
    ark_solver *a = ark_of(s);
    lb__sun_base *b = &a->base;
    double tret = b->t;
    int rc, tries;

    if (lb__sun_check_limit(b, t_limit) != 0) {
        return LB_STEP_FAIL;
    }
    if (b->jump) {
        return lb__sun_jump(b, t_limit, t_out);
    }
    if (ark_catch_up(a, t_limit) != 0) {
        return LB_STEP_FAIL;
    }
    b->sun_msg[0] = '\0';
    memcpy(a->x_start, b->x, (size_t)b->n_sun * sizeof *b->x);
    rc = ark_evolve(a, t_limit, &tret);
    for (tries = 0; rc == ARK_UNREC_RHSFUNC_ERR && tries < MAX_DISCARD_RETRIES; tries++) {
        rc = ark_retry(a, t_limit, &tret);
    }
    if (tries > 0) {
        ERKStepSetInitStep(a->mem, a->h_hint); /* later resets estimate h0 again */
    }
    if (rc < 0) {
        lb__sun_fail(b, ark_flags, rc, tret);
        return LB_STEP_FAIL;
    }
    /* ARKODE reports the stop time itself on ARK_TSTOP_RETURN; force it bit for bit. */
    lb__sun_advanced(b, rc == ARK_TSTOP_RETURN ? t_limit : tret);
    *t_out = b->t;
    if (rc == ARK_ROOT_RETURN) {
        b->after_root = 1;
        ERKStepGetRootInfo(a->mem, b->root_flags);
        return LB_STEP_ROOT;
    }
    return LB_STEP_OK;
}

static const double *ark_state(lb_solver *s)
{
    return ark_of(s)->base.x;
}

static int ark_dense(lb_solver *s, double t, double *x)
{
    ark_solver *a = ark_of(s);
    lb__sun_base *b = &a->base;
    int rc = lb__sun_dense_check(b, t, x);
    if (rc != 0) {
        return rc < 0 ? -1 : 0;
    }
    N_VSetArrayPointer(x, b->dky);
    rc = ERKStepGetDky(a->mem, t, 0, b->dky);
    if (rc != ARK_SUCCESS) {
        lb__sun_fail(b, ark_flags, rc, t);
        return -1;
    }
    return 0;
}

static int ark_reset(lb_solver *s, double t, const double *x)
{
    ark_solver *a = ark_of(s);
    lb__sun_base *b = &a->base;
    long steps = 0, fails = 0;
    int rc;
    lb__sun_set_state(b, t, x);
    if (b->jump) {
        return 0;
    }
    /* ReInit zeroes SUNDIALS' counters; keep the totals. */
    ERKStepGetNumSteps(a->mem, &steps);
    ERKStepGetNumErrTestFails(a->mem, &fails);
    b->steps_before += steps;
    b->rejected_before += fails;
    b->sun_msg[0] = '\0';
    rc = ERKStepReInit(a->mem, lb__sun_rhs, t, b->y);
    if (rc != ARK_SUCCESS) {
        lb__sun_fail(b, ark_flags, rc, t);
        return -1;
    }
    return 0;
}

static void ark_roots_found(lb_solver *s, int *flags)
{
    lb__sun_roots_copy(&ark_of(s)->base, flags);
}

static void ark_stats(const lb_solver *s, lb_solver_stats *out)
{
    const ark_solver *a = ark_of_const(s);
    long steps = 0, fails = 0;
    if (a->mem != NULL) {
        ERKStepGetNumSteps(a->mem, &steps);
        ERKStepGetNumErrTestFails(a->mem, &fails);
    }
    out->steps = a->base.steps_before + steps;
    out->rejected = a->base.rejected_before + fails;
    out->rhs_evals = a->base.rhs_evals;
    out->root_evals = a->base.root_evals;
    out->jac_evals = 0; /* explicit: no Jacobian */
}

static const char *ark_message(const lb_solver *s)
{
    return ark_of_const(s)->base.msg;
}

/* ARKODE 6.4's vectors for ERKStep with the Dormand-Prince table: its seven stage derivatives,
 * the integrator's ewt, yn, fn and tempv1-4 (rwt is ewt without a mass matrix), the Hermite
 * interpolation's four; root finding's three values and three flags per function; and the
 * adapter's copies. */
static void ark_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac, lb_linear_solver linsol,
                       lb_solver_memory *out)
{
    size_t n_sun = n > 0 ? n : 1;
    (void)jac;
    (void)linsol;
    memset(out, 0, sizeof *out);
    lb__solver_memory_add(out, sizeof(ark_solver), 1);
    lb__solver_memory_add(out, n_sun, sizeof(double));
    lb__solver_memory_add(out, n_roots > 0 ? n_roots : 1, sizeof(int));
    if (n == 0 && n_roots == 0) {
        return;
    }
    lb__solver_memory_add(out, 1 + 7 + 7 + 4, n_sun * sizeof(double)); /* x_start, then ARKODE's */
    lb__solver_memory_add(out, 3 * n_roots, sizeof(double) + sizeof(int));
}

const lb_solver_ops lb__solver_dopri5 = {
    .name = "dopri5",
    .variable_step = 1,
    .create = ark_create,
    .step = ark_step,
    .state = ark_state,
    .dense = ark_dense,
    .reset = ark_reset,
    .roots_found = ark_roots_found,
    .stats = ark_stats,
    .message = ark_message,
    .destroy = ark_destroy,
    .memory = ark_memory,
};
