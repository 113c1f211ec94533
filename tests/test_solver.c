/*
 * Tests of the integrators behind solver/solver.h: convergence order of the fixed-step methods,
 * dense output, accuracy against tolerances, exact landing on t_limit, reset, root finding,
 * failures and the n == 0 case. Reference values are closed-form solutions, except Robertson's
 * kinetics whose reference is the output printed by SUNDIALS' cvRoberts_dns example.
 */
#include "solver/solver.h"
#include "testlib.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const all_names[] = {"euler", "heun", "rk4", "dopri5", "bdf", "adams"};
#define N_SOLVERS 6

/* ---- problems ---- */

/* x' = -x + sin t; closed form x(t) = (x0 + 1/2) e^-t + (sin t - cos t) / 2. */
static int rhs_forced(void *user, double t, const double *x, double *dx)
{
    (void)user;
    dx[0] = -x[0] + sin(t);
    return 0;
}

static double exact_forced(double x0, double t)
{
    return (x0 + 0.5) * exp(-t) + 0.5 * (sin(t) - cos(t));
}

/* Harmonic oscillator x'' = -x; from (1, 0) at t = 0 the closed form is (cos t, -sin t). */
static int rhs_osc(void *user, double t, const double *x, double *dx)
{
    (void)user;
    (void)t;
    dx[0] = x[1];
    dx[1] = -x[0];
    return 0;
}

/* Falling ball y'' = -9.81 from y = 10 at rest; y = 0 at t = sqrt(2 * 10 / 9.81). */
static int rhs_ball(void *user, double t, const double *x, double *dx)
{
    (void)user;
    (void)t;
    dx[0] = x[1];
    dx[1] = -9.81;
    return 0;
}

static int roots_height(void *user, double t, const double *x, double *g)
{
    (void)user;
    (void)t;
    g[0] = x[0];
    return 0;
}

/* Robertson's kinetics as in SUNDIALS' cvRoberts_dns example. */
static int rhs_robertson(void *user, double t, const double *y, double *dy)
{
    (void)user;
    (void)t;
    dy[0] = -0.04 * y[0] + 1.0e4 * y[1] * y[2];
    dy[2] = 3.0e7 * y[1] * y[1];
    dy[1] = -dy[0] - dy[2];
    return 0;
}

/* Fails (< 0) or discards (> 0) once t >= 0.5, per *(int *)user. */
static int rhs_failing(void *user, double t, const double *x, double *dx)
{
    dx[0] = -x[0];
    return t >= 0.5 ? *(const int *)user : 0;
}

/* Discards the first three evaluations past t = 0.5, as a block would that rejects a too-long
 * step, then accepts everything. */
static int rhs_discard_few(void *user, double t, const double *x, double *dx)
{
    int *left = user;
    dx[0] = -x[0];
    if (t > 0.5 && *left > 0) {
        (*left)--;
        return 1;
    }
    return 0;
}

static int roots_time(void *user, double t, const double *x, double *g)
{
    (void)user;
    (void)x;
    g[0] = t - 0.7;
    return 0;
}

/* ---- helpers ---- */

static lb_solver_settings settings(double h, double rtol, double atol)
{
    lb_solver_settings s;
    memset(&s, 0, sizeof s);
    s.h = h;
    s.rtol = rtol;
    s.atol = atol;
    return s;
}

static lb_solver *make(const lb_solver_ops *ops, const lb_ode *ode, lb_solver_settings set,
                       double t0, const double *x0)
{
    char msg[256] = "";
    lb_solver *s = ops->create(ode, &set, t0, x0, msg, sizeof msg);
    if (s == NULL) {
        lb_test_fail(__FILE__, __LINE__, "create %s: %s", ops->name, msg);
    }
    return s;
}

/* Step until t_end; returns the last result (LB_STEP_OK when t_end was reached). */
static lb_step_result run_to(const lb_solver_ops *ops, lb_solver *s, double t_end)
{
    double t = -HUGE_VAL;
    lb_step_result r = LB_STEP_OK;
    while (r == LB_STEP_OK && t != t_end) {
        r = ops->step(s, t_end, &t);
    }
    return r;
}

static const lb_solver_ops *find(const char *name)
{
    const lb_solver_ops *ops = lb__solver_find(name);
    if (ops == NULL) {
        lb_test_fail(__FILE__, __LINE__, "solver %s not found", name);
    }
    return ops;
}

/* ---- tests ---- */

