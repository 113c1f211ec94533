/*
 * Slosh (docs/physics/slosh.md):
 *  - the upright-cylinder analog against the NASA SP-106 formulas evaluated here independently,
 *    and VALIDATION.md's h/R = 1 values (omega^2 R / a = 1.7508, m1/mT = 0.4322), plus the exact
 *    static-moment identity m1 L1 = m_T 2 R^2 / (h xi^2 (xi^2 - 1));
 *  - the sphere: half full omega^2 R / g = 1.565 (Budiansky 1960), the empty limit 1, and
 *    m1 L1 = m_T d_cg;
 *  - the empirical damping 0.83 sqrt(nu / sqrt(a R^3));
 *  - a pendulum on a free mass M0 (rotation locked) under thrust acceleration a: oscillation at
 *    omega^2 = (a/L)(1 + m/M0) and lateral momentum M0 v0 + m (v0 + L psi') conserved
 *    (VALIDATION.md), for the pendulum and the spring form;
 *  - the frequency following a fill level that changes during the run.
 */
#include <math.h>

#include "aero_sim.h"
#include "testlib.h"

static const double PI = 3.14159265358979323846;
static const double XI = 1.841184; /* VALIDATION.md: first root of J1' */

/* info = [omega1, m1, L1, hinge station, mass station, zeta] for constant h and a. */
static int slosh_info(const char *params, double h, double a, double info[6])
{
    table tb;
    int ok = run_xmlf(&tb,
                      "<diagram schema=\"1\" name=\"s\"><simulation stop_time=\"1e-3\" "
                      "solver=\"rk4\" step=\"1e-3\"/>"
                      "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"%.17g\"/>"
                      "</block><block name=\"a\" type=\"Constant\"><param name=\"value\" "
                      "value=\"%.17g\"/></block><block name=\"z\" type=\"Constant\"><param "
                      "name=\"value\" value=\"0\"/></block>"
                      "<block name=\"s\" type=\"Slosh\">%s</block>"
                      "<connect from=\"h.y\" to=\"s.h\"/><connect from=\"a.y\" to=\"s.a\"/>"
                      "<connect from=\"z.y\" to=\"s.a_lat s.q_dot\"/>"
                      "<log signal=\"s.info\"/></diagram>",
                      h, a, params);
    ok = ok && tb.rows >= 1 && tb.width == 6;
    for (int k = 0; k < 6; k++) {
        info[k] = ok ? at(&tb, 0, k) : NAN;
    }
    tbl_free(&tb);
    return ok;
}

#define CYL                                                                                        \
    "<param name=\"R\" value=\"2\"/><param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" "    \
    "value=\"20\"/><param name=\"rho_liquid\" value=\"800\"/>"

static void test_cylinder_sp106(void)
{
    const double R = 2, a = 12, rho = 800;
    const double fills[] = {0.25, 0.5, 1.0, 2.0, 4.0};
    double info[6];
    for (size_t k = 0; k < sizeof fills / sizeof fills[0]; k++) {
        double hR = fills[k], h = hR * R, mT = rho * PI * R * R * h;
        /* SP-106 (VALIDATION.md), evaluated here. */
        double w2 = XI * a / R * tanh(XI * hR);
        double m1 = mT * 2 * tanh(XI * hR) / (hR * XI * (XI * XI - 1));
        double L1 = a / w2;
        double h_mass = h - 2 * R / XI * tanh(XI * hR / 2);
        CHECK(slosh_info(CYL "<param name=\"damping\" value=\"0.01\"/>", h, a, info));
        CHECK_NEAR(info[0] * info[0], w2, 1e-6 * w2);
        CHECK_NEAR(info[1], m1, 1e-6 * m1);
        CHECK_NEAR(info[2], L1, 1e-6 * L1);
        CHECK_NEAR(info[4], 30 - h_mass, 1e-6);
        CHECK_NEAR(info[3], 30 - h_mass - L1, 1e-6);
        CHECK_NEAR(info[5], 0.01, 0);
        /* The static moment identity: the first mode carries 98.7 % of m_T R^2 / (4 h). */
        CHECK_NEAR(info[1] * info[2], mT * 2 * R * R / (h * XI * XI * (XI * XI - 1)),
                   1e-6 * mT * R * R / h);
        if (hR == 1.0) {
            printf("SP-106 h/R = 1: omega^2 R / a = %.5f (1.7508), m1/mT = %.5f (0.4322)\n",
                   info[0] * info[0] * R / a, info[1] / mT);
            CHECK_NEAR(info[0] * info[0] * R / a, 1.7508, 1e-4);
            CHECK_NEAR(info[1] / mT, 0.4322, 1e-4);
        }
    }
    /* Empirical damping (Stephens et al. 1962): 0.83 sqrt(nu / sqrt(a R^3)). */
    CHECK(slosh_info(CYL "<param name=\"viscosity\" value=\"3e-6\"/>", 2.0, a, info));
    CHECK_NEAR(info[5], 0.83 * sqrt(3e-6 / sqrt(a * R * R * R)), 1e-12);
    /* An empty tank has no slosh mass. */
    CHECK(slosh_info(CYL, 0.0, a, info));
    CHECK_NEAR(info[1], 0, 0);
}

