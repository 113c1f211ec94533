/*
 * Slosh2Axis (docs/physics/slosh.md, "Two axes"), each check against a reference made another
 * way:
 *  - its single-plane limit: the linearised pendulum and the spring, driven in the x-z plane by
 *    a draining fill, a varying thrust, a lateral acceleration and a pitch acceleration, equal
 *    Slosh's outputs and states (1e-12 of their scale); driven in the x-y plane (the same inputs
 *    turned by +90 degrees about x) they equal Slosh's turned the same way;
 *  - the small-oscillation frequency of the exact spherical pendulum in any direction against
 *    the SP-106 closed form sqrt(xi1 a / R tanh(xi1 h / R)), the motion staying in its plane;
 *    on a free mass in a skew direction, omega^2 = (a/L)(1 + m/M0) with both lateral momenta
 *    conserved (VALIDATION.md);
 *  - a conical motion at 0.5 rad tilt: the closed-form conical pendulum rate
 *    Omega^2 = a / (L cos theta), the tilt held, and the energy and the angular momentum about
 *    the tank axis conserved; a general (non-conical) motion conserves both too;
 *  - frame="body" (the rotating-frame terms): a tank rolling at a constant rate about its axis
 *    sees the still tank's motion and force turned by -p t (a spherical joint passes no roll);
 *    with no rates and accelerations it integrates exactly the translating frame's numbers;
 *  - the linear model that the linearizer takes of the exact pendulum at rest equals the
 *    small-angle model's, and both equal the closed-form A, B, C of Slosh's equations;
 *  - bad initial states and a pendulum swung past 90 degrees are errors, not numbers;
 *  - a symmetric vehicle (RigidBody6DOF, GimbaledEngine2Axis, Slosh2Axis): the yaw-plane
 *    response to a yaw gimbal step and yaw slosh equals the pitch-plane response turned by +90
 *    degrees about x (1e-12).
 */
#include <math.h>

#include "aero_sim.h"
#include "limber/linearize.h"
#include "testlib.h"

static const double PI = 3.14159265358979323846;
static const double XI = 1.8411837813406593; /* first root of J1' */

/* Largest |a(r, ca) - s * a(r, cb)| over the rows, and the largest |a(r, ca)| (the scale). */
static double col_diff(const table *tb, int ca, int cb, double s, double *scale)
{
    double d = 0, m = 0;
    for (int r = 0; r < tb->rows; r++) {
        d = fmax(d, fabs(at(tb, r, ca) - s * at(tb, r, cb)));
        m = fmax(m, fabs(at(tb, r, ca)));
    }
    *scale = m;
    return d;
}

/* Slosh s1 and three Slosh2Axis driven by the same inputs: p1 in the x-z plane, p2 the same
 * turned by +90 degrees about x (z -> -y: a_lat [-al, 0], omega_dot [0, 0, qd], state
 * [-psi0, 0]), p3 a plane-free reference that must stay zero. */
static int run_plane_limit(const char *common, const char *model2, table *tb)
{
    return run_xmlf(
        tb,
        "<diagram schema=\"1\" name=\"lim\"><simulation stop_time=\"3\" solver=\"rk4\" "
        "step=\"1e-3\" output_step=\"1e-2\"/>"
        "<block name=\"h\" type=\"Ramp\"><param name=\"slope\" value=\"-0.3\"/>"
        "<param name=\"initial\" value=\"2\"/></block>"
        "<block name=\"a\" type=\"Sine\"><param name=\"amplitude\" value=\"3\"/>"
        "<param name=\"frequency\" value=\"2\"/><param name=\"bias\" value=\"12\"/></block>"
        "<block name=\"al\" type=\"Sine\"><param name=\"amplitude\" value=\"0.5\"/>"
        "<param name=\"frequency\" value=\"5\"/></block>"
        "<block name=\"qd\" type=\"Sine\"><param name=\"amplitude\" value=\"0.1\"/>"
        "<param name=\"frequency\" value=\"3\"/></block>"
        "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"neg\" type=\"Gain\"><param name=\"K\" value=\"-1\"/></block>"
        "<block name=\"lat1\" type=\"Mux\"/><block name=\"lat2\" type=\"Mux\"/>"
        "<block name=\"wd1\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"wd2\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"s1\" type=\"Slosh\">%s<param name=\"state0\" value=\"0.03\"/></block>"
        "<block name=\"p1\" type=\"Slosh2Axis\">%s%s<param name=\"state0\" value=\"[0 0.03]\"/>"
        "</block>"
        "<block name=\"p2\" type=\"Slosh2Axis\">%s%s<param name=\"state0\" value=\"[-0.03 0]\"/>"
        "</block>"
        "<connect from=\"h.y\" to=\"s1.h p1.h p2.h\"/><connect from=\"a.y\" to=\"s1.a p1.a p2.a\"/>"
        "<connect from=\"al.y\" to=\"s1.a_lat lat1.u2 neg.u\"/><connect from=\"neg.y\" "
        "to=\"lat2.u1\"/><connect from=\"z.y\" to=\"lat1.u1 lat2.u2 wd1.u1 wd1.u3 wd2.u1 "
        "wd2.u2\"/><connect from=\"qd.y\" to=\"s1.q_dot wd1.u2 wd2.u3\"/>"
        "<connect from=\"lat1.y\" to=\"p1.a_lat\"/><connect from=\"lat2.y\" to=\"p2.a_lat\"/>"
        "<connect from=\"wd1.y\" to=\"p1.omega_dot\"/><connect from=\"wd2.y\" "
        "to=\"p2.omega_dot\"/>"
        "<log signal=\"s1.Fx\"/><log signal=\"s1.Fz\"/><log signal=\"s1.My\"/>"
        "<log signal=\"s1.state\"/><log signal=\"s1.info\"/>"
        "<log signal=\"p1.F\"/><log signal=\"p1.M\"/><log signal=\"p1.state\"/>"
        "<log signal=\"p1.info\"/><log signal=\"p2.F\"/><log signal=\"p2.M\"/>"
        "<log signal=\"p2.state\"/><log signal=\"s1.load\"/><log signal=\"p1.load_z\"/>"
        "<log signal=\"p2.load_y\"/></diagram>",
        common, common, model2, common, model2);
}

