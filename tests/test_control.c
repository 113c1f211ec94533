/*
 * The control block library (blocks/control) against closed forms and exact difference
 * equations, run through diagrams (the whole engine: setup, modes, zero crossings, time events)
 * and through the linearizer. Every reference is derived in the comment next to it, from the
 * block's transfer function or differential equation, not from its code:
 *  - PID, parallel and ideal: step and ramp responses in closed form; the discrete forms
 *    (forward, backward, trapezoidal) against difference equations written from their transfer
 *    functions; a saturated PI without anti-windup, with clamping and with back-calculation,
 *    recovering from saturation at the instants the closed form gives; the discrete
 *    back-calculation PI against the same controller built by hand from UnitDelay and
 *    Saturation (docs/examples/control/antiwindup_pi.xml); linearized, the transfer function;
 *  - DiscreteIntegrator: the three sums of a sampled ramp in closed form, limits, reset;
 *  - Notch: |H(j w)| = zeta_z/zeta_p and the linear model equal to the transfer function;
 *  - Derivative: the step response e^(-t/tau)/tau; tau = 0 refused;
 *  - Chirp: the zeros of a linear and a logarithmic sweep where the phase is k pi;
 *  - Quantizer: values, halves away from zero;
 *  - ScheduledGain, ScheduledTransferFcn, ScheduledPID: at each design point the fixed block's
 *    response to 1e-12, continuous in between, linearized at an instant the frozen model;
 *    schedules from a CSV file next to the diagram, and the file errors;
 *  - Lookup2D: bilinear values, clamped;
 *  - the conformance suite over parameter sets the defaults do not reach.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "blocks/control/control.h"
#include "engine/core/runner.h"
#include "limber/conformance.h"
#include "limber/linearize.h"
#include "testlib.h"

static const double PI = 3.14159265358979323846;

/* ---- diagrams ------------------------------------------------------------------------------ */

/* A diagram from a simulation element and a body, in buf. */
static const char *diagram(char *buf, size_t size, const char *sim, const char *fmt, ...)
{
    char body[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    snprintf(buf, size, "<diagram schema=\"1\" name=\"t\"><simulation %s/>%s</diagram>", sim, body);
    return buf;
}

static int run(const char *xml, lb_test_table *tb)
{
    memset(tb, 0, sizeof *tb);
    if (lb_test_run(xml, NULL, NULL, tb, NULL, NULL) != LB_OK) {
        lb_test_fail(__FILE__, __LINE__, "diagram did not run:\n%s", xml);
        return 0;
    }
    return 1;
}

static int col(const lb_test_table *tb, const char *name)
{
    int c = lb_test_col(tb, name, 0);
    if (c < 0) {
        lb_test_fail(__FILE__, __LINE__, "no logged signal '%s'", name);
    }
    return c;
}

/* The compile error of a diagram, for the refusal tests. */
static int compile_error(const char *xml, const char *words)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    char msg[2048] = "";
    int ok;
    lb_diag_clear(&d);
    if (lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "bad.xml", &m, &d) == LB_OK) {
        lb_system_compile(ctx, m, &sys, &d);
    }
    lb_diag_format(&d, msg, sizeof msg);
    ok = d.status != LB_OK && strstr(msg, words) != NULL;
    if (!ok) {
        fprintf(stderr, "  expected an error containing '%s', got: '%s'\n", words, msg);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return ok;
}

/* ---- linearization ------------------------------------------------------------------------- */

typedef struct model {
    lb_context *ctx;
    lb_model *m;
    lb_system *sys;
} model;

