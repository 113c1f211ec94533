/*
 * Actuator (docs/physics/actuator.md) through diagrams: the unlimited first- and second-order
 * step responses against their closed forms (VALIDATION.md, second-order step), and the limits
 * acting on the states: a rate limit gives an exact ramp, a position stop holds without windup
 * (the way back from the stop is the closed-form step response from rest at the stop), and the
 * dead band and backlash give the steady positions their definitions imply.
 */
#include <math.h>

#include "aero_sim.h"
#include "testlib.h"

#define HEADER                                                                                     \
    "<diagram schema=\"1\" name=\"act\">"                                                          \
    "<simulation stop_time=\"%g\" solver=\"rk4\" step=\"%g\" output_step=\"%g\"/>"
#define LOGS                                                                                       \
    "<connect from=\"cmd.y\" to=\"act.u\"/>"                                                       \
    "<log signal=\"act.delta\"/><log signal=\"act.delta_dot\"/><log signal=\"act.delta_ddot\"/>"   \
    "</diagram>"

/* Second-order unit step response and its derivatives (VALIDATION.md closed form). */
static void second_order(double wn, double z, double t, double *y, double *yd, double *ydd)
{
    double wd = wn * sqrt(1 - z * z), e = exp(-z * wn * t), ph = acos(z);
    *y = 1 - e / sqrt(1 - z * z) * sin(wd * t + ph);
    /* y' = (wn / sqrt(1 - z^2)) e sin(wd t): the impulse response; y'' its derivative. */
    *yd = wn / sqrt(1 - z * z) * e * sin(wd * t);
    *ydd = wn / sqrt(1 - z * z) * e * (wd * cos(wd * t) - z * wn * sin(wd * t));
}

static void test_second_order_step(void)
{
    table tb;
    double err[3] = {0, 0, 0};
    CHECK(run_xmlf(&tb,
                   HEADER "<block name=\"cmd\" type=\"Step\"/>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"40\"/>"
                          "<param name=\"zeta\" value=\"0.5\"/></block>" LOGS,
                   0.5, 1e-4, 1e-3));
    for (int r = 1; r < tb.rows; r++) {
        double y, yd, ydd;
        second_order(40, 0.5, tb.t[r], &y, &yd, &ydd);
        err[0] = fmax(err[0], fabs(at(&tb, r, 0) - y));
        err[1] = fmax(err[1], fabs(at(&tb, r, 1) - yd));
        err[2] = fmax(err[2], fabs(at(&tb, r, 2) - ydd));
    }
    CHECK(tb.rows == 501);
    CHECK_NEAR(err[0], 0, 1e-9);
    CHECK_NEAR(err[1], 0, 1e-7);
    CHECK_NEAR(err[2], 0, 1e-5);
    tbl_free(&tb);
}

static void test_first_order_step(void)
{
    table tb;
    double tau = 0.05, err[3] = {0, 0, 0};
    CHECK(run_xmlf(&tb,
                   HEADER
                   "<block name=\"cmd\" type=\"Step\"/>"
                   "<block name=\"act\" type=\"Actuator\"><param name=\"order\" value=\"1\"/>"
                   "<param name=\"tau\" value=\"0.05\"/></block>" LOGS,
                   0.3, 1e-4, 1e-3));
    for (int r = 1; r < tb.rows; r++) {
        double e = exp(-tb.t[r] / tau);
        err[0] = fmax(err[0], fabs(at(&tb, r, 0) - (1 - e)));
        err[1] = fmax(err[1], fabs(at(&tb, r, 1) - e / tau));
        err[2] = fmax(err[2], fabs(at(&tb, r, 2) + e / (tau * tau)));
    }
    CHECK_NEAR(err[0], 0, 1e-10);
    CHECK_NEAR(err[1], 0, 1e-8);
    CHECK_NEAR(err[2], 0, 1e-6);
    tbl_free(&tb);
}

/* First order, unit step, rate limit R: delta = R t exactly until (1 - delta) / tau = R, i.e.
 * until t1 = (1 - R tau) / R; the rate never exceeds R. */
