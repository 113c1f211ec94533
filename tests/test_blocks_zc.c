/*
 * Tests of the core blocks' modes and zero-crossing surfaces (docs/zero-crossings.md), driven
 * through the block ABI alone. The engine's single-block runner (engine/core/runner.h) evaluates
 * the parameters, calls setup and lays the instance out; the tests play the run loop's part of
 * the contract in block.h: event() before output() at every major step, with
 * zc_dir set when the step ended on a located crossing. On top of it, a miniature variable-step
 * loop (RK4 steps with frozen modes, crossings located by bisection on the surfaces, as CVODE's
 * root finding would) checks event times against closed forms named next to each test.
 */
#include "blocks/core/core.h"
#include "engine/core/runner.h"
#include "testlib.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define CAP 8
#define MAXN 32 /* states, modes, surfaces per test block */

/* ---- harness: the engine's single-block runner (engine/core/runner.h) --------------------- */

typedef lb_runner tb;

static void tb_begin(tb *t, const lb_block_type *type)
{
    char msg[256];
    if (lb__runner_begin(t, type, "test") != LB_OK ||
        lb__runner_defaults(t, msg, sizeof msg) != LB_OK) {
        fprintf(stderr, "test bug: %s: cannot start the runner\n", type->name);
        abort();
    }
}

static int param_index(const tb *t, const char *name)
{
    int k = lb__runner_param_index(t, name);
    if (k < 0) {
        fprintf(stderr, "test bug: %s has no parameter %s\n", t->type->name, name);
        abort();
    }
    return k;
}

static void tb_set(tb *t, const char *name, const char *value)
{
    char msg[256];
    if (lb__runner_param(t, param_index(t, name), value, 1, msg, sizeof msg) != LB_OK) {
        fprintf(stderr, "test bug: %s = '%s': %s\n", name, value, msg);
        abort();
    }
}

static void tb_str(tb *t, const char *name, const char *value)
{
    tb_set(t, name, value);
}

/* Final setup with n connected input widths. */
static lb_status tb_setup(tb *t, int n, ...)
{
    int widths[CAP] = {0};
    va_list ap;
    va_start(ap, n);
    for (int i = 0; i < n && i < CAP; i++) {
        widths[i] = va_arg(ap, int);
    }
    va_end(ap);
    return lb__runner_setup(t, 1, n, widths);
}

/* Lay out the instance as the engine does (modes and work zeroed) and call init. */
static lb_status tb_init(tb *t)
{
    if (t->sh.nx > MAXN || t->sh.nmode > MAXN || t->sh.nzc > MAXN) {
        fprintf(stderr, "test bug: block too large for the harness\n");
        abort();
    }
    if (lb__runner_alloc(t) != LB_OK) {
        return LB_ERR_NOMEM;
    }
    return lb__runner_init(t);
}

static void tb_free(tb *t)
{
    lb__runner_free(t);
}

static void tb_u(tb *t, int i, int n, ...)
{
    va_list ap;
    va_start(ap, n);
    for (int j = 0; j < n; j++) {
        t->u[i][j] = va_arg(ap, double);
    }
    va_end(ap);
}

/* A major step at time: event with the given surface directions (k, dir pairs, -1 ends), then
 * the directions are cleared again. */
static void tb_event(tb *t, double time, ...)
{
    va_list ap;
    int k;
    t->b.t = time;
    t->b.x_changed = 0;
    va_start(ap, time);
    while ((k = va_arg(ap, int)) >= 0) {
        t->zc_dir[k] = va_arg(ap, int);
    }
    va_end(ap);
    CHECK(t->type->event(&t->b) == LB_OK);
    memset(t->zc_dir, 0, (size_t)t->sh.nzc * sizeof(int));
}

/* Output j of port 0 without an event: a trial point between major steps. */
static double tb_out(tb *t, int j)
{
    CHECK(t->type->output(&t->b) == LB_OK);
    return t->y[0][j];
}

/* Event (no crossing located) then output, as at an ordinary major step. */
static double tb_major(tb *t, double time, int j)
{
    tb_event(t, time, -1);
    return tb_out(t, j);
}

static double tb_zc(tb *t, int k)
{
    CHECK(t->type->zero_crossings(&t->b) == LB_OK);
    return t->zc[k];
}

static double tb_dx(tb *t, int i)
{
    CHECK(t->type->derivatives(&t->b) == LB_OK);
    return t->dx[i];
}

static int has_error(const tb *t, lb_status rc, const char *text)
{
    if (rc != LB_ERROR || strstr(t->log, text) == NULL) {
        fprintf(stderr, "  expected error containing \"%s\", got rc %d: \"%s\"\n", text, (int)rc,
                t->log);
        return 0;
    }
    return 1;
}

/* ---- a miniature variable-step loop --------------------------------------------------------
 * Scalar-input blocks only: u(t) comes from a function. Each step is RK4 with the modes frozen;
 * a surface that leaves a nonzero value and ends on the other side of 0 (or on 0) is a crossing,
 * located by bisection on the step length to 1e-13 and handed to event with its direction, as
 * CVODE's root finding would. locate = 0 plays zero_crossings="off": an event at every step with
 * no directions. */

typedef double (*input_fn)(double t);

typedef struct loop {
    tb *t;
    input_fn u;
    int locate;
    double events[64];
    int n_events;
} loop;

