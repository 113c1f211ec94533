/*
 * Tests of the delay blocks (TransportDelay, VariableTransportDelay, VectorDelay, DiscreteDelay)
 * and of their shared history (blocks/core/delay_history.c).
 *
 * Most checks run diagrams through the public API (lb_model_load_string, a memory sink). The
 * references are independent of the blocks: a method-of-steps solution of the delay equation
 * computed here, closed forms (sin(t - d(t)), shifted samples, a pulse of known width and area),
 * and, for the history itself, polynomials that its interpolation reproduces exactly. A small
 * hand-built host drives the callbacks directly where the engine would hide what is checked:
 * that trial points never enter the history, and that the ring buffer survives growing while
 * wrapped.
 */
#include "blocks/core/core.h"
#include "blocks/core/delay_history.h"
#include "engine/core/runner.h"
#include "limber/limber.h"
#include "testlib.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- running diagrams -------------------------------------------------------------------- */

typedef lb_test_table table;

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

static double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

static void quiet(void *user, lb_log_level level, const char *message)
{
    (void)user;
    (void)level;
    (void)message;
}

/* Load, compile and simulate an XML diagram; solver NULL / step NAN keep the diagram's. Returns
 * the status of the first failing stage; the diagnostic goes to *d. */
static lb_status run_diagram(const char *xml, const char *solver, double step, table *out,
                             lb_diag *d, lb_sim_stats *stats)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_sim_options o;
    lb_sink sink;
    lb_status st;
    lb_test_table_sink(out, &sink);
    lb_diag_clear(d);
    lb_sim_options_init(&o);
    o.solver = solver;
    o.step = step;
    lb_context_set_logger(ctx, quiet, NULL);
    st = lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "test.xml", &m, d);
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, d);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, stats, d);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st;
}

static int run_ok(const char *xml, const char *solver, double step, table *out)
{
    lb_diag d;
    lb_status st = run_diagram(xml, solver, step, out, &d, NULL);
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "run failed: %s\n", buf);
    }
    return st == LB_OK;
}

/* ---- the closed loop with a 0.3 s transport delay ---------------------------------------- */

/* x'(t) = 1 - x(t) - 2 x(t - 0.3), x(t) = 0 for t <= 0: an Integrator fed by a Sum of a constant,
 * its own output and twice its output delayed by a TransportDelay (initial 0). */
static const char *loop_xml =
    "<diagram schema=\"1\" name=\"delay_loop\">"
    "<simulation stop_time=\"3\" solver=\"dopri5\" rtol=\"1e-10\" atol=\"1e-12\" "
    "output_step=\"0.01\"/>"
    "<block name=\"one\" type=\"Constant\"><param name=\"value\" value=\"1\"/></block>"
    "<block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+--\"/></block>"
    "<block name=\"x\" type=\"Integrator\"><param name=\"x0\" value=\"0\"/></block>"
    "<block name=\"delay\" type=\"TransportDelay\"><param name=\"delay\" value=\"0.3\"/></block>"
    "<block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"2\"/></block>"
    "<connect from=\"one.y\" to=\"sum.u1\"/>"
    "<connect from=\"x.y\" to=\"sum.u2\"/>"
    "<connect from=\"k.y\" to=\"sum.u3\"/>"
    "<connect from=\"sum.y\" to=\"x.u\"/>"
    "<connect from=\"x.y\" to=\"delay.u\"/>"
    "<connect from=\"delay.y\" to=\"k.u\"/>"
    "<log signal=\"x.y\" name=\"x\"/>"
    "<log signal=\"delay.y\" name=\"xd\"/>"
    "</diagram>";

#define MOS_TAU 0.3
#define MOS_N 3000                 /* RK4 steps per delay interval */
#define MOS_H (MOS_TAU / MOS_N)    /* 1e-4: the grid is aligned with the delay */
#define MOS_STEPS (10 * MOS_N + 1) /* up to t = 3 */

static double mos_f(double x, double xd)
{
    return 1.0 - x - 2.0 * xd;
}