static void test_sphere(void)
{
    const double R = 1.5, a = 9.80665, rho = 1000;
    double info[6];
    const char *sph = "<param name=\"tank\" value=\"sphere\"/><param name=\"R\" value=\"1.5\"/>"
                      "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                      "<param name=\"damping\" value=\"0.01\"/>";
    /* Half full: omega^2 R / g = 1.565 (Budiansky 1960); the hinge is the centre (30 - R). */
    CHECK(slosh_info(sph, R, a, info));
    CHECK_NEAR(info[0] * info[0] * R / a, 1.565, 1e-12);
    CHECK_NEAR(info[3], 30 - R, 1e-12);
    CHECK_NEAR(info[2], R / 1.565, 1e-12);
    {
        /* m1 L1 = m_T d_cg, d_cg = 3 (2R - h)^2 / (4 (3R - h)) = 3R/8 at half fill. */
        double mT = rho * PI * R * R * (3 * R - R) / 3;
        CHECK_NEAR(info[1] * info[2], mT * 3 * R / 8, 1e-9 * mT * R);
    }
    /* Nearly empty: the puddle is a pendulum of length R about the centre. */
    CHECK(slosh_info(sph, 1e-6 * R, a, info));
    CHECK_NEAR(info[0] * info[0] * R / a, 1.0, 1e-5);
    /* A user table overrides the built-in one; interpolation is linear in the fill fraction. */
    CHECK(slosh_info("<param name=\"tank\" value=\"sphere\"/><param name=\"R\" value=\"1.5\"/>"
                     "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                     "<param name=\"sphere_table\" value=\"[0 0.5 1; 1 2 4]\"/>",
                     0.5 * R, a, info)); /* fill 0.25 */
    CHECK_NEAR(info[0] * info[0] * R / a, 1.5, 1e-12);
}

/* The pendulum on a free mass: Slosh driven by the lateral acceleration of a mass M0 that only
 * the slosh force moves (a_lat = Fz / M0, q_dot = 0). */
static int run_free_mass(const char *model, double stop, table *tb)
{
    return run_xmlf(tb,
                    "<diagram schema=\"1\" name=\"fm\"><simulation stop_time=\"%g\" "
                    "solver=\"rk4\" step=\"1e-3\" output_step=\"1e-3\"/>"
                    "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"1\"/>"
                    "</block><block name=\"a\" type=\"Constant\"><param name=\"value\" "
                    "value=\"10\"/></block><block name=\"z\" type=\"Constant\"><param "
                    "name=\"value\" value=\"0\"/></block>"
                    "<block name=\"s\" type=\"Slosh\"><param name=\"model\" value=\"%s\"/>"
                    "<param name=\"R\" value=\"1\"/><param name=\"x_tank\" value=\"30\"/>"
                    "<param name=\"x_cg\" value=\"20\"/><param name=\"damping\" value=\"0\"/>"
                    "<param name=\"state0\" value=\"%s\"/></block>"
                    "<block name=\"invM\" type=\"Gain\"><param name=\"K\" value=\"1/5000\"/>"
                    "</block><block name=\"v0\" type=\"Integrator\"/>"
                    "<connect from=\"h.y\" to=\"s.h\"/><connect from=\"a.y\" to=\"s.a\"/>"
                    "<connect from=\"z.y\" to=\"s.q_dot\"/><connect from=\"s.Fz\" to=\"invM.u\"/>"
                    "<connect from=\"invM.y\" to=\"s.a_lat v0.u\"/>"
                    "<log signal=\"s.state\"/><log signal=\"s.info\"/><log signal=\"v0.y\"/>"
                    "</diagram>",
                    stop, model, strcmp(model, "spring") == 0 ? "0.05*0.5711" : "0.05");
}