/* State at t0 + tau from x0 at t0: one RK4 step with frozen modes (the harness sets u(t)). */
static void advance(loop *L, const double *x0, double t0, double tau)
{
    tb *t = L->t;
    int n = t->b.n_x;
    double k[4][MAXN];
    static const double c[4] = {0.0, 0.5, 0.5, 1.0};
    for (int s = 0; s < 4; s++) {
        for (int i = 0; i < n; i++) {
            t->x[i] = x0[i] + (s == 0 ? 0.0 : c[s] * tau * k[s - 1][i]);
        }
        t->b.t = t0 + c[s] * tau;
        t->u[0][0] = L->u(t->b.t);
        if (n > 0) {
            CHECK(t->type->derivatives(&t->b) == LB_OK);
        }
        memcpy(k[s], t->dx, (size_t)n * sizeof(double));
    }
    for (int i = 0; i < n; i++) {
        t->x[i] = x0[i] + tau / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    t->b.t = t0 + tau;
    t->u[0][0] = L->u(t->b.t);
}

static int crossed(double g0, double g1)
{
    return (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0);
}

static int any_crossed(loop *L, const double *g0)
{
    tb *t = L->t;
    CHECK(t->type->zero_crossings(&t->b) == LB_OK);
    for (int k = 0; k < t->b.n_zc; k++) {
        if (crossed(g0[k], t->zc[k])) {
            return 1;
        }
    }
    return 0;
}

/* One major step from t0 (modes already set there); returns the time it ended at. */
static double loop_step(loop *L, double t0, double h)
{
    tb *t = L->t;
    double x0[MAXN], g0[MAXN], lo = 0.0, hi = h;
    memcpy(x0, t->x, (size_t)t->sh.nx * sizeof(double));
    t->b.t = t0;
    t->u[0][0] = L->u(t0);
    CHECK(t->type->zero_crossings(&t->b) == LB_OK);
    memcpy(g0, t->zc, (size_t)t->sh.nzc * sizeof(double));
    /* A surface exactly 0 at the start takes its sign from just after it, as CVODE and ARKODE
     * do for a root at the initial point. */
    advance(L, x0, t0, 1e-9 * h);
    CHECK(t->type->zero_crossings(&t->b) == LB_OK);
    for (int k = 0; k < t->b.n_zc; k++) {
        g0[k] = g0[k] == 0.0 ? t->zc[k] : g0[k];
    }
    advance(L, x0, t0, h);
    if (L->locate && any_crossed(L, g0)) {
        while (hi - lo > 1e-13) {
            double mid = 0.5 * (lo + hi);
            advance(L, x0, t0, mid);
            if (any_crossed(L, g0)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        advance(L, x0, t0, hi);
        CHECK(t->type->zero_crossings(&t->b) == LB_OK);
        for (int k = 0; k < t->b.n_zc; k++) {
            t->zc_dir[k] = crossed(g0[k], t->zc[k]) ? (t->zc[k] > g0[k] ? 1 : -1) : 0;
        }
        if (L->n_events < 64) {
            L->events[L->n_events++] = t0 + hi;
        }
    }
    t->b.x_changed = 0;
    CHECK(t->type->event(&t->b) == LB_OK);
    memset(t->zc_dir, 0, (size_t)t->sh.nzc * sizeof(int));
    CHECK(t->type->output(&t->b) == LB_OK);
    return t0 + hi;
}

/* Start at t = 0 (event before the first output) and step to t_end with at most step h. */
static void loop_run(loop *L, double h, double t_end)
{
    tb *t = L->t;
    double time = 0.0;
    t->b.t = 0.0;
    t->u[0][0] = L->u(0.0);
    CHECK(t->type->event(&t->b) == LB_OK);
    while (time < t_end - 1e-12) {
        time = loop_step(L, time, fmin(h, t_end - time));
    }
}

/* The largest distance between the located events and the expected times (all of them must be
 * found, and nothing else). */
static double event_error(const loop *L, const double *want, int n)
{
    double worst = 0.0;
    if (L->n_events != n) {
        fprintf(stderr, "  expected %d events, got %d:", n, L->n_events);
        for (int k = 0; k < L->n_events; k++) {
            fprintf(stderr, " %.12g", L->events[k]);
        }
        fprintf(stderr, "\n");
        return INFINITY;
    }
    for (int k = 0; k < n; k++) {
        worst = fmax(worst, fabs(L->events[k] - want[k]));
    }
    return worst;
}

static double sin_t(double t)
{
    return sin(t);
}

static double cos_t(double t)
{
    return cos(t);
}

static double two_sin_t(double t)
{
    return 2.0 * sin(t);
}

/* 0 before t = 0.05, 1 from then on. */
static double late_step(double t)
{
    return t < 0.05 ? 0.0 : 1.0;
}

/* ---- Saturation and DeadZone --------------------------------------------------------------- */

static void test_saturation(void)
{
    tb t;
    tb_begin(&t, &lb_block_Saturation);
    tb_set(&t, "upper", "[1 2]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK);
    CHECK(t.sh.nmode == 2 && t.sh.nzc == 4 && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);

    /* Modes from the inputs at a major step. */
    tb_u(&t, 0, 2, 0.5, 3.0);
    CHECK(tb_major(&t, 0.0, 0) == 0.5 && t.y[0][1] == 2.0);
    CHECK(t.mode[0] == LB__CORE_INSIDE && t.mode[1] == LB__CORE_ABOVE);
    /* A trial point: the frozen pieces are extended (linear above the limit gives u). */
    tb_u(&t, 0, 2, 1.5, 1.0);
    CHECK(tb_out(&t, 0) == 1.5 && t.y[0][1] == 2.0);
    /* Surfaces u - upper, u - lower per element; signs where the mode should change. */
    CHECK(tb_zc(&t, 0) == 0.5 && t.zc[1] == 2.5 && t.zc[2] == -1.0 && t.zc[3] == 2.0);
    CHECK(tb_major(&t, 0.1, 0) == 1.0 && t.y[0][1] == 1.0); /* the next major step clamps */

    /* A located rising crossing of u - upper settles u = upper - rounding as "at upper". */
    tb_u(&t, 0, 2, 1.0 - 1e-15, 0.0);
    tb_event(&t, 0.2, 0, 1, -1);
    CHECK(t.mode[0] == LB__CORE_ABOVE);
    tb_u(&t, 0, 2, 1.2, 0.0);
    CHECK(tb_out(&t, 0) == 1.0);
    /* Without the direction, the same input is inside. */
    tb_u(&t, 0, 2, 1.0 - 1e-15, 0.0);
    tb_event(&t, 0.3, -1);
    CHECK(t.mode[0] == LB__CORE_INSIDE);
    /* A located falling crossing leaves the limit even at upper + rounding. */
    tb_u(&t, 0, 2, 5.0, 0.0);
    tb_event(&t, 0.4, -1);
    tb_u(&t, 0, 2, 1.0 + 1e-15, 0.0);
    tb_event(&t, 0.5, 0, -1, -1);
    CHECK(t.mode[0] == LB__CORE_INSIDE);
    tb_u(&t, 0, 2, 0.7, 0.0);
    CHECK(tb_out(&t, 0) == 0.7);
    /* Lower limit, and its falling crossing settling a tie. */
    tb_u(&t, 0, 2, -3.0, -1.0 + 1e-15);
    tb_event(&t, 0.6, 3, -1, -1);
    CHECK(t.mode[0] == LB__CORE_BELOW && t.mode[1] == LB__CORE_BELOW);
    CHECK(tb_out(&t, 0) == -1.0 && t.y[0][1] == -1.0);

    /* An infinite limit gives a finite surface of constant sign. */
    tb_set(&t, "upper", "inf");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    tb_u(&t, 0, 1, 1e300);
    CHECK(tb_major(&t, 0.0, 0) == 1e300);
    CHECK(tb_zc(&t, 0) == -1.0 && isfinite(t.zc[1]));

    tb_set(&t, "lower", "2");
    tb_set(&t, "upper", "1");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'lower' (2) must not exceed 'upper' (1)"));
    tb_free(&t);
}

/* u = 2 sin t through limits +-1: the crossings are where sin t = +-1/2, t = pi/6, 5 pi/6,
 * 7 pi/6, 11 pi/6 (closed form), and at every major step y = clamp(u). */
static void test_saturation_located(void)
{
    const double want[] = {PI / 6, 5 * PI / 6, 7 * PI / 6, 11 * PI / 6};
    tb t;
    loop L = {&t, two_sin_t, 1, {0}, 0};
    tb_begin(&t, &lb_block_Saturation);
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    loop_run(&L, 0.1, 2 * PI - 0.1);
    CHECK(event_error(&L, want, 4) < 1e-12);
    CHECK(t.mode[0] == LB__CORE_INSIDE);
    CHECK_NEAR(t.y[0][0], 2 * sin(2 * PI - 0.1), 1e-15);
    tb_free(&t);
}

static void test_dead_zone(void)
{
    tb t;
    tb_begin(&t, &lb_block_DeadZone);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.nmode == 3 && t.sh.nzc == 6);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, -2.0, 0.3, 1.0);
    CHECK(tb_major(&t, 0.0, 0) == -1.5 && t.y[0][1] == 0.0 && t.y[0][2] == 0.5);
    CHECK(t.mode[0] == LB__CORE_BELOW && t.mode[1] == LB__CORE_INSIDE);
    /* Frozen: the dead element stays 0 past the edge, the others keep their offset piece. */
    tb_u(&t, 0, 3, 0.0, 0.9, 0.2);
    CHECK(tb_out(&t, 0) == 0.5 && t.y[0][1] == 0.0 && t.y[0][2] == -0.3);
    CHECK(tb_zc(&t, 2) == 0.4 && t.zc[3] == 1.4); /* element 1: u - 0.5, u + 0.5 */
    CHECK(tb_major(&t, 0.1, 1) == 0.4 && t.y[0][2] == 0.0);
    /* Tie at the edge settled by a located rising crossing of u - upper. */
    tb_u(&t, 0, 3, 0.0, 0.5 - 1e-16, 0.0);
    tb_event(&t, 0.2, 2, 1, -1);
    CHECK(t.mode[1] == LB__CORE_ABOVE);
    tb_free(&t);
}

/* ---- Abs, Sign ----------------------------------------------------------------------------- */

static void test_abs_sign(void)
{
    tb t;
    tb_begin(&t, &lb_block_Abs);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, -2.0, 3.0);
    CHECK(tb_major(&t, 0.0, 0) == 2.0 && t.y[0][1] == 3.0);
    tb_u(&t, 0, 2, 1.0, -0.5); /* trial point past 0: the pieces are -u and u */
    CHECK(tb_out(&t, 0) == -1.0 && t.y[0][1] == -0.5);
    CHECK(tb_zc(&t, 0) == 1.0 && t.zc[1] == -0.5);
    CHECK(tb_major(&t, 0.1, 0) == 1.0 && t.y[0][1] == 0.5);
    tb_u(&t, 0, 2, 0.0, 0.0);
    tb_event(&t, 0.2, 0, -1, 1, 1, -1); /* both on 0: the directions choose the pieces */
    tb_u(&t, 0, 2, -0.25, 0.25);
    CHECK(tb_out(&t, 0) == 0.25 && t.y[0][1] == 0.25);

    tb_free(&t);
    tb_begin(&t, &lb_block_Sign);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.nmode == 3 && t.sh.nzc == 3);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, -0.1, 0.0, 7.0);
    CHECK(tb_major(&t, 0.0, 0) == -1.0 && t.y[0][1] == 0.0 && t.y[0][2] == 1.0);
    tb_u(&t, 0, 3, 0.1, 5.0, -7.0); /* held between major steps */
    CHECK(tb_out(&t, 0) == -1.0 && t.y[0][1] == 0.0 && t.y[0][2] == 1.0);
    CHECK(tb_zc(&t, 0) == 0.1 && t.zc[2] == -7.0);
    /* A located rising crossing gives 1 although u is still -1e-17 to rounding. */
    tb_u(&t, 0, 3, -1e-17, 0.0, 1e-17);
    tb_event(&t, 0.1, 0, 1, 2, -1, -1);
    CHECK(tb_out(&t, 0) == 1.0 && t.y[0][1] == 0.0 && t.y[0][2] == -1.0);
    tb_free(&t);
}