/* The reference by the method of steps. On each interval [k tau, (k + 1) tau] the delayed term
 * x(t - tau) is the already computed solution of the previous interval (0 before t = 0), so the
 * equation there is an ODE in x alone. It is integrated by classical RK4 with h = tau / 3000 on a
 * grid aligned with the delay, storing x and x' at every grid point. An RK4 stage at a grid point
 * reads the stored x(t_j) exactly; a stage at a half step reads the midpoint of a previous grid
 * interval from the cubic Hermite interpolant of the stored values and exact slopes x' (error
 * h^4 / 384 |x''''|, about 1e-19). No step straddles a point k tau where derivatives jump, so the
 * reference is accurate to about 1e-13, far below the 1e-6 under test. */
static void mos_reference(double *x, double *f)
{
    x[0] = 0.0;
    f[0] = mos_f(0.0, 0.0);
    for (int n = 0; n + 1 < MOS_STEPS; n++) {
        double h = MOS_H, d0, dm, d1, k1, k2, k3, k4;
        int j = n - MOS_N; /* grid index of t_n - tau */
        d0 = j >= 0 ? x[j] : 0.0;
        d1 = j + 1 >= 0 ? x[j + 1] : 0.0;
        dm = j >= 0 ? 0.5 * (x[j] + x[j + 1]) + h / 8.0 * (f[j] - f[j + 1]) : 0.0;
        k1 = mos_f(x[n], d0);
        k2 = mos_f(x[n] + 0.5 * h * k1, dm);
        k3 = mos_f(x[n] + 0.5 * h * k2, dm);
        k4 = mos_f(x[n] + h * k3, d1);
        x[n + 1] = x[n] + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        f[n + 1] = mos_f(x[n + 1], d1);
    }
}

/* Largest |x - reference| over the rows, and the same for the delayed signal. */
static double loop_error(const table *tb, const double *ref, double *err_delayed)
{
    double worst = 0.0, worst_d = 0.0;
    for (int r = 0; r < tb->rows; r++) {
        long n = lround(tb->t[r] / MOS_H);
        double xd = n - MOS_N >= 0 ? ref[n - MOS_N] : 0.0;
        if (fabs(tb->t[r] - (double)n * MOS_H) > 1e-9) {
            continue; /* not on the reference grid (never with output_step 0.01) */
        }
        worst = fmax(worst, fabs(at(tb, r, 0) - ref[n]));
        worst_d = fmax(worst_d, fabs(at(tb, r, 1) - xd));
    }
    *err_delayed = worst_d;
    return worst;
}

static void test_loop_method_of_steps(void)
{
    double *ref = malloc(MOS_STEPS * sizeof *ref), *f = malloc(MOS_STEPS * sizeof *f);
    table a, b;
    double ea, ead, eb, ebd, diff = 0.0;
    CHECK(ref != NULL && f != NULL);
    if (!ref || !f) {
        free(ref);
        free(f);
        return;
    }
    mos_reference(ref, f);
    /* Sanity of the reference itself: on [0, 0.3] the delayed term is 0, so x = 1 - exp(-t). */
    CHECK_NEAR(ref[MOS_N], 1.0 - exp(-MOS_TAU), 1e-13);

    CHECK(run_ok(loop_xml, NULL, NAN, &a));
    CHECK(run_ok(loop_xml, "rk4", 0.01, &b));
    CHECK(a.rows == 301 && b.rows == 301);
    if (a.rows == 301 && b.rows == 301) {
        ea = loop_error(&a, ref, &ead);
        eb = loop_error(&b, ref, &ebd);
        for (int r = 0; r < a.rows; r++) {
            diff = fmax(diff, fabs(at(&a, r, 0) - at(&b, r, 0)));
        }
        printf("delay loop vs method of steps: dopri5 (rtol 1e-10) %.3g (delayed %.3g), "
               "rk4 (h 0.01) %.3g (delayed %.3g); dopri5 vs rk4 %.3g\n",
               ea, ead, eb, ebd, diff);
        CHECK(ea <= 1e-6);
        CHECK(ead <= 1e-6);
        CHECK(eb <= 1e-6);
        CHECK(ebd <= 1e-6);
        CHECK(diff <= 1e-6);
        /* The delay matters: x overshoots its equilibrium 1 / 3 by far. */
        {
            double peak = 0.0;
            for (int n = 0; n < MOS_STEPS; n++) {
                peak = fmax(peak, ref[n]);
            }
            printf("delay loop: peak x %.6f (equilibrium 1/3)\n", peak);
            CHECK(peak > 1.0 / 3.0 + 0.03); /* without the delay, x rises monotonically */
        }
    }
    tbl_free(&a);
    tbl_free(&b);
    free(ref);
    free(f);
}