/* Columns of run_plane_limit. */
enum { S_FX = 0, S_FZ, S_MY, S_X, S_XD, S_INFO };
enum { P1_F = 11, P1_M = 14, P1_X = 17, P1_INFO = 21, P2_F = 27, P2_M = 30, P2_X = 33 };
enum { S_LOAD = 37, P1_LOADZ, P2_LOADY, N_LIMIT_COLS };

static void check_plane_limit(const char *what, const char *common, const char *model2)
{
    table tb;
    CHECK(run_plane_limit(common, model2, &tb));
    CHECK(tb.rows == 301 && tb.width == N_LIMIT_COLS);
    if (tb.rows == 301 && tb.width == N_LIMIT_COLS) {
        /* [Slosh column, Slosh2Axis column, sign]: p1 in the same plane, p2 turned about x. */
        const int pairs[][3] = {
            {S_FX, P1_F, 1},    {S_FZ, P1_F + 2, 1},  {S_MY, P1_M + 1, 1},
            {S_X, P1_X + 1, 1}, {S_XD, P1_X + 3, 1},  {S_LOAD, P1_LOADZ, 1},
            {S_FX, P2_F, 1},    {S_FZ, P2_F + 1, -1}, {S_MY, P2_M + 2, 1},
            {S_X, P2_X, -1},    {S_XD, P2_X + 2, -1}, {S_LOAD, P2_LOADY, -1},
        };
        /* Columns that must stay zero: p1's y axis and roll, p2's z axis and roll. */
        const int zeros[] = {P1_F + 1, P1_M, P1_M + 2, P1_X,     P1_X + 2,
                             P2_F + 2, P2_M, P2_M + 1, P2_X + 1, P2_X + 3};
        double worst = 0, scale, d;
        for (size_t k = 0; k < sizeof pairs / sizeof pairs[0]; k++) {
            d = col_diff(&tb, pairs[k][0], pairs[k][1], pairs[k][2], &scale);
            CHECK(scale > 0);
            CHECK(d <= 1e-12 * scale);
            worst = fmax(worst, d / scale);
        }
        for (int k = 0; k < 6; k++) {
            d = col_diff(&tb, S_INFO + k, P1_INFO + k, 1, &scale);
            CHECK(d <= 1e-12 * fmax(scale, 1e-300));
        }
        for (size_t k = 0; k < sizeof zeros / sizeof zeros[0]; k++) {
            d = col_diff(&tb, zeros[k], zeros[k], 0, &scale);
            CHECK(scale == 0);
        }
        printf("%s: single-plane limit against Slosh, worst relative difference %.3g "
               "(x-z plane and x-y plane)\n",
               what, worst);
        /* The inputs really moved the slosh: the states swung and the fill drained. */
        CHECK(col_diff(&tb, S_X, S_X, 0, &scale) >= 0 && scale > 0.02);
    }
    tbl_free(&tb);
}

static void test_plane_limit(void)
{
    const char *cyl = "<param name=\"R\" value=\"1.2\"/><param name=\"x_tank\" value=\"30\"/>"
                      "<param name=\"x_cg\" value=\"20\"/>";
    const char *sph_spring = "<param name=\"model\" value=\"spring\"/><param name=\"tank\" "
                             "value=\"sphere\"/><param name=\"R\" value=\"1.5\"/><param "
                             "name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>";
    check_plane_limit("pendulum (small_angle), cylinder", cyl,
                      "<param name=\"small_angle\" value=\"1\"/>");
    check_plane_limit("spring, sphere", sph_spring, "");
}

/* A tank held still (constant inputs, no lateral or angular acceleration): the exact pendulum
 * from state0 and rate0, h = 1, R = 1, a = 10, no damping. Logs state (4) and info (6). */