/* ---- Switch -------------------------------------------------------------------------------- */

static void test_switch(void)
{
    tb t;
    tb_begin(&t, &lb_block_Switch);
    tb_set(&t, "threshold", "0.5");
    CHECK(tb_setup(&t, 3, 2, 1, 2) == LB_OK && t.sh.nmode == 1 && t.sh.nzc == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    tb_u(&t, 1, 1, 0.5);
    tb_u(&t, 2, 2, -1.0, -2.0);
    CHECK(tb_major(&t, 0.0, 1) == 2.0); /* 0.5 >= 0.5 selects u1 */
    t.u[1][0] = 0.4;
    CHECK(tb_out(&t, 1) == 2.0); /* frozen until the next major step */
    CHECK_NEAR(tb_zc(&t, 0), -0.1, 1e-15);
    CHECK(tb_major(&t, 0.1, 1) == -2.0);
    /* On the threshold: the located direction decides (falling: u3, rising: u1). */
    t.u[1][0] = 0.5;
    tb_event(&t, 0.2, 0, 1, -1);
    CHECK(tb_out(&t, 0) == 1.0);
    tb_event(&t, 0.3, 0, -1, -1);
    CHECK(tb_out(&t, 0) == -1.0);

    /* Elementwise control: one mode and surface per element. */
    CHECK(tb_setup(&t, 3, 2, 2, 2) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    tb_u(&t, 1, 2, 1.0, 0.0);
    tb_u(&t, 2, 2, -1.0, -2.0);
    CHECK(tb_major(&t, 0.0, 0) == 1.0 && t.y[0][1] == -2.0);
    CHECK(tb_zc(&t, 0) == 0.5 && t.zc[1] == -0.5);
    tb_free(&t);
}

/* ---- MinMax -------------------------------------------------------------------------------- */

static void test_minmax(void)
{
    tb t;
    tb_begin(&t, &lb_block_MinMax);
    tb_str(&t, "function", "max");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.nmode == 1 && t.sh.nzc == 3);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 2.0, -4.0, 1.0);
    CHECK(tb_major(&t, 0.0, 0) == 2.0 && t.mode[0] == 0);
    /* Trial point: element 2 has overtaken, but the winner is frozen. */
    tb_u(&t, 0, 3, 2.0, -4.0, 2.5);
    CHECK(tb_out(&t, 0) == 2.0);
    CHECK(tb_zc(&t, 0) == 1.0 && t.zc[1] == 6.0 && t.zc[2] == -0.5); /* winner - candidate */
    CHECK(tb_major(&t, 0.1, 0) == 2.5 && t.mode[0] == 2);
    /* Ties keep the present winner; a located falling crossing hands over at the tie. */
    tb_u(&t, 0, 3, 2.5, -4.0, 2.5);
    CHECK(tb_major(&t, 0.2, 0) == 2.5 && t.mode[0] == 2);
    tb_event(&t, 0.3, 0, -1, -1);
    CHECK(t.mode[0] == 0);
    /* NaN loses to any number. */
    tb_u(&t, 0, 3, NAN, -4.0, 1.0);
    CHECK(tb_major(&t, 0.4, 0) == 1.0);

    /* Several inputs with a scalar broadcast: one mode per output element. */
    tb_str(&t, "function", "min");
    tb_set(&t, "inputs", "2");
    CHECK(tb_setup(&t, 2, 3, 1) == LB_OK && t.sh.out_w[0] == 3);
    CHECK(t.sh.nmode == 3 && t.sh.nzc == 6);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 2.0, -4.0, 1.0);
    tb_u(&t, 1, 1, 1.5);
    CHECK(tb_major(&t, 0.0, 0) == 1.5 && t.y[0][1] == -4.0 && t.y[0][2] == 1.0);
    CHECK(t.mode[0] == 1 && t.mode[1] == 0 && t.mode[2] == 0);
    tb_u(&t, 1, 1, 0.5); /* the scalar now beats element 2 too */
    CHECK(tb_zc(&t, 5) == -0.5 && t.zc[4] == 1.0 && t.zc[3] == 4.5);
    CHECK(tb_out(&t, 2) == 1.0);
    CHECK(tb_major(&t, 0.1, 2) == 0.5);
    tb_free(&t);
}