/* ---- VectorDelay: a unit pulse reaching every tap ----------------------------------------- */

static void vd_xml(char *buf, size_t size, const char *vd_params, int stations)
{
    snprintf(buf, size,
             "<diagram schema=\"1\" name=\"pulse\">"
             "<simulation stop_time=\"1.6\" solver=\"rk4\" step=\"0.001\" output_step=\"0.001\"/>"
             "<block name=\"on\" type=\"Step\"><param name=\"time\" value=\"0.1\"/></block>"
             "<block name=\"off\" type=\"Step\"><param name=\"time\" value=\"0.2\"/></block>"
             "<block name=\"pulse\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>"
             "<block name=\"V\" type=\"Constant\"><param name=\"value\" value=\"20\"/></block>"
             "<block name=\"vd\" type=\"VectorDelay\">%s</block>"
             "<connect from=\"on.y\" to=\"pulse.u1\"/>"
             "<connect from=\"off.y\" to=\"pulse.u2\"/>"
             "<connect from=\"pulse.y\" to=\"vd.u1\"/>"
             "%s"
             "<log signal=\"vd.y\" name=\"y\"/>"
             "</diagram>",
             vd_params, stations ? "<connect from=\"V.y\" to=\"vd.u2\"/>" : "");
}

/* Each tap: the pulse (height 1 on [0.1, 0.2)) must arrive at 0.1 + tau and leave at
 * 0.2 + tau within one output sample (0.001 s), with its area 0.1 within 1 %. */
static void check_pulse(const table *tb, const double *taus, int n, const char *what)
{
    const double dt = 0.001;
    CHECK(tb->width == n);
    if (tb->width != n) {
        return;
    }
    for (int i = 0; i < n; i++) {
        double rise = NAN, fall = NAN, area = 0.0, before = 0.0;
        for (int r = 0; r < tb->rows; r++) {
            double y = at(tb, r, i);
            if (isnan(rise) && y >= 0.5) {
                rise = tb->t[r];
            } else if (!isnan(rise) && isnan(fall) && y < 0.5) {
                fall = tb->t[r];
            }
            if (tb->t[r] < 0.1 + taus[i] - 2 * dt) {
                before = fmax(before, fabs(y));
            }
            if (r > 0) {
                area += 0.5 * (y + at(tb, r - 1, i)) * (tb->t[r] - tb->t[r - 1]);
            }
        }
        printf("%s tap %d (tau %g): rise %.4f, fall %.4f, area %.6f\n", what, i + 1, taus[i], rise,
               fall, area);
        CHECK(fabs(rise - (0.1 + taus[i])) <= dt + 1e-9);
        CHECK(fabs(fall - (0.2 + taus[i])) <= dt + 1e-9);
        CHECK(fabs(area - 0.1) <= 0.01 * 0.1);
        CHECK(before <= 1e-12);
    }
}

static void test_vector_delay_pulse(void)
{
    char xml[4096];
    table tb;
    const double taus[] = {0, 0.25, 0.5, 1.0};
    const double odd[] = {0, 0.2505, 0.5, 1.0}; /* reads between records */

    vd_xml(xml, sizeof xml, "<param name=\"taus\" value=\"[0 0.25 0.5 1.0]\"/>", 0);
    CHECK(run_ok(xml, NULL, NAN, &tb));
    check_pulse(&tb, taus, 4, "taus");
    tbl_free(&tb);

    vd_xml(xml, sizeof xml, "<param name=\"taus\" value=\"[0 0.2505 0.5 1.0]\"/>", 0);
    CHECK(run_ok(xml, NULL, NAN, &tb));
    check_pulse(&tb, odd, 4, "taus (off grid)");
    tbl_free(&tb);

    /* Stations 0, 5, 10, 20 at V = 20: tau = (x - 0) / 20 = 0, 0.25, 0.5, 1. */
    vd_xml(xml, sizeof xml,
           "<param name=\"mode\" value=\"stations\"/>"
           "<param name=\"stations\" value=\"[0 5 10 20]\"/>"
           "<param name=\"max_delay\" value=\"1.5\"/>",
           1);
    CHECK(run_ok(xml, NULL, NAN, &tb));
    check_pulse(&tb, taus, 4, "stations");
    tbl_free(&tb);
}