static int run_fixed_tank(const char *state0, const char *rate0, const char *extra, double stop,
                          double step, table *tb)
{
    return run_xmlf(tb,
                    "<diagram schema=\"1\" name=\"fixed\"><simulation stop_time=\"%g\" "
                    "solver=\"rk4\" step=\"%g\" output_step=\"1e-2\"/>"
                    "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"1\"/>"
                    "</block><block name=\"a\" type=\"Constant\"><param name=\"value\" "
                    "value=\"10\"/></block><block name=\"z2\" type=\"Constant\"><param "
                    "name=\"value\" value=\"[0; 0]\"/></block><block name=\"z3\" "
                    "type=\"Constant\"><param name=\"value\" value=\"[0; 0; 0]\"/></block>"
                    "<block name=\"p\" type=\"Slosh2Axis\"><param name=\"R\" value=\"1\"/>"
                    "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                    "<param name=\"damping\" value=\"0\"/><param name=\"state0\" value=\"%s\"/>"
                    "<param name=\"rate0\" value=\"%s\"/>%s</block>"
                    "<connect from=\"h.y\" to=\"p.h\"/><connect from=\"a.y\" to=\"p.a\"/>"
                    "<connect from=\"z2.y\" to=\"p.a_lat\"/><connect from=\"z3.y\" "
                    "to=\"p.omega_dot\"/><log signal=\"p.state\"/><log signal=\"p.info\"/>"
                    "<log signal=\"p.F\"/><log signal=\"p.M\"/></diagram>",
                    stop, step, state0, rate0, extra);
}

/* omega from the upward zero crossings of a signal given per row. */
static double omega_of(const table *tb, const double *y)
{
    double first = NAN, last = NAN;
    int n = 0;
    for (int r = 1; r < tb->rows; r++) {
        if (y[r - 1] < 0 && y[r] >= 0) {
            double tc = tb->t[r - 1] + (tb->t[r] - tb->t[r - 1]) * (-y[r - 1]) / (y[r] - y[r - 1]);
            if (n == 0) {
                first = tc;
            }
            last = tc;
            n++;
        }
    }
    return n >= 2 ? 2 * PI * (n - 1) / (last - first) : NAN;
}

static void test_frequency_any_direction(void)
{
    const double a = 10, R = 1, h = 1, amp = 1e-3;
    const double w_ref = sqrt(XI * a / R * tanh(XI * h / R)); /* SP-106, VALIDATION.md */
    const double dirs[] = {0.0, 37.0, 90.0, 120.0, 250.0};
    for (size_t k = 0; k < sizeof dirs / sizeof dirs[0]; k++) {
        double phi = dirs[k] * PI / 180, c = cos(phi), s = sin(phi), perp = 0, w;
        char s0[96];
        table tb;
        snprintf(s0, sizeof s0, "[%.17g %.17g]", amp * c, amp * s);
        CHECK(run_fixed_tank(s0, "0", "", 20, 1e-3, &tb));
        if (tb.rows == 2001) {
            double *par = malloc(sizeof(double) * (size_t)tb.rows);
            for (int r = 0; par && r < tb.rows; r++) {
                par[r] = at(&tb, r, 0) * c + at(&tb, r, 1) * s;
                perp = fmax(perp, fabs(-at(&tb, r, 0) * s + at(&tb, r, 1) * c));
            }
            w = par ? omega_of(&tb, par) : NAN;
            free(par);
            printf("exact pendulum, tilt toward %5.1f deg: omega = %.9f rad/s (SP-106 %.9f, "
                   "rel. error %.2g; sqrt(a / L1) %.9f), off-plane %.2g\n",
                   dirs[k], w, w_ref, fabs(w - w_ref) / w_ref, sqrt(a / at(&tb, 0, 6)), perp);
            /* The amplitude correction of a pendulum, w0 theta0^2 / 16 = 6e-8 relative here,
             * and rk4's phase error are far below 1e-6. */
            CHECK_NEAR(w, w_ref, 1e-6 * w_ref);
            /* and against the pendulum's own sqrt(a / L1), L1 from the info output */
            CHECK_NEAR(w, sqrt(a / at(&tb, 0, 6)), 1e-6 * w_ref);
            CHECK(perp <= 1e-12 * amp);
            CHECK_NEAR(at(&tb, 0, 4), w_ref, 1e-12 * w_ref); /* info: omega1 */
        } else {
            CHECK(0);
        }
        tbl_free(&tb);
    }
}

/* The tank on a free mass M0 = 5000 kg that only the slosh force moves (a_lat = F_lat / M0),
 * rotation locked, tilted toward 120 degrees. Logs state, info, the mass's velocity (2). */