/* ---- Integrator limits --------------------------------------------------------------------- */

static void test_integrator_limits(void)
{
    tb t;
    tb_begin(&t, &lb_block_Integrator);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 0 && t.sh.nzc == 0); /* no limits */
    tb_set(&t, "lower", "-1");
    tb_set(&t, "upper", "1");
    tb_set(&t, "x0", "0.5");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 6);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 2.0, -3.0);
    tb_event(&t, 0.0, -1);
    CHECK(t.mode[0] == 0 && t.mode[1] == 0);
    CHECK(tb_dx(&t, 0) == 2.0 && t.dx[1] == -3.0);
    CHECK(tb_zc(&t, 0) == -0.5 && t.zc[1] == 1.5 && t.zc[2] == 1.0); /* x - up, x - lo, free */

    /* Element 0 located reaching upper (to rounding), element 1 overshot lower (a fixed step). */
    t.x[0] = 1.0 - 1e-15;
    t.x[1] = -1.25;
    tb_event(&t, 0.3, 0, 1, -1);
    CHECK(t.mode[0] == 1 && t.mode[1] == -1);
    CHECK(t.x[0] == 1.0 && t.x[1] == -1.0 && t.b.x_changed == 1); /* exactly on the limits */
    CHECK(tb_dx(&t, 0) == 0.0 && t.dx[1] == 0.0);                 /* held: anti-windup */
    CHECK(tb_out(&t, 0) == 1.0 && t.y[0][1] == -1.0);
    /* While held, the third surface is u: it changes sign where the input turns back. */
    CHECK(tb_zc(&t, 2) == 2.0 && t.zc[5] == -3.0);
    tb_u(&t, 0, 2, -0.5, 3.0);
    CHECK(tb_zc(&t, 2) == -0.5 && t.zc[5] == 3.0);
    CHECK(tb_dx(&t, 0) == 0.0); /* frozen until the event */
    tb_event(&t, 0.5, -1);
    CHECK(t.mode[0] == 0 && t.mode[1] == 0 && t.b.x_changed == 0);
    CHECK(tb_dx(&t, 0) == -0.5 && t.dx[1] == 3.0);

    /* Held at upper with u = 0 stays held; a located falling crossing of u releases it. */
    t.x[0] = 1.0;
    tb_u(&t, 0, 2, 0.0, 0.0);
    tb_event(&t, 0.6, -1);
    CHECK(t.mode[0] == 1);
    tb_event(&t, 0.7, 2, -1, -1);
    CHECK(t.mode[0] == 0);

    /* Free mode at a trial point past the limit: the piece is extended (x' = u, y = x). */
    tb_u(&t, 0, 2, 1.0, 0.0);
    t.x[0] = 1.2;
    CHECK(tb_dx(&t, 0) == 1.0 && tb_out(&t, 0) == 1.2);
    CHECK(tb_zc(&t, 0) > 0.0); /* the surface has changed sign: the solver locates it */

    /* The first major step: x0 on the limit with the input pushing into it is held at once. */
    tb_set(&t, "x0", "1");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    tb_u(&t, 0, 1, 1.0);
    tb_event(&t, 0.0, -1);
    CHECK(t.mode[0] == 1 && tb_dx(&t, 0) == 0.0);

    /* lower = upper: the sign of u picks the limit. */
    tb_set(&t, "lower", "[0 -1]");
    tb_set(&t, "upper", "[0 inf]");
    tb_set(&t, "x0", "0");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, -1.0, 5.0);
    tb_event(&t, 0.0, -1);
    CHECK(t.mode[0] == -1 && t.mode[1] == 0);
    CHECK(tb_zc(&t, 3) == -1.0); /* no upper limit to reach: a constant surface */
    tb_free(&t);
}

