/*
 * Discontinuities through the engine (docs/design.md, "Time events"): every reference here is
 * made another way — a closed form, or an exact discrete-time recursion.
 *
 *  - Sine -> ZeroOrderHold(0.02) -> TransportDelay(0.4) -> 1/(3s+1): the delayed signal is the
 *    held input one delay earlier, sin(0.02 k) with k = floor((t - 0.4) / 0.02), exactly, with
 *    every solver and tolerance; it never leaves the input's range.
 *  - A discrete PI loop with a saturation and a dead time of m sample periods around 1/(3s+1)
 *    (diagrams/deadtime_pi.xml):
 *    the plant input is piecewise constant, so the exact solution at the sample instants is the
 *    recursion y(k+1) = a y(k) + (1 - a) v(k), a = exp(-T/3), with v the saturated PI output
 *    m samples earlier (the zero-order-hold discretization, exact for this plant).
 *  - rk4 h = 0.1 on the integral of a unit step at t = 1: exactly 0 up to t = 1, t - 1 after;
 *    the area of a pulse train whose edges are off every grid, with every solver.
 *  - A mass-spring-damper driven through a Saturation by a step on the grid: the rk4 error
 *    against the closed form of the step response falls as h^4.
 *  - Every mode block with zero-crossing location on and off: the output at every row is the
 *    block's true function of the logged input (within its range).
 *  - The output grid: row times are exactly k * output_step; a row on an event holds the value
 *    from the event on.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

static const char *const solvers[] = {"dopri5", "bdf", "adams", "rk4", "heun", "euler"};
enum { N_SOLVERS = sizeof solvers / sizeof solvers[0] };

static lb_status run_with(const char *xml, const char *solver, double rtol, double step, int zc,
                          lb_test_table *tb)
{
    lb_sim_options o;
    lb_sim_options_init(&o);
    o.solver = solver;
    if (rtol > 0) {
        o.rtol = rtol;
        o.atol = rtol * 1e-2;
    }
    if (step > 0) {
        o.step = step;
    }
    o.zero_crossings = zc;
    return lb_test_run(xml, NULL, &o, tb, NULL, NULL);
}

/* ---- a sampled signal through a transport delay ------------------------------------------ */

static const char *zoh_delay_xml =
    "<diagram schema=\"1\" name=\"zoh_delay\">\n"
    "  <simulation stop_time=\"3\" output_step=\"0.005\"/>\n"
    "  <block name=\"src\" type=\"Sine\"/>\n"
    "  <block name=\"zoh\" type=\"ZeroOrderHold\"><param name=\"sample_time\" value=\"0.02\"/>"
    "</block>\n"
    "  <block name=\"dly\" type=\"TransportDelay\"><param name=\"delay\" value=\"0.4\"/></block>\n"
    "  <block name=\"lag\" type=\"TransferFcn\"><param name=\"den\" value=\"[3 1]\"/></block>\n"
    "  <connect from=\"src.y\" to=\"zoh.u\"/><connect from=\"zoh.y\" to=\"dly.u\"/>\n"
    "  <connect from=\"dly.y\" to=\"lag.u\"/>\n"
    "  <log signal=\"zoh.y\" name=\"held\"/><log signal=\"dly.y\" name=\"delayed\"/>\n"
    "</diagram>\n";

