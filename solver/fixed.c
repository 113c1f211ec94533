/*
 * Fixed-step explicit integrators: euler (order 1), heun (explicit trapezoid, order 2) and rk4
 * (the classic four-stage method, order 4).
 *
 * Every work array is allocated in create; step, dense and reset never allocate. Time follows a
 * grid t = origin + k*h with an integer counter, so thousands of steps do not accumulate
 * round-off in t. A step that would pass t_limit (or stop within 1e-10*h of it, which would leave
 * a sliver step) lands exactly on t_limit instead; the grid keeps its origin, so the step after
 * an off-grid limit is the short one back onto the grid.
 *
 * Dense output is a cubic Hermite interpolant over the last step (linear for euler) built from
 * x and f at both ends. f at the end of a step is computed only when dense output asks for it and
 * is then reused as the first stage of the next step, so dense output costs at most one rhs
 * evaluation per step and none when it is not used. reset() drops that cached value because the
 * state may have jumped.
 *
 * Fixed-step solvers do no root finding: roots_found() always reports no roots.
 */
#include "solver/solver.h"
#include "solver/solver_ops.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum fixed_method { METHOD_EULER, METHOD_HEUN, METHOD_RK4 } fixed_method;

typedef struct fixed_solver {
    lb_allocator alloc; /* of block and of the struct */
    fixed_method method;
    const char *name;
    lb_ode ode;
    double h;
    double t;      /* end of the last step: the current time */
    double t_prev; /* start of the last step (== t before the first step and after reset) */
    double grid_origin;
    long grid_k;
    /* Rotating buffers, n values each, all carved from one allocation. */
    double *x;      /* state at t */
    double *x_prev; /* state at t_prev */
    double *x_new;  /* the step under construction */
    double *f_now;  /* f(t, x), valid when f_now_valid */
    double *f_prev; /* f(t_prev, x_prev): the first stage of the last step */
    double *k2, *k3, *k4, *xs;
    double *kb;    /* stage derivatives: the engine's dx buffer when it offers one, else k3 */
    double *block; /* the allocation all slices above point into */
    int f_now_valid;
    lb_solver_stats stats;
    char msg[256];
} fixed_solver;

static fixed_solver *fixed_of(lb_solver *s)
{
    return (fixed_solver *)s;
}

static const fixed_solver *fixed_of_const(const lb_solver *s)
{
    return (const fixed_solver *)s;
}

/* One rhs evaluation with the failure text the engine will show. */
static int eval_rhs(fixed_solver *f, double t, const double *x, double *dx)
{
    int rc;
    f->stats.rhs_evals++;
    rc = f->ode.rhs(f->ode.user, t, x, dx);
    if (rc > 0) {
        snprintf(f->msg, sizeof f->msg,
                 "right-hand side discarded the step at t = %.9g (fixed-step solvers cannot retry)",
                 t);
    } else if (rc < 0) {
        snprintf(f->msg, sizeof f->msg, "right-hand side failed at t = %.9g", t);
    }
    return rc;
}

/* f at the current point, computed once per step and shared by dense output and the next step. */
static int ensure_f_now(fixed_solver *f)
{
    int rc;
    if (f->f_now_valid) {
        return 0;
    }
    rc = eval_rhs(f, f->t, f->x, f->f_now);
    if (rc != 0) {
        return rc;
    }
    f->f_now_valid = 1;
    return 0;
}

/* out = x + a * k over n values. The work buffers never overlap, and restrict says so to the
 * compiler. */
static void axpy(int n, const double *restrict x, double a, const double *restrict k,
                 double *restrict out)
{
    int i;
    for (i = 0; i < n; i++) {
        out[i] = x[i] + a * k[i];
    }
}

/* out = x + a * (k1 + k2). */
static void combine2(int n, const double *restrict x, double a, const double *restrict k1,
                     const double *restrict k2, double *restrict out)
{
    int i;
    for (i = 0; i < n; i++) {
        out[i] = x[i] + a * (k1[i] + k2[i]);
    }
}

/* Stage states go to xs and stage derivatives to kb; with the engine's buffers (lb_ode.x_buf,
 * dx_buf) no evaluation copies anything. Stage derivatives are accumulated into acc as they
 * come, so one derivative buffer is enough. */