/* x' = cos t, x(0) = 0, limits [-0.5, 0.5]: x = sin t reaches 0.5 at pi/6 and is held until
 * cos t < 0 at pi/2; then x = sin t - 0.5 reaches -0.5 at pi, held until 3 pi/2; then
 * x = sin t + 0.5 reaches 0.5 at 2 pi (closed form). The located times inherit the
 * integration error of x (RK4, global error ~h^4). */
static void test_integrator_located(void)
{
    const double want[] = {PI / 6, PI / 2, PI, 3 * PI / 2, 2 * PI};
    tb t;
    loop L = {&t, cos_t, 1, {0}, 0};
    tb_begin(&t, &lb_block_Integrator);
    tb_set(&t, "lower", "-0.5");
    tb_set(&t, "upper", "0.5");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    loop_run(&L, 0.01, 2 * PI + 0.3); /* RK4 at 0.01: x error ~1e-12 */
    CHECK(event_error(&L, want, 5) < 1e-9);
    CHECK(t.mode[0] == 1 && t.x[0] == 0.5);
    tb_free(&t);
}

/* ---- HitCrossing --------------------------------------------------------------------------- */

static void test_hit_crossing(void)
{
    tb t;
    tb_begin(&t, &lb_block_HitCrossing);
    tb_set(&t, "offset", "0.5");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 1, 0.0);
    CHECK(tb_major(&t, 0.0, 0) == 0.0); /* the first step never reports a crossing */
    tb_u(&t, 0, 1, 0.3);
    CHECK(tb_major(&t, 0.1, 0) == 0.0);
    CHECK_NEAR(tb_zc(&t, 0), -0.2, 1e-15);
    tb_u(&t, 0, 1, 0.7); /* a fixed step across the offset */
    CHECK(tb_major(&t, 0.2, 0) == 1.0);
    tb_u(&t, 0, 1, 0.2);
    CHECK(tb_out(&t, 0) == 1.0);        /* held until the next major step */
    CHECK(tb_major(&t, 0.3, 0) == 1.0); /* falling: also a crossing for "either" */
    CHECK(tb_major(&t, 0.4, 0) == 0.0);
    /* Exactly on the offset is on neither side: touching is not a crossing... */
    tb_u(&t, 0, 1, 0.5);
    CHECK(tb_major(&t, 0.5, 0) == 0.0);
    tb_u(&t, 0, 1, 0.2);
    CHECK(tb_major(&t, 0.6, 0) == 0.0);
    /* ...passing through it is, at the step found on the other side... */
    tb_u(&t, 0, 1, 0.5);
    CHECK(tb_major(&t, 0.7, 0) == 0.0);
    tb_u(&t, 0, 1, 0.6);
    CHECK(tb_major(&t, 0.8, 0) == 1.0);
    /* ...and a located crossing reports at the crossing itself, u on the offset to rounding. */
    tb_u(&t, 0, 1, 0.5 + 1e-16);
    tb_event(&t, 0.85, 0, -1, -1);
    CHECK(tb_out(&t, 0) == 1.0);

    /* Direction "rising" ignores falling crossings; vectors are elementwise. */
    tb_str(&t, "direction", "rising");
    tb_set(&t, "offset", "[0 1]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 4 && t.sh.nzc == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 0.0);
    CHECK(tb_major(&t, 0.0, 0) == 0.0);
    tb_u(&t, 0, 2, -1.0, 2.0);
    CHECK(tb_major(&t, 0.1, 0) == 0.0 && t.y[0][1] == 1.0);
    CHECK(tb_zc(&t, 0) == -1.0 && t.zc[1] == 1.0);
    tb_str(&t, "direction", "falling");
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 0.0);
    tb_major(&t, 0.0, 0);
    tb_u(&t, 0, 2, -1.0, 2.0);
    CHECK(tb_major(&t, 0.1, 0) == 1.0 && t.y[0][1] == 0.0);

    tb_str(&t, "direction", "up");
    CHECK(has_error(&t, tb_setup(&t, 1, 1),
                    "parameter 'direction' must be \"either\", \"rising\" or \"falling\", got "
                    "\"up\""));
    tb_str(&t, "direction", "either");
    tb_set(&t, "offset", "[1 2 3]");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'offset' must be a scalar or have 2"));
    tb_free(&t);
}

/* u = sin t, offset 0.5, rising: sin t = 0.5 at pi/6 and 13 pi/6 rising, 5 pi/6 falling (closed
 * form); all three are located, y = 1 exactly at the two rising ones. */