static int open_xml(model *md, const char *xml, const char *path)
{
    lb_diag d;
    lb_diag_clear(&d);
    md->ctx = lb_context_create(NULL);
    md->m = NULL;
    md->sys = NULL;
    if ((xml ? lb_model_load_string(md->ctx, xml, strlen(xml), LB_FORMAT_XML, "lin.xml", &md->m, &d)
             : lb_model_load(md->ctx, path, LB_FORMAT_AUTO, &md->m, &d)) != LB_OK ||
        lb_system_compile(md->ctx, md->m, &md->sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        lb_test_fail(__FILE__, __LINE__, "model: %s", buf);
        return 0;
    }
    return 1;
}

static void close_model(model *md)
{
    lb_system_destroy(md->sys);
    lb_model_destroy(md->m);
    lb_context_destroy(md->ctx);
}

static lb_lti_set *linearize(model *md, const double *t, int nt, const char *in, const char *out)
{
    lb_lin_options o;
    lb_lti_set *set = NULL;
    lb_diag d;
    const char *ins[1] = {in}, *outs[1] = {out};
    lb_lin_options_init(&o);
    lb_diag_clear(&d);
    o.times = t;
    o.n_times = nt;
    o.inputs = ins;
    o.n_inputs = 1;
    o.outputs = outs;
    o.n_outputs = 1;
    if (lb_system_linearize(md->sys, &o, &set, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        lb_test_fail(__FILE__, __LINE__, "linearize: %s", buf);
        return NULL;
    }
    return set;
}

/* |G(s) - H(s)| relative, with G the model's and H = num/den given in descending powers. */
static double tf_gap(const lb_lti *m, double re, double im, const double *num, int nn,
                     const double *den, int nd)
{
    double gr = 0, gi = 0, nr = 0, ni = 0, dr = 0, di = 0, hr, hi, den2;
    if (lb_lti_eval(m, 0, 0, re, im, &gr, &gi, NULL) != LB_OK) {
        return INFINITY;
    }
    for (int k = 0; k < nn; k++) { /* Horner in complex arithmetic */
        double t = nr * re - ni * im + num[k];
        ni = nr * im + ni * re;
        nr = t;
    }
    for (int k = 0; k < nd; k++) {
        double t = dr * re - di * im + den[k];
        di = dr * im + di * re;
        dr = t;
    }
    den2 = dr * dr + di * di;
    hr = (nr * dr + ni * di) / den2;
    hi = (ni * dr - nr * di) / den2;
    return hypot(gr - hr, gi - hi) / fmax(1.0, hypot(hr, hi));
}

/* ---- PID, continuous ----------------------------------------------------------------------- */

/* The PID's step and ramp responses from rest (the filter state starts at 0):
 *   parallel C(s) = P + I/s + D N s/(s + N):
 *     step e = 1:  y = P + I t + D N e^(-N t)
 *     ramp e = t:  y = P t + I t^2/2 + D (1 - e^(-N t))      (D N/(s (s + N)) = D (1/s - 1/(s+N)))
 *   ideal C(s) = P (1 + I/s + D N s/(s + N)): P times the parallel responses with gains 1, I, D. */
static void test_pid_closed_form(void)
{
    const double P = 2, I = 3, D = 0.5, N = 20;
    char xml[16384];
    for (int form = 0; form < 2; form++) {
        for (int ramp = 0; ramp < 2; ramp++) {
            lb_test_table tb;
            diagram(xml, sizeof xml,
                    "stop_time=\"2\" solver=\"dopri5\" rtol=\"1e-11\" "
                    "atol=\"1e-13\" output_step=\"0.05\"",
                    "<block name=\"e\" type=\"%s\"/>"
                    "<block name=\"c\" type=\"PID\"><param name=\"P\" value=\"%g\"/>"
                    "<param name=\"I\" value=\"%g\"/><param name=\"D\" value=\"%g\"/>"
                    "<param name=\"N\" value=\"%g\"/><param name=\"form\" value=\"%s\"/></block>"
                    "<connect from=\"e.y\" to=\"c.u\"/><log signal=\"c.y\" name=\"y\"/>",
                    ramp ? "Ramp" : "Constant", P, I, D, N, form ? "ideal" : "parallel");
            if (!run(xml, &tb)) {
                continue;
            }
            for (int r = 0; r < tb.rows; r++) {
                double t = tb.t[r], want;
                double kp = form ? P : P, ki = form ? P * I : I, kd = form ? P * D : D;
                want = ramp ? kp * t + ki * t * t / 2 + kd * (1 - exp(-N * t))
                            : kp + ki * t + kd * N * exp(-N * t);
                CHECK_NEAR(lb_test_at(&tb, r, col(&tb, "y")), want, 1e-8 * (1 + fabs(want)));
            }
            CHECK(tb.rows == 41);
            lb_test_table_free(&tb);
        }
    }
}

/* Linearized, the PID is its transfer function: C(s) = (Kp + Kd N) s^2 + (Kp N + Ki) s + Ki N
 * over s (s + N) for the parallel form with Kp = P, Ki = I, Kd = D (ideal: Ki = P I, Kd = P D). */
static void test_pid_linearized(void)
{
    const double P = 1.5, I = 0.7, D = 0.2, N = 30;
    char xml[8192];
    for (int form = 0; form < 2; form++) {
        model md;
        double t = 0.5, kp = P, ki = form ? P * I : I, kd = form ? P * D : D;
        double num[3] = {kp + kd * N, kp * N + ki, ki * N}, den[3] = {1, N, 0};
        lb_lti_set *set;
        diagram(xml, sizeof xml, "stop_time=\"1\"",
                "<block name=\"e\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
                "<block name=\"c\" type=\"PID\"><param name=\"P\" value=\"%g\"/>"
                "<param name=\"I\" value=\"%g\"/><param name=\"D\" value=\"%g\"/>"
                "<param name=\"N\" value=\"%g\"/><param name=\"form\" value=\"%s\"/></block>"
                "<connect from=\"e.y\" to=\"c.u\"/>",
                P, I, D, N, form ? "ideal" : "parallel");
        if (!open_xml(&md, xml, NULL)) {
            continue;
        }
        set = linearize(&md, &t, 1, "e.y", "c.y");
        if (set) {
            const lb_lti *m = set->models[0];
            CHECK(m->n == 2);
            for (int k = 0; k < 4; k++) {
                CHECK(tf_gap(m, 0.3 * k, 0.5 + 3.0 * k, num, 3, den, 3) < 1e-12);
            }
        }
        lb_lti_set_destroy(set);
        close_model(&md);
    }
}

/* ---- PID, discrete ------------------------------------------------------------------------- */

/* The discrete PID is P + I Ts K(z) + D N / (1 + N Ts K(z)), with K(z) = 1/(z - 1) (forward),
 * z/(z - 1) (backward), (z + 1)/(2 (z - 1)) (trapezoidal). Written as difference equations from
 * rest (e[-1] = 0, every term 0 before k = 0):
 *   integral   forward      i[k] = i[k-1] + I Ts e[k-1]
 *              backward     i[k] = i[k-1] + I Ts e[k]
 *              trapezoidal  i[k] = i[k-1] + I Ts (e[k] + e[k-1]) / 2
 *   derivative forward      D N (z - 1)/(z - 1 + N Ts):
 *                           d[k] = (1 - N Ts) d[k-1] + D N (e[k] - e[k-1])
 *              backward     D N (z - 1)/((1 + N Ts) z - 1):
 *                           d[k] = (d[k-1] + D N (e[k] - e[k-1])) / (1 + N Ts)
 *              trapezoidal  2 D N (z - 1)/((2 + N Ts) z + N Ts - 2):
 *                           d[k] = ((2 - N Ts) d[k-1] + 2 D N (e[k] - e[k-1])) / (2 + N Ts)
 *   y[k] = P e[k] + i[k] + d[k], with e[k] = sin(1.3 k Ts) (a Sine sampled by the PID). */
static void test_pid_discrete(void)
{
    const char *methods[3] = {"forward", "backward", "trapezoidal"};
    const double P = 2, I = 3, D = 0.4, N = 10, Ts = 0.05;
    char xml[8192];
    for (int mth = 0; mth < 3; mth++) {
        lb_test_table tb;
        double i = 0, d = 0, eprev = 0, worst = 0;
        diagram(xml, sizeof xml,
                "stop_time=\"2\" solver=\"rk4\" step=\"0.05\" output_step=\"0.05\"",
                "<block name=\"e\" type=\"Sine\"><param name=\"frequency\" value=\"1.3\"/></block>"
                "<block name=\"c\" type=\"PID\"><param name=\"P\" value=\"%g\"/>"
                "<param name=\"I\" value=\"%g\"/><param name=\"D\" value=\"%g\"/>"
                "<param name=\"N\" value=\"%g\"/><param name=\"sample_time\" value=\"%g\"/>"
                "<param name=\"method\" value=\"%s\"/></block>"
                "<connect from=\"e.y\" to=\"c.u\"/><log signal=\"c.y\" name=\"y\"/>",
                P, I, D, N, Ts, methods[mth]);
        if (!run(xml, &tb)) {
            continue;
        }
        CHECK(tb.rows == 41);
        for (int k = 0; k < tb.rows; k++) {
            double e = sin(1.3 * k * Ts), y;
            if (mth == 0) {
                i += I * Ts * eprev;
                d = (1 - N * Ts) * d + D * N * (e - eprev);
            } else if (mth == 1) {
                i += I * Ts * e;
                d = (d + D * N * (e - eprev)) / (1 + N * Ts);
            } else {
                i += I * Ts * (e + eprev) / 2;
                d = ((2 - N * Ts) * d + 2 * D * N * (e - eprev)) / (2 + N * Ts);
            }
            y = P * e + i + d;
            CHECK_NEAR(tb.t[k], k * Ts, 1e-12);
            worst = fmax(worst, fabs(lb_test_at(&tb, k, col(&tb, "y")) - y));
            eprev = e;
        }
        CHECK(worst < 1e-12);
        fprintf(stderr, "  discrete PID %s: max |y - difference equation| = %.3g\n", methods[mth],
                worst);
        lb_test_table_free(&tb);
    }
}

/* ---- anti-windup --------------------------------------------------------------------------- */

/* A PI (Kp = 1, Ki = 4) on an error that is E1 = 1 until t1 = 3 and -E2 = -0.5 after, output
 * limited to U = 2 (lower -10, never reached). Before saturation v = Kp E1 + Ki E1 t = 1 + 4 t,
 * which reaches U at ts = (U - Kp E1)/(Ki E1) = 0.25, the integral then xi* = U - Kp E1 = 1.
 *  none:  xi = 4 t keeps growing; after t1, v = -0.5 + 12 - 2 (t - 3) falls to U at
 *         t = 3 + (11.5 - 2)/2 = 7.75 (the windup), then y = v.
 *  clamping: xi stays at xi* = 1 while saturated (Ki e > 0 pushes further); after t1 the error
 *         is negative, v = -0.5 + 1 - 2 (t - 3) < U at once: y = 0.5 - 2 (t - 3).
 *  back-calculation (Kb = 1): saturated, xi' = Ki E1 + Kb (U - Kp E1 - xi) = 5 - xi, so
 *         xi = 5 - 4 e^(-(t - ts)) up to t1, xi1 = 5 - 4 e^(-2.75). After t1, saturated while
 *         v = xi - 0.5 > U, with xi' = -Ki E2 + Kb (U + Kp E2 - xi) = 0.5 - xi:
 *         xi = 0.5 + (xi1 - 0.5) e^(-(t - 3)), leaving U when xi = 2.5, at
 *         tr = 3 + ln((xi1 - 0.5)/2); then y = 2 - 2 (t - tr) (xi' = -Ki E2). */
static double aw_closed_form(int aw, double t)
{
    const double ts = 0.25, t1 = 3.0;
    double xi1 = 5.0 - 4.0 * exp(-2.75), tr = t1 + log((xi1 - 0.5) / 2.0);
    if (t < ts) {
        return 1.0 + 4.0 * t;
    }
    if (aw == 0) {
        return t < t1 ? 2.0 : fmin(2.0, 11.5 - 2.0 * (t - t1));
    }
    if (t < t1) {
        return 2.0;
    }
    if (aw == 1) {
        return fmax(-10.0, 0.5 - 2.0 * (t - t1)); /* the lower limit from t = 8.25 */
    }
    return t < tr ? 2.0 : 2.0 - 2.0 * (t - tr);
}

static void test_antiwindup(void)
{
    const char *aws[3] = {"none", "clamping", "back-calculation"};
    char xml[8192];
    for (int aw = 0; aw < 3; aw++) {
        lb_test_table tb;
        double worst = 0;
        diagram(xml, sizeof xml,
                "stop_time=\"9\" solver=\"dopri5\" rtol=\"1e-11\" atol=\"1e-13\" "
                "output_step=\"0.01\"",
                "<block name=\"e\" type=\"Step\"><param name=\"time\" value=\"3\"/>"
                "<param name=\"before\" value=\"1\"/><param name=\"after\" value=\"-0.5\"/></block>"
                "<block name=\"c\" type=\"PID\"><param name=\"P\" value=\"1\"/>"
                "<param name=\"I\" value=\"4\"/><param name=\"upper\" value=\"2\"/>"
                "<param name=\"lower\" value=\"-10\"/><param name=\"anti_windup\" value=\"%s\"/>"
                "<param name=\"Kb\" value=\"1\"/></block>"
                "<connect from=\"e.y\" to=\"c.u\"/><log signal=\"c.y\" name=\"y\"/>",
                aws[aw]);
        if (!run(xml, &tb)) {
            continue;
        }
        for (int r = 0; r < tb.rows; r++) {
            worst =
                fmax(worst, fabs(lb_test_at(&tb, r, col(&tb, "y")) - aw_closed_form(aw, tb.t[r])));
        }
        fprintf(stderr, "  anti-windup %s: max |y - closed form| = %.3g over %d rows\n", aws[aw],
                worst, tb.rows);
        CHECK(worst < 1e-7);
        CHECK(tb.rows == 901);
        lb_test_table_free(&tb);
    }
}

/* The discrete anti-windup PI a user built by hand from UnitDelay, Sum, Gain and Saturation
 * (v = Kp e + xi, y = sat(v), xi[k+1] = xi[k] + Ts (Ki e[k] + Kb (y[k] - v[k]))) and the PID
 * block with sample_time, anti_windup="back-calculation", each closing a loop around its own
 * plant 1/(s + 1): docs/examples/control/antiwindup_pi.xml. The two loops agree to 1e-12, and
 * the output really saturates (so the anti-windup is exercised). */
static void test_antiwindup_example(void)
{
    char path[1024];
    lb_test_table tb;
    double worst = 0, ymax = -INFINITY;
    memset(&tb, 0, sizeof tb);
    snprintf(path, sizeof path, "%s/docs/examples/control/antiwindup_pi.xml", LIMBER_SOURCE_DIR);
    if (lb_test_run(NULL, path, NULL, &tb, NULL, NULL) != LB_OK) {
        lb_test_fail(__FILE__, __LINE__, "%s did not run", path);
        return;
    }
    for (int r = 0; r < tb.rows; r++) {
        double a = lb_test_at(&tb, r, col(&tb, "u_by_hand")),
               b = lb_test_at(&tb, r, col(&tb, "u_pid"));
        worst = fmax(worst, fabs(a - b));
        worst = fmax(worst, fabs(lb_test_at(&tb, r, col(&tb, "y_by_hand")) -
                                 lb_test_at(&tb, r, col(&tb, "y_pid"))));
        ymax = fmax(ymax, b);
    }
    fprintf(stderr, "  hand-built vs PID anti-windup PI: max difference %.3g\n", worst);
    CHECK(worst <= 1e-12);
    CHECK(ymax == 2.0); /* the example's upper limit is reached */
    lb_test_table_free(&tb);
}

/* Reset and tracking. A PI (P = 0, I = 1) on e = 1 with a rising reset at t = 1 (a Step):
 * y = t before, y = t - 1 after (the integral restarts from xi0 = 0). With tracking (Kt = 2) of
 * tr = 0.5 and no error: xi' = Kt (tr - y), y = xi: y = 0.5 (1 - e^(-2 t)). */
static void test_reset_tracking(void)
{
    char xml[8192];
    lb_test_table tb;
    diagram(xml, sizeof xml,
            "stop_time=\"2\" solver=\"dopri5\" rtol=\"1e-11\" atol=\"1e-13\" output_step=\"0.05\"",
            "<block name=\"e\" type=\"Constant\"/>"
            "<block name=\"r\" type=\"Step\"><param name=\"time\" value=\"1\"/></block>"
            "<block name=\"c\" type=\"PID\"><param name=\"P\" value=\"0\"/>"
            "<param name=\"reset\" value=\"rising\"/></block>"
            "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"tr\" type=\"Constant\"><param name=\"value\" value=\"0.5\"/></block>"
            "<block name=\"k\" type=\"PID\"><param name=\"P\" value=\"0\"/>"
            "<param name=\"tracking\" value=\"1\"/><param name=\"Kt\" value=\"2\"/></block>"
            "<connect from=\"e.y\" to=\"c.u1\"/><connect from=\"r.y\" to=\"c.u2\"/>"
            "<connect from=\"z.y\" to=\"k.u1\"/><connect from=\"tr.y\" to=\"k.u2\"/>"
            "<log signal=\"c.y\" name=\"y\"/><log signal=\"k.y\" name=\"yt\"/>");
    if (run(xml, &tb)) {
        for (int r = 0; r < tb.rows; r++) {
            double t = tb.t[r];
            CHECK_NEAR(lb_test_at(&tb, r, col(&tb, "y")), t < 1 ? t : t - 1, 1e-9);
            CHECK_NEAR(lb_test_at(&tb, r, col(&tb, "yt")), 0.5 * (1 - exp(-2 * t)), 1e-9);
        }
        lb_test_table_free(&tb);
    }
}

/* The initial integral xi0 is the output of a controller with no gains, continuous and
 * discrete: y = 0.7 throughout. */
static void test_pid_initial_integral(void)
{
    char xml[4096];
    for (int disc = 0; disc < 2; disc++) {
        lb_test_table tb;
        diagram(xml, sizeof xml, "stop_time=\"1\" output_step=\"0.1\"",
                "<block name=\"e\" type=\"Sine\"/><block name=\"c\" type=\"PID\">"
                "<param name=\"P\" value=\"0\"/><param name=\"I\" value=\"0\"/>"
                "<param name=\"xi0\" value=\"0.7\"/><param name=\"sample_time\" value=\"%s\"/>"
                "</block><connect from=\"e.y\" to=\"c.u\"/><log signal=\"c.y\" name=\"y\"/>",
                disc ? "0.1" : "0");
        if (run(xml, &tb)) {
            for (int r = 0; r < tb.rows; r++) {
                CHECK_NEAR(lb_test_at(&tb, r, col(&tb, "y")), 0.7, 1e-15); /* dense output */
            }
            CHECK(tb.rows == 11);
            lb_test_table_free(&tb);
        }
    }
}

static void test_pid_refusals(void)
{
    char xml[4096];
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"/><block name=\"c\" type=\"PID\">"
            "<param name=\"D\" value=\"1\"/><param name=\"N\" value=\"0\"/></block>"
            "<connect from=\"e.y\" to=\"c.u\"/>");
    CHECK(compile_error(xml, "a pure derivative is improper"));
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"/><block name=\"c\" type=\"PID\">"
            "<param name=\"anti_windup\" value=\"clamping\"/></block>"
            "<connect from=\"e.y\" to=\"c.u\"/>");
    CHECK(compile_error(xml, "needs output limits"));
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"/><block name=\"c\" type=\"PID\">"
            "<param name=\"form\" value=\"serial\"/></block><connect from=\"e.y\" to=\"c.u\"/>");
    CHECK(compile_error(xml, "parameter 'form' must be \"parallel\" or \"ideal\", got \"serial\""));
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"/><block name=\"c\" type=\"PID\">"
            "<param name=\"sample_time\" value=\"-1\"/></block><connect from=\"e.y\" to=\"c.u\"/>");
    CHECK(compile_error(xml, "the discrete form needs its period"));
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"/><block name=\"c\" type=\"PID\">"
            "<param name=\"D\" value=\"0.1\"/><param name=\"sample_time\" value=\"0.1\"/>"
            "</block><connect from=\"e.y\" to=\"c.u\"/>");
    CHECK(compile_error(xml, "unstable for N Ts >= 2 (N Ts = 10 at row 1)"));
}