/* ---- VariableTransportDelay -------------------------------------------------------------- */

static void test_variable_delay(void)
{
    /* y = sin(t - d(t)) with d(t) = 0.2 + 0.05 sin(2 t); t - d(t) crosses 0 near t = 0.2, where
     * the initial value 0 = sin(0) joins continuously. */
    const char *xml =
        "<diagram schema=\"1\" name=\"vtd\">"
        "<simulation stop_time=\"5\" solver=\"rk4\" step=\"0.01\" output_step=\"0.01\"/>"
        "<block name=\"u\" type=\"Sine\"/>"
        "<block name=\"d\" type=\"Sine\"><param name=\"amplitude\" value=\"0.05\"/>"
        "<param name=\"frequency\" value=\"2\"/><param name=\"bias\" value=\"0.2\"/></block>"
        "<block name=\"vtd\" type=\"VariableTransportDelay\">"
        "<param name=\"max_delay\" value=\"0.5\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"now\" type=\"VariableTransportDelay\">"
        "<param name=\"max_delay\" value=\"0.5\"/></block>"
        "<connect from=\"u.y\" to=\"vtd.u1\"/>"
        "<connect from=\"d.y\" to=\"vtd.u2\"/>"
        "<connect from=\"u.y\" to=\"now.u1\"/>"
        "<connect from=\"zero.y\" to=\"now.u2\"/>"
        "<log signal=\"vtd.y\"/><log signal=\"now.y\"/><log signal=\"u.y\"/>"
        "</diagram>";
    table tb;
    double worst = 0.0, worst_now = 0.0;
    CHECK(run_ok(xml, NULL, NAN, &tb));
    CHECK(tb.rows == 501);
    for (int r = 0; r < tb.rows; r++) {
        double t = tb.t[r], q = t - (0.2 + 0.05 * sin(2 * t));
        double expect = q >= 0 ? sin(q) : 0.0;
        worst = fmax(worst, fabs(at(&tb, r, 0) - expect));
        worst_now = fmax(worst_now, fabs(at(&tb, r, 1) - at(&tb, r, 2)));
    }
    printf("VariableTransportDelay (rk4, h 0.01): max error vs sin(t - d(t)) %.3g; delay 0: %.3g\n",
           worst, worst_now);
    CHECK(worst <= 1e-6);
    CHECK(worst_now == 0.0);
    tbl_free(&tb);
}

/* ---- DiscreteDelay ----------------------------------------------------------------------- */

static void test_discrete_delay(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"dd\">"
        "<simulation stop_time=\"1\" solver=\"rk4\" step=\"0.01\" output_step=\"0.1\"/>"
        "<block name=\"clk\" type=\"Clock\"/>"
        "<block name=\"dd\" type=\"DiscreteDelay\"><param name=\"n\" value=\"3\"/>"
        "<param name=\"x0\" value=\"-1\"/><param name=\"sample_time\" value=\"0.1\"/></block>"
        "<block name=\"c\" type=\"Constant\"><param name=\"value\" value=\"[3 4]\"/></block>"
        "<block name=\"dv\" type=\"DiscreteDelay\"><param name=\"n\" value=\"2\"/>"
        "<param name=\"x0\" value=\"[1 2]\"/><param name=\"sample_time\" value=\"0.1\"/></block>"
        "<connect from=\"clk.y\" to=\"dd.u\"/>"
        "<connect from=\"c.y\" to=\"dv.u\"/>"
        "<log signal=\"dd.y\"/><log signal=\"dv.y\"/>"
        "</diagram>";
    table tb;
    CHECK(run_ok(xml, NULL, NAN, &tb));
    CHECK(tb.rows == 11 && tb.width == 3);
    for (int r = 0; r < tb.rows && tb.width == 3; r++) {
        /* Hit k at t = 0.1 k sees u[k - 3] = 0.1 (k - 3), or x0 = -1 for k < 3. */
        double expect = r >= 3 ? 0.1 * (r - 3) : -1.0;
        CHECK_NEAR(at(&tb, r, 0), expect, 1e-12);
        CHECK(at(&tb, r, 1) == (r >= 2 ? 3.0 : 1.0));
        CHECK(at(&tb, r, 2) == (r >= 2 ? 4.0 : 2.0));
    }
    tbl_free(&tb);
}