static void test_hit_crossing_located(void)
{
    const double want[] = {PI / 6, 5 * PI / 6, 13 * PI / 6};
    tb t;
    loop L = {&t, sin_t, 1, {0}, 0};
    tb_begin(&t, &lb_block_HitCrossing);
    tb_set(&t, "offset", "0.5");
    tb_str(&t, "direction", "rising");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    /* Step by hand to see y at each event: the falling crossing is located too (the surface
     * does not know the direction) but gives 0. */
    {
        double time = 0.0;
        int hits = 0, k = 0;
        t.u[0][0] = 0.0;
        tb_event(&t, 0.0, -1);
        while (time < 2.5 * PI) {
            int before = L.n_events;
            time = loop_step(&L, time, 0.1);
            if (L.n_events > before) {
                CHECK(t.y[0][0] == (k == 1 ? 0.0 : 1.0));
                k++;
            }
            hits += t.y[0][0] == 1.0;
        }
        CHECK(hits == 2);
    }
    CHECK(event_error(&L, want, 3) < 1e-12);
    tb_free(&t);
}

/* ---- Relay --------------------------------------------------------------------------------- */

static void test_relay(void)
{
    tb t;
    tb_begin(&t, &lb_block_Relay);
    tb_set(&t, "on_value", "[1 10]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 0.0, 0.6);
    CHECK(tb_major(&t, 0.0, 0) == 0.0 && t.y[0][1] == 10.0); /* starts on only if u >= on */
    CHECK(tb_zc(&t, 0) == -0.5 && t.zc[1] == 1.1); /* u - on while off, u - off while on */
    tb_u(&t, 0, 2, 0.4, 0.0);
    CHECK(tb_major(&t, 0.1, 0) == 0.0 && t.y[0][1] == 10.0); /* inside the band: kept */
    tb_u(&t, 0, 2, 0.5, -0.5);
    CHECK(tb_major(&t, 0.2, 0) == 1.0 && t.y[0][1] == 0.0); /* u >= on, u <= off */
    CHECK(tb_zc(&t, 0) == 1.0 && t.zc[1] == -1.0);
    tb_u(&t, 0, 2, -0.4, 0.4);
    CHECK(tb_out(&t, 0) == 1.0);                            /* frozen between major steps */
    CHECK(tb_major(&t, 0.3, 0) == 1.0 && t.y[0][1] == 0.0); /* band */
    /* Ties at the switching points settled by the located direction. */
    tb_u(&t, 0, 2, -0.5 + 1e-16, 0.5 - 1e-16);
    tb_event(&t, 0.4, 0, -1, 1, 1, -1);
    CHECK(tb_out(&t, 0) == 0.0 && t.y[0][1] == 10.0);

    /* on = off: an input resting on the point does not toggle at every step. */
    tb_set(&t, "on", "0");
    tb_set(&t, "off", "0");
    tb_set(&t, "on_value", "1");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    tb_u(&t, 0, 1, 0.0);
    CHECK(tb_major(&t, 0.0, 0) == 1.0 && tb_major(&t, 0.1, 0) == 1.0);
    tb_u(&t, 0, 1, -1e-3);
    CHECK(tb_major(&t, 0.2, 0) == 0.0);

    tb_set(&t, "on", "0.5");
    tb_set(&t, "off", "1");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'off' (1) must not exceed 'on' (0.5)"));
    tb_set(&t, "off", "0");
    tb_set(&t, "off_value", "[1 2 3]");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'off_value' must be a scalar or have 2"));
    tb_free(&t);
}

/* u = sin t, on 0.5, off -0.5: on at pi/6, off at 7 pi/6, on at 13 pi/6, off at 19 pi/6 (closed
 * form). Located within 1e-9; without location (events at the step ends) the error is of the
 * order of the step. Both are printed. */
static void test_relay_located(void)
{
    const double want[] = {PI / 6, 7 * PI / 6, 13 * PI / 6, 19 * PI / 6};
    double err_on, err_off = 0.0;
    tb t;
    loop L = {&t, sin_t, 1, {0}, 0};
    tb_begin(&t, &lb_block_Relay);
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    loop_run(&L, 0.1, 11.0);
    err_on = event_error(&L, want, 4);
    CHECK(err_on < 1e-9);

    /* Detection off: the switch happens at the first step end past the crossing. */
    CHECK(tb_init(&t) == LB_OK);
    {
        double time = 0.0;
        int k = 0, on = 0;
        L.locate = 0;
        t.u[0][0] = 0.0;
        tb_event(&t, 0.0, -1);
        while (time < 11.0 && k < 4) {
            time = loop_step(&L, time, 0.1);
            if (t.mode[0] != on) {
                on = t.mode[0];
                err_off = fmax(err_off, fabs(time - want[k++]));
            }
        }
        CHECK(k == 4);
    }
    CHECK(err_off > 1e-3 && err_off < 0.1);
    printf("relay switching times vs closed form: located %.3g, detection off %.3g\n", err_on,
           err_off);
    tb_free(&t);
}

/* ---- RateLimiter --------------------------------------------------------------------------- */

static void test_rate_limiter(void)
{
    tb t;
    tb_begin(&t, &lb_block_RateLimiter);
    tb_set(&t, "rising", "2");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nx == 2 && t.sh.nmode == 2);
    CHECK(t.sh.nzc == 4);
    CHECK(tb_init(&t) == LB_OK);
    /* t0: tracking, y = u. */
    tb_u(&t, 0, 2, 0.25, -1.0);
    CHECK(tb_major(&t, 0.0, 0) == 0.25 && t.y[0][1] == -1.0);
    CHECK(t.mode[0] == 0 && t.x[0] == 0.25 && tb_dx(&t, 0) == 0.0);
    /* Within the limits over the step (slopes 1 and -0.5): still tracking. */
    tb_u(&t, 0, 2, 0.35, -1.05);
    t.b.t = 0.1;
    CHECK_NEAR(tb_zc(&t, 0), 0.35 - (0.25 + 2 * 0.1), 1e-15); /* u - rising chord */
    CHECK_NEAR(t.zc[1], 0.35 - (0.25 - 0.1), 1e-15);          /* u - falling chord */
    CHECK(tb_major(&t, 0.1, 0) == 0.35 && t.y[0][1] == -1.05 && t.mode[0] == 0);
    /* A jump: Simulink's rule gives y = y_k + rising dt and the rising mode. */
    tb_u(&t, 0, 2, 2.0, -3.0);
    CHECK_NEAR(tb_major(&t, 0.2, 0), 0.35 + 2 * 0.1, 1e-15);
    CHECK_NEAR(t.y[0][1], -1.05 - 0.1, 1e-15);
    CHECK(t.mode[0] == 1 && t.mode[1] == -1 && t.b.x_changed == 1);
    CHECK(tb_dx(&t, 0) == 2.0 && t.dx[1] == -1.0);
    /* While rising the surface is u - y (the state), positive until u is met. */
    t.x[0] = 1.9; /* as integrated to a later trial point */
    CHECK_NEAR(tb_zc(&t, 0), 0.1, 1e-15);
    CHECK(tb_out(&t, 0) == 1.9);
    t.x[0] = 2.0 + 1e-15; /* located crossing of u - y, falling, to rounding */
    t.x[1] = -3.0;
    tb_event(&t, 0.6, 0, -1, 3, 1, -1);
    CHECK(t.mode[0] == 0 && t.mode[1] == 0);
    CHECK(tb_out(&t, 0) == 2.0 && t.y[0][1] == -3.0);
    /* Tracking, a trial point whose input has outrun the chords (a limit passed just after the
     * major step, which no root finder sees): the output stays on the bound. */
    tb_u(&t, 0, 2, 2.5, -3.5);
    t.b.t = 0.7;
    CHECK_NEAR(tb_out(&t, 0), 2.0 + 2 * 0.1, 1e-15);
    CHECK_NEAR(t.y[0][1], -3.0 - 0.1, 1e-15);
    /* The next major step takes the limited mode from the same bound: no jump. */
    tb_event(&t, 0.7, -1);
    CHECK(t.mode[0] == 1 && t.mode[1] == -1);
    CHECK_NEAR(tb_out(&t, 0), 2.2, 1e-15);
    CHECK_NEAR(t.y[0][1], -3.1, 1e-15);
    /* Rising with u exactly on the state keeps rising (a value on a bound keeps the mode). */
    tb_u(&t, 0, 2, 2.2, -3.1);
    t.x[0] = 2.2;
    t.x[1] = -3.1;
    tb_event(&t, 0.7, -1);
    CHECK(t.mode[0] == 1 && t.mode[1] == -1);

    tb_set(&t, "rising", "-1");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'rising' must be finite and >= 0, got -1"));
    tb_set(&t, "rising", "1");
    tb_set(&t, "falling", "inf");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'falling' must be finite and <= 0"));
    tb_free(&t);
}