static void test_zoh_delay(void)
{
    const double rtols[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
    for (int s = 0; s < N_SOLVERS; s++) {
        for (int k = 0; k < 5; k++) {
            lb_test_table tb;
            double worst = 0, lo = INFINITY, hi = -INFINITY;
            int cd;
            if (k > 0 && s >= 3) {
                break; /* fixed-step solvers have no tolerance: one run at h = 1e-3 */
            }
            CHECK(run_with(zoh_delay_xml, solvers[s], rtols[k], 1e-3, -1, &tb) == LB_OK);
            cd = lb_test_col(&tb, "delayed", 0);
            for (int r = 0; r < tb.rows; r++) {
                double t = tb.t[r], q = (t - 0.4) / 0.02, y = lb_test_at(&tb, r, cd);
                double ref = t < 0.4 ? 0.0 : sin(0.02 * floor(q + 1e-9));
                lo = fmin(lo, y);
                hi = fmax(hi, y);
                if (fabs(q - floor(q + 0.5)) > 1e-6) { /* away from the jump instants */
                    worst = fmax(worst, fabs(y - ref));
                }
            }
            printf("ZOH -> delay, %s rtol %g: max |delayed - held(t - 0.4)| %.3g, range [%.4f, "
                   "%.4f]\n",
                   solvers[s], s < 3 ? rtols[k] : 0.0, worst, lo, hi);
            CHECK(tb.rows == 601);
            CHECK(worst <= 1e-12);
            CHECK(lo >= 0.0 && hi <= 1.0); /* the held sine's range over the run */
            lb_test_table_free(&tb);
        }
    }
}

/* ---- a discrete PI loop with saturation and dead time ------------------------------------ */

#define PI_T 0.1
#define PI_M 3
#define PI_KP 2.0
#define PI_KI 3.0

static void test_pi_deadtime(void)
{
    /* The exact recursion at the sample instants. */
    double y[101], u_sat[101], w = 0.0, a = exp(-PI_T / 3.0);
    int n_sat = 0;
    y[0] = 0.0;
    for (int k = 0; k < 100; k++) {
        double e = 0.6 - y[k], u = PI_KP * e + w;
        w += PI_KI * PI_T * e;
        u_sat[k] = fmax(-1.0, fmin(1.0, u));
        n_sat += fabs(u) > 1.0;
        y[k + 1] = a * y[k] + (1 - a) * (k >= PI_M ? u_sat[k - PI_M] : 0.0);
    }
    CHECK(n_sat >= 3 && n_sat <= 90); /* the saturation acts, and lets go */
    for (int s = 0; s < N_SOLVERS - 2; s++) {
        lb_test_table tb;
        double worst = 0;
        int cy;
        lb_sim_options o;
        lb_sim_options_init(&o);
        o.solver = solvers[s];
        o.step = 1e-3;
        CHECK(lb_test_run(NULL, LIMBER_SOURCE_DIR "/diagrams/deadtime_pi.xml", &o, &tb, NULL,
                          NULL) == LB_OK);
        cy = lb_test_col(&tb, "y", 0);
        CHECK(tb.rows == 101);
        for (int r = 0; r < tb.rows && r <= 100; r++) {
            worst = fmax(worst, fabs(lb_test_at(&tb, r, cy) - y[r]));
        }
        printf("discrete PI + saturation + dead time 3T, %s: max error against the exact "
               "recursion %.3g (%d saturated samples)\n",
               solvers[s], worst, n_sat);
        CHECK(worst <= 1e-9);
        lb_test_table_free(&tb);
    }
}

/* ---- steps on a fixed-step grid ------------------------------------------------------------ */

static void test_rk4_step_integral(void)
{
    const char *xml = "<diagram schema=\"1\" name=\"step_integral\">\n"
                      "  <simulation stop_time=\"3\" solver=\"rk4\" step=\"0.1\" "
                      "output_step=\"0.1\"/>\n"
                      "  <block name=\"u\" type=\"Step\"><param name=\"time\" value=\"1\"/>"
                      "</block>\n"
                      "  <block name=\"i\" type=\"Integrator\"/>\n"
                      "  <connect from=\"u.y\" to=\"i.u\"/><log signal=\"i.y\"/>\n"
                      "</diagram>\n";
    for (int s = 0; s < N_SOLVERS; s++) {
        lb_test_table tb;
        double worst = 0;
        CHECK(run_with(xml, solvers[s], 1e-10, 0.1, -1, &tb) == LB_OK);
        for (int r = 0; r < tb.rows; r++) {
            double t = tb.t[r];
            worst = fmax(worst, fabs(lb_test_at(&tb, r, 0) - (t > 1 ? t - 1 : 0.0)));
        }
        printf("integral of a step at t = 1, %s (h = 0.1): max error %.3g\n", solvers[s], worst);
        CHECK(tb.rows == 31);
        CHECK(worst <= 1e-12);
        lb_test_table_free(&tb);
    }
}

/* The area of a pulse train: amplitude 2, period 0.7, on 0.2 s from 0.35 (edges off every grid),
 * 14 whole pulses up to t = 10: 2 * 0.2 * 14 = 5.6. Every solver, even euler, is exact to
 * rounding, because every edge is a time event and the level comes from the step's start. */
static void test_pulse_area(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"pulse\">\n"
        "  <simulation stop_time=\"10\" output_step=\"0.1\"/>\n"
        "  <block name=\"p\" type=\"Pulse\"><param name=\"period\" value=\"0.7\"/>"
        "<param name=\"width\" value=\"0.2\"/><param name=\"delay\" value=\"0.35\"/>"
        "<param name=\"amplitude\" value=\"2\"/></block>\n"
        "  <block name=\"i\" type=\"Integrator\"/>\n"
        "  <connect from=\"p.y\" to=\"i.u\"/><log signal=\"i.y\"/><log signal=\"p.y\"/>\n"
        "</diagram>\n";
    for (int s = 0; s < N_SOLVERS; s++) {
        lb_test_table tb;
        double worst = 0;
        CHECK(run_with(xml, solvers[s], 1e-10, 0.1, -1, &tb) == LB_OK);
        for (int r = 0; r < tb.rows; r++) {
            /* The area up to t: whole pulses before t plus the part of the current one. */
            double t = tb.t[r], area = 0;
            for (int k = 0; 0.35 + 0.7 * k < t; k++) {
                area += 2 * (fmin(0.35 + 0.7 * k + 0.2, t) - (0.35 + 0.7 * k));
            }
            worst = fmax(worst, fabs(lb_test_at(&tb, r, 0) - area));
        }
        printf("pulse train area, %s: max error %.3g\n", solvers[s], worst);
        CHECK(tb.rows == 101);
        CHECK(worst <= 1e-12);
        lb_test_table_free(&tb);
    }
}

/* x'' + 0.4 x' + 4 x = f, f = sat(3 step(t - 0.5), +-2) = 2 for t >= 0.5: the step response. */
static double msd_exact(double t)
{
    const double zeta_w = 0.2, wd = sqrt(4.0 - 0.04), tau = t - 0.5;
    if (tau <= 0) {
        return 0.0;
    }
    return 0.5 * (1 - exp(-zeta_w * tau) * (cos(wd * tau) + zeta_w / wd * sin(wd * tau)));
}

static void test_rk4_order_through_saturation(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"msd_sat\">\n"
        "  <simulation stop_time=\"5\" solver=\"rk4\" output_step=\"0.1\"/>\n"
        "  <block name=\"u\" type=\"Step\"><param name=\"time\" value=\"0.5\"/>"
        "<param name=\"after\" value=\"3\"/></block>\n"
        "  <block name=\"sat\" type=\"Saturation\"><param name=\"lower\" value=\"-2\"/>"
        "<param name=\"upper\" value=\"2\"/></block>\n"
        "  <block name=\"msd\" type=\"TransferFcn\"><param name=\"den\" value=\"[1 0.4 4]\"/>"
        "</block>\n"
        "  <connect from=\"u.y\" to=\"sat.u\"/><connect from=\"sat.y\" to=\"msd.u\"/>\n"
        "  <log signal=\"msd.y\"/>\n"
        "</diagram>\n";
    const double hs[2] = {1e-2, 1e-3};
    double err[2];
    for (int k = 0; k < 2; k++) {
        lb_test_table tb;
        err[k] = 0;
        CHECK(run_with(xml, "rk4", 0, hs[k], -1, &tb) == LB_OK);
        for (int r = 0; r < tb.rows; r++) {
            err[k] = fmax(err[k], fabs(lb_test_at(&tb, r, 0) - msd_exact(tb.t[r])));
        }
        lb_test_table_free(&tb);
    }
    printf("mass-spring-damper through a saturation, rk4: error %.3g at h = 1e-2, %.3g at h = "
           "1e-3 (ratio %.0f; h^4 gives 10000)\n",
           err[0], err[1], err[0] / err[1]);
    CHECK(err[0] < 1e-8);
    CHECK(err[1] < 1e-11);
    CHECK(err[0] / err[1] > 5000);
}

/* ---- mode blocks give their true function at every row ----------------------------------- */

typedef struct mode_case {
    const char *name, *block; /* the block element, reading u (and c for Switch) */
    int kind;
} mode_case;

enum { K_SAT, K_DEAD, K_ABS, K_SIGN, K_SWITCH, K_MIN, K_RELAY, K_BACKLASH };

static double true_value(int kind, double u, double c, double y)
{
    switch (kind) {
    case K_SAT:
        return fmax(-1.0, fmin(1.0, u));
    case K_DEAD:
        return u > 0.5 ? u - 0.5 : (u < -0.5 ? u + 0.5 : 0.0);
    case K_ABS:
        return fabs(u);
    case K_SIGN:
        return (double)((u > 0) - (u < 0));
    case K_SWITCH:
        return c >= 0 ? u : 0.25;
    case K_MIN:
        return fmin(u, c);
    case K_RELAY: /* on at u >= 0.5, off at u <= -0.5, in between either */
        return u >= 0.5 ? 1.0 : (u <= -0.5 ? 0.0 : (y == 1.0 || y == 0.0 ? y : NAN));
    case K_BACKLASH: /* width 1: the output stays within 0.5 of the input */
        return fabs(u - y) <= 0.5 + 1e-12 ? y : NAN;
    }
    return NAN;
}

static void test_mode_blocks(void)
{
    static const mode_case cases[] = {
        {"Saturation", "<block name=\"m\" type=\"Saturation\"/>", K_SAT},
        {"DeadZone",
         "<block name=\"m\" type=\"DeadZone\"><param name=\"lower\" value=\"-0.5\"/>"
         "<param name=\"upper\" value=\"0.5\"/></block>",
         K_DEAD},
        {"Abs", "<block name=\"m\" type=\"Abs\"/>", K_ABS},
        {"Sign", "<block name=\"m\" type=\"Sign\"/>", K_SIGN},
        {"Switch", "<block name=\"m\" type=\"Switch\"/>", K_SWITCH},
        {"MinMax",
         "<block name=\"m\" type=\"MinMax\"><param name=\"function\" value=\"min\"/>"
         "<param name=\"inputs\" value=\"2\"/></block>",
         K_MIN},
        {"Relay", "<block name=\"m\" type=\"Relay\"/>", K_RELAY},
        {"Backlash", "<block name=\"m\" type=\"Backlash\"/>", K_BACKLASH},
    };
    const char *mode_solvers[] = {"dopri5", "bdf", "rk4"};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char xml[4096];
        int two = cases[c].kind == K_SWITCH || cases[c].kind == K_MIN;
        const char *wiring =
            cases[c].kind == K_SWITCH
                ? "<connect from=\"u.y\" to=\"m.u1\"/><connect from=\"c.y\" to=\"m.u2\"/>"
                  "<connect from=\"k.y\" to=\"m.u3\"/>"
            : two ? "<connect from=\"u.y\" to=\"m.u1\"/><connect from=\"c.y\" to=\"m.u2\"/>"
                  : "<connect from=\"u.y\" to=\"m.u\"/>";
        snprintf(xml, sizeof xml,
                 "<diagram schema=\"1\" name=\"modes\">\n"
                 "  <simulation stop_time=\"6\" output_step=\"0.013\"/>\n"
                 "  <block name=\"u\" type=\"Sine\"><param name=\"amplitude\" value=\"3\"/>"
                 "<param name=\"frequency\" value=\"2.3\"/></block>\n"
                 "  <block name=\"c\" type=\"Sine\"><param name=\"frequency\" value=\"1.7\"/>"
                 "</block>\n"
                 "  <block name=\"k\" type=\"Constant\"><param name=\"value\" value=\"0.25\"/>"
                 "</block>\n"
                 "  %s\n  %s\n"
                 "  <block name=\"x\" type=\"Integrator\"/><connect from=\"m.y\" to=\"x.u\"/>\n"
                 "  <log signal=\"u.y\" name=\"u\"/><log signal=\"c.y\" name=\"c\"/>"
                 "<log signal=\"m.y\" name=\"y\"/>\n"
                 "</diagram>\n",
                 cases[c].block, wiring);
        for (int s = 0; s < 3; s++) {
            for (int zc = 0; zc <= 1; zc++) {
                lb_test_table tb;
                int bad = 0;
                double worst = 0;
                if (zc == 1 && s == 2) {
                    continue; /* fixed-step solvers do not locate crossings */
                }
                CHECK(run_with(xml, mode_solvers[s], 1e-8, 1e-2, zc, &tb) == LB_OK);
                for (int r = 0; r < tb.rows; r++) {
                    double u = lb_test_at(&tb, r, lb_test_col(&tb, "u", 0));
                    double cv = lb_test_at(&tb, r, lb_test_col(&tb, "c", 0));
                    double y = lb_test_at(&tb, r, lb_test_col(&tb, "y", 0));
                    double want = true_value(cases[c].kind, u, cv, y);
                    /* Exactly at a switching point either piece is right. */
                    if (isnan(want) || fabs(want - y) > 1e-9) {
                        int tie =
                            (cases[c].kind == K_SIGN || cases[c].kind == K_ABS) && fabs(u) < 1e-9;
                        tie |= cases[c].kind == K_SWITCH && fabs(cv) < 1e-9;
                        tie |= cases[c].kind == K_MIN && fabs(u - cv) < 1e-9;
                        if (!tie) {
                            bad++;
                            worst = fmax(worst, isnan(want) ? INFINITY : fabs(want - y));
                        }
                    }
                }
                if (bad > 0) {
                    printf("%s with %s, location %s: %d of %d rows off its function (worst "
                           "%.3g)\n",
                           cases[c].name, mode_solvers[s], zc ? "on" : "off", bad, tb.rows, worst);
                }
                CHECK(bad == 0);
                CHECK(tb.rows == 463);
                lb_test_table_free(&tb);
            }
        }
    }
    printf("mode blocks: %d types, true function at every row with location on and off\n", 8);
}