/* ---- DiscreteIntegrator -------------------------------------------------------------------- */

/* u = t sampled at k Ts (a Clock): forward y[k] = K Ts sum_{j<k} j Ts = K Ts^2 k (k - 1)/2,
 * backward K Ts^2 k (k + 1)/2, trapezoidal K Ts^2 k^2/2. With upper = U the sum stops at U. A
 * rising reset at t = 1 restarts the forward sum: y[k] = K Ts^2 (k - k1)(k - k1 - 1)/2 + K Ts
 * ... from x0 = 0 at k1 = 1/Ts, where the rising sample itself gives x0, so y = K Ts^2
 * (k - k1) (k - k1 - 1)/2 + K Ts^2 k1 (k - k1) (the ramp's value k1 Ts integrated since). */
static void test_discrete_integrator(void)
{
    const char *methods[3] = {"forward", "backward", "trapezoidal"};
    const double K = 2, Ts = 0.1, U = 5;
    char xml[8192];
    for (int mth = 0; mth < 3; mth++) {
        lb_test_table tb;
        diagram(xml, sizeof xml, "stop_time=\"3\" solver=\"rk4\" step=\"0.1\" output_step=\"0.1\"",
                "<block name=\"t\" type=\"Clock\"/>"
                "<block name=\"a\" type=\"DiscreteIntegrator\"><param name=\"K\" value=\"%g\"/>"
                "<param name=\"method\" value=\"%s\"/><param name=\"sample_time\" value=\"%g\"/>"
                "</block>"
                "<block name=\"b\" type=\"DiscreteIntegrator\"><param name=\"K\" value=\"%g\"/>"
                "<param name=\"method\" value=\"%s\"/><param name=\"sample_time\" value=\"%g\"/>"
                "<param name=\"upper\" value=\"%g\"/></block>"
                "<connect from=\"t.y\" to=\"a.u\"/><connect from=\"t.y\" to=\"b.u\"/>"
                "<log signal=\"a.y\" name=\"y\"/><log signal=\"b.y\" name=\"yl\"/>",
                K, methods[mth], Ts, K, methods[mth], Ts, U);
        if (!run(xml, &tb)) {
            continue;
        }
        CHECK(tb.rows == 31);
        for (int k = 0; k < tb.rows; k++) {
            double kk = k, want = mth == 0   ? K * Ts * Ts * kk * (kk - 1) / 2
                                  : mth == 1 ? K * Ts * Ts * kk * (kk + 1) / 2
                                             : K * Ts * Ts * kk * kk / 2;
            CHECK_NEAR(lb_test_at(&tb, k, col(&tb, "y")), want, 1e-12 * (1 + want));
            CHECK_NEAR(lb_test_at(&tb, k, col(&tb, "yl")), fmin(want, U), 1e-12 * (1 + want));
        }
        lb_test_table_free(&tb);
    }
    {
        lb_test_table tb;
        diagram(xml, sizeof xml, "stop_time=\"2\" solver=\"rk4\" step=\"0.1\" output_step=\"0.1\"",
                "<block name=\"t\" type=\"Clock\"/>"
                "<block name=\"r\" type=\"Step\"><param name=\"time\" value=\"1\"/></block>"
                "<block name=\"a\" type=\"DiscreteIntegrator\"><param name=\"K\" value=\"%g\"/>"
                "<param name=\"reset\" value=\"rising\"/><param name=\"sample_time\" value=\"%g\"/>"
                "</block>"
                "<connect from=\"t.y\" to=\"a.u1\"/><connect from=\"r.y\" to=\"a.u2\"/>"
                "<log signal=\"a.y\" name=\"y\"/>",
                K, Ts);
        if (run(xml, &tb)) {
            for (int k = 0; k < tb.rows; k++) {
                double kk = k, k1 = 10,
                       want = k < 10
                                  ? K * Ts * Ts * kk * (kk - 1) / 2
                                  : K * Ts * Ts * ((kk - k1) * (kk - k1 - 1) / 2 + k1 * (kk - k1));
                CHECK_NEAR(lb_test_at(&tb, k, col(&tb, "y")), want, 1e-12 * (1 + want));
            }
            lb_test_table_free(&tb);
        }
    }
}