/* A unit step in u at t = 0.05, rising 2. Located: the jump crosses the rising chord at 0.05,
 * where the chord from the last major step (t_k = 0, y_k = 0) gives y = 2 * 0.05 = 0.1, so
 * y = 2 t meets u = 1 at t = 0.5 (closed form; as in Simulink's rule the ramp is anchored at the
 * last major step, not at the jump, which an engine stopping on the jump would make the same).
 * Fixed steps of 0.1: the rule gives y(0.1) = 0 + 2 * 0.1 = 0.2, and 0.2 + 2 (t - 0.1) meets u
 * at 0.5 as well. */
static void test_rate_limiter_located(void)
{
    tb t;
    loop L = {&t, late_step, 1, {0}, 0};
    tb_begin(&t, &lb_block_RateLimiter);
    tb_set(&t, "rising", "2");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    loop_run(&L, 0.1, 0.8);
    CHECK(L.n_events == 2);
    CHECK_NEAR(L.events[0], 0.05, 1e-12);
    CHECK_NEAR(L.events[1], 0.5, 1e-12);
    CHECK(t.mode[0] == 0 && t.y[0][0] == 1.0);

    CHECK(tb_init(&t) == LB_OK);
    L.locate = 0;
    L.n_events = 0;
    {
        double time = 0.0;
        t.u[0][0] = 0.0;
        tb_event(&t, 0.0, -1);
        time = loop_step(&L, time, 0.1);
        CHECK_NEAR(t.y[0][0], 0.2, 1e-15);
        while (time < 0.8 - 1e-12) {
            time = loop_step(&L, time, 0.1);
            CHECK(t.y[0][0] <= 1.0 + 1e-12);
        }
        CHECK(t.mode[0] == 0 && t.y[0][0] == 1.0);
    }
    tb_free(&t);
}

/* ---- Backlash ------------------------------------------------------------------------------ */