static void test_registry(void)
{
    const char *names = lb__solver_names();
    int i;
    for (i = 0; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = lb__solver_find(all_names[i]);
        CHECK(ops != NULL);
        if (ops != NULL) {
            CHECK(strcmp(ops->name, all_names[i]) == 0);
            CHECK(ops->variable_step == (i >= 3));
        }
        CHECK(strstr(names, all_names[i]) != NULL);
    }
    CHECK(lb__solver_find("rk45") == NULL);
    CHECK(lb__solver_find(NULL) == NULL);
}

static double forced_error(const char *name, double h)
{
    const lb_solver_ops *ops = find(name);
    lb_ode ode = {1, 0, rhs_forced, NULL, NULL, NULL, NULL, NULL, NULL};
    double x0 = 2.0, err = HUGE_VAL;
    lb_solver *s = make(ops, &ode, settings(h, 0, 0), 0.0, &x0);
    if (s != NULL) {
        CHECK(run_to(ops, s, 10.0) == LB_STEP_OK);
        err = fabs(ops->state(s)[0] - exact_forced(x0, 10.0));
        ops->destroy(s);
    }
    return err;
}

/* VALIDATION.md: "RK4 global error scales as h^4: halving h divides the error by 16 (±10 %)";
 * the same test gives 2 for euler and 4 for heun. */
static void test_convergence_order(void)
{
    static const struct {
        const char *name;
        double h, ratio;
    } cases[] = {{"euler", 0.01, 2.0}, {"heun", 0.01, 4.0}, {"rk4", 0.1, 16.0}};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double e1 = forced_error(cases[i].name, cases[i].h);
        double e2 = forced_error(cases[i].name, cases[i].h / 2);
        CHECK(e2 > 0.0);
        CHECK_NEAR(e1 / e2, cases[i].ratio, 0.1 * cases[i].ratio);
    }
}

/* Largest error of the rk4 Hermite interpolant at mid-steps of the oscillator on [0, 5]. */
static double rk4_midstep_error(double h, long *evals, long *steps)
{
    const lb_solver_ops *ops = find("rk4");
    lb_ode ode = {2, 0, rhs_osc, NULL, NULL, NULL, NULL, NULL, NULL};
    double x0[2] = {1.0, 0.0}, xm[2], t = 0.0, t_prev, worst = 0.0;
    lb_solver_stats st;
    lb_solver *s = make(ops, &ode, settings(h, 0, 0), 0.0, x0);
    if (s == NULL) {
        return HUGE_VAL;
    }
    while (t < 5.0) {
        t_prev = t;
        CHECK(ops->step(s, 5.0, &t) == LB_STEP_OK);
        CHECK(ops->dense(s, 0.5 * (t_prev + t), xm) == 0);
        worst = fmax(worst, fabs(xm[0] - cos(0.5 * (t_prev + t))));
        worst = fmax(worst, fabs(xm[1] + sin(0.5 * (t_prev + t))));
    }
    ops->stats(s, &st);
    *evals = st.rhs_evals;
    *steps = st.steps;
    ops->destroy(s);
    return worst;
}

static void test_rk4_dense(void)
{
    long evals1, steps1, evals2, steps2;
    double e1 = rk4_midstep_error(0.1, &evals1, &steps1);
    double e2 = rk4_midstep_error(0.05, &evals2, &steps2);
    /* Both the global error and the Hermite remainder are O(h^4): halving h divides by ~16. */
    CHECK(e1 < 1e-5);
    CHECK(e1 / e2 > 12.0 && e1 / e2 < 20.0);
    /* f at a step's end, computed for dense output, is reused as the next step's first stage:
     * 4 evaluations per step plus the one for the last dense call. */
    CHECK(steps1 == 50);
    CHECK(evals1 == 4 * steps1 + 1);
    CHECK(evals2 == 4 * steps2 + 1);
}

/* The oscillator to t = 10 with sample hits every 0.25 (t_limit) and dense output at a third of
 * each step; returns the largest error at step ends and at dense points. */