/* ---- Notch, Derivative --------------------------------------------------------------------- */

/* H(s) = (s^2 + 2 zz w s + w^2)/(s^2 + 2 zp w s + w^2); at s = j w, H = (2 j zz w^2)/(2 j zp w^2)
 * = zz/zp exactly (real). The linear model is H at every s. */
static void test_notch(void)
{
    const double w = 12.5, zz = 0.03, zp = 0.6;
    char xml[4096];
    model md;
    double t = 0.2;
    lb_lti_set *set;
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"u\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"f\" type=\"Notch\"><param name=\"w\" value=\"%g\"/>"
            "<param name=\"zeta_z\" value=\"%g\"/><param name=\"zeta_p\" value=\"%g\"/></block>"
            "<connect from=\"u.y\" to=\"f.u\"/>",
            w, zz, zp);
    if (!open_xml(&md, xml, NULL)) {
        return;
    }
    set = linearize(&md, &t, 1, "u.y", "f.y");
    if (set) {
        const lb_lti *m = set->models[0];
        double gr = 0, gi = 0, num[3] = {1, 2 * zz * w, w * w}, den[3] = {1, 2 * zp * w, w * w};
        CHECK(lb_lti_eval(m, 0, 0, 0.0, w, &gr, &gi, NULL) == LB_OK);
        CHECK_NEAR(hypot(gr, gi), zz / zp, 1e-12);
        CHECK_NEAR(gi, 0.0, 1e-12);
        for (int k = 0; k < 5; k++) {
            CHECK(tf_gap(m, 0.1 * k, 1.0 + 7.0 * k, num, 3, den, 3) < 1e-12);
        }
        CHECK(strcmp(m->method_names[0], "exact") == 0);
    }
    lb_lti_set_destroy(set);
    close_model(&md);
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"u\" type=\"Constant\"/><block name=\"f\" type=\"Notch\">"
            "<param name=\"zeta_p\" value=\"0\"/></block><connect from=\"u.y\" to=\"f.u\"/>");
    CHECK(compile_error(xml, "parameter 'zeta_p' must be positive"));
}

/* s/(tau s + 1) on a unit step from rest: y = e^(-t/tau)/tau. */
static void test_derivative(void)
{
    const double tau = 0.05;
    char xml[4096];
    lb_test_table tb;
    diagram(
        xml, sizeof xml,
        "stop_time=\"0.5\" solver=\"dopri5\" rtol=\"1e-11\" atol=\"1e-13\" output_step=\"0.01\"",
        "<block name=\"u\" type=\"Constant\"/><block name=\"d\" type=\"Derivative\">"
        "<param name=\"tau\" value=\"%g\"/></block><connect from=\"u.y\" to=\"d.u\"/>"
        "<log signal=\"d.y\" name=\"y\"/>",
        tau);
    if (run(xml, &tb)) {
        for (int r = 0; r < tb.rows; r++) {
            CHECK_NEAR(lb_test_at(&tb, r, col(&tb, "y")), exp(-tb.t[r] / tau) / tau, 1e-8);
        }
        lb_test_table_free(&tb);
    }
    diagram(xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"u\" type=\"Constant\"/><block name=\"d\" type=\"Derivative\">"
            "<param name=\"tau\" value=\"0\"/></block><connect from=\"u.y\" to=\"d.u\"/>");
    CHECK(compile_error(xml, "a pure derivative (tau = 0) is improper"));
}