static void test_rate_limit_first_order(void)
{
    table tb;
    double R = 2.0, tau = 0.05, t1 = (1 - R * tau) / R, ramp_err = 0, max_rate = 0;
    int ramp_rows = 0;
    CHECK(run_xmlf(&tb,
                   HEADER
                   "<block name=\"cmd\" type=\"Step\"/>"
                   "<block name=\"act\" type=\"Actuator\"><param name=\"order\" value=\"1\"/>"
                   "<param name=\"tau\" value=\"0.05\"/><param name=\"rate_limit\" "
                   "value=\"2\"/></block>" LOGS,
                   1.0, 1e-3, 1e-2));
    for (int r = 0; r < tb.rows; r++) {
        max_rate = fmax(max_rate, fabs(at(&tb, r, 1)));
        if (tb.t[r] < t1 - 1e-3) {
            ramp_err = fmax(ramp_err, fabs(at(&tb, r, 0) - R * tb.t[r]));
            ramp_rows++;
        }
    }
    CHECK(ramp_rows >= 40);
    CHECK_NEAR(ramp_err, 0, 1e-12);
    CHECK(max_rate <= R * (1 + 1e-12));
    /* After the ramp the lag takes over: delta = 1 - R tau exp(-(t - t1) / tau). */
    CHECK_NEAR(at(&tb, tb.rows - 1, 0), 1 - R * tau * exp(-(1.0 - t1) / tau), 1e-6);
    tbl_free(&tb);
}

/* Second order with a stop at 1 and a command of 2 until t = 1, then 0. The state rests on the
 * stop (delta = 1, delta' = 0), so from t = 1 on the position must be that of an unlimited
 * actuator resting at 1 whose command steps from 1 to 0 at t = 1 (same solver, same steps: equal
 * to rounding), and close to the closed form 1 - step(t - 1). Output clipping of an unlimited
 * state would instead wind up beyond the stop and come back late. */
static void test_position_stop(void)
{
    table tb, twin;
    double max_delta = -1, err = 0, err_twin = 0, wn = 40, z = 0.5;
    int at_stop = 0, rows_back = 0;
    CHECK(run_xmlf(&tb,
                   HEADER "<block name=\"cmd\" type=\"Step\"><param name=\"time\" value=\"1\"/>"
                          "<param name=\"before\" value=\"2\"/><param name=\"after\" "
                          "value=\"0\"/></block>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"40\"/>"
                          "<param name=\"zeta\" value=\"0.5\"/><param name=\"upper\" value=\"1\"/>"
                          "<param name=\"lower\" value=\"-1\"/></block>" LOGS,
                   1.4, 1e-4, 1e-3));
    CHECK(run_xmlf(&twin,
                   HEADER "<block name=\"cmd\" type=\"Step\"><param name=\"time\" value=\"1\"/>"
                          "<param name=\"before\" value=\"1\"/><param name=\"after\" "
                          "value=\"0\"/></block>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"40\"/>"
                          "<param name=\"zeta\" value=\"0.5\"/><param name=\"delta0\" "
                          "value=\"1\"/></block>" LOGS,
                   1.4, 1e-4, 1e-3));
    CHECK(tb.rows == twin.rows);
    for (int r = 0; r < tb.rows && r < twin.rows; r++) {
        double t = tb.t[r];
        max_delta = fmax(max_delta, at(&tb, r, 0));
        if (t > 0.6 && t < 1.0 - 1e-6) {
            /* Resting on the stop: no rate and no acceleration. */
            at_stop += at(&tb, r, 0) == 1.0 && at(&tb, r, 1) == 0.0 && at(&tb, r, 2) == 0.0;
        }
        if (t > 1.0 + 1e-6) {
            double y, yd, ydd;
            second_order(wn, z, t - 1.0, &y, &yd, &ydd);
            err = fmax(err, fabs(at(&tb, r, 0) - (1.0 - y)));
            err_twin = fmax(err_twin, fabs(at(&tb, r, 0) - at(&twin, r, 0)));
            rows_back++;
        }
    }
    CHECK(max_delta <= 1.0);
    CHECK(at_stop >= 390);
    CHECK(rows_back >= 390);
    CHECK_NEAR(err_twin, 0, 1e-12);
    /* Against the closed form the step's timing within one rk4 step (the last stage before t = 1
     * already sees the new command) costs about h / 6 of delay: 1e-3 bounds it. */
    CHECK_NEAR(err, 0, 1e-3);
    tbl_free(&tb);
    tbl_free(&twin);
}