static void run_osc(const char *name, double rtol, double atol, double *end_err, double *dense_err,
                    double *final_err)
{
    const lb_solver_ops *ops = find(name);
    lb_ode ode = {2, 0, rhs_osc, NULL, NULL, NULL, NULL, NULL, NULL};
    double x0[2] = {1.0, 0.0}, xd[2], t = 0.0, t_prev, td;
    int k;
    lb_solver *s = make(ops, &ode, settings(0, rtol, atol), 0.0, x0);
    *end_err = *dense_err = *final_err = HUGE_VAL;
    if (s == NULL) {
        return;
    }
    *end_err = *dense_err = 0.0;
    for (k = 1; k <= 40; k++) {
        double hit = 0.25 * k;
        while (t < hit) {
            t_prev = t;
            if (ops->step(s, hit, &t) != LB_STEP_OK) {
                lb_test_fail(__FILE__, __LINE__, "%s: %s", name, ops->message(s));
                ops->destroy(s);
                return;
            }
            CHECK(t <= hit);
            *end_err = fmax(*end_err, fabs(ops->state(s)[0] - cos(t)));
            td = t_prev + (t - t_prev) / 3.0;
            CHECK(ops->dense(s, td, xd) == 0);
            *dense_err = fmax(*dense_err, fmax(fabs(xd[0] - cos(td)), fabs(xd[1] + sin(td))));
        }
        CHECK(t == hit); /* landed exactly on the sample hit */
    }
    *final_err = fmax(fabs(ops->state(s)[0] - cos(10.0)), fabs(ops->state(s)[1] + sin(10.0)));
    ops->destroy(s);
}

static void test_variable_step_accuracy(void)
{
    static const char *const names[] = {"dopri5", "bdf", "adams"};
    double end_err, dense_err, final_err;
    int i;
    /* dopri5 with rtol 1e-9, atol 1e-12: error below 1e-7 at t = 10 (closed form cos, -sin). */
    run_osc("dopri5", 1e-9, 1e-12, &end_err, &dense_err, &final_err);
    CHECK(final_err < 1e-7);
    CHECK(dense_err < 1e-7);
    /* Dense output between steps is as good as the steps themselves (within ~10 rtol). */
    for (i = 0; i < 3; i++) {
        const double rtol = 1e-8;
        run_osc(names[i], rtol, 1e-10, &end_err, &dense_err, &final_err);
        CHECK(dense_err < 10.0 * rtol + 2.0 * end_err);
        CHECK(end_err < 100.0 * rtol); /* global error over ~1.6 periods */
        CHECK(dense_err < 100.0 * rtol);
    }
}

/* SUNDIALS cvRoberts_dns prints y1 = 5.2083e-08 at t = 4e10; mass is conserved exactly. */
static void test_robertson_bdf(void)
{
    const lb_solver_ops *ops = find("bdf");
    lb_ode ode = {3, 0, rhs_robertson, NULL, NULL, NULL, NULL, NULL, NULL};
    double y0[3] = {1.0, 0.0, 0.0};
    const double *y;
    lb_solver_stats st;
    lb_solver *s = make(ops, &ode, settings(0, 1e-4, 1e-10), 0.0, y0);
    if (s == NULL) {
        return;
    }
    CHECK(run_to(ops, s, 4e10) == LB_STEP_OK);
    y = ops->state(s);
    CHECK_NEAR(y[0] + y[1] + y[2], 1.0, 1e-6);
    CHECK_NEAR(y[0], 5.2083e-08, 0.05 * 5.2083e-08);
    ops->stats(s, &st);
    CHECK(st.steps > 0 && st.steps < 5000); /* stiff: an explicit method would need ~1e12 */
    CHECK(st.rhs_evals >= st.steps);
    ops->destroy(s);
}

/* Fixed-step time grid: t = origin + k*h exactly; a t_limit that cuts a step shortens it and
 * the next step returns to the grid. */
static void test_fixed_grid(void)
{
    const lb_solver_ops *ops = find("rk4");
    lb_ode ode = {1, 0, rhs_forced, NULL, NULL, NULL, NULL, NULL, NULL};
    double x0 = 0.0, t = 0.0, sum = 0.0;
    int k;
    lb_solver *s = make(ops, &ode, settings(0.1, 0, 0), 0.0, &x0);
    if (s == NULL) {
        return;
    }
    for (k = 1; k <= 1000; k++) {
        CHECK(ops->step(s, 1000.0, &t) == LB_STEP_OK);
        sum += 0.1;
    }
    CHECK(t == 1000 * 0.1);
    CHECK(t != sum); /* what accumulating h would have given */
    /* A sample hit at 100.25 cuts a step. */
    CHECK(ops->step(s, 100.25, &t) == LB_STEP_OK);
    CHECK(t == 1001 * 0.1);
    CHECK(ops->step(s, 100.25, &t) == LB_STEP_OK);
    CHECK(t == 1002 * 0.1);
    CHECK(ops->step(s, 100.25, &t) == LB_STEP_OK);
    CHECK(t == 100.25);
    /* The grid keeps its origin: a short step back onto it, then whole steps on it. */
    CHECK(ops->step(s, 200.0, &t) == LB_STEP_OK);
    CHECK(t == 1003 * 0.1);
    CHECK(ops->step(s, 200.0, &t) == LB_STEP_OK);
    CHECK(t == 1004 * 0.1);
    /* Within 1e-10 h of a limit: step onto it rather than leave a sliver. */
    CHECK(ops->step(s, 1005 * 0.1 + 1e-13, &t) == LB_STEP_OK);
    CHECK(t == 1005 * 0.1 + 1e-13);
    CHECK(ops->step(s, 200.0, &t) == LB_STEP_OK);
    CHECK(t == 1006 * 0.1);
    /* t_limit not after t is a caller error. */
    CHECK(ops->step(s, t, &t) == LB_STEP_FAIL);
    CHECK(strstr(ops->message(s), "not after") != NULL);
    ops->destroy(s);
}

