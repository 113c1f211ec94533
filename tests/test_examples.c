/*
 * Every example in diagrams/ against a closed form or an independent reference:
 *  - closed forms for the second-order step response (VALIDATION.md) and the two lags in series;
 *  - for linear closed loops, the state space assembled by hand from the diagram's equations and
 *    solved exactly with a matrix exponential (Taylor series with scaling and squaring, below);
 *  - for the nonlinear loop, the same equations integrated independently with RK4 at a 100x
 *    smaller step;
 *  - for the sampled-data examples, the exact discretization of the plant between sample hits.
 * Each diagram's JSON twin must give bit-identical output.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

/* ---- a memory sink ------------------------------------------------------------------------ */

typedef lb_test_table table;

static double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

/* Run a diagram file with options (solver/step may be NULL/NAN to keep the file's). */
static int run_file(const char *file, const char *solver, double step, table *out)
{
    char path[1024];
    lb_sim_options o;
    snprintf(path, sizeof path, "%s/diagrams/%s", LIMBER_SOURCE_DIR, file);
    lb_sim_options_init(&o);
    o.solver = solver;
    o.step = step;
    return lb_test_run(NULL, path, &o, out, NULL, NULL) == LB_OK;
}

/* ---- matrix exponential ---------------------------------------------------------------- */

#define NMAX 8

static void matmul(int n, const double *a, const double *b, double *c)
{
    double t[NMAX * NMAX];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < n; k++) {
                s += a[i * n + k] * b[k * n + j];
            }
            t[i * n + j] = s;
        }
    }
    memcpy(c, t, (size_t)(n * n) * sizeof *c);
}