/* ---- bad input --------------------------------------------------------------------------- */

static void expect_failure(const char *xml, lb_status want, const char *text, lb_diag *d)
{
    table tb;
    lb_status st = run_diagram(xml, NULL, NAN, &tb, d, NULL);
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    printf("expected failure (%s): %s\n", lb_status_str(st), buf);
    CHECK(st == want);
    CHECK(strstr(buf, text) != NULL);
    tbl_free(&tb);
}

static void test_bad_input(void)
{
    lb_diag d;
    char xml[4096];
    const char *time_at;
    expect_failure("<diagram schema=\"1\" name=\"neg\">"
                   "<block name=\"c\" type=\"Constant\"/>"
                   "<block name=\"td\" type=\"TransportDelay\">"
                   "<param name=\"delay\" value=\"-0.1\"/></block>"
                   "<connect from=\"c.y\" to=\"td.u\"/><log signal=\"td.y\"/></diagram>",
                   LB_ERR_MODEL, "parameter 'delay' must be positive", &d);
    CHECK(strstr(d.path, "td") != NULL);

    /* The delay input is a ramp t that passes max_delay = 0.5 at t = 0.5: the run stops with
     * LB_ERR_SOLVER (the CLI's exit code 1) and a message naming the time. */
    expect_failure("<diagram schema=\"1\" name=\"over\">"
                   "<simulation stop_time=\"2\" solver=\"rk4\" step=\"0.01\"/>"
                   "<block name=\"u\" type=\"Sine\"/><block name=\"d\" type=\"Ramp\"/>"
                   "<block name=\"vtd\" type=\"VariableTransportDelay\">"
                   "<param name=\"max_delay\" value=\"0.5\"/></block>"
                   "<connect from=\"u.y\" to=\"vtd.u1\"/><connect from=\"d.y\" to=\"vtd.u2\"/>"
                   "<log signal=\"vtd.y\"/></diagram>",
                   LB_ERR_SOLVER, "exceeds max_delay (0.5)", &d);
    time_at = strstr(d.message, "at t = ");
    CHECK(time_at != NULL);
    if (time_at) {
        double t = strtod(time_at + 7, NULL);
        CHECK(t > 0.5 && t <= 0.51);
    }

    expect_failure("<diagram schema=\"1\" name=\"negtau\">"
                   "<block name=\"c\" type=\"Constant\"/>"
                   "<block name=\"vd\" type=\"VectorDelay\">"
                   "<param name=\"taus\" value=\"[0 -0.1 0.2]\"/></block>"
                   "<connect from=\"c.y\" to=\"vd.u\"/><log signal=\"vd.y\"/></diagram>",
                   LB_ERR_MODEL, "parameter 'taus' must be >= 0 and finite (element 2 is -0.1)",
                   &d);

    snprintf(xml, sizeof xml, "%s",
             "<diagram schema=\"1\" name=\"mode\">"
             "<block name=\"c\" type=\"Constant\"/>"
             "<block name=\"vd\" type=\"VectorDelay\"><param name=\"mode\" value=\"tau\"/>"
             "<param name=\"taus\" value=\"1\"/></block>"
             "<connect from=\"c.y\" to=\"vd.u\"/><log signal=\"vd.y\"/></diagram>");
    expect_failure(xml, LB_ERR_MODEL, "parameter 'mode' must be \"taus\" or \"stations\"", &d);

    expect_failure(
        "<diagram schema=\"1\" name=\"nomax\">"
        "<block name=\"c\" type=\"Constant\"/>"
        "<block name=\"vd\" type=\"VectorDelay\"><param name=\"mode\" value=\"stations\"/>"
        "<param name=\"stations\" value=\"[0 1]\"/></block>"
        "<connect from=\"c.y\" to=\"vd.u1\"/><connect from=\"c.y\" to=\"vd.u2\"/>"
        "<log signal=\"vd.y\"/></diagram>",
        LB_ERR_MODEL, "parameter 'max_delay' must be a positive finite scalar", &d);
}