static int stages_heun(fixed_solver *f, double hs)
{
    int rc;
    axpy(f->ode.n, f->x, hs, f->f_now, f->xs);
    rc = eval_rhs(f, f->t + hs, f->xs, f->kb);
    if (rc != 0) {
        return rc;
    }
    combine2(f->ode.n, f->x, 0.5 * hs, f->f_now, f->kb, f->x_new);
    return 0;
}

/* acc = acc0 + 2 k and xs = x + a * k in one pass; acc0 is a different buffer. */
static void stage_pass(int n, double *restrict acc, const double *restrict acc0,
                       const double *restrict k, const double *restrict x, double a,
                       double *restrict xs)
{
    for (int i = 0; i < n; i++) {
        acc[i] = acc0[i] + 2.0 * k[i];
        xs[i] = x[i] + a * k[i];
    }
}

/* acc += 2 k and xs = x + a * k in one pass. */
static void stage_pass_acc(int n, double *restrict acc, const double *restrict k,
                           const double *restrict x, double a, double *restrict xs)
{
    for (int i = 0; i < n; i++) {
        acc[i] += 2.0 * k[i];
        xs[i] = x[i] + a * k[i];
    }
}

static int stages_rk4(fixed_solver *f, double hs)
{
    const int n = f->ode.n;
    const double t = f->t, half = 0.5 * hs;
    double *acc = f->k2;
    int rc;
    axpy(n, f->x, half, f->f_now, f->xs);
    rc = eval_rhs(f, t + half, f->xs, f->kb);
    if (rc != 0) {
        return rc;
    }
    stage_pass(n, acc, f->f_now, f->kb, f->x, half, f->xs);
    rc = eval_rhs(f, t + half, f->xs, f->kb);
    if (rc != 0) {
        return rc;
    }
    stage_pass_acc(n, acc, f->kb, f->x, hs, f->xs);
    rc = eval_rhs(f, t + hs, f->xs, f->kb);
    if (rc != 0) {
        return rc;
    }
    combine2(n, f->x, hs / 6.0, acc, f->kb, f->x_new);
    return 0;
}

/* Compute x_new from (t, x) over a step of hs; x itself is left untouched on failure. */
static int advance(fixed_solver *f, double hs)
{
    int rc = ensure_f_now(f);
    if (rc != 0) {
        return rc;
    }
    switch (f->method) {
    case METHOD_EULER:
        axpy(f->ode.n, f->x, hs, f->f_now, f->x_new);
        return 0;
    case METHOD_HEUN:
        return stages_heun(f, hs);
    case METHOD_RK4:
        return stages_rk4(f, hs);
    }
    return -1;
}

/* Make the step just computed current: x_new becomes x, the old x and f(t, x) describe the
 * start of the step. Pointer swaps only, no copies. */
static void commit_step(fixed_solver *f, double t_new)
{
    double *spare = f->x_prev;
    double *f_spare = f->f_prev;
    f->x_prev = f->x;
    f->x = f->x_new;
    f->x_new = spare;
    f->f_prev = f->f_now;
    f->f_now = f_spare;
    f->f_now_valid = 0;
    f->t_prev = f->t;
    f->t = t_new;
}

/* Stand at t: grid_k becomes the last grid point at or before t (a point within 1e-10 h of t
 * counts as t itself). The origin never moves, so a stop off the grid (a time event, a sample
 * hit, a snapshot) shortens one step and the next step ends on the grid again: rows on the grid
 * stay steps of the method, not interpolations. */
static void regrid(fixed_solver *f, double t)
{
    double k = floor((t - f->grid_origin) / f->h + 1e-10);
    if (k >= 0 && k < 9e15) {
        f->grid_k = (long)k;
    } else {
        f->grid_origin = t;
        f->grid_k = 0;
    }
}