static void test_free_mass_skew(void)
{
    const char *models[2] = {"<param name=\"small_angle\" value=\"1\"/>",
                             "<param name=\"model\" value=\"spring\"/>"};
    const double c = cos(120 * PI / 180), s = sin(120 * PI / 180);
    for (int k = 0; k < 2; k++) {
        table tb;
        double scale0 = k == 0 ? 0.05 : 0.05 * 0.5711;
        CHECK(run_xmlf(&tb,
                       "<diagram schema=\"1\" name=\"fm\"><simulation stop_time=\"20\" "
                       "solver=\"rk4\" step=\"1e-3\" output_step=\"1e-3\"/>"
                       "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"1\"/>"
                       "</block><block name=\"a\" type=\"Constant\"><param name=\"value\" "
                       "value=\"10\"/></block><block name=\"z3\" type=\"Constant\"><param "
                       "name=\"value\" value=\"[0; 0; 0]\"/></block>"
                       "<block name=\"p\" type=\"Slosh2Axis\">%s<param name=\"R\" value=\"1\"/>"
                       "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                       "<param name=\"damping\" value=\"0\"/>"
                       "<param name=\"state0\" value=\"[%.17g %.17g]\"/></block>"
                       "<block name=\"invM\" type=\"Gain\"><param name=\"K\" "
                       "value=\"[0 1 0; 0 0 1]/5000\"/></block>"
                       "<block name=\"v0\" type=\"Integrator\"><param name=\"x0\" "
                       "value=\"[0; 0]\"/></block>"
                       "<connect from=\"h.y\" to=\"p.h\"/><connect from=\"a.y\" to=\"p.a\"/>"
                       "<connect from=\"z3.y\" to=\"p.omega_dot\"/>"
                       "<connect from=\"p.F\" to=\"invM.u\"/>"
                       "<connect from=\"invM.y\" to=\"p.a_lat v0.u\"/>"
                       "<log signal=\"p.state\"/><log signal=\"p.info\"/><log signal=\"v0.y\"/>"
                       "</diagram>",
                       models[k], scale0 * c, scale0 * s));
        if (tb.rows > 100 && tb.width == 12) {
            double m = at(&tb, 0, 5), L = at(&tb, 0, 6), M0 = 5000, a = 10;
            double w_ref = sqrt(a / L * (1 + m / M0)), pmax = 0, w;
            double scale = m * L * w_ref * 0.05;
            double *par = malloc(sizeof(double) * (size_t)tb.rows);
            for (int r = 0; r < tb.rows; r++) {
                for (int j = 0; j < 2; j++) {
                    double v0 = at(&tb, r, 10 + j);
                    double rel = k == 0 ? L * at(&tb, r, 2 + j) : at(&tb, r, 2 + j);
                    pmax = fmax(pmax, fabs(M0 * v0 + m * (v0 + rel)));
                }
                if (par) {
                    par[r] = at(&tb, r, 0) * c + at(&tb, r, 1) * s;
                }
            }
            w = par ? omega_of(&tb, par) : NAN;
            free(par);
            printf("%s on a free mass, toward 120 deg: omega = %.8f (formula %.8f, rel. error "
                   "%.2g), max |momentum| / scale = %.2g\n",
                   k == 0 ? "pendulum" : "spring", w, w_ref, fabs(w - w_ref) / w_ref, pmax / scale);
            CHECK_NEAR(w, w_ref, 1e-6 * w_ref);
            CHECK(pmax <= 1e-10 * scale);
            CHECK(fabs(w - sqrt(a / L)) > 0.1 * w_ref);
        } else {
            CHECK(0);
        }
        tbl_free(&tb);
    }
}

/* Energy (per unit mass) and angular momentum about the axis (per unit mass) of the exact
 * pendulum at a row, from its states: e = (-sqrt(1 - |s|^2), s), potential a L e_x. */
static void pendulum_invariants(const table *tb, int r, double L, double a, double *E, double *Lx)
{
    double sy = at(tb, r, 0), sz = at(tb, r, 1), vy = at(tb, r, 2), vz = at(tb, r, 3);
    double ex = -sqrt(1 - sy * sy - sz * sz), exd = -(sy * vy + sz * vz) / ex;
    *E = 0.5 * L * L * (vy * vy + vz * vz + exd * exd) + a * L * ex;
    *Lx = L * L * (sy * vz - sz * vy);
}

static void test_conical(void)
{
    const double a = 10, theta = 0.5;
    const double L = 1 / (XI * tanh(XI));         /* R / lambda, R = h = 1 */
    const double Om = sqrt(a / (L * cos(theta))); /* the conical pendulum */
    char r0[64], s0[64];
    table tb;
    snprintf(s0, sizeof s0, "[%.17g 0]", sin(theta));
    snprintf(r0, sizeof r0, "[0 %.17g]", Om * sin(theta));
    CHECK(run_fixed_tank(s0, r0, "", 10, 1e-3, &tb));
    if (tb.rows == 1001) {
        double E0, L0, E, Lx, dE = 0, dL = 0, dtilt = 0, phase = 0, prev = 0;
        pendulum_invariants(&tb, 0, L, a, &E0, &L0);
        for (int r = 0; r < tb.rows; r++) {
            double sy = at(&tb, r, 0), sz = at(&tb, r, 1), ang = atan2(sz, sy);
            pendulum_invariants(&tb, r, L, a, &E, &Lx);
            dE = fmax(dE, fabs(E - E0));
            dL = fmax(dL, fabs(Lx - L0));
            dtilt = fmax(dtilt, fabs(hypot(sy, sz) - sin(theta)));
            if (r > 0) {
                double step = ang - prev;
                phase += step - 2 * PI * round(step / (2 * PI));
            }
            prev = ang;
        }
        {
            double Om_meas = phase / tb.t[tb.rows - 1];
            printf("conical pendulum at 0.5 rad: rate %.10f rad/s (closed form %.10f, rel. "
                   "error %.2g; the linear model would give %.6f), tilt error %.2g, energy "
                   "drift %.2g, axial angular momentum drift %.2g (relative)\n",
                   Om_meas, Om, fabs(Om_meas - Om) / Om, sqrt(a / L), dtilt, dE / fabs(a * L),
                   dL / fabs(L0));
            CHECK_NEAR(Om_meas, Om, 1e-9 * Om);
            CHECK(dtilt <= 1e-9);
            CHECK(dE <= 1e-10 * fabs(a * L));
            CHECK(dL <= 1e-10 * fabs(L0));
            CHECK(fabs(Om - sqrt(a / L)) > 0.03 * Om); /* the cone really is not small */
        }
        /* The roll moment of an undamped pendulum is zero (the rod passes the axis). */
        for (int r = 0; r < tb.rows; r++) {
            CHECK_NEAR(at(&tb, r, 13), 0, 0);
        }
    } else {
        CHECK(0);
    }
    tbl_free(&tb);

    /* A general motion, neither planar nor conical: both invariants are kept too. */
    CHECK(run_fixed_tank("[0.3 -0.1]", "[0.5 1.7]", "", 10, 1e-3, &tb));
    if (tb.rows == 1001) {
        double E0, L0, E, Lx, dE = 0, dL = 0;
        pendulum_invariants(&tb, 0, L, a, &E0, &L0);
        for (int r = 0; r < tb.rows; r++) {
            pendulum_invariants(&tb, r, L, a, &E, &Lx);
            dE = fmax(dE, fabs(E - E0));
            dL = fmax(dL, fabs(Lx - L0));
        }
        printf("general spherical motion: energy drift %.2g, axial angular momentum drift %.2g "
               "(relative)\n",
               dE / fabs(a * L), dL / fabs(L0));
        CHECK(dE <= 1e-10 * fabs(a * L));
        CHECK(dL <= 1e-10 * fabs(L0));
    } else {
        CHECK(0);
    }
    tbl_free(&tb);
}