/* ---- the output grid --------------------------------------------------------------------- */

static void test_output_grid(void)
{
    /* A relay switching on at t = 0.5 (located by root finding) and a step at t = 0.5. */
    const char *xml =
        "<diagram schema=\"1\" name=\"grid\">\n"
        "  <simulation stop_time=\"1\" output_step=\"0.01\"/>\n"
        "  <block name=\"clk\" type=\"Clock\"/>\n"
        "  <block name=\"rel\" type=\"Relay\"><param name=\"on\" value=\"0.5\"/>"
        "<param name=\"off\" value=\"0.2\"/></block>\n"
        "  <block name=\"st\" type=\"Step\"><param name=\"time\" value=\"0.5\"/></block>\n"
        "  <block name=\"i\" type=\"Integrator\"/>\n"
        "  <connect from=\"clk.y\" to=\"rel.u\"/><connect from=\"st.y\" to=\"i.u\"/>\n"
        "  <log signal=\"rel.y\" name=\"relay\"/><log signal=\"st.y\" name=\"step\"/>"
        "<log signal=\"i.y\" name=\"x\"/>\n"
        "</diagram>\n";
    for (int s = 0; s < N_SOLVERS; s++) {
        lb_test_table tb;
        int off_grid = 0;
        CHECK(run_with(xml, solvers[s], 1e-8, 1e-3, -1, &tb) == LB_OK);
        CHECK(tb.rows == 101);
        for (int r = 0; r < tb.rows; r++) {
            off_grid += tb.t[r] != 0.01 * r; /* bit for bit: t0 + k * output_step */
        }
        CHECK(off_grid == 0);
        if (tb.rows == 101) {
            /* The row on the events holds the values from the events on. */
            CHECK(lb_test_at(&tb, 50, lb_test_col(&tb, "step", 0)) == 1.0);
            CHECK(lb_test_at(&tb, 49, lb_test_col(&tb, "step", 0)) == 0.0);
            CHECK(lb_test_at(&tb, 49, lb_test_col(&tb, "relay", 0)) == 0.0);
            CHECK(lb_test_at(&tb, 51, lb_test_col(&tb, "relay", 0)) == 1.0);
            CHECK_NEAR(lb_test_at(&tb, 50, lb_test_col(&tb, "x", 0)), 0.0, 1e-12);
            CHECK_NEAR(lb_test_at(&tb, 60, lb_test_col(&tb, "x", 0)), 0.1, 1e-12);
        }
        printf("output grid, %s: %d of %d rows off k * 0.01\n", solvers[s], off_grid, tb.rows);
        lb_test_table_free(&tb);
    }
}

int main(void)
{
    test_zoh_delay();
    test_pi_deadtime();
    test_rk4_step_integral();
    test_pulse_area();
    test_rk4_order_through_saturation();
    test_mode_blocks();
    test_output_grid();
    return lb_test_report("test_discont");
}