static lb_step_result fixed_step(lb_solver *s, double t_limit, double *t_out)
{
    fixed_solver *f = fixed_of(s);
    double t_grid, t_new;
    int landed_on_limit;

    if (!(t_limit > f->t)) {
        snprintf(f->msg, sizeof f->msg,
                 "%s: step requested up to t = %.17g, which is not after the current t = %.17g",
                 f->name, t_limit, f->t);
        return LB_STEP_FAIL;
    }
    t_grid = f->grid_origin + (double)(f->grid_k + 1) * f->h;
    landed_on_limit = t_grid > t_limit - 1e-10 * f->h;
    t_new = landed_on_limit ? t_limit : t_grid;

    if (f->ode.n > 0) {
        if (advance(f, t_new - f->t) != 0) {
            return LB_STEP_FAIL;
        }
    }
    commit_step(f, t_new);
    if (landed_on_limit) {
        regrid(f, t_limit);
    } else {
        f->grid_k++;
    }
    f->stats.steps++;
    *t_out = t_new;
    return LB_STEP_OK;
}

static const double *fixed_state(lb_solver *s)
{
    return fixed_of(s)->x;
}

static void hermite(int n, double theta, double hs, const double *x0, const double *f0,
                    const double *x1, const double *f1, double *out)
{
    const double t2 = theta * theta, t3 = t2 * theta;
    const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    const double h10 = (t3 - 2.0 * t2 + theta) * hs;
    const double h01 = -2.0 * t3 + 3.0 * t2;
    const double h11 = (t3 - t2) * hs;
    int i;
    for (i = 0; i < n; i++) {
        out[i] = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
    }
}

static int fixed_dense(lb_solver *s, double t, double *x)
{
    fixed_solver *f = fixed_of(s);
    const int n = f->ode.n;
    const double hs = f->t - f->t_prev;
    const double fuzz = 1e-12 * (fabs(f->t) + fabs(hs));
    double theta;
    int i;

    if (t < f->t_prev - fuzz || t > f->t + fuzz) {
        snprintf(f->msg, sizeof f->msg,
                 "%s: dense output requested at t = %.17g outside the last step [%.17g, %.17g]",
                 f->name, t, f->t_prev, f->t);
        return -1;
    }
    if (n == 0) {
        return 0;
    }
    if (t == f->t || hs <= 0.0) {
        memcpy(x, f->x, (size_t)n * sizeof *x);
        return 0;
    }
    theta = (t - f->t_prev) / hs;
    if (f->method == METHOD_EULER) {
        for (i = 0; i < n; i++) {
            x[i] = f->x_prev[i] + theta * (f->x[i] - f->x_prev[i]);
        }
        return 0;
    }
    if (ensure_f_now(f) != 0) {
        return -1;
    }
    hermite(n, theta, hs, f->x_prev, f->f_prev, f->x, f->f_now, x);
    return 0;
}

static int fixed_reset(lb_solver *s, double t, const double *x)
{
    fixed_solver *f = fixed_of(s);
    if (f->ode.n > 0 && x != f->x) {
        memcpy(f->x, x, (size_t)f->ode.n * sizeof *x);
    }
    f->t = f->t_prev = t;
    regrid(f, t);
    f->f_now_valid = 0;
    return 0;
}

static double fixed_grid_origin(const lb_solver *s)
{
    return fixed_of_const(s)->grid_origin;
}

static void fixed_roots_found(lb_solver *s, int *flags)
{
    const fixed_solver *f = fixed_of(s);
    int i;
    for (i = 0; i < f->ode.n_roots; i++) {
        flags[i] = 0;
    }
}

static void fixed_stats(const lb_solver *s, lb_solver_stats *out)
{
    *out = fixed_of_const(s)->stats;
}

static const char *fixed_message(const lb_solver *s)
{
    return fixed_of_const(s)->msg;
}

static void fixed_destroy(lb_solver *s)
{
    fixed_solver *f = fixed_of(s);
    lb_allocator al;
    if (f == NULL) {
        return;
    }
    al = f->alloc;
    lb__solver_free(&al, f->block);
    lb__solver_free(&al, f);
}