/* The tank on the roll axis of a body that rolls at a constant rate p (frame="body", omega
 * [0 0 0 p 0 0]), from the inertial initial state of the tank held still (state0, rate0 of the
 * translating run, the rate made relative to the rolling tank). */
static int run_rolling_tank(double p, const double *s0, const double *r0, table *tb)
{
    return run_xmlf(tb,
                    "<diagram schema=\"1\" name=\"roll\"><simulation stop_time=\"10\" "
                    "solver=\"rk4\" step=\"1e-3\" output_step=\"1e-2\"/>"
                    "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"1\"/>"
                    "</block><block name=\"a\" type=\"Constant\"><param name=\"value\" "
                    "value=\"10\"/></block><block name=\"z2\" type=\"Constant\"><param "
                    "name=\"value\" value=\"[0; 0]\"/></block><block name=\"w\" "
                    "type=\"Constant\"><param name=\"value\" value=\"[0; 0; 0; %.17g; 0; 0]\"/>"
                    "</block><block name=\"p\" type=\"Slosh2Axis\"><param name=\"R\" value=\"1\"/>"
                    "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
                    "<param name=\"damping\" value=\"0\"/><param name=\"frame\" value=\"body\"/>"
                    "<param name=\"state0\" value=\"[%.17g %.17g]\"/>"
                    "<param name=\"rate0\" value=\"[%.17g %.17g]\"/></block>"
                    "<connect from=\"h.y\" to=\"p.h\"/><connect from=\"a.y\" to=\"p.a\"/>"
                    "<connect from=\"z2.y\" to=\"p.a_lat\"/><connect from=\"w.y\" "
                    "to=\"p.omega_dot\"/><log signal=\"p.state\"/><log signal=\"p.info\"/>"
                    "<log signal=\"p.F\"/><log signal=\"p.M\"/></diagram>",
                    p, s0[0], s0[1], r0[0] + p * s0[1], r0[1] - p * s0[0]);
}

/* frame="body", the rotating-frame terms alone: a spherical joint passes no roll, so the bob of
 * a tank rolling at p about its axis moves in inertial space exactly as in a tank held still;
 * seen from the rolling tank its state and its force are the still tank's turned by -p t about
 * x (both runs the exact pendulum, the still one in frame="translating"). With no rates, no
 * angular and no lateral acceleration the two frames are the same equations: identical runs. */