/* ---- Chirp, Quantizer, Lookup2D: the block alone, on the engine's single-block runner ------- */

/* A runner for type with parameters (name, value pairs), set up with n inputs of these widths,
 * initialized. */
static int rb_open(lb_runner *r, const lb_block_type *type, const char *const *kv, int n_kv,
                   int n_in, const int *widths)
{
    char msg[256];
    if (lb__runner_begin(r, type, "test") != LB_OK) {
        return 0;
    }
    for (int k = 0; k < n_kv; k++) {
        int idx = lb__runner_param_index(r, kv[2 * k]);
        if (idx < 0 || lb__runner_param(r, idx, kv[2 * k + 1], 1, msg, sizeof msg) != LB_OK) {
            lb_test_fail(__FILE__, __LINE__, "%s = %s: %s", kv[2 * k], kv[2 * k + 1], msg);
            return 0;
        }
    }
    if (lb__runner_defaults(r, msg, sizeof msg) != LB_OK ||
        lb__runner_setup(r, 1, n_in, widths) != LB_OK || lb__runner_alloc(r) != LB_OK ||
        lb__runner_init(r) != LB_OK) {
        lb_test_fail(__FILE__, __LINE__, "%s: %s", type->name, r->log);
        return 0;
    }
    return 1;
}

/* The output at a major step at t (event first, as the engine calls them). */
static double rb_out(lb_runner *r, double t)
{
    r->b.t = t;
    r->b.t_major = t;
    if (r->type->event) {
        CHECK(r->type->event(&r->b) == LB_OK);
    }
    CHECK(r->type->output(&r->b) == LB_OK);
    return r->y[0][0];
}

/* Linear sweep from f0 to f1 over T: phi = 2 pi (f0 t + (f1 - f0) t^2/(2 T)), zero at phi = m pi:
 * t = (-f0 + sqrt(f0^2 + m (f1 - f0)/T)) T/(f1 - f0). Log sweep, k = f1/f0:
 * phi = 2 pi f0 T (k^(t/T) - 1)/ln k = m pi at t = T ln(1 + m ln k/(2 f0 T))/ln k. After T the
 * frequency is f1: zeros 1/(2 f1) apart from phi(T). The instantaneous frequency is the phase's
 * rate: between neighbouring zeros t_m, t_m+1 the mean frequency is 1/(2 (t_m+1 - t_m)), which
 * for the linear sweep is exactly f at the midpoint (f is linear in t); the check is the output
 * at those instants: 0 to rounding, and +-A at the phase's (m + 1/2) pi. */
static void test_chirp(void)
{
    const double f0 = 0.5, f1 = 4, T = 10, A = 1.5;
    for (int lg = 0; lg < 2; lg++) {
        lb_runner r;
        const char *kv[] = {"f0", "0.5",       "f1",  "4",     "T",
                            "10", "amplitude", "1.5", "sweep", lg ? "log" : "linear"};
        double worst0 = 0, worst1 = 0, lk = log(f1 / f0);
        if (!rb_open(&r, &lb_block_Chirp, kv, 5, 0, NULL)) {
            lb__runner_free(&r);
            continue;
        }
        for (int m2 = 1; m2 < 2 * 80; m2++) {
            double m = 0.5 * m2, phiT = lg ? 2 * PI * f0 * T * (f1 / f0 - 1) / lk
                                           : 2 * PI * (f0 * T + (f1 - f0) * T / 2);
            double tm = lg ? T * log(1 + m * lk / (2 * f0 * T)) / lk
                           : (-f0 + sqrt(f0 * f0 + m * (f1 - f0) / T)) * T / (f1 - f0);
            double y, want;
            if (m * PI > phiT) {
                tm = T + (m * PI - phiT) / (2 * PI * f1);
            }
            y = rb_out(&r, tm);
            want = m2 % 2 == 0 ? 0.0 : A * ((m2 / 2) % 2 == 0 ? 1.0 : -1.0);
            if (m2 % 2 == 0) {
                worst0 = fmax(worst0, fabs(y - want));
            } else {
                worst1 = fmax(worst1, fabs(y - want));
            }
        }
        if (!lg) {
            /* The instantaneous frequency measured on the block's own output: its zeros found by
             * bisection (bracketed a quarter period around the closed-form ones); phi is
             * quadratic, so the mean frequency between neighbouring zeros, 1/(2 dt), is exactly
             * f at their midpoint, f0 + (f1 - f0) t_mid/T. */
            double prev = NAN, worstf = 0;
            for (int m = 1; m < 100; m++) {
                double tm = (-f0 + sqrt(f0 * f0 + m * (f1 - f0) / T)) * T / (f1 - f0);
                double fq = f0 + (f1 - f0) * tm / T, lo = tm - 0.25 / fq, hi = tm + 0.25 / fq;
                double ylo = rb_out(&r, lo);
                if (hi > T) {
                    break;
                }
                for (int it = 0; it < 200 && hi - lo > 1e-15 * (1 + tm); it++) {
                    double mid = 0.5 * (lo + hi), ym = rb_out(&r, mid);
                    if ((ym > 0) == (ylo > 0)) {
                        lo = mid;
                        ylo = ym;
                    } else {
                        hi = mid;
                    }
                }
                if (!isnan(prev)) {
                    double fmeas = 1.0 / (2.0 * (lo - prev)), tmid = 0.5 * (lo + prev);
                    worstf = fmax(worstf, fabs(fmeas - (f0 + (f1 - f0) * tmid / T)));
                }
                prev = lo;
            }
            fprintf(stderr,
                    "  chirp linear: instantaneous frequency from the zeros within %.3g Hz\n",
                    worstf);
            CHECK(worstf < 1e-9);
        }
        fprintf(stderr, "  chirp %s: |y| at the zeros <= %.3g, |y -+ A| at the peaks <= %.3g\n",
                lg ? "log" : "linear", worst0, worst1);
        CHECK(worst0 < 1e-10);
        CHECK(worst1 < 1e-10);
        lb__runner_free(&r);
    }
}

/* q round(u/q), halves away from zero. */
static void test_quantizer(void)
{
    const double u[] = {0.74, 0.75, -0.75, 1.26, -0.2, 0.0, 3.99, -1.25};
    const double want[] = {0.5, 1.0, -1.0, 1.5, 0.0, 0.0, 4.0, -1.5};
    const char *kv[] = {"q", "0.5"};
    int w = 1;
    lb_runner r;
    if (rb_open(&r, &lb_block_Quantizer, kv, 1, 1, &w)) {
        for (size_t k = 0; k < sizeof u / sizeof u[0]; k++) {
            r.u[0][0] = u[k];
            CHECK_NEAR(rb_out(&r, 0.0), want[k], 0.0);
        }
    }
    lb__runner_free(&r);
    /* Through a diagram, on a ramp u = t with q = 0.5: the level changes at the located crossings
     * t = 0.25, 0.75, 1.25, so the integral of y over [0, 1.3] is 0.5 (0.75 - 0.25) + 1.0
     * (1.25 - 0.75) + 1.5 (1.3 - 1.25) = 0.825 exactly, and every row away from a switch is
     * q round(t/q). */
    {
        char xml[4096];
        lb_test_table tb;
        diagram(xml, sizeof xml,
                "stop_time=\"1.3\" solver=\"dopri5\" rtol=\"1e-10\" "
                "atol=\"1e-12\" output_step=\"0.01\"",
                "<block name=\"u\" type=\"Ramp\"/><block name=\"q\" type=\"Quantizer\"/>"
                "<block name=\"i\" type=\"Integrator\"/>"
                "<connect from=\"u.y\" to=\"q.u\"/><connect from=\"q.y\" to=\"i.u\"/>"
                "<log signal=\"q.y\" name=\"y\"/><log signal=\"i.y\" name=\"area\"/>");
        if (run(xml, &tb)) {
            CHECK_NEAR(lb_test_at(&tb, tb.rows - 1, col(&tb, "area")), 0.825, 1e-10);
            for (int k = 0; k < tb.rows; k++) {
                double t = tb.t[k], frac = fmod(t, 0.5);
                if (fabs(frac - 0.25) > 1e-6) {
                    CHECK(lb_test_at(&tb, k, col(&tb, "y")) == 0.5 * round(t / 0.5));
                }
            }
            lb_test_table_free(&tb);
        }
    }
}