static void test_backlash(void)
{
    tb t;
    double *y_ref;
    tb_begin(&t, &lb_block_Backlash);
    tb_set(&t, "x0", "[0 3]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nmode == 2 && t.sh.nzc == 4);
    CHECK(tb_init(&t) == LB_OK);
    y_ref = (double *)(void *)t.work;
    /* t0: element 0 within the play keeps x0; element 1 is dragged at once (|u - x0| > 0.5). */
    tb_u(&t, 0, 2, 0.3, 1.0);
    CHECK(tb_major(&t, 0.0, 0) == 0.0 && t.y[0][1] == 1.5);
    CHECK(t.mode[0] == 0 && t.mode[1] == -1);
    /* Surfaces u - (y_ref + 0.5), u - (y_ref - 0.5). */
    CHECK_NEAR(tb_zc(&t, 0), -0.2, 1e-15);
    CHECK_NEAR(t.zc[1], 0.8, 1e-15);
    CHECK_NEAR(t.zc[2], 1.0 - 2.0, 1e-15);
    CHECK_NEAR(t.zc[3], 0.0, 1e-15); /* engaged downward: u - u_k */
    /* Element 0 takes up the slack (fixed step past the contact), element 1 reverses. */
    tb_u(&t, 0, 2, 0.8, 1.2);
    CHECK_NEAR(tb_out(&t, 0), 0.0, 0); /* frozen: still disengaged */
    CHECK_NEAR(t.y[0][1], 1.5, 1e-15); /* engaged downward, but not dragged back up past y_ref */
    tb_u(&t, 0, 2, 0.8, 0.9);
    CHECK_NEAR(tb_out(&t, 1), 1.4, 1e-15); /* while it pushes down, y = u + 0.5 */
    tb_u(&t, 0, 2, 0.8, 1.2);
    CHECK_NEAR(tb_major(&t, 0.1, 0), 0.3, 1e-15);
    CHECK_NEAR(t.y[0][1], 1.5, 1e-15); /* released, held at the last major step's value */
    CHECK(t.mode[0] == 1 && t.mode[1] == 0 && y_ref[1] == 1.5);
    /* Engaged upward, the first surface is u - u_k: a located falling crossing releases. */
    tb_u(&t, 0, 2, 0.8 + 1e-16, 1.2);
    CHECK(fabs(tb_zc(&t, 0)) < 1e-15);
    tb_event(&t, 0.2, 0, -1, -1);
    CHECK(t.mode[0] == 0);
    tb_u(&t, 0, 2, 0.5, 1.2);
    CHECK_NEAR(tb_out(&t, 0), 0.3, 1e-15);
    /* Engaged upward, a trial point after an unlocated turn: held at y_ref, not dragged back. */
    tb_u(&t, 0, 2, 1.0, 1.2);
    tb_event(&t, 0.25, -1);
    CHECK(t.mode[0] == 1 && y_ref[0] == 0.5);
    tb_u(&t, 0, 2, 0.9, 1.2);
    CHECK_NEAR(tb_out(&t, 0), 0.5, 0);
    /* An input that stops exactly where it was keeps the contact. */
    tb_u(&t, 0, 2, 1.0, 1.2);
    tb_event(&t, 0.27, -1);
    CHECK(t.mode[0] == 1);
    tb_u(&t, 0, 2, 0.3, 1.2);
    tb_event(&t, 0.28, -1);
    CHECK(t.mode[0] == 0 && tb_out(&t, 0) == 0.5);
    /* A contact point exactly reached keeps the present mode (here disengaged). */
    tb_u(&t, 0, 2, 1.0, 1.2);
    tb_event(&t, 0.3, -1);
    CHECK(t.mode[0] == 0);
    tb_event(&t, 0.35, 0, 1, -1); /* ...unless located crossing into contact */
    CHECK(t.mode[0] == 1);

    tb_set(&t, "x0", "0");
    tb_set(&t, "width", "-1");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'width' must be finite and >= 0, got -1"));
    tb_free(&t);
}

/* u = sin t, width 1, x0 = 0, steps of 0.1 (and events): contact at sin t = 0.5, t = pi/6
 * (closed form). Near the top the input turns at pi/2; with t_k the last major step before it,
 * the release is located where sin t comes back to sin t_k, t = pi - t_k, and the output is held
 * at sin t_k - 0.5. The downward contact is then at sin t = sin t_k - 1. */
static void test_backlash_located(void)
{
    tb t;
    loop L = {&t, sin_t, 1, {0}, 0};
    double time = 0.0, t_k = 0.0, hold;
    tb_begin(&t, &lb_block_Backlash);
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    t.u[0][0] = 0.0;
    tb_event(&t, 0.0, -1);
    while (time < 4.0 && L.n_events < 3) {
        if (time < PI / 2) {
            t_k = time;
        }
        time = loop_step(&L, time, 0.1);
    }
    CHECK(L.n_events == 3);
    hold = sin(t_k) - 0.5;
    CHECK_NEAR(L.events[0], PI / 6, 1e-12);
    CHECK_NEAR(L.events[1], PI - t_k, 1e-9);
    CHECK_NEAR(L.events[2], PI + asin(1.0 - sin(t_k)), 1e-9);
    CHECK(t.mode[0] == -1);
    CHECK(1.0 - 0.5 - hold < 0.1 * 0.1); /* the documented shortfall: within one step's rise */
    tb_free(&t);
}

/* ---- library ------------------------------------------------------------------------------- */

static void test_descriptors(void)
{
    const lb_block_type *const zc_types[] = {
        &lb_block_Saturation, &lb_block_DeadZone,    &lb_block_Abs,        &lb_block_Sign,
        &lb_block_Switch,     &lb_block_MinMax,      &lb_block_Integrator, &lb_block_HitCrossing,
        &lb_block_Relay,      &lb_block_RateLimiter, &lb_block_Backlash,
    };
    const char *const new_names[] = {"HitCrossing", "Relay", "RateLimiter", "Backlash"};
    for (size_t k = 0; k < sizeof zc_types / sizeof zc_types[0]; k++) {
        const lb_block_type *ty = zc_types[k];
        CHECK(ty->zero_crossings != NULL && ty->event != NULL && ty->output != NULL);
        CHECK(strstr(ty->doc, "docs/zero-crossings.md") != NULL);
        CHECK(strstr(ty->doc, "Zero crossings:") != NULL);
    }
    for (size_t k = 0; k < sizeof new_names / sizeof new_names[0]; k++) {
        int found = 0;
        for (int j = 0; j < lb_core_library.n_types; j++) {
            found += strcmp(lb_core_library.types[j]->name, new_names[k]) == 0;
        }
        CHECK(found == 1);
    }
}

int main(void)
{
    test_descriptors();
    test_saturation();
    test_saturation_located();
    test_dead_zone();
    test_abs_sign();
    test_switch();
    test_minmax();
    test_integrator_limits();
    test_integrator_located();
    test_hit_crossing();
    test_hit_crossing_located();
    test_relay();
    test_relay_located();
    test_rate_limiter();
    test_rate_limiter_located();
    test_backlash();
    test_backlash_located();
    return lb_test_report("test_blocks_zc");
}