/* ---- the callbacks on the engine's single-block runner (engine/core/runner.h) ------------- */

typedef lb_runner hb;

/* type with these parameters (name, value text, ..., NULL), set up as the compiler would with
 * inputs of width `width` (a second input, the delay, of width 1) and laid out; init not yet
 * called. type NULL: only the host and a block bound to it. The setup's status. */
static lb_status hb_start(hb *h, const lb_block_type *type, int width, const char *const *params)
{
    const int widths[2] = {width, 1};
    char msg[256];
    lb_status st;
    if (lb__runner_begin(h, type, "test") != LB_OK) {
        fprintf(stderr, "test bug: out of memory\n");
        abort();
    }
    if (!type) {
        return LB_OK;
    }
    for (int k = 0; params && params[k]; k += 2) {
        int i = lb__runner_param_index(h, params[k]);
        if (i < 0 || lb__runner_param(h, i, params[k + 1], 1, msg, sizeof msg) != LB_OK) {
            fprintf(stderr, "test bug: %s = %s\n", params[k], params[k + 1]);
            abort();
        }
    }
    if (lb__runner_defaults(h, msg, sizeof msg) != LB_OK) {
        fprintf(stderr, "test bug: %s\n", msg);
        abort();
    }
    st = lb__runner_setup(h, 1, type->n_inputs > 1 ? 2 : 1, widths);
    if (st == LB_OK && lb__runner_alloc(h) != LB_OK) {
        st = LB_ERR_NOMEM;
    }
    return st;
}

static void hb_end(hb *h)
{
    lb__runner_free(h);
}

/* Trial points never enter the history. The test plays an explicit solver: every step calls
 * output at four stage times with a wild input (1000, which no accepted step ever has), then
 * output and update at the accepted time with u = sin(t). The delayed output must follow
 * sin(t - delay) throughout (Hermite error about 1e-8 here), and the history must hold exactly
 * one record per accepted step plus the one at the start. Steps vary from 0.002 to 0.01. */
static void test_trial_points(void)
{
    hb h;
    static const char *const params[] = {"delay", "0.05", "initial", "0", NULL};
    const double delay = 0.05;
    double t = 0.0, worst = 0.0, wild = 0.0;
    long steps = 0;
    CHECK(hb_start(&h, &lb_block_TransportDelay, 1, params) == LB_OK);
    CHECK(h.sh.max_step == delay);
    CHECK(h.sh.ft[0] == 0);
    CHECK(h.sh.out_w[0] == 1);
    h.b.t = 0.0;
    h.b.t_major = h.b.t; /* a major step */
    CHECK(lb_block_TransportDelay.init(&h.b) == LB_OK);
    h.u[0][0] = sin(0.0);
    CHECK(lb_block_TransportDelay.output(&h.b) == LB_OK);
    CHECK(h.y[0][0] == 0.0); /* the initial value before t = delay */
    CHECK(lb_block_TransportDelay.update(&h.b) == LB_OK);
    while (t < 2.0) {
        double step = 0.002 + 0.008 * (0.5 + 0.5 * sin(37.0 * (double)steps));
        const double c[4] = {0.0, 0.5, 0.5, 1.0};
        for (int k = 0; k < 4; k++) {
            h.b.t = t + c[k] * step;
            h.b.t_major = t; /* a trial point of the step from t */
            h.u[0][0] = 1000.0;
            CHECK(lb_block_TransportDelay.output(&h.b) == LB_OK);
            wild = fmax(wild, fabs(h.y[0][0]));
        }
        t += step;
        steps++;
        h.b.t = t;
        h.b.t_major = h.b.t; /* a major step */
        h.u[0][0] = sin(t);
        CHECK(lb_block_TransportDelay.output(&h.b) == LB_OK);
        if (t >= delay) {
            worst = fmax(worst, fabs(h.y[0][0] - sin(t - delay)));
        }
        CHECK(lb_block_TransportDelay.update(&h.b) == LB_OK);
    }
    printf("trial points: %ld accepted steps, %zu records taken, %zu held; max error %.3g, "
           "largest output %.3g\n",
           steps, lb__dhist_total(&h.b), lb__dhist_count(&h.b), worst, wild);
    CHECK(lb__dhist_total(&h.b) == (size_t)steps + 1);
    /* Old records are dropped: only about delay / step (at most 25) plus a few are held. */
    CHECK(lb__dhist_count(&h.b) <= 30);
    CHECK(worst <= 1e-6);
    CHECK(wild <= 1.0 + 1e-6);
    CHECK(h.n_errors == 0 && h.n_warnings == 0);
    hb_end(&h);
}