/* Every solver stops exactly on t_limit and never passes it. */
static void test_exact_stop(void)
{
    int i;
    for (i = 0; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        lb_ode ode = {2, 0, rhs_osc, NULL, NULL, NULL, NULL, NULL, NULL};
        double x0[2] = {1.0, 0.0}, t = 0.0;
        const double limit = 0.3; /* not a multiple of h in binary */
        const double tol = i == 0 ? 1e-2 : i == 1 ? 1e-3 : 1e-5;
        lb_solver *s = make(ops, &ode, settings(0.07, 1e-6, 1e-9), 0.0, x0);
        if (s == NULL) {
            continue;
        }
        while (t < limit) {
            if (ops->step(s, limit, &t) != LB_STEP_OK) {
                break;
            }
            CHECK(t <= limit);
        }
        CHECK(t == limit);
        CHECK_NEAR(ops->state(s)[0], cos(limit), tol);
        ops->destroy(s);
    }
}

/* After reset at t = 1 to (0, 1), the oscillator follows (sin(t - 1), cos(t - 1)). Dense output
 * is asked for just before the reset so that a stale cached f would show up. */
static void test_reset(void)
{
    int i;
    for (i = 0; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        lb_ode ode = {2, 0, rhs_osc, NULL, NULL, NULL, NULL, NULL, NULL};
        double x0[2] = {1.0, 0.0}, x1[2] = {0.0, 1.0}, xd[2], t = 0.0;
        const double tol = i == 0 ? 1e-2 : i == 1 ? 1e-4 : 1e-5;
        lb_solver_stats before, after;
        lb_solver *s = make(ops, &ode, settings(0.01, 1e-8, 1e-10), 0.0, x0);
        if (s == NULL) {
            continue;
        }
        CHECK(run_to(ops, s, 1.0) == LB_STEP_OK);
        CHECK(ops->dense(s, 1.0 - 1e-3, xd) == 0);
        CHECK_NEAR(xd[0], cos(1.0 - 1e-3), tol);
        ops->stats(s, &before);
        CHECK(ops->reset(s, 1.0, x1) == 0);
        CHECK(ops->dense(s, 1.0, xd) == 0); /* the degenerate step [1, 1] */
        CHECK(xd[0] == 0.0 && xd[1] == 1.0);
        CHECK(run_to(ops, s, 3.0) == LB_STEP_OK);
        CHECK(ops->step(s, 3.0, &t) == LB_STEP_FAIL); /* already there */
        CHECK_NEAR(ops->state(s)[0], sin(2.0), tol);
        CHECK_NEAR(ops->state(s)[1], cos(2.0), tol);
        ops->stats(s, &after);
        CHECK(after.steps > before.steps); /* counters survive ReInit */
        CHECK(after.rhs_evals > before.rhs_evals);
        ops->destroy(s);
    }
}