/* A fast sine command through a rate-limited second-order actuator: the rate state never
 * exceeds the limit, and the limit is actually reached. */
static void test_rate_limit_second_order(void)
{
    table tb;
    double max_rate = 0;
    CHECK(run_xmlf(&tb,
                   HEADER "<block name=\"cmd\" type=\"Sine\"><param name=\"amplitude\" "
                          "value=\"0.2\"/><param name=\"frequency\" value=\"20\"/></block>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"60\"/>"
                          "<param name=\"rate_limit\" value=\"1.5\"/></block>" LOGS,
                   2.0, 1e-4, 1e-3));
    for (int r = 0; r < tb.rows; r++) {
        max_rate = fmax(max_rate, fabs(at(&tb, r, 1)));
    }
    CHECK(max_rate <= 1.5 * (1 + 1e-12));
    CHECK(max_rate >= 1.5 * (1 - 1e-12));
    tbl_free(&tb);
}

/* Dead band of total width 0.2: a command of 0.3 settles at 0.2, one of 0.05 at 0. Backlash of
 * total width 0.2 from rest at 0: a command of 1 engages the far side of the gap and settles at
 * 0.9; stepping the command back to 0.5 engages the near side at 0.6. */
static void test_dead_band_and_backlash(void)
{
    table tb;
    CHECK(run_xmlf(&tb,
                   HEADER "<block name=\"cmd\" type=\"Step\"><param name=\"time\" value=\"1\"/>"
                          "<param name=\"before\" value=\"0.3\"/><param name=\"after\" "
                          "value=\"0.05\"/></block>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"40\"/>"
                          "<param name=\"deadband\" value=\"0.2\"/></block>" LOGS,
                   2.0, 1e-3, 1e-2));
    CHECK_NEAR(at(&tb, 99, 0), 0.2, 1e-9);
    CHECK_NEAR(at(&tb, tb.rows - 1, 0), 0.0, 1e-9);
    tbl_free(&tb);
    CHECK(run_xmlf(&tb,
                   HEADER "<block name=\"cmd\" type=\"Step\"><param name=\"time\" value=\"1\"/>"
                          "<param name=\"before\" value=\"1\"/><param name=\"after\" "
                          "value=\"0.5\"/></block>"
                          "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"40\"/>"
                          "<param name=\"backlash\" value=\"0.2\"/></block>" LOGS,
                   2.0, 1e-3, 1e-2));
    CHECK_NEAR(at(&tb, 99, 0), 0.9, 1e-9);
    CHECK_NEAR(at(&tb, tb.rows - 1, 0), 0.6, 1e-9);
    tbl_free(&tb);
}

/* The variable-step solver honours the limits too (the states are clamped at major steps). */
static void test_limits_dopri5(void)
{
    table tb;
    double max_delta = -1;
    CHECK(run_xmlf(&tb,
                   "<diagram schema=\"1\" name=\"act\"><simulation stop_time=\"1\" "
                   "solver=\"dopri5\" output_step=\"1e-3\"/>"
                   "<block name=\"cmd\" type=\"Step\"><param name=\"after\" value=\"3\"/></block>"
                   "<block name=\"act\" type=\"Actuator\"><param name=\"upper\" value=\"0.5\"/>"
                   "<param name=\"rate_limit\" value=\"4\"/></block>" LOGS));
    for (int r = 0; r < tb.rows; r++) {
        max_delta = fmax(max_delta, at(&tb, r, 0));
        CHECK(fabs(at(&tb, r, 1)) <= 4.0);
    }
    CHECK(max_delta <= 0.5);
    CHECK_NEAR(at(&tb, tb.rows - 1, 0), 0.5, 1e-12);
    tbl_free(&tb);
}

int main(void)
{
    test_second_order_step();
    test_first_order_step();
    test_rate_limit_first_order();
    test_position_stop();
    test_rate_limit_second_order();
    test_dead_band_and_backlash();
    test_limits_dopri5();
    return lb_test_report("aero_actuator");
}