/* Bilinear in the cell, clamped outside. Table over x = [0 1 3], y = [0 2]: z(x, y) = x + 10 y
 * exactly is bilinear, so any inside point gives x + 10 y; beyond the edges the nearest edge. */
static void test_lookup2d(void)
{
    const char *kv[] = {"x", "[0 1 3]", "y", "[0 2]", "table", "[0 20; 1 21; 3 23]"};
    const double pts[][3] = {{0.5, 1.0, 10.5}, {2.0, 0.5, 7.0}, {3.0, 2.0, 23.0}, {-1.0, 1.0, 10.0},
                             {5.0, -3.0, 3.0}, {1.0, 0.0, 1.0}, {2.9, 1.9, 21.9}};
    int w[2] = {1, 1};
    lb_runner r;
    if (rb_open(&r, &lb_block_Lookup2D, kv, 3, 2, w)) {
        for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
            r.u[0][0] = pts[k][0];
            r.u[1][0] = pts[k][1];
            CHECK_NEAR(rb_out(&r, 0.0), pts[k][2], 1e-13);
        }
    }
    lb__runner_free(&r);
}

/* ---- scheduled blocks ---------------------------------------------------------------------- */

/* ScheduledGain on an input, alone: at every breakpoint exactly the row's gain (the fixed Gain's
 * response K u to the bit), linear in between, clamped beyond the ends, continuous across a
 * breakpoint (the gap at +-1e-9 is the slope times 1e-9); on time, the same in t. */
static void test_scheduled_gain(void)
{
    const double bp[3] = {0.0, 1.0, 2.5}, K[3] = {1.0, 3.0, -2.0}, u = 0.7;
    const char *kv[] = {"breakpoints", "[0 1 2.5]", "gains", "[1 3 -2]", "schedule", "input"};
    int w[2] = {1, 1};
    lb_runner r;
    if (rb_open(&r, &lb_block_ScheduledGain, kv, 3, 2, w)) {
        r.u[0][0] = u;
        for (int k = 0; k < 3; k++) {
            double slope_left = k > 0 ? (K[k] - K[k - 1]) / (bp[k] - bp[k - 1]) : 0.0;
            double slope_right = k < 2 ? (K[k + 1] - K[k]) / (bp[k + 1] - bp[k]) : 0.0;
            r.u[1][0] = bp[k];
            CHECK(rb_out(&r, 0.0) == K[k] * u); /* the fixed Gain's product, to the bit */
            r.u[1][0] = bp[k] - 1e-9;
            CHECK_NEAR(rb_out(&r, 0.0), K[k] * u - slope_left * 1e-9 * u, 1e-15);
            r.u[1][0] = bp[k] + 1e-9;
            CHECK_NEAR(rb_out(&r, 0.0), K[k] * u + slope_right * 1e-9 * u, 1e-15);
        }
        r.u[1][0] = 0.25; /* a quarter into the first segment */
        CHECK_NEAR(rb_out(&r, 0.0), (1.0 + 0.25 * 2.0) * u, 1e-15);
        r.u[1][0] = -5.0;
        CHECK(rb_out(&r, 0.0) == K[0] * u);
        r.u[1][0] = 9.0;
        CHECK(rb_out(&r, 0.0) == K[2] * u);
    }
    lb__runner_free(&r);
    {
        const char *kt[] = {"breakpoints", "[0 1 2.5]", "gains", "[1 3 -2]"};
        int w1 = 1;
        if (rb_open(&r, &lb_block_ScheduledGain, kt, 2, 1, &w1)) {
            r.u[0][0] = u;
            for (int k = 0; k < 3; k++) {
                CHECK(rb_out(&r, bp[k]) == K[k] * u);
            }
            CHECK_NEAR(rb_out(&r, 1.75), (3.0 + 0.5 * (-5.0)) * u, 1e-15);
        }
        lb__runner_free(&r);
    }
}

/* The rows of the scheduled transfer functions below: second order, the last with
 * feedthrough. */
#define STF_BP "[0 1 2]"
#define STF_NUM "[0 1 4; 0.5 1 9; 1 0 16]"
#define STF_DEN "[1 0.8 4; 1 1.2 9; 1 2 16]"
static const double stf_bp[3] = {0, 1, 2};
static const double stf_num[3][3] = {{0, 1, 4}, {0.5, 1, 9}, {1, 0, 16}};
static const double stf_den[3][3] = {{1, 0.8, 4}, {1, 1.2, 9}, {1, 2, 16}};

/* At each design point (the scheduling input a constant equal to a breakpoint) the scheduled
 * transfer function's response to a sine is TransferFcn's with that row, to 1e-12. */
static void test_scheduled_tf_design_points(void)
{
    char xml[8192];
    for (int k = 0; k < 3; k++) {
        lb_test_table tb;
        double worst = 0;
        diagram(
            xml, sizeof xml,
            "stop_time=\"6\" solver=\"dopri5\" rtol=\"1e-10\" atol=\"1e-12\" output_step=\"0.01\"",
            "<block name=\"u\" type=\"Sine\"><param name=\"frequency\" value=\"2.3\"/></block>"
            "<block name=\"s\" type=\"Constant\"><param name=\"value\" value=\"%g\"/></block>"
            "<block name=\"h\" type=\"ScheduledTransferFcn\">"
            "<param name=\"breakpoints\" value=\"" STF_BP "\"/>"
            "<param name=\"num\" value=\"" STF_NUM "\"/><param name=\"den\" value=\"" STF_DEN "\"/>"
            "<param name=\"schedule\" value=\"input\"/></block>"
            "<block name=\"f\" type=\"TransferFcn\"><param name=\"num\" value=\"[%g %g %g]\"/>"
            "<param name=\"den\" value=\"[%g %g %g]\"/></block>"
            "<connect from=\"u.y\" to=\"h.u1\"/><connect from=\"s.y\" to=\"h.u2\"/>"
            "<connect from=\"u.y\" to=\"f.u\"/>"
            "<log signal=\"h.y\" name=\"ys\"/><log signal=\"f.y\" name=\"yf\"/>",
            stf_bp[k], stf_num[k][0], stf_num[k][1], stf_num[k][2], stf_den[k][0], stf_den[k][1],
            stf_den[k][2]);
        if (!run(xml, &tb)) {
            continue;
        }
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(worst, fabs(lb_test_at(&tb, r, col(&tb, "ys")) -
                                     lb_test_at(&tb, r, col(&tb, "yf"))));
        }
        fprintf(stderr, "  scheduled TF at breakpoint %g: max |y - TransferFcn| = %.3g\n",
                stf_bp[k], worst);
        CHECK(worst <= 1e-12);
        lb_test_table_free(&tb);
    }
}

/* Scheduled on time, linearized at t: the transfer function with the rows interpolated at t,
 * num(t)/den(t) (at a breakpoint, that row), at several s. */