/* A fixed step longer than the delay: the newest record is held, and a warning says so once. */
static void test_long_step_warning(void)
{
    hb h;
    static const char *const params[] = {"delay", "0.05", "initial", "0", NULL};
    CHECK(hb_start(&h, &lb_block_TransportDelay, 1, params) == LB_OK);
    h.b.t = 0.0;
    h.b.t_major = h.b.t; /* a major step */
    CHECK(lb_block_TransportDelay.init(&h.b) == LB_OK);
    for (int k = 0; k <= 10; k++) {
        h.b.t = 0.1 * k;
        h.b.t_major = h.b.t; /* a major step */
        h.u[0][0] = (double)k;
        CHECK(lb_block_TransportDelay.output(&h.b) == LB_OK);
        if (k >= 1) {
            /* t - delay = 0.1 k - 0.05 lies after the newest record (k - 1): held. */
            CHECK_NEAR(h.y[0][0], (double)(k - 1), 1e-12);
        }
        CHECK(lb_block_TransportDelay.update(&h.b) == LB_OK);
    }
    CHECK(h.n_warnings == 1);
    hb_end(&h);
}

/* The ring survives wrapping, dropping and doubling while wrapped, and its interpolation is
 * exact for a cubic (the slopes, from cubics through four records, are then exact, and cubic
 * Hermite with exact slopes reproduces any cubic): p(t) = 2 - 3 t + 0.5 t^2 - 0.01 t^3, recorded
 * at uneven times. */
static double quad(double t)
{
    return 2.0 - 3.0 * t + 0.5 * t * t - 0.01 * t * t * t;
}

static void test_ring(void)
{
    hb h, all;
    double t = 0.0, worst = 0.0, v[2];
    int ok = 1, same = 1;
    size_t steady = 0;
    hb_start(&h, NULL, 2, NULL);
    h.b.t = 0.0;
    h.b.t_major = h.b.t; /* a major step */
    CHECK(lb__dhist_init(&h.b, 2, 1.0, 0.0) == LB_OK);
    /* A twin that keeps everything: dropping old records must not change any value read. */
    hb_start(&all, NULL, 2, NULL);
    all.b.t = 0.0;
    all.b.t_major = all.b.t; /* a major step */
    CHECK(lb__dhist_init(&all.b, 2, 1e3, 0.0) == LB_OK);
    /* Phase 1: steps of about 0.01 with keep = 1 s: about 100 records held in 128 slots, so the
     * ring wraps many times. Phase 2: steps of about 0.001: it must grow while wrapped. */
    for (int k = 0; k < 6000; k++) {
        double step = (k < 3000 ? 0.01 : 0.001) * (1.0 + 0.3 * sin(3.0 * k));
        t += step;
        h.b.t = t;
        h.b.t_major = h.b.t; /* a major step */
        v[0] = quad(t);
        v[1] = -quad(t);
        ok &= lb__dhist_record(&h.b, t, v) == LB_OK;
        ok &= lb__dhist_record(&all.b, t, v) == LB_OK;
        /* Values near the old end, right where records are being dropped, must not change. */
        if (k % 7 == 0) {
            double q = t - 1.0 + 0.0003 * (k % 13);
            same &= lb__dhist_read1(&h.b, q, 0, NULL, t) == lb__dhist_read1(&all.b, q, 0, NULL, t);
        }
        if (k == 2999) {
            steady = lb__dhist_count(&h.b);
        }
    }
    CHECK(ok);
    CHECK(same);
    CHECK(lb__dhist_count(&all.b) == 6000);
    printf("ring: %zu records held at steps of 0.01, %zu at steps of 0.001, capacity %llu\n",
           steady, lb__dhist_count(&h.b), (unsigned long long)((const lb__dhist *)h.b.aux)->cap);
    CHECK(steady >= 90 && steady <= 140);
    CHECK(lb__dhist_count(&h.b) >= 900);
    for (int k = 0; k <= 1000; k++) {
        double q = t - 1.0 + 0.001 * k;
        double out[2];
        lb__dhist_read(&h.b, q, NULL, t, out);
        worst = fmax(worst, fabs(out[0] - quad(q)));
        worst = fmax(worst, fabs(out[1] + quad(q)));
        worst = fmax(worst, fabs(lb__dhist_read1(&h.b, q, 1, NULL, t) + quad(q)));
    }
    printf("ring: max interpolation error for a cubic %.3g\n", worst);
    CHECK(worst <= 1e-9);
    CHECK(h.n_errors == 0 && all.n_errors == 0);
    hb_end(&h);
    hb_end(&all);
}