static void test_rolling_tank(void)
{
    const double p = 2.0, s0[2] = {0.3, -0.1}, r0[2] = {0.5, 1.7};
    char s0t[64], r0t[64];
    table still, roll, roll0;
    snprintf(s0t, sizeof s0t, "[%.17g %.17g]", s0[0], s0[1]);
    snprintf(r0t, sizeof r0t, "[%.17g %.17g]", r0[0], r0[1]);
    CHECK(run_fixed_tank(s0t, r0t, "", 10, 1e-3, &still));
    CHECK(run_rolling_tank(p, s0, r0, &roll));
    CHECK(run_rolling_tank(0.0, s0, r0, &roll0));
    if (still.rows == 1001 && roll.rows == 1001 && roll.width == still.width) {
        double ds = 0, dF = 0, Fmax = 0, Mx = 0;
        for (int r = 0; r < still.rows; r++) {
            double c = cos(p * still.t[r]), sn = sin(p * still.t[r]);
            /* body components of an inertial lateral vector: R_x(-p t) */
            double sy = c * at(&still, r, 0) + sn * at(&still, r, 1);
            double sz = -sn * at(&still, r, 0) + c * at(&still, r, 1);
            double Fy = c * at(&still, r, 11) + sn * at(&still, r, 12);
            double Fz = -sn * at(&still, r, 11) + c * at(&still, r, 12);
            ds = fmax(ds, fmax(fabs(at(&roll, r, 0) - sy), fabs(at(&roll, r, 1) - sz)));
            dF = fmax(dF, fmax(fabs(at(&roll, r, 10) - at(&still, r, 10)),
                               fmax(fabs(at(&roll, r, 11) - Fy), fabs(at(&roll, r, 12) - Fz))));
            Fmax = fmax(Fmax, fabs(at(&still, r, 11)));
            Mx = fmax(Mx, fabs(at(&roll, r, 13)));
        }
        printf("frame=\"body\", tank rolling at %g rad/s: rod direction against the still tank's "
               "turned by -p t, worst %.2g; force %.2g of its lateral peak; roll moment %.2g\n",
               p, ds, dF / Fmax, Mx);
        CHECK(ds <= 1e-9);
        CHECK(dF <= 1e-9 * Fmax);
        CHECK(Mx <= 1e-9 * Fmax);
    } else {
        CHECK(0);
    }
    if (still.rows == 1001 && roll0.rows == 1001 && roll0.width == still.width) {
        /* States (columns 0-3) identical; F and M (10-15) to rounding: the body frame takes the
         * moment as rho x F, the translating frame as r_hinge x F. */
        double ds = 0, dy = 0, scale = 0;
        for (int r = 0; r < still.rows; r++) {
            for (int k = 0; k < 4; k++) {
                ds = fmax(ds, fabs(at(&roll0, r, k) - at(&still, r, k)));
            }
            for (int k = 10; k < 16; k++) {
                dy = fmax(dy, fabs(at(&roll0, r, k) - at(&still, r, k)));
                scale = fmax(scale, fabs(at(&still, r, k)));
            }
        }
        printf("frame=\"body\" without rates or accelerations against frame=\"translating\": "
               "states identical (largest difference %g), F and M within %.2g of their peak\n",
               ds, dy / scale);
        CHECK(ds == 0);
        CHECK(dy <= 1e-12 * scale);
    } else {
        CHECK(0);
    }
    tbl_free(&still);
    tbl_free(&roll);
    tbl_free(&roll0);
}

/* Linearize the tank held still at rest (damping 0.02) from the lateral specific force along z
 * (signal g.y, fed by a Step that stays 0: a signal of constant sample time is not perturbed) to
 * load_z; extra selects the model. The set lives in ctx's memory. */
static lb_lti_set *linearize_tank(lb_context *ctx, const char *extra)
{
    char xml[4096];
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_lti_set *set = NULL;
    lb_diag d;
    lb_lin_options o;
    const char *ins[1] = {"g.y"}, *outs[1] = {"p.load_z"};
    double t = 0.5;
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"lin\"><simulation stop_time=\"1\" solver=\"rk4\" "
             "step=\"1e-3\"/>"
             "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"1\"/></block>"
             "<block name=\"a\" type=\"Constant\"><param name=\"value\" value=\"10\"/></block>"
             "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
             "<block name=\"z3\" type=\"Constant\"><param name=\"value\" value=\"[0; 0; 0]\"/>"
             "</block><block name=\"src\" type=\"Step\"><param name=\"time\" value=\"100\"/>"
             "</block><block name=\"g\" type=\"Gain\"/><block name=\"lat\" type=\"Mux\"/>"
             "<block name=\"p\" type=\"Slosh2Axis\"><param name=\"R\" value=\"1\"/>"
             "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"20\"/>"
             "<param name=\"damping\" value=\"0.02\"/>%s</block>"
             "<connect from=\"h.y\" to=\"p.h\"/><connect from=\"a.y\" to=\"p.a\"/>"
             "<connect from=\"src.y\" to=\"g.u\"/><connect from=\"z.y\" to=\"lat.u1\"/><connect "
             "from=\"g.y\" to=\"lat.u2\"/>"
             "<connect from=\"lat.y\" to=\"p.a_lat\"/><connect from=\"z3.y\" "
             "to=\"p.omega_dot\"/></diagram>",
             extra);
    lb_diag_clear(&d);
    lb_lin_options_init(&o);
    o.times = &t;
    o.n_times = 1;
    o.inputs = ins;
    o.n_inputs = 1;
    o.outputs = outs;
    o.n_outputs = 1;
    if (lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "lin.xml", &m, &d) != LB_OK ||
        lb_system_compile(ctx, m, &sys, &d) != LB_OK ||
        lb_system_linearize(sys, &o, &set, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        set = NULL;
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    return set;
}