static void test_scheduled_tf_linearized(void)
{
    char xml[8192];
    model md;
    const double times[5] = {0.0, 0.5, 1.0, 1.7, 3.0};
    lb_lti_set *set;
    diagram(xml, sizeof xml, "stop_time=\"3\"",
            "<block name=\"u\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"h\" type=\"ScheduledTransferFcn\">"
            "<param name=\"breakpoints\" value=\"" STF_BP "\"/>"
            "<param name=\"num\" value=\"" STF_NUM "\"/><param name=\"den\" value=\"" STF_DEN "\"/>"
            "</block><connect from=\"u.y\" to=\"h.u\"/>");
    if (!open_xml(&md, xml, NULL)) {
        return;
    }
    set = linearize(&md, times, 5, "u.y", "h.y");
    for (int i = 0; set && i < 5; i++) {
        double t = times[i], num[3], den[3];
        int k = t >= 2 ? 2 : (int)floor(t);
        double f = t >= 2 ? 0.0 : t - k;
        for (int j = 0; j < 3; j++) {
            num[j] = stf_num[k][j] + (f > 0 ? f * (stf_num[k + 1][j] - stf_num[k][j]) : 0.0);
            den[j] = stf_den[k][j] + (f > 0 ? f * (stf_den[k + 1][j] - stf_den[k][j]) : 0.0);
        }
        for (int q = 0; q < 4; q++) {
            double gap = tf_gap(set->models[i], -0.2 * q, 0.4 + 2.5 * q, num, 3, den, 3);
            if (!(gap < 1e-12)) {
                lb_test_fail(__FILE__, __LINE__, "t = %g: |H_lin - H(t)| = %.3g", t, gap);
            }
        }
    }
    lb_lti_set_destroy(set);
    close_model(&md);
}

/* ScheduledPID: at a design point (constant scheduling input) the fixed PID's response; scheduled
 * on time and linearized between breakpoints, the PID with the interpolated gains. */
static void test_scheduled_pid(void)
{
    char xml[8192];
    const double bp[2] = {0, 2}, P[2] = {1, 3}, I[2] = {0.5, 2}, D[2] = {0.1, 0.3}, N = 25;
    for (int k = 0; k < 2; k++) {
        lb_test_table tb;
        double worst = 0;
        diagram(
            xml, sizeof xml,
            "stop_time=\"3\" solver=\"dopri5\" rtol=\"1e-10\" atol=\"1e-12\" output_step=\"0.01\"",
            "<block name=\"e\" type=\"Sine\"/>"
            "<block name=\"s\" type=\"Constant\"><param name=\"value\" value=\"%g\"/></block>"
            "<block name=\"c\" type=\"ScheduledPID\"><param name=\"breakpoints\" value=\"[0 2]\"/>"
            "<param name=\"P\" value=\"[1 3]\"/><param name=\"I\" value=\"[0.5 2]\"/>"
            "<param name=\"D\" value=\"[0.1 0.3]\"/><param name=\"N\" value=\"25\"/>"
            "<param name=\"schedule\" value=\"input\"/><param name=\"form\" value=\"ideal\"/>"
            "</block>"
            "<block name=\"f\" type=\"PID\"><param name=\"P\" value=\"%g\"/>"
            "<param name=\"I\" value=\"%g\"/><param name=\"D\" value=\"%g\"/>"
            "<param name=\"N\" value=\"%g\"/><param name=\"form\" value=\"ideal\"/></block>"
            "<connect from=\"e.y\" to=\"c.u1\"/><connect from=\"s.y\" to=\"c.u2\"/>"
            "<connect from=\"e.y\" to=\"f.u\"/>"
            "<log signal=\"c.y\" name=\"ys\"/><log signal=\"f.y\" name=\"yf\"/>",
            bp[k], P[k], I[k], D[k], N);
        if (!run(xml, &tb)) {
            continue;
        }
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(worst, fabs(lb_test_at(&tb, r, col(&tb, "ys")) -
                                     lb_test_at(&tb, r, col(&tb, "yf"))));
        }
        CHECK(worst <= 1e-12);
        lb_test_table_free(&tb);
    }
    {
        model md;
        double t = 0.5, f = 0.25, p = P[0] + f * (P[1] - P[0]), i = I[0] + f * (I[1] - I[0]);
        double d = D[0] + f * (D[1] - D[0]), kp = p, ki = p * i, kd = p * d;
        double num[3] = {kp + kd * N, kp * N + ki, ki * N}, den[3] = {1, N, 0};
        lb_lti_set *set;
        diagram(
            xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"e\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"c\" type=\"ScheduledPID\"><param name=\"breakpoints\" value=\"[0 2]\"/>"
            "<param name=\"P\" value=\"[1 3]\"/><param name=\"I\" value=\"[0.5 2]\"/>"
            "<param name=\"D\" value=\"[0.1 0.3]\"/><param name=\"N\" value=\"25\"/>"
            "<param name=\"form\" value=\"ideal\"/></block><connect from=\"e.y\" to=\"c.u\"/>");
        if (open_xml(&md, xml, NULL)) {
            set = linearize(&md, &t, 1, "e.y", "c.y");
            for (int q = 0; set && q < 4; q++) {
                CHECK(tf_gap(set->models[0], 0.1 * q, 0.3 + 4.0 * q, num, 3, den, 3) < 1e-12);
            }
            lb_lti_set_destroy(set);
            close_model(&md);
        }
    }
}

/* ---- schedules from CSV files --------------------------------------------------------------- */

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        return 0;
    }
    fputs(text, f);
    return fclose(f) == 0;
}

/* A diagram in a folder of its own names its schedule by a relative file name: the file next to
 * the diagram is read (whatever the current directory), and gives the same run as the schedule
 * written in the diagram. Then the refusals: a missing file, a folder, a bad field, breakpoints
 * out of order, both forms at once. */
