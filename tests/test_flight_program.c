/*
 * FlightProgram (blocks/aero/flight_program.c, docs/physics/flight-program.md), each against a
 * value computed by hand or in closed form:
 *  - table interpolation over time: linear between breakpoints, held at the ends, both planes;
 *  - the table over another variable (an airspeed ramp), read through the input x;
 *  - the gravity turn with a speed growing linearly, V = V0 + a t, whose rate equation
 *    gamma' = -g cos(gamma)/V has the closed form atanh(sin gamma) = atanh(sin gamma0)
 *    - (g/a) ln(V/V0) (separate the variables: the integral of sec is atanh(sin));
 *  - the switch at t_turn: the command is continuous (it starts from the table's value there),
 *    and an explicit gamma_turn is honoured;
 *  - bad parameters are refused with a message.
 * The coupled point-mass gravity turn is checked against scipy in tests/ref_flight_program.py.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testlib.h"

#define G0 9.80665

static int run(const char *xml, lb_test_table *tb, lb_diag *d)
{
    return lb_test_run(xml, NULL, NULL, tb, NULL, d) == LB_OK;
}

/* Hand interpolation of [0 2 6] -> [1.5 1.4 1.0] (pitch) and [0 0.1 0.3] (yaw). */
static double hand_pitch(double t)
{
    if (t <= 0) {
        return 1.5;
    }
    if (t <= 2) {
        return 1.5 - 0.05 * t;
    }
    if (t <= 6) {
        return 1.4 - 0.1 * (t - 2);
    }
    return 1.0;
}

static double hand_yaw(double t)
{
    if (t <= 0) {
        return 0.0;
    }
    if (t <= 2) {
        return 0.05 * t;
    }
    return t <= 6 ? 0.1 + 0.05 * (t - 2) : 0.3;
}

static void test_time_table(void)
{
    const char *xml =
        "<diagram schema=\"1\"><simulation stop_time=\"8\" solver=\"rk4\" step=\"0.01\" "
        "output_step=\"0.25\" start_time=\"-1\"/>"
        "<block name=\"clock\" type=\"Clock\"/>"
        "<block name=\"prog\" type=\"FlightProgram\"><param name=\"breakpoints\" value=\"[0 2 "
        "6]\"/>"
        "<param name=\"pitch\" value=\"[1.5 1.4 1.0]\"/><param name=\"yaw\" value=\"[0 0.1 0.3]\"/>"
        "</block><connect from=\"clock.y\" to=\"prog.x prog.V\"/>"
        "<log signal=\"prog.theta_c\" name=\"theta\"/><log signal=\"prog.psi_c\" name=\"psi\"/>"
        "</diagram>";
    lb_test_table tb;
    CHECK(run(xml, &tb, NULL));
    CHECK(tb.rows == 37);
    for (int r = 0; r < tb.rows; r++) {
        CHECK_NEAR(lb_test_at(&tb, r, 0), hand_pitch(tb.t[r]), 1e-15);
        CHECK_NEAR(lb_test_at(&tb, r, 1), hand_yaw(tb.t[r]), 1e-15);
    }
    lb_test_table_free(&tb);
}

/* A program over airspeed: V = 50 + 10 t, breakpoints in m/s. */
static void test_speed_table(void)
{
    const char *xml =
        "<diagram schema=\"1\"><simulation stop_time=\"10\" solver=\"rk4\" step=\"0.01\" "
        "output_step=\"0.5\"/>"
        "<block name=\"V\" type=\"Ramp\"><param name=\"slope\" value=\"10\"/>"
        "<param name=\"initial\" value=\"50\"/></block>"
        "<block name=\"prog\" type=\"FlightProgram\"><param name=\"breakpoints\" value=\"[60 100 "
        "140]\"/>"
        "<param name=\"pitch\" value=\"[1.5 1.3 0.9]\"/><param name=\"yaw\" value=\"0.2\"/></block>"
        "<connect from=\"V.y\" to=\"prog.x prog.V\"/>"
        "<log signal=\"prog.theta_c\" name=\"theta\"/><log signal=\"prog.psi_c\" name=\"psi\"/>"
        "</diagram>";
    lb_test_table tb;
    CHECK(run(xml, &tb, NULL));
    CHECK(tb.rows == 21);
    for (int r = 0; r < tb.rows; r++) {
        double v = 50 + 10 * tb.t[r];
        double want = v <= 60    ? 1.5
                      : v <= 100 ? 1.5 - 0.2 * (v - 60) / 40
                      : v <= 140 ? 1.3 - 0.4 * (v - 100) / 40
                                 : 0.9;
        CHECK_NEAR(lb_test_at(&tb, r, 0), want, 1e-14);
        CHECK(lb_test_at(&tb, r, 1) == 0.2);
    }
    lb_test_table_free(&tb);
}

static double turn_closed_form(double gamma0, double v0, double a, double t)
{
    return asin(tanh(atanh(sin(gamma0)) - (G0 / a) * log((v0 + a * t) / v0)));
}