/* E = exp(A t) by scaling and squaring of a 20-term Taylor series. */
static void expm(int n, const double *a, double t, double *e)
{
    double m[NMAX * NMAX], term[NMAX * NMAX], norm = 0;
    int s = 0;
    for (int i = 0; i < n * n; i++) {
        m[i] = a[i] * t;
        norm = fmax(norm, fabs(m[i]));
    }
    while (norm * n > 0.5) {
        norm /= 2;
        s++;
    }
    for (int i = 0; i < n * n; i++) {
        m[i] = ldexp(m[i], -s);
        e[i] = term[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    }
    for (int k = 1; k <= 20; k++) {
        matmul(n, term, m, term);
        for (int i = 0; i < n * n; i++) {
            term[i] /= k;
            e[i] += term[i];
        }
    }
    for (int k = 0; k < s; k++) {
        matmul(n, e, e, e);
    }
}

/* x(t) = exp(A t) x0 for an autonomous linear system (inputs folded in as constant states). */
static double lin_state(int n, const double *a, const double *x0, double t, int which)
{
    double e[NMAX * NMAX], s = 0;
    expm(n, a, t, e);
    for (int k = 0; k < n; k++) {
        s += e[which * n + k] * x0[k];
    }
    return s;
}

/* ---- the examples ------------------------------------------------------------------------ */

static double max_err_json_twin(const char *xml, const table *a)
{
    char json[256];
    table b;
    double worst = 0;
    snprintf(json, sizeof json, "%.*s.json", (int)(strlen(xml) - 4), xml);
    if (!run_file(json, NULL, NAN, &b)) {
        return INFINITY;
    }
    if (b.rows != a->rows || b.width != a->width) {
        tbl_free(&b);
        return INFINITY;
    }
    for (int r = 0; r < a->rows; r++) {
        worst = fmax(worst, fabs(a->t[r] - b.t[r]));
        for (int c = 0; c < a->width; c++) {
            worst = fmax(worst, fabs(at(a, r, c) - at(&b, r, c)));
        }
    }
    tbl_free(&b);
    return worst;
}

static double second_order_exact(double t)
{
    const double wn = 2, zeta = 0.3, wd = wn * sqrt(1 - zeta * zeta);
    return 1 - exp(-zeta * wn * t) / sqrt(1 - zeta * zeta) * sin(wd * t + acos(zeta));
}

static void test_second_order(void)
{
    table tb;
    double worst = 0;
    CHECK(run_file("second_order.xml", NULL, NAN, &tb));
    CHECK(tb.rows == 1001);
    for (int r = 0; r < tb.rows; r++) {
        worst = fmax(worst, fabs(at(&tb, r, 0) - second_order_exact(tb.t[r])));
    }
    printf("second_order (dopri5, rtol 1e-9): max error vs closed form %.3g\n", worst);
    CHECK(worst < 1e-6);
    CHECK(max_err_json_twin("second_order.xml", &tb) == 0.0);
    tbl_free(&tb);
}

/* Fixed-step order: the error must fall by 2^p when h halves. It is measured at the rows that
 * are steps of both runs (the file's output step is 0.01), so dense output plays no part. */
static void test_order(const char *solver, double h, double expect)
{
    double err[2];
    int stride = h > 0.01 ? (int)lround(h / 0.01) : 1;
    for (int k = 0; k < 2; k++) {
        table tb;
        err[k] = 0;
        CHECK(run_file("second_order.xml", solver, h / (1 << k), &tb));
        for (int r = 0; r < tb.rows; r += stride) {
            err[k] = fmax(err[k], fabs(at(&tb, r, 0) - second_order_exact(tb.t[r])));
        }
        tbl_free(&tb);
    }
    printf("%s: error %.3g at h = %g, %.3g at h/2, ratio %.3f (expected %g)\n", solver, err[0], h,
           err[1], err[0] / err[1], expect);
    CHECK(fabs(err[0] / err[1] / expect - 1) < 0.1);
}

static void test_pi_loop(void)
{
    /* x = [xi, a, p, p', r]: PI state, actuator, plant position and rate, reference. */
    const double Kp = 2, Ki = 0.5, tau = 0.05;
    const double A[25] = {0, 0, -1, 0, 1, Ki / tau, -1 / tau, -Kp / tau, 0, Kp / tau, 0, 0, 0,
                          1, 0, 0,  1, 0, -1,       0,        0,         0, 0,        0, 0};
    const double x0[5] = {0, 0, 0, 0, 1};
    table tb;
    double worst = 0;
    CHECK(run_file("pi_loop.xml", NULL, NAN, &tb));
    for (int r = 0; r < tb.rows; r++) {
        worst = fmax(worst, fabs(at(&tb, r, 0) - lin_state(5, A, x0, tb.t[r], 2)));
        worst = fmax(worst, fabs(at(&tb, r, 1) - lin_state(5, A, x0, tb.t[r], 1)));
    }
    printf("pi_loop: max error vs matrix exponential %.3g\n", worst);
    CHECK(tb.rows == 401);
    CHECK(worst < 1e-7);
    CHECK(max_err_json_twin("pi_loop.xml", &tb) == 0.0);
    tbl_free(&tb);
}

static void test_pitch_loop(void)
{
    /* x = [xi, theta, theta', r]; delta = xi + Kp (r - theta). */
    const double Kp = 2, wn = 3.14159265358979323846, z = 0.3, w2 = wn * wn;
    const double A[16] = {0,           -1,      0, 1, 0, 0, 1, 0, w2, -w2 - w2 * Kp,
                          -2 * z * wn, w2 * Kp, 0, 0, 0, 0};
    const double x0[4] = {0, 0, 0, 1};
    table tb;
    double worst = 0;
    CHECK(run_file("pitch_loop.xml", NULL, NAN, &tb));
    for (int r = 0; r < tb.rows; r++) {
        double th = lin_state(4, A, x0, tb.t[r], 1), xi = lin_state(4, A, x0, tb.t[r], 0);
        worst = fmax(worst, fabs(at(&tb, r, 0) - th));
        worst = fmax(worst, fabs(at(&tb, r, 1) - (xi + Kp * (1 - th))));
    }
    printf("pitch_loop (rk4, h = 1e-3): max error vs matrix exponential %.3g\n", worst);
    CHECK(tb.rows == 2001);
    CHECK(worst < 1e-8);
    CHECK(max_err_json_twin("pitch_loop.xml", &tb) == 0.0);
    tbl_free(&tb);
}

/* The dead-zone/saturation loop integrated independently. */
static double dz(double u)
{
    return u > 0.1 ? u - 0.1 : u < -0.1 ? u + 0.1 : 0;
}

static double sat(double u)
{
    return u > 1 ? 1 : u < -1 ? -1 : u;
}

static void dzs_rhs(const double *x, double *dx)
{
    double u = sat(dz(4 * (1 - x[1]) - 2 * x[0]));
    dx[0] = u;
    dx[1] = x[0];
}

static void test_deadzone_saturation(void)
{
    table tb;
    double x[2] = {0, 0}, t = 0, worst = 0;
    const double h = 1e-5;
    long steps = 0;
    CHECK(run_file("deadzone_saturation.xml", NULL, NAN, &tb));
    for (int r = 0; r < tb.rows; r++) {
        while (t < tb.t[r] - 1e-12) {
            double k1[2], k2[2], k3[2], k4[2], y[2];
            dzs_rhs(x, k1);
            for (int i = 0; i < 2; i++) {
                y[i] = x[i] + 0.5 * h * k1[i];
            }
            dzs_rhs(y, k2);
            for (int i = 0; i < 2; i++) {
                y[i] = x[i] + 0.5 * h * k2[i];
            }
            dzs_rhs(y, k3);
            for (int i = 0; i < 2; i++) {
                y[i] = x[i] + h * k3[i];
            }
            dzs_rhs(y, k4);
            for (int i = 0; i < 2; i++) {
                x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
            }
            t = (double)++steps * h;
        }
        worst = fmax(worst, fabs(at(&tb, r, 0) - x[1]));
        worst = fmax(worst, fabs(at(&tb, r, 1) - x[0]));
    }
    printf("deadzone_saturation: max error vs RK4 at h = 1e-5: %.3g\n", worst);
    CHECK(tb.rows == 1001);
    CHECK(worst < 1e-5);
    /* The loop settles inside the dead zone: |4 (1 - theta)| <= 0.1 once the rate has died. */
    CHECK(fabs(1 - at(&tb, tb.rows - 1, 0)) < 0.05);
    CHECK(max_err_json_twin("deadzone_saturation.xml", &tb) == 0.0);
    tbl_free(&tb);
}

static void test_discrete_controller(void)
{
    /* Exact sampled-data solution: y(t_k+1) = e^-Ts y_k + (1 - e^-Ts) u_k and
     * u_k = u_k-1 + Kp e_k + (Ki Ts - Kp) e_k-1 with e_k = 1 - y_k. */
    const double Ts = 0.01, Kp = 3, Ki = 2, a = exp(-Ts);
    double y = 0, u_prev = 0, e_prev = 0, worst = 0;
    table tb;
    CHECK(run_file("discrete_controller.xml", NULL, NAN, &tb));
    CHECK(tb.rows == 501);
    for (int r = 0; r < tb.rows; r++) {
        double e = 1 - y;
        double u = u_prev + Kp * e + (Ki * Ts - Kp) * e_prev;
        worst = fmax(worst, fabs(at(&tb, r, 0) - y));
        worst = fmax(worst, fabs(at(&tb, r, 1) - u));
        y = a * y + (1 - a) * u;
        u_prev = u;
        e_prev = e;
    }
    printf("discrete_controller: max error vs exact discretization %.3g\n", worst);
    CHECK(worst < 1e-8);
    CHECK(max_err_json_twin("discrete_controller.xml", &tb) == 0.0);
    tbl_free(&tb);
}

static void test_multirate(void)
{
    /* Events: outer hits at 0.1 k sample 1.5 (1 - p); inner hits at 0.002 + 0.01 k output the
     * held command and store 4 (outer - v). Between events v' = 2 (cmd - v), p' = v exactly. */
    double v = 0, p = 0, cmd = 0, z = 0, outer = 0, t = 0, worst = 0;
    long k_out = 0, k_in = 0;
    table tb;
    CHECK(run_file("multirate.xml", NULL, NAN, &tb));
    CHECK(tb.rows == 801);
    for (int r = 0; r < tb.rows; r++) {
        double tr = tb.t[r];
        for (;;) {
            double to = 0.1 * (double)k_out, ti = 0.002 + 0.01 * (double)k_in;
            double te = fmin(to, ti), dt, g;
            if (te > tr + 1e-12) {
                break;
            }
            dt = te - t;
            g = exp(-2 * dt);
            p += cmd * dt + (v - cmd) * (1 - g) / 2;
            v = cmd + (v - cmd) * g;
            t = te;
            if (to <= ti) {
                outer = 1.5 * (1 - p);
                k_out++;
            } else {
                cmd = z;
                z = 4 * (outer - v);
                k_in++;
            }
        }
        {
            double dt = tr - t, g = exp(-2 * dt);
            double pr = p + cmd * dt + (v - cmd) * (1 - g) / 2, vr = cmd + (v - cmd) * g;
            worst = fmax(worst, fabs(at(&tb, r, 0) - pr));
            worst = fmax(worst, fabs(at(&tb, r, 1) - vr));
            worst = fmax(worst, fabs(at(&tb, r, 2) - cmd));
        }
    }
    printf("multirate (rk4, h = 1e-3, rates 0.1 and 0.01+0.002): max error vs exact %.3g\n", worst);
    CHECK(worst < 1e-9);
    CHECK(max_err_json_twin("multirate.xml", &tb) == 0.0);
    tbl_free(&tb);
}

static void test_filters(void)
{
    const double t1 = 0.2, t2 = 1.0;
    table tb;
    double worst = 0;
    CHECK(run_file("filters.xml", NULL, NAN, &tb));
    for (int r = 0; r < tb.rows; r++) {
        double t = tb.t[r];
        double fast = 2 * (1 - exp(-t / t1));
        double slow = 2 * (1 - (t1 * exp(-t / t1) - t2 * exp(-t / t2)) / (t1 - t2));
        worst = fmax(worst, fabs(at(&tb, r, 0) - fast));
        worst = fmax(worst, fabs(at(&tb, r, 1) - slow));
    }
    printf("filters (one subsystem file used twice): max error vs closed form %.3g\n", worst);
    CHECK(tb.rows == 301);
    CHECK(worst < 1e-7);
    CHECK(max_err_json_twin("filters.xml", &tb) == 0.0);
    tbl_free(&tb);
}

int main(void)
{
    test_second_order();
    test_order("euler", 1e-3, 2);
    test_order("heun", 1e-2, 4);
    test_order("rk4", 2e-2, 16);
    test_pi_loop();
    test_pitch_loop();
    test_deadzone_saturation();
    test_discrete_controller();
    test_multirate();
    test_filters();
    return lb_test_report("test_examples");
}