static void test_roots(void)
{
    static const char *const names[] = {"dopri5", "bdf", "adams"};
    const double t_root = sqrt(2.0 * 10.0 / 9.81);
    int i;
    for (i = 0; i < 3; i++) {
        const lb_solver_ops *ops = find(names[i]);
        lb_ode ode = {2, 1, rhs_ball, roots_height, NULL, NULL, NULL, NULL, NULL};
        double x0[2] = {10.0, 0.0}, t = 0.0;
        int flags[1] = {7};
        lb_step_result r = LB_STEP_OK;
        lb_solver_stats st;
        lb_solver *s = make(ops, &ode, settings(0, 1e-10, 1e-12), 0.0, x0);
        if (s == NULL) {
            continue;
        }
        while (r == LB_STEP_OK && t < 5.0) {
            r = ops->step(s, 5.0, &t);
        }
        CHECK(r == LB_STEP_ROOT);
        CHECK_NEAR(t, t_root, 1e-9);
        CHECK_NEAR(ops->state(s)[0], 0.0, 1e-8);
        ops->roots_found(s, flags);
        CHECK(flags[0] == -1); /* falling */
        ops->stats(s, &st);
        CHECK(st.root_evals > 0);
        /* Bounce with half the impact speed v1: after reset the ball lands again 2 v1 / g
         * later (closed form), so reset kept the root function and the tolerances. */
        {
            const double v1 = 0.5 * 9.81 * t_root;
            double x1[2] = {0.0, v1};
            CHECK(ops->reset(s, t, x1) == 0);
            r = ops->step(s, 5.0, &t);
            CHECK(r == LB_STEP_OK); /* no spurious root at the restart point */
            CHECK(ops->state(s)[0] > 0.0);
            while (r == LB_STEP_OK && t < 5.0) {
                r = ops->step(s, 5.0, &t);
            }
            CHECK(r == LB_STEP_ROOT);
            CHECK_NEAR(t, t_root + 2.0 * v1 / 9.81, 1e-8);
        }
        ops->destroy(s);
    }
}

/* After a root the engine may go on without a reset, to a t_limit just past the root, i.e. behind
 * SUNDIALS' internal time; the ball keeps falling, y = 10 - 9.81 t^2 / 2. */
static void test_limit_after_root(void)
{
    static const char *const names[] = {"dopri5", "bdf", "adams"};
    const double t_root = sqrt(2.0 * 10.0 / 9.81);
    int i;
    for (i = 0; i < 3; i++) {
        const lb_solver_ops *ops = find(names[i]);
        lb_ode ode = {2, 1, rhs_ball, roots_height, NULL, NULL, NULL, NULL, NULL};
        double x0[2] = {10.0, 0.0}, t = 0.0, xd[2];
        const double t_next = t_root + 1e-6;
        lb_step_result r = LB_STEP_OK;
        lb_solver *s = make(ops, &ode, settings(0, 1e-10, 1e-12), 0.0, x0);
        if (s == NULL) {
            continue;
        }
        while (r == LB_STEP_OK && t < 5.0) {
            r = ops->step(s, 5.0, &t);
        }
        CHECK(r == LB_STEP_ROOT);
        r = run_to(ops, s, t_next);
        if (r == LB_STEP_FAIL) {
            lb_test_fail(__FILE__, __LINE__, "%s: %s", names[i], ops->message(s));
        }
        CHECK(r == LB_STEP_OK);
        CHECK_NEAR(ops->state(s)[0], 10.0 - 0.5 * 9.81 * t_next * t_next, 1e-8);
        CHECK(ops->dense(s, t_next, xd) == 0);
        CHECK_NEAR(xd[1], -9.81 * t_next, 1e-7);
        CHECK(run_to(ops, s, 2.0) == LB_STEP_OK);
        CHECK_NEAR(ops->state(s)[0], 10.0 - 0.5 * 9.81 * 4.0, 1e-7);
        ops->destroy(s);
    }
}

static void test_failures(void)
{
    int i;
    for (i = 0; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        int fail_code = -1;
        lb_ode ode = {1, 0, rhs_failing, NULL, &fail_code, NULL, NULL, NULL, NULL};
        double x0 = 1.0, t_fail;
        const char *msg, *at;
        lb_solver *s = make(ops, &ode, settings(0.1, 1e-6, 1e-9), 0.0, &x0);
        if (s == NULL) {
            continue;
        }
        CHECK(run_to(ops, s, 2.0) == LB_STEP_FAIL);
        msg = ops->message(s);
        at = strstr(msg, "t = ");
        CHECK(at != NULL);
        if (at != NULL) {
            t_fail = strtod(at + 4, NULL);
            CHECK(t_fail >= 0.0 && t_fail < 1.0); /* around the failure at 0.5 */
        }
        if (i == 2) {
            CHECK(strstr(msg, "right-hand side failed at t = 0.5") != NULL);
        }
        if (i >= 3) {
            CHECK(strstr(msg, "failed at t = ") != NULL);
            CHECK(strstr(msg, "RHSFUNC") != NULL);
        }
        ops->destroy(s);
    }
    {
        /* A fixed-step solver cannot shrink the step a block discarded. */
        const lb_solver_ops *ops = find("heun");
        int discard = 1;
        lb_ode ode = {1, 0, rhs_failing, NULL, &discard, NULL, NULL, NULL, NULL};
        double x0 = 1.0;
        lb_solver *s = make(ops, &ode, settings(0.1, 0, 0), 0.0, &x0);
        if (s != NULL) {
            CHECK(run_to(ops, s, 2.0) == LB_STEP_FAIL);
            CHECK(strstr(ops->message(s), "discarded the step at t = 0.5") != NULL);
            CHECK(strstr(ops->message(s), "cannot retry") != NULL);
            ops->destroy(s);
        }
    }
}