/* Period from the upward zero crossings of column col (linear interpolation between rows). */
static double measured_omega(const table *tb, int col)
{
    double first = NAN, last = NAN;
    int n = 0;
    for (int r = 1; r < tb->rows; r++) {
        double y0 = at(tb, r - 1, col), y1 = at(tb, r, col);
        if (y0 < 0 && y1 >= 0) {
            double tc = tb->t[r - 1] + (tb->t[r] - tb->t[r - 1]) * (-y0) / (y1 - y0);
            if (n == 0) {
                first = tc;
            }
            last = tc;
            n++;
        }
    }
    return n >= 2 ? 2 * PI * (n - 1) / (last - first) : NAN;
}

static void test_free_mass(void)
{
    const char *models[2] = {"pendulum", "spring"};
    for (int k = 0; k < 2; k++) {
        table tb;
        CHECK(run_free_mass(models[k], 20.0, &tb));
        if (tb.rows > 100 && tb.width == 9) {
            /* columns: state (2), info (6), v0 */
            double m = at(&tb, 0, 3), L = at(&tb, 0, 4), M0 = 5000, a = 10;
            double w_ref = sqrt(a / L * (1 + m / M0)), w = measured_omega(&tb, 1);
            double pmax = 0, scale = m * L * w_ref * 0.05;
            for (int r = 0; r < tb.rows; r++) {
                double v0 = at(&tb, r, 8);
                double rel = k == 0 ? L * at(&tb, r, 1) : at(&tb, r, 1); /* y' of the mass */
                double P = M0 * v0 + m * (v0 + rel);
                pmax = fmax(pmax, fabs(P));
            }
            printf("%s on a free mass: omega = %.8f rad/s (formula %.8f, rel. error %.2g), "
                   "max |momentum| / scale = %.2g\n",
                   models[k], w, w_ref, fabs(w - w_ref) / w_ref, pmax / scale);
            CHECK_NEAR(w, w_ref, 1e-6 * w_ref);
            CHECK(pmax <= 1e-10 * scale);
            /* The uncoupled frequency differs: the coupling is really there. */
            CHECK(fabs(w - sqrt(a / L)) > 0.1 * w_ref);
        } else {
            CHECK(0);
        }
        tbl_free(&tb);
    }
}

/* Draining tank: h falls from 2 m to 0.5 m; omega1 follows the SP-106 formula at every row. */
static void test_varying_fill(void)
{
    table tb;
    double err = 0;
    CHECK(run_xmlf(&tb, "<diagram schema=\"1\" name=\"drain\"><simulation stop_time=\"3\" "
                        "solver=\"dopri5\" output_step=\"0.01\"/>"
                        "<block name=\"h\" type=\"Ramp\"><param name=\"slope\" value=\"-0.5\"/>"
                        "<param name=\"initial\" value=\"2\"/></block>"
                        "<block name=\"a\" type=\"Constant\"><param name=\"value\" value=\"15\"/>"
                        "</block><block name=\"z\" type=\"Constant\"><param name=\"value\" "
                        "value=\"0\"/></block>"
                        "<block name=\"s\" type=\"Slosh\"><param name=\"R\" value=\"1\"/>"
                        "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                        "</block>"
                        "<connect from=\"h.y\" to=\"s.h\"/><connect from=\"a.y\" to=\"s.a\"/>"
                        "<connect from=\"z.y\" to=\"s.a_lat s.q_dot\"/>"
                        "<log signal=\"h.y\"/><log signal=\"s.info\"/></diagram>"));
    for (int r = 0; r < tb.rows; r++) {
        double h = at(&tb, r, 0), w = at(&tb, r, 1);
        err = fmax(err, fabs(w - sqrt(XI * 15 * tanh(XI * h))));
    }
    CHECK(tb.rows == 301);
    CHECK(err < 1e-5);
    tbl_free(&tb);
}

int main(void)
{
    test_cylinder_sp106();
    test_sphere();
    test_free_mass();
    test_varying_fill();
    return lb_test_report("aero_slosh");
}