static void test_csv_schedules(void)
{
    char dir[] = "/tmp/limber_ctl_XXXXXX", path[512], csv[512], xml[8192];
    const char *blocks =
        "<block name=\"u\" type=\"Sine\"/>"
        "<block name=\"g\" type=\"ScheduledGain\"><param name=\"table_file\" value=\"%s\"/></block>"
        "<block name=\"h\" type=\"ScheduledGain\"><param name=\"breakpoints\" value=\"[0 0.5 2]\"/>"
        "<param name=\"gains\" value=\"[1 4 -1]\"/></block>"
        "<block name=\"c\" type=\"ScheduledPID\"><param name=\"table_file\" value=\"%s\"/></block>"
        "<block name=\"d\" type=\"ScheduledPID\"><param name=\"breakpoints\" value=\"[0 0.5 2]\"/>"
        "<param name=\"P\" value=\"[1 2 3]\"/><param name=\"I\" value=\"[0 1 0.5]\"/>"
        "<param name=\"D\" value=\"[0.1 0 0.2]\"/></block>"
        "<connect from=\"u.y\" to=\"g.u\"/><connect from=\"u.y\" to=\"h.u\"/>"
        "<connect from=\"u.y\" to=\"c.u\"/><connect from=\"u.y\" to=\"d.u\"/>"
        "<log signal=\"g.y\" name=\"g\"/><log signal=\"h.y\" name=\"h\"/>"
        "<log signal=\"c.y\" name=\"c\"/><log signal=\"d.y\" name=\"d\"/>";
    char body[4096];
    lb_test_table tb;
    if (!mkdtemp(dir)) {
        lb_test_fail(__FILE__, __LINE__, "mkdtemp failed");
        return;
    }
    snprintf(csv, sizeof csv, "%s/gains.csv", dir);
    CHECK(write_file(csv, "t,K\n0,1\n# the max-q point\n0.5, 4\n\n2,-1\n"));
    snprintf(csv, sizeof csv, "%s/pid.csv", dir);
    CHECK(write_file(csv, "t,P,I,D\n0,1,0,0.1\n0.5,2,1,0\n2,3,0.5,0.2\n"));
    snprintf(body, sizeof body, blocks, "gains.csv", "pid.csv");
    diagram(xml, sizeof xml,
            "stop_time=\"3\" solver=\"dopri5\" rtol=\"1e-10\" atol=\"1e-12\" output_step=\"0.05\"",
            "%s", body);
    snprintf(path, sizeof path, "%s/sched.xml", dir);
    CHECK(write_file(path, xml));
    memset(&tb, 0, sizeof tb);
    if (lb_test_run(NULL, path, NULL, &tb, NULL, NULL) == LB_OK) {
        double worst = 0;
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(
                worst, fabs(lb_test_at(&tb, r, col(&tb, "g")) - lb_test_at(&tb, r, col(&tb, "h"))));
            worst = fmax(
                worst, fabs(lb_test_at(&tb, r, col(&tb, "c")) - lb_test_at(&tb, r, col(&tb, "d"))));
        }
        CHECK(tb.rows == 61);
        CHECK(worst == 0.0);
        lb_test_table_free(&tb);
    } else {
        lb_test_fail(__FILE__, __LINE__, "the diagram with schedule files did not run");
    }
    /* Refusals, each with the file named. */
    {
        struct {
            const char *content, *words;
        } bad[] = {
            {NULL, "cannot open table file"},
            {"t,K\n0,1\n0.5,x\n", "bad1.csv:3: field 2 is not a finite number"},
            {"0,1\n0.5,2\n0.4,3\n", "bad2.csv:3: breakpoint 0.4 does not follow 0.5"},
            {"0,1\n0.5,2,3\n", "bad3.csv:2: 2 values after the breakpoint, expected 1"},
            {"t,K\n", "has no rows"},
        };
        for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            char name[64], one[4096];
            snprintf(name, sizeof name, "bad%zu.csv", k);
            snprintf(csv, sizeof csv, "%s/%s", dir, name);
            if (bad[k].content) {
                CHECK(write_file(csv, bad[k].content));
            }
            diagram(xml, sizeof xml, "stop_time=\"1\"",
                    "<block name=\"u\" type=\"Sine\"/><block name=\"g\" type=\"ScheduledGain\">"
                    "<param name=\"table_file\" value=\"%s\"/></block>"
                    "<connect from=\"u.y\" to=\"g.u\"/>",
                    name);
            snprintf(path, sizeof path, "%s/bad.xml", dir);
            CHECK(write_file(path, xml));
            {
                lb_context *ctx = lb_context_create(NULL);
                lb_model *m = NULL;
                lb_system *sys = NULL;
                lb_diag d;
                lb_diag_clear(&d);
                if (lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) == LB_OK) {
                    lb_system_compile(ctx, m, &sys, &d);
                }
                lb_diag_format(&d, one, sizeof one);
                if (d.status == LB_OK || !strstr(one, bad[k].words) || !strstr(one, "bad.xml:")) {
                    lb_test_fail(__FILE__, __LINE__, "expected '%s' at bad.xml, got '%s'",
                                 bad[k].words, one);
                }
                lb_system_destroy(sys);
                lb_model_destroy(m);
                lb_context_destroy(ctx);
            }
            remove(csv);
        }
        /* A folder is not a table. */
        diagram(xml, sizeof xml, "stop_time=\"1\"",
                "<block name=\"u\" type=\"Sine\"/><block name=\"g\" type=\"ScheduledGain\">"
                "<param name=\"table_file\" value=\"/tmp\"/></block><connect from=\"u.y\" "
                "to=\"g.u\"/>");
        CHECK(compile_error(xml, "table file '/tmp' is not a regular file"));
        diagram(
            xml, sizeof xml, "stop_time=\"1\"",
            "<block name=\"u\" type=\"Sine\"/><block name=\"g\" type=\"ScheduledGain\">"
            "<param name=\"table_file\" value=\"/tmp/x.csv\"/>"
            "<param name=\"gains\" value=\"[1 2]\"/></block><connect from=\"u.y\" to=\"g.u\"/>");
        CHECK(compile_error(xml, "not both"));
    }
    snprintf(csv, sizeof csv, "%s/gains.csv", dir);
    remove(csv);
    snprintf(csv, sizeof csv, "%s/pid.csv", dir);
    remove(csv);
    snprintf(path, sizeof path, "%s/sched.xml", dir);
    remove(path);
    snprintf(path, sizeof path, "%s/bad.xml", dir);
    remove(path);
    rmdir(dir);
}

/* ---- conformance over the parameter sets the defaults do not reach -------------------------- */

typedef struct cset {
    const lb_block_type *type;
    const char *const *kv;
    int n;
} cset;

static void test_conformance_sets(void)
{
    static const char *const pid_disc[] = {
        "D",     "0.2", "sample_time", "0.05", "method",      "trapezoidal",
        "upper", "1",   "lower",       "-1",   "anti_windup", "back-calculation"};
    static const char *const pid_clamp[] = {
        "D",  "0.2",         "form",     "ideal", "upper",  "0.4",      "lower",
        "-1", "anti_windup", "clamping", "reset", "rising", "tracking", "1"};
    static const char *const pid_back[] = {"D",        "0.3", "upper",       "5",
                                           "lower",    "-5",  "anti_windup", "back-calculation",
                                           "tracking", "1",   "xi0",         "0.2"};
    static const char *const spid_in[] = {"schedule", "input",       "D",     "[0.1 0.4]", "N",
                                          "[20 40]",  "breakpoints", "[0 1]", "form",      "ideal"};
    static const char *const spid_disc[] = {"schedule",    "input", "D",      "[0.1 0.4]",
                                            "sample_time", "0.1",   "method", "backward"};
    static const char *const di_trap[] = {"method", "trapezoidal", "x0",    "[0.1 0.2]",
                                          "upper",  "1",           "reset", "rising"};
    static const char *const di_back[] = {"method", "backward", "lower", "-1", "upper", "0.3"};
    static const char *const sg_in[] = {"schedule",       "input",       "gains",
                                        "[1 2 3; 4 5 6]", "breakpoints", "[0 1]"};
    static const char *const stf_in[] = {"schedule",    "input",
                                         "breakpoints", "[0 0.5 1]",
                                         "num",         "[1 2 3; 2 1 5; 0 1 1]",
                                         "den",         "[1 3 2; 2 4 8; 1 1 4]"};
    static const char *const q_vec[] = {"q", "0.25"};
    static const cset sets[] = {
        {&lb_block_PID, pid_disc, 6},
        {&lb_block_PID, pid_clamp, 7},
        {&lb_block_PID, pid_back, 6},
        {&lb_block_ScheduledPID, spid_in, 5},
        {&lb_block_ScheduledPID, spid_disc, 4},
        {&lb_block_DiscreteIntegrator, di_trap, 4},
        {&lb_block_DiscreteIntegrator, di_back, 3},
        {&lb_block_ScheduledGain, sg_in, 3},
        {&lb_block_ScheduledTransferFcn, stf_in, 4},
        {&lb_block_Quantizer, q_vec, 1},
    };
    for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
        lb_conformance_options o;
        lb_conformance_result res;
        lb_conformance_options_init(&o);
        o.params = sets[k].kv;
        o.n_params = sets[k].n;
        if (lb_conformance_run(sets[k].type, &o, &res) != LB_OK) {
            lb_test_fail(__FILE__, __LINE__, "%s (set %zu) fails the conformance suite",
                         sets[k].type->name, k);
        }
        CHECK(res.skipped == 0 && res.checks > 10);
    }
}

int main(void)
{
    test_pid_closed_form();
    test_pid_linearized();
    test_pid_discrete();
    test_antiwindup();
    test_antiwindup_example();
    test_reset_tracking();
    test_pid_initial_integral();
    test_pid_refusals();
    test_discrete_integrator();
    test_notch();
    test_derivative();
    test_chirp();
    test_quantizer();
    test_lookup2d();
    test_scheduled_gain();
    test_scheduled_tf_design_points();
    test_scheduled_tf_linearized();
    test_scheduled_pid();
    test_csv_schedules();
    test_conformance_sets();
    return lb_test_report("control");
}