/* A discarded evaluation makes the variable-step solvers retry with a smaller step. */
static void test_recoverable(void)
{
    int i;
    for (i = 3; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        int left = 3;
        lb_ode ode = {1, 0, rhs_discard_few, NULL, &left, NULL, NULL, NULL, NULL};
        double x0 = 1.0;
        lb_solver *s = make(ops, &ode, settings(0, 1e-8, 1e-10), 0.0, &x0);
        if (s == NULL) {
            continue;
        }
        if (run_to(ops, s, 2.0) != LB_STEP_OK) {
            lb_test_fail(__FILE__, __LINE__, "%s: %s", ops->name, ops->message(s));
        } else {
            CHECK(left == 0);
            CHECK_NEAR(ops->state(s)[0], exp(-2.0), 1e-6);
        }
        ops->destroy(s);
    }
}

/* No states: time advances; with a time-only root function, roots are still found. */
static void test_no_states(void)
{
    int i;
    for (i = 0; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        lb_ode ode = {0, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
        double t = 0.0, none[1];
        lb_solver *s = make(ops, &ode, settings(0.1, 0, 0), 0.0, NULL);
        if (s == NULL) {
            continue;
        }
        CHECK(run_to(ops, s, 1.0) == LB_STEP_OK);
        CHECK(ops->step(s, 2.5, &t) == LB_STEP_OK);
        CHECK(t <= 2.5 && t > 1.0);
        CHECK(ops->dense(s, t, none) == 0);
        CHECK(ops->reset(s, 3.0, none) == 0);
        CHECK(ops->step(s, 4.0, &t) == LB_STEP_OK);
        CHECK(t > 3.0 && t <= 4.0);
        ops->destroy(s);
    }
    for (i = 3; i < N_SOLVERS; i++) {
        const lb_solver_ops *ops = find(all_names[i]);
        lb_ode ode = {0, 1, NULL, roots_time, NULL, NULL, NULL, NULL, NULL};
        double t = 0.0;
        int flags[1] = {0};
        lb_step_result r = LB_STEP_OK;
        lb_solver *s = make(ops, &ode, settings(0, 1e-6, 1e-9), 0.0, NULL);
        if (s == NULL) {
            continue;
        }
        while (r == LB_STEP_OK && t < 2.0) {
            r = ops->step(s, 2.0, &t);
        }
        CHECK(r == LB_STEP_ROOT);
        CHECK_NEAR(t, 0.7, 1e-9);
        ops->roots_found(s, flags);
        CHECK(flags[0] == 1);
        ops->destroy(s);
    }
}

static void test_bad_settings(void)
{
    lb_ode ode = {1, 0, rhs_forced, NULL, NULL, NULL, NULL, NULL, NULL};
    double x0 = 0.0;
    char msg[256] = "";
    lb_solver_settings set = settings(0, 0, 0);
    CHECK(lb__solver_find("rk4")->create(&ode, &set, 0.0, &x0, msg, sizeof msg) == NULL);
    CHECK(strstr(msg, "h > 0") != NULL);
    set.rtol = -1.0;
    CHECK(lb__solver_find("bdf")->create(&ode, &set, 0.0, &x0, msg, sizeof msg) == NULL);
    CHECK(strstr(msg, "invalid settings") != NULL);
    lb__solver_find("bdf")->destroy(NULL);
    lb__solver_find("dopri5")->destroy(NULL);
    lb__solver_find("euler")->destroy(NULL);
}

int main(void)
{
    test_registry();
    test_convergence_order();
    test_rk4_dense();
    test_variable_step_accuracy();
    test_robertson_bdf();
    test_fixed_grid();
    test_exact_stop();
    test_reset();
    test_roots();
    test_limit_after_root();
    test_failures();
    test_recoverable();
    test_no_states();
    test_bad_settings();
    return lb_test_report("test_solver");
}