static lb_solver *fixed_create(fixed_method method, const char *name, const lb_ode *ode,
                               const lb_solver_settings *set, double t0, const double *x0,
                               char *msg, size_t msg_size)
{
    fixed_solver *f;
    double *b;
    size_t n;
    lb_allocator al;

    if (ode == NULL || set == NULL || ode->n < 0 || ode->n_roots < 0 ||
        (ode->n > 0 && (ode->rhs == NULL || x0 == NULL))) {
        snprintf(msg, msg_size, "%s: invalid ODE description", name);
        return NULL;
    }
    if (!(set->h > 0.0) || !isfinite(set->h)) {
        snprintf(msg, msg_size, "%s: fixed-step solver needs a step h > 0 (got %g)", name, set->h);
        return NULL;
    }
    n = (size_t)ode->n;
    al = lb__solver_allocator(set->alloc);
    f = lb__solver_alloc(&al, sizeof *f);
    /* Nine slices of n values; one spare value keeps the block non-empty when n == 0. */
    b = lb__solver_alloc(&al, (9 * n + 1) * sizeof *b);
    if (f == NULL || b == NULL) {
        lb__solver_free(&al, f);
        lb__solver_free(&al, b);
        snprintf(msg, msg_size, "%s: out of memory", name);
        return NULL;
    }
    f->alloc = al;
    f->block = b;
    f->x = b;
    f->x_prev = b + n;
    f->x_new = b + 2 * n;
    f->f_now = b + 3 * n;
    f->f_prev = b + 4 * n;
    f->k2 = b + 5 * n;
    f->k3 = b + 6 * n;
    f->k4 = b + 7 * n;
    f->xs = ode->x_buf ? ode->x_buf : b + 8 * n;
    f->kb = ode->dx_buf ? ode->dx_buf : f->k3;
    f->method = method;
    f->name = name;
    f->ode = *ode;
    f->h = set->h;
    if (n > 0) {
        memcpy(f->x, x0, n * sizeof *x0);
    }
    f->t = f->t_prev = t0;
    f->grid_origin = isnan(set->grid_origin) ? t0 : set->grid_origin;
    regrid(f, t0);
    return (lb_solver *)f;
}

static lb_solver *euler_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                               const double *x0, char *msg, size_t msg_size)
{
    return fixed_create(METHOD_EULER, "euler", ode, set, t0, x0, msg, msg_size);
}

static lb_solver *heun_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                              const double *x0, char *msg, size_t msg_size)
{
    return fixed_create(METHOD_HEUN, "heun", ode, set, t0, x0, msg, msg_size);
}

static lb_solver *rk4_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                             const double *x0, char *msg, size_t msg_size)
{
    return fixed_create(METHOD_RK4, "rk4", ode, set, t0, x0, msg, msg_size);
}

/* The nine slices of fixed_create and the solver itself; no root finding (crossings are not
 * located by the fixed-step solvers). */
static void fixed_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac,
                         lb_linear_solver linsol, lb_solver_memory *out)
{
    (void)n_roots;
    (void)jac;
    (void)linsol;
    memset(out, 0, sizeof *out);
    lb__solver_memory_add(out, sizeof(fixed_solver), 1);
    lb__solver_memory_add(out, n < SIZE_MAX / 9 ? 9 * n + 1 : SIZE_MAX, sizeof(double));
}

const lb_solver_ops lb__solver_euler = {
    .name = "euler",
    .variable_step = 0,
    .create = euler_create,
    .step = fixed_step,
    .state = fixed_state,
    .dense = fixed_dense,
    .reset = fixed_reset,
    .roots_found = fixed_roots_found,
    .stats = fixed_stats,
    .message = fixed_message,
    .destroy = fixed_destroy,
    .grid_origin = fixed_grid_origin,
    .memory = fixed_memory,
};

const lb_solver_ops lb__solver_heun = {
    .name = "heun",
    .variable_step = 0,
    .create = heun_create,
    .step = fixed_step,
    .state = fixed_state,
    .dense = fixed_dense,
    .reset = fixed_reset,
    .roots_found = fixed_roots_found,
    .stats = fixed_stats,
    .message = fixed_message,
    .destroy = fixed_destroy,
    .grid_origin = fixed_grid_origin,
    .memory = fixed_memory,
};

const lb_solver_ops lb__solver_rk4 = {
    .name = "rk4",
    .variable_step = 0,
    .create = rk4_create,
    .step = fixed_step,
    .state = fixed_state,
    .dense = fixed_dense,
    .reset = fixed_reset,
    .roots_found = fixed_roots_found,
    .stats = fixed_stats,
    .message = fixed_message,
    .destroy = fixed_destroy,
    .grid_origin = fixed_grid_origin,
    .memory = fixed_memory,
};