/* Setup facts: feedthrough as declared in docs/delays.md, max_step hints. */
static void test_setup_facts(void)
{
    hb h;
    static const char *const no_min[] = {"max_delay", "1", "initial", "0", "min_delay", "0", NULL};
    static const char *const min[] = {"max_delay", "1", "initial", "0", "min_delay", "0.1", NULL};
    static const char *const above[] = {"max_delay", "0.1", "initial", "0", "min_delay", "1", NULL};
    static const char *const zero_delay[] = {"delay", "0", "initial", "0", NULL};

    CHECK(hb_start(&h, &lb_block_VariableTransportDelay, 1, no_min) == LB_OK);
    CHECK(h.sh.ft[0] == 1 && h.sh.ft[1] == 1);
    CHECK(h.sh.max_step == 0.0);
    hb_end(&h);
    CHECK(hb_start(&h, &lb_block_VariableTransportDelay, 1, min) == LB_OK);
    CHECK(h.sh.ft[0] == 0 && h.sh.ft[1] == 1);
    CHECK(h.sh.max_step == 0.1);
    hb_end(&h);
    CHECK(hb_start(&h, &lb_block_VariableTransportDelay, 1, above) == LB_ERROR);
    CHECK(strstr(h.log, "min_delay") != NULL);
    hb_end(&h);

    CHECK(hb_start(&h, &lb_block_TransportDelay, 1, zero_delay) == LB_ERROR);
    CHECK(strstr(h.log, "parameter 'delay' must be positive") != NULL);
    hb_end(&h);
}

/* A delay below min_delay at run time is an error naming the time, like one above max_delay. */
static void test_below_min_delay(void)
{
    hb h;
    static const char *const params[] = {"max_delay", "1",   "initial", "0",
                                         "min_delay", "0.1", NULL};
    CHECK(hb_start(&h, &lb_block_VariableTransportDelay, 1, params) == LB_OK);
    h.b.t = 0.0;
    h.b.t_major = h.b.t; /* a major step */
    CHECK(lb_block_VariableTransportDelay.init(&h.b) == LB_OK);
    h.b.t = 0.25;
    h.b.t_major = h.b.t; /* a major step */
    h.u[1][0] = 0.05;
    CHECK(lb_block_VariableTransportDelay.output(&h.b) == LB_ERROR);
    CHECK(strstr(h.log, "u2 = 0.05 at t = 0.25 is below min_delay (0.1)") != NULL);
    hb_end(&h);
}

int main(void)
{
    test_loop_method_of_steps();
    test_vector_delay_pulse();
    test_variable_delay();
    test_discrete_delay();
    test_bad_input();
    test_trial_points();
    test_long_step_warning();
    test_ring();
    test_setup_facts();
    test_below_min_delay();
    return lb_test_report("blocks_delay");
}
