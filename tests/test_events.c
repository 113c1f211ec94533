/*
 * Zero crossings through the engine: event times against closed forms.
 *
 * A Relay (on 0.5, off -0.5, values 1 and 0) on u = sin t switches on at pi/6 and off at 7pi/6;
 * integrating its output gives x(2) = 2 - pi/6 and x(4) = 7pi/6 - pi/6 = pi. The integral
 * reveals the switching instant exactly, so its error is the event-time error. With root
 * finding the error is at rounding level; with zero_crossings off the switch waits for the next
 * major step and the error is of the order of the solver's step (both printed).
 *
 * A Saturation (limits +-0.5) on sin t integrated to t = pi: the exact integral is
 * 2 - 2 * (pi/2 - pi/3) * 0.5 ... computed in closed form below.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

#define LB_PI 3.14159265358979323846

/* Run xml with solver and zero crossings on or off into tb. */
static lb_status run(const char *xml, const char *solver, int zc, lb_test_table *tb,
                     lb_sim_stats *stats)
{
    lb_sim_options o;
    lb_sim_options_init(&o);
    o.solver = solver;
    o.zero_crossings = zc;
    return lb_test_run(xml, NULL, &o, tb, stats, NULL);
}

/* The first logged value at the output row at time t (NAN when there is none). */
static double value_at(const lb_test_table *tb, double t)
{
    for (int r = 0; r < tb->rows; r++) {
        if (fabs(tb->t[r] - t) < 1e-9) {
            return lb_test_at(tb, r, 0);
        }
    }
    return NAN;
}

static const char *relay_xml =
    "<diagram schema=\"1\" name=\"relay\">\n"
    "  <simulation stop_time=\"4\" rtol=\"1e-10\" atol=\"1e-12\" output_step=\"1\"/>\n"
    "  <block name=\"u\" type=\"Sine\"/>\n"
    "  <block name=\"r\" type=\"Relay\"/>\n"
    "  <block name=\"x\" type=\"Integrator\"/>\n"
    "  <connect from=\"u.y\" to=\"r.u\"/><connect from=\"r.y\" to=\"x.u\"/>\n"
    "  <log signal=\"x.y\"/>\n"
    "</diagram>\n";

static void test_relay(const char *solver)
{
    double err[2];
    long events[2];
    for (int zc = 1; zc >= 0; zc--) {
        lb_test_table tb;
        lb_sim_stats st;
        CHECK(run(relay_xml, solver, zc, &tb, &st) == LB_OK);
        err[zc] = fmax(fabs(value_at(&tb, 2) - (2 - LB_PI / 6)), fabs(value_at(&tb, 4) - LB_PI));
        lb_test_table_free(&tb);
        events[zc] = st.events;
    }
    printf("Relay with %s: event-time error %.3g with root finding (%ld events), %.3g without\n",
           solver, err[1], events[1], err[0]);
    CHECK(err[1] < 1e-9);
    CHECK(events[1] >= 2);
    CHECK(err[0] > 100 * err[1]);
    CHECK(events[0] == 0);
}

/* The integral of clamp(sin t, -0.5, 0.5) over [0, pi]: 0.5 (pi - 2 pi/6) ... */
static double sat_integral(void)
{
    /* sin t > 0.5 on (pi/6, 5pi/6): there the integrand is 0.5; elsewhere sin t. */
    double a = LB_PI / 6, b = 5 * LB_PI / 6;
    return (1 - cos(a)) + 0.5 * (b - a) + (cos(b) - cos(LB_PI));
}

static void test_saturation(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"sat\">\n"
        "  <simulation stop_time=\"3.141592653589793\" rtol=\"1e-10\" atol=\"1e-12\""
        " output_step=\"3.141592653589793\"/>\n"
        "  <block name=\"u\" type=\"Sine\"/>\n"
        "  <block name=\"s\" type=\"Saturation\"><param name=\"lower\" value=\"-0.5\"/>"
        "<param name=\"upper\" value=\"0.5\"/></block>\n"
        "  <block name=\"x\" type=\"Integrator\"/>\n"
        "  <connect from=\"u.y\" to=\"s.u\"/><connect from=\"s.y\" to=\"x.u\"/>\n"
        "  <log signal=\"x.y\"/>\n"
        "</diagram>\n";
    double err[2];
    long rejected[2];
    for (int zc = 1; zc >= 0; zc--) {
        lb_test_table tb;
        lb_sim_stats st;
        CHECK(run(xml, "bdf", zc, &tb, &st) == LB_OK);
        err[zc] = fabs(value_at(&tb, LB_PI) - sat_integral());
        rejected[zc] = st.rejected_steps;
        lb_test_table_free(&tb);
    }
    printf("Saturation with bdf: integral error %.3g with root finding (%ld rejected steps), "
           "%.3g without (%ld rejected)\n",
           err[1], rejected[1], err[0], rejected[0]);
    CHECK(err[1] < 1e-8);
    /* Without location the saturation evaluates its true function at every trial point (its
     * mode function), so the kink is resolved by the error control instead: still accurate,
     * paid for with rejected steps. (Before mode functions, the frozen mode let trial points
     * pass the limit and the error was ten times larger.) */
    CHECK(err[0] < 1e-8);
    CHECK(rejected[0] > rejected[1]);
}

int main(void)
{
    test_relay("dopri5");
    test_relay("bdf");
    test_saturation();
    return lb_test_report("test_events");
}