static void test_linearization(void)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_lti_set *exact = linearize_tank(ctx, ""), *small;
    small = linearize_tank(ctx, "<param name=\"small_angle\" value=\"1\"/>");
    CHECK(exact && small && exact->n == 1 && small->n == 1);
    if (exact && small && exact->n == 1 && small->n == 1 && exact->models[0]->n == 4 &&
        small->models[0]->n == 4) {
        const lb_lti *e = exact->models[0], *s = small->models[0];
        /* Closed form (Slosh's equations per axis, states [sy sz sy' sz']): R = h = 1, a = 10. */
        double lam = XI * tanh(XI), L = 1 / lam, w2 = lam * 10, zw = 2 * 0.02 * sqrt(w2);
        double mT = 1000 * PI, m1 = mT * 2 * tanh(XI) / (XI * (XI * XI - 1));
        double A[16] = {0, 0, 1, 0, 0, 0, 0, 1, -w2, 0, -zw, 0, 0, -w2, 0, -zw};
        double B[4] = {0, 0, 0, -1 / L}, C[4] = {0, m1 * 10, 0, m1 * zw * L};
        double dA = 0, dB = 0, dC = 0;
        for (int k = 0; k < 16; k++) {
            dA = fmax(dA, fmax(fabs(e->A[k] - A[k]), fabs(s->A[k] - A[k])) / w2);
        }
        for (int k = 0; k < 4; k++) {
            dB = fmax(dB, fmax(fabs(e->B[k] - B[k]), fabs(s->B[k] - B[k])) * L);
            dC = fmax(dC, fmax(fabs(e->C[k] - C[k]), fabs(s->C[k] - C[k])) / (m1 * 10));
        }
        printf("linearized at rest: exact and small-angle pendulum against the closed form, "
               "worst relative |dA| %.2g, |dB| %.2g, |dC| %.2g, D %g %g\n",
               dA, dB, dC, e->D[0], s->D[0]);
        /* The linearizer's Jacobians are exact for the small-angle model (linear in the
         * states) and accurate to its finite differences for the exact one. */
        CHECK(dA <= 1e-6 && dB <= 1e-6 && dC <= 1e-6);
        CHECK(e->D[0] == 0 && s->D[0] == 0);
    } else {
        CHECK(0);
    }
    lb_lti_set_destroy(exact);
    lb_lti_set_destroy(small);
    lb_context_destroy(ctx);
}

static void test_errors(void)
{
    table tb;
    /* The rod's direction cannot have lateral components of norm >= 1. */
    CHECK(!run_fixed_tank("[0.8 0.8]", "0", "", 1, 1e-3, &tb));
    tbl_free(&tb);
    /* Flung past 90 degrees: a clear error, not NaN. */
    CHECK(!run_fixed_tank("[0.5 0]", "[20 0]", "", 1, 1e-3, &tb));
    tbl_free(&tb);
    /* The same state is fine for the linearised model (it has no 90-degree limit). */
    CHECK(run_fixed_tank("[0.5 0]", "[20 0]", "<param name=\"small_angle\" value=\"1\"/>", 1, 1e-3,
                         &tb));
    tbl_free(&tb);
    CHECK(!run_fixed_tank("[0 0 0]", "0", "", 1, 1e-3, &tb));
    tbl_free(&tb);
    /* frame: an unknown name; "body" with the linearised pendulum; "body" wired with a 3-wide
     * omega_dot (it takes [omega_dot; omega]). */
    CHECK(!run_fixed_tank("0", "0", "<param name=\"frame\" value=\"rotating\"/>", 1, 1e-3, &tb));
    tbl_free(&tb);
    CHECK(!run_fixed_tank("0", "0",
                          "<param name=\"frame\" value=\"body\"/><param name=\"small_angle\" "
                          "value=\"1\"/>",
                          1, 1e-3, &tb));
    tbl_free(&tb);
    CHECK(!run_fixed_tank("0", "0", "<param name=\"frame\" value=\"body\"/>", 1, 1e-3, &tb));
    tbl_free(&tb);
}

/* A symmetric vehicle (Iyy = Izz) in free flight without gravity: thrust 1e6 N through a
 * GimbaledEngine2Axis whose actuator steps to 0.01 rad, a Slosh2Axis tank with an initial slosh
 * angle, on a RigidBody6DOF that carries everything but the slosh mass. 'plane' 0 drives the
 * pitch gimbal and tilts the slosh toward +z, 1 drives the yaw gimbal and tilts it toward -y
 * (the pitch case turned by +90 degrees about x). */