/* Gravity turn from t = 0 with an explicit gamma_turn, V = 100 + 20 t. */
static void test_turn_closed_form(void)
{
    const char *xml =
        "<diagram schema=\"1\"><simulation stop_time=\"60\" solver=\"rk4\" step=\"1e-2\" "
        "output_step=\"1\"/>"
        "<block name=\"clock\" type=\"Clock\"/>"
        "<block name=\"V\" type=\"Fcn\"><param name=\"expr\" value=\"100 + 20*u\"/></block>"
        "<block name=\"prog\" type=\"FlightProgram\"><param name=\"breakpoints\" value=\"0\"/>"
        "<param name=\"pitch\" value=\"0\"/><param name=\"mode\" value=\"gravity_turn\"/>"
        "<param name=\"gamma_turn\" value=\"1.4\"/></block>"
        "<connect from=\"clock.y\" to=\"prog.x V.u\"/><connect from=\"V.y\" to=\"prog.V\"/>"
        "<log signal=\"prog.theta_c\" name=\"theta\"/></diagram>";
    lb_test_table tb;
    double worst = 0;
    CHECK(run(xml, &tb, NULL));
    CHECK(tb.rows == 61);
    for (int r = 0; r < tb.rows; r++) {
        double want = turn_closed_form(1.4, 100, 20, tb.t[r]);
        worst = fmax(worst, fabs(lb_test_at(&tb, r, 0) - want));
    }
    /* rk4 at h = 0.01 on a smooth scalar ODE: truncation ~ h^4 times small derivatives. */
    printf("gravity turn, V = 100 + 20 t, 60 s: max |gamma - closed form| = %.3g rad\n", worst);
    CHECK(tb.rows == 61 && worst < 1e-11);
    CHECK(tb.rows == 61 && lb_test_at(&tb, 60, 0) < 1.0); /* it did turn: 1.4 -> 0.96 rad */
    lb_test_table_free(&tb);
}

/* The table until t_turn = 3 (a time event), then the turn from the table's value 1.3. */
static void test_turn_switch(void)
{
    const char *xml =
        "<diagram schema=\"1\"><simulation stop_time=\"10\" solver=\"%s\" step=\"1e-3\" "
        "output_step=\"0.5\" rtol=\"1e-12\" atol=\"1e-12\"/>"
        "<block name=\"clock\" type=\"Clock\"/>"
        "<block name=\"V\" type=\"Fcn\"><param name=\"expr\" value=\"100 + 20*u\"/></block>"
        "<block name=\"prog\" type=\"FlightProgram\"><param name=\"breakpoints\" value=\"[0 2 "
        "6]\"/>"
        "<param name=\"pitch\" value=\"[1.5 1.4 1.0]\"/><param name=\"mode\" "
        "value=\"gravity_turn\"/>"
        "<param name=\"t_turn\" value=\"3\"/></block>"
        "<connect from=\"clock.y\" to=\"prog.x V.u\"/><connect from=\"V.y\" to=\"prog.V\"/>"
        "<log signal=\"prog.theta_c\" name=\"theta\"/></diagram>";
    const char *solvers[] = {"rk4", "dopri5"};
    for (int k = 0; k < 2; k++) {
        char text[2048];
        lb_test_table tb;
        snprintf(text, sizeof text, xml, solvers[k]);
        CHECK(run(text, &tb, NULL));
        CHECK(tb.rows == 21);
        for (int r = 0; r < tb.rows; r++) {
            double t = tb.t[r];
            /* from 3 s: V(3) = 160, so V = 160 + 20 (t - 3) */
            double want = t < 3 ? hand_pitch(t) : turn_closed_form(1.3, 160, 20, t - 3);
            CHECK_NEAR(lb_test_at(&tb, r, 0), want, 1e-9);
        }
        lb_test_table_free(&tb);
    }
}

static void expect_error(const char *params, const char *needle)
{
    char xml[1024];
    lb_test_table tb;
    lb_diag d;
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><simulation stop_time=\"1\"/>"
             "<block name=\"clock\" type=\"Clock\"/>"
             "<block name=\"prog\" type=\"FlightProgram\">%s</block>"
             "<connect from=\"clock.y\" to=\"prog.x prog.V\"/></diagram>",
             params);
    memset(&d, 0, sizeof d);
    CHECK(!run(xml, &tb, &d));
    if (strstr(d.message, needle) == NULL) {
        lb_test_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", d.message, needle);
    }
    lb_test_table_free(&tb);
}

static void test_bad_params(void)
{
    expect_error("<param name=\"breakpoints\" value=\"[0 2 1]\"/><param name=\"pitch\" "
                 "value=\"[1 1 1]\"/>",
                 "strictly increasing");
    expect_error("<param name=\"breakpoints\" value=\"[0 2]\"/><param name=\"pitch\" "
                 "value=\"[1 1 1]\"/>",
                 "'pitch' must be a vector as long as 'breakpoints'");
    expect_error("<param name=\"breakpoints\" value=\"[0 2]\"/><param name=\"pitch\" "
                 "value=\"[1 1]\"/><param name=\"mode\" value=\"gravity\"/>",
                 "'table' or 'gravity_turn'");
    expect_error("<param name=\"breakpoints\" value=\"[0 2]\"/><param name=\"pitch\" "
                 "value=\"[1 1]\"/><param name=\"yaw\" value=\"[1 2 3]\"/>",
                 "'yaw'");
    expect_error("<param name=\"breakpoints\" value=\"[0 2]\"/><param name=\"pitch\" "
                 "value=\"[1 1]\"/><param name=\"V_min\" value=\"0\"/>",
                 "'V_min' > 0");
}

int main(void)
{
    test_time_table();
    test_speed_table();
    test_turn_closed_form();
    test_turn_switch();
    test_bad_params();
    return lb_test_report("flight_program");
}