static int run_symmetric(int plane, table *tb)
{
    return run_xmlf(
        tb,
        "<diagram schema=\"1\" name=\"sym\"><simulation stop_time=\"2\" solver=\"rk4\" "
        "step=\"1e-3\" output_step=\"1e-2\"/>"
        "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"1e6\"/></block>"
        "<block name=\"acc\" type=\"Constant\"><param name=\"value\" value=\"1e6/54100\"/></block>"
        "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"3\"/></block>"
        "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"cmd\" type=\"Step\"><param name=\"time\" value=\"0.2\"/>"
        "<param name=\"after\" value=\"%s\"/></block>"
        "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"60\"/>"
        "<param name=\"zeta\" value=\"0.7\"/></block>"
        "<block name=\"eng\" type=\"GimbaledEngine2Axis\"><param name=\"x_gimbal\" value=\"40\"/>"
        "<param name=\"x_cg\" value=\"22\"/><param name=\"m_engine\" value=\"1500\"/>"
        "<param name=\"l_h\" value=\"1.2\"/><param name=\"J_engine\" value=\"800\"/></block>"
        "<block name=\"slosh\" type=\"Slosh2Axis\"><param name=\"R\" value=\"1.8\"/>"
        "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"22\"/>"
        "<param name=\"rho_liquid\" value=\"1100\"/><param name=\"damping\" value=\"0.01\"/>"
        "<param name=\"state0\" value=\"%s\"/></block>"
        "<block name=\"Fsum\" type=\"Sum\"/><block name=\"Msum\" type=\"Sum\"/>"
        "<block name=\"body\" type=\"RigidBody6DOF\"><param name=\"mass\" value=\"45000\"/>"
        "<param name=\"inertia\" value=\"diag([2e5 6e6 6e6])\"/>"
        "<param name=\"V0\" value=\"[300 0 0]\"/></block>"
        "<block name=\"lat_a\" type=\"Gain\"><param name=\"K\" value=\"[0 1 0; 0 0 1]\"/></block>"
        "<block name=\"lat_w\" type=\"Gain\"><param name=\"K\" "
        "value=\"(22 - 30) * [0 0 1; 0 -1 0]\"/></block>"
        "<block name=\"lat\" type=\"Sum\"/>"
        "<connect from=\"T.y\" to=\"eng.T\"/><connect from=\"cmd.y\" to=\"act.u\"/>"
        "<connect from=\"act.delta\" to=\"eng.%s\"/>"
        "<connect from=\"act.delta_ddot\" to=\"eng.%s_ddot\"/>"
        "<connect from=\"z.y\" to=\"eng.%s eng.%s_ddot\"/>"
        "<connect from=\"h.y\" to=\"slosh.h\"/><connect from=\"acc.y\" to=\"slosh.a\"/>"
        "<connect from=\"eng.F\" to=\"Fsum.u1\"/><connect from=\"slosh.F\" to=\"Fsum.u2\"/>"
        "<connect from=\"eng.M\" to=\"Msum.u1\"/><connect from=\"slosh.M\" to=\"Msum.u2\"/>"
        "<connect from=\"Fsum.y\" to=\"body.F\"/><connect from=\"Msum.y\" to=\"body.M\"/>"
        "<connect from=\"body.a\" to=\"lat_a.u\"/><connect from=\"body.omega_dot\" "
        "to=\"lat_w.u slosh.omega_dot\"/>"
        "<connect from=\"lat_a.y\" to=\"lat.u1\"/><connect from=\"lat_w.y\" to=\"lat.u2\"/>"
        "<connect from=\"lat.y\" to=\"slosh.a_lat\"/>"
        "<log signal=\"body.V\"/><log signal=\"body.omega\"/><log signal=\"body.euler\"/>"
        "<log signal=\"slosh.state\"/><log signal=\"eng.M\"/><log signal=\"slosh.F\"/>"
        "</diagram>",
        plane == 0 ? "0.01" : "0.01", plane == 0 ? "[0 0.02]" : "[-0.02 0]",
        plane == 0 ? "delta_y" : "delta_z", plane == 0 ? "delta_y" : "delta_z",
        plane == 0 ? "delta_z" : "delta_y", plane == 0 ? "delta_z" : "delta_y");
}

static void test_symmetric_vehicle(void)
{
    table p, y;
    CHECK(run_symmetric(0, &p));
    CHECK(run_symmetric(1, &y));
    CHECK(p.rows == 201 && y.rows == 201 && p.width == 19 && y.width == 19);
    if (p.rows == 201 && y.rows == 201 && p.width == 19 && y.width == 19) {
        /* Turning by +90 degrees about x maps (x, y, z) to (x, -z, y): [pitch column, yaw
         * column, sign] for V (0..2), omega (3..5), euler (6..8: the pitch angle becomes the
         * yaw angle), slosh state (9..12: [sy sz] -> [-sz sy]), engine M (13..15), slosh F
         * (16..18). */
        const int map[][3] = {{0, 0, 1},    {2, 1, -1},  {4, 5, 1},   {7, 8, 1},   {10, 9, -1},
                              {12, 11, -1}, {14, 15, 1}, {16, 16, 1}, {18, 17, -1}};
        const int zero_p[] = {1, 3, 5, 6, 8, 9, 11, 13, 15, 17};
        const int zero_y[] = {2, 3, 4, 6, 7, 10, 12, 13, 14, 18};
        double worst = 0;
        for (size_t k = 0; k < sizeof map / sizeof map[0]; k++) {
            double d = 0, s = 0;
            for (int r = 0; r < p.rows; r++) {
                d = fmax(d, fabs(at(&y, r, map[k][1]) - map[k][2] * at(&p, r, map[k][0])));
                s = fmax(s, fabs(at(&p, r, map[k][0])));
            }
            CHECK(s > 0);
            CHECK(d <= 1e-12 * s);
            worst = fmax(worst, d / s);
        }
        /* Each run stays in its plane. */
        for (size_t k = 0; k < sizeof zero_p / sizeof zero_p[0]; k++) {
            for (int r = 0; r < p.rows; r++) {
                CHECK_NEAR(at(&p, r, zero_p[k]), 0, 0);
                CHECK_NEAR(at(&y, r, zero_y[k]), 0, 0);
            }
        }
        printf("symmetric vehicle: yaw response = pitch response turned about x, worst relative "
               "difference %.3g; pitch rate at 2 s %.4g rad/s\n",
               worst, at(&p, 200, 4));
    }
    tbl_free(&p);
    tbl_free(&y);
}

int main(void)
{
    test_plane_limit();
    test_frequency_any_direction();
    test_free_mass_skew();
    test_conical();
    test_rolling_tank();
    test_linearization();
    test_errors();
    test_symmetric_vehicle();
    return lb_test_report("aero_slosh3d");
}
