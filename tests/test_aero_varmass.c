/*
 * RigidBody6DOFVariableMass (version 2) and MassProperties (docs/physics/variable-mass.md),
 * each against a closed form, with RK4 at a small step and with CVODE's Adams method (and BDF)
 * at tight tolerances:
 *  - Delta v in vacuum without gravity: the rocket equation (Tsiolkovsky), dv = Isp g0 ln(m0/m),
 *    to 1e-9 relative; MassProperties' mass m0 - q t exactly;
 *  - vertical ascent under uniform gravity with constant thrust and mass flow:
 *    v(t) = -Isp g0 ln(1 - q t/m0) - g t and its integral, the altitude (Sutton & Biblarz,
 *    Rocket Propulsion Elements, ch. 4, the vertical flight without drag);
 *  - jet damping: I(t) dq/dt = mdot l^2 q for I(t) = I0 + I' t gives
 *    q = q0 (1 + I' t/I0)^(mdot l^2/I'), with -I' q added ("full") the exponent
 *    (mdot l^2 - I')/I' (Thomson, Introduction to Space Dynamics, ch. 7; Cornelisse, Schoyer &
 *    Wakker, Rocket Propulsion and Spaceflight Dynamics, ch. 15); roll damping of two off-axis
 *    nozzles p = p0 exp(mdot r^2 t/Ixx); the Coriolis force 2 mdot Omega x e in the output a;
 *  - the moving CG: a lump at the nozzle exit shed with no relative velocity. Nothing acts on
 *    the body left (the material view), so its rate stays q0 and, from rest, the CG moves
 *    through the structure at exactly x_cg' = mdot (s_e - x_cg)/m: the "full" terms reproduce
 *    both, "jet_damping" alone does not.
 *  - MassPropertiesTable: a throttled burn given as a table of m over time (kinks off the RK4
 *    grid, time events), thrust -mdot Isp g0: the rocket equation holds at every instant
 *    whatever the flow history; the other columns against their linear interpolants.
 * tests/ref_varmass.py checks the full 3D equations and MassProperties against scipy.
 */
#include <math.h>

#include "aero_run.h"
#include "testlib.h"

#define G0 9.80665

typedef struct solver_case {
    const char *name;
    const char *sim; /* attributes of <simulation> besides stop_time and output_step */
    double tol;      /* relative tolerance the closed forms are checked to */
} solver_case;

static const solver_case solvers[] = {
    {"rk4", "solver=\"rk4\" step=\"0.01\"", 1e-9},
    {"adams", "solver=\"adams\" rtol=\"1e-13\" atol=\"1e-14\"", 1e-9},
    {"bdf", "solver=\"bdf\" rtol=\"1e-13\" atol=\"1e-14\"", 1e-9},
};
#define N_SOLVERS ((int)(sizeof solvers / sizeof solvers[0]))

/* A vehicle of one cylinder tank drained at q kg/s, pushed by T = q Isp g0 along body x. With
 * gravity, body x points up and m g pulls it back. The momentum of the internal flow is left
 * out ("jet_damping": Omega = 0, so nothing of it acts): the closed forms are those of a body of
 * momentum m v. */
static int run_rocket(const solver_case *sc, int gravity, double stop, table *tb)
{
    char xml[8192];
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"rocket\">"
        "<parameters><param name=\"q\" value=\"20\"/><param name=\"Isp\" value=\"300\"/>"
        "<param name=\"g\" value=\"%s\"/></parameters>"
        "<simulation stop_time=\"%g\" output_step=\"1\" %s/>"
        "<block name=\"flow\" type=\"Constant\"><param name=\"value\" value=\"q\"/></block>"
        "<block name=\"mp\" type=\"MassProperties\">"
        "<param name=\"m_dry\" value=\"1000\"/><param name=\"x_dry\" value=\"10\"/>"
        "<param name=\"I_dry\" value=\"[500 0 0; 0 8e4 0; 0 0 8e4]\"/>"
        "<param name=\"R\" value=\"1.2\"/><param name=\"x_tank\" value=\"18\"/>"
        "<param name=\"m_p0\" value=\"4000\"/></block>"
        "<block name=\"Fx\" type=\"Fcn\"><param name=\"expr\" value=\"q*Isp*9.80665 - "
        "g*u\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"F\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOFVariableMass\">"
        "<param name=\"terms\" value=\"jet_damping\"/><param name=\"x_exit\" value=\"22\"/>"
        "<param name=\"euler0\" value=\"[0 %s 0]\"/></block>"
        "<connect from=\"flow.y\" to=\"mp.flow\"/><connect from=\"mp.m\" to=\"Fx.u\"/>"
        "<connect from=\"Fx.y\" to=\"F.u1\"/><connect from=\"zero.y\" to=\"F.u2\"/>"
        "<connect from=\"zero.y\" to=\"F.u3\"/>"
        "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"M.y\" to=\"body.M\"/>"
        "<connect from=\"mp.m\" to=\"body.m\"/><connect from=\"mp.I\" to=\"body.I\"/>"
        "<connect from=\"mp.mdot\" to=\"body.mdot\"/><connect from=\"mp.I_dot\" to=\"body.I_dot\"/>"
        "<connect from=\"mp.x_cg\" to=\"body.x_cg\"/>"
        "<connect from=\"mp.x_cg_dot\" to=\"body.x_cg_dot\"/>"
        "<log signal=\"mp.m\" name=\"m\"/><log signal=\"body.V\" name=\"V\"/>"
        "<log signal=\"body.V_e\" name=\"Ve\"/><log signal=\"body.pos\" name=\"pos\"/>"
        "</diagram>",
        gravity ? "9.79" : "0", stop, sc->sim, gravity ? "1.5707963267948966" : "0");
    return run_xml(xml, tb);
}

static void test_rocket_equation(const solver_case *sc)
{
    table tb;
    const double ve = 300 * G0, m0 = 5000, q = 20;
    CHECK(run_rocket(sc, 0, 150, &tb));
    CHECK(tb.rows == 151);
    if (tb.rows != 151) {
        tbl_free(&tb);
        return;
    }
    double worst = 0, worst_m = 0;
    for (int r = 1; r < tb.rows; r++) {
        double t = tb.t[r], m = m0 - q * t, dv = ve * log(m0 / m); /* Tsiolkovsky */
        worst_m = fmax(worst_m, fabs(at(&tb, r, 0) / m - 1));
        worst = fmax(worst, fabs(at(&tb, r, 1) / dv - 1));
        CHECK_NEAR(at(&tb, r, 2), 0.0, 1e-12);
        CHECK_NEAR(at(&tb, r, 3), 0.0, 1e-12);
    }
    printf("rocket equation (%s): dv(150 s) = %.9f m/s (Isp g0 ln(m0/m1) = %.9f), max rel. "
           "error %.2e; mass rel. error %.2e\n",
           sc->name, at(&tb, 150, 1), ve * log(2.5), worst, worst_m);
    CHECK(worst < sc->tol);
    CHECK(worst_m < 1e-12); /* the integral of a constant flow: rounding over 1.5e4 steps */
    tbl_free(&tb);
}

static void test_vertical_ascent(const solver_case *sc)
{
    table tb;
    const double ve = 300 * G0, m0 = 5000, q = 20, g = 9.79;
    CHECK(run_rocket(sc, 1, 140, &tb));
    CHECK(tb.rows == 141);
    if (tb.rows != 141) {
        tbl_free(&tb);
        return;
    }
    double wv = 0, wh = 0;
    for (int r = 1; r < tb.rows; r++) {
        double t = tb.t[r], x = q * t / m0;
        double v = -ve * log(1 - x) - g * t;
        double h = ve * (m0 / q) * ((1 - x) * log(1 - x) + x) - 0.5 * g * t * t;
        /* Body x points up: the inertial velocity and position are along -z_e (z down). */
        wv = fmax(wv, fabs(-at(&tb, r, 4 + 2) / v - 1));
        wh = fmax(wh, fabs(-at(&tb, r, 7 + 2) / h - 1));
        CHECK_NEAR(at(&tb, r, 4 + 0), 0.0, 1e-9 * fabs(v));
        CHECK_NEAR(at(&tb, r, 7 + 0), 0.0, 1e-9 * fabs(h));
    }
    printf("vertical ascent (%s): v(140 s) = %.6f m/s, h = %.6f m; max rel. error v %.2e, "
           "h %.2e\n",
           sc->name, -at(&tb, 140, 6), -at(&tb, 140, 9), wv, wh);
    CHECK(wv < sc->tol);
    CHECK(wh < sc->tol);
    tbl_free(&tb);
}

/* Mass properties from closed forms in t (Fcn of a Clock): m = m0 + mdot t, I_yy = I_zz =
 * I0 + Idot t, I_xx = 500, the CG at station 10 (the nozzle at 22: l = 12). */
static int run_damping(const solver_case *sc, const char *terms, const char *omega0,
                       const char *exits, table *tb)
{
    char xml[8192];
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"jet\">"
        "<parameters><param name=\"mdot\" value=\"-20\"/><param name=\"I0\" value=\"8e4\"/>"
        "<param name=\"Idot\" value=\"-100\"/></parameters>"
        "<simulation stop_time=\"100\" output_step=\"1\" %s/>"
        "<block name=\"clock\" type=\"Clock\"/>"
        "<block name=\"m\" type=\"Fcn\"><param name=\"expr\" value=\"5000 + mdot*u\"/></block>"
        "<block name=\"It\" type=\"Fcn\"><param name=\"expr\" value=\"I0 + Idot*u\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"Ixx\" type=\"Constant\"><param name=\"value\" value=\"500\"/></block>"
        "<block name=\"I\" type=\"Mux\"><param name=\"inputs\" value=\"9\"/></block>"
        "<block name=\"Id\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0 0 Idot 0 0 0 "
        "Idot]\"/></block>"
        "<block name=\"md\" type=\"Constant\"><param name=\"value\" value=\"mdot\"/></block>"
        "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"10\"/></block>"
        "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOFVariableMass\">"
        "<param name=\"terms\" value=\"%s\"/>%s"
        "<param name=\"omega0\" value=\"%s\"/></block>"
        "<connect from=\"clock.y\" to=\"m.u\"/><connect from=\"clock.y\" to=\"It.u\"/>"
        "<connect from=\"Ixx.y\" to=\"I.u1\"/><connect from=\"zero.y\" to=\"I.u2\"/>"
        "<connect from=\"zero.y\" to=\"I.u3\"/><connect from=\"zero.y\" to=\"I.u4\"/>"
        "<connect from=\"It.y\" to=\"I.u5\"/><connect from=\"zero.y\" to=\"I.u6\"/>"
        "<connect from=\"zero.y\" to=\"I.u7\"/><connect from=\"zero.y\" to=\"I.u8\"/>"
        "<connect from=\"It.y\" to=\"I.u9\"/>"
        "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"F.y\" to=\"body.M\"/>"
        "<connect from=\"m.y\" to=\"body.m\"/><connect from=\"I.y\" to=\"body.I\"/>"
        "<connect from=\"md.y\" to=\"body.mdot\"/><connect from=\"Id.y\" to=\"body.I_dot\"/>"
        "<connect from=\"xcg.y\" to=\"body.x_cg\"/><connect from=\"zero.y\" to=\"body.x_cg_dot\"/>"
        "<log signal=\"body.omega\" name=\"w\"/><log signal=\"body.a\" name=\"a\"/>"
        "<log signal=\"m.y\" name=\"m\"/>"
        "</diagram>",
        sc->sim, terms, exits, omega0);
    return run_xml(xml, tb);
}

static void test_jet_damping(const solver_case *sc)
{
    const double mdot = -20, I0 = 8e4, Idot = -100, l = 12, q0 = 0.2;
    static const char *const terms[2] = {"jet_damping", "full"};
    for (int k = 0; k < 2; k++) {
        table tb;
        /* Exponent of (1 + Idot t / I0): mdot l^2 / Idot, minus 1 with the -Idot q term. */
        double ex = (mdot * l * l - (k ? Idot : 0.0)) / Idot, worst = 0, worst_a = 0;
        CHECK(run_damping(sc, terms[k], "[0 0.2 0]", "<param name=\"x_exit\" value=\"22\"/>", &tb));
        CHECK(tb.rows == 101);
        for (int r = 0; r < tb.rows && tb.rows == 101; r++) {
            double t = tb.t[r], q = q0 * pow(1 + Idot * t / I0, ex);
            worst = fmax(worst, fabs(at(&tb, r, 1) / q - 1));
            CHECK_NEAR(at(&tb, r, 0), 0.0, 1e-15);
            CHECK_NEAR(at(&tb, r, 2), 0.0, 1e-15);
            /* Coriolis: 2 mdot Omega x e, e = (-l, 0, 0): along +z, 2 mdot l q / m. */
            worst_a =
                fmax(worst_a, fabs(at(&tb, r, 5) - 2 * mdot * l * at(&tb, r, 1) / at(&tb, r, 6)));
        }
        if (tb.rows == 101) {
            printf("jet damping (%s, %s): q(100 s)/q0 = %.9f (closed form %.9f), max rel. error "
                   "%.2e; Coriolis a_z error %.2e\n",
                   sc->name, terms[k], at(&tb, 100, 1) / q0, pow(1 + Idot * 100 / I0, ex), worst,
                   worst_a);
        }
        CHECK(worst < sc->tol);
        CHECK(worst_a < 1e-15);
        tbl_free(&tb);
    }
    /* Roll: two nozzles at y = +-0.8, each half the flow: Ixx p' = mdot r^2 p. */
    table tb;
    CHECK(run_damping(sc, "full", "[0.5 0 0]",
                      "<param name=\"x_exit\" value=\"[22 22]\"/>"
                      "<param name=\"y_exit\" value=\"[0.8 -0.8]\"/>",
                      &tb));
    double worst = 0;
    for (int r = 0; r < tb.rows; r++) {
        double p = 0.5 * exp(mdot * 0.64 * tb.t[r] / 500);
        worst = fmax(worst, fabs(at(&tb, r, 0) / p - 1));
        CHECK_NEAR(at(&tb, r, 1), 0.0, 1e-15);
        CHECK_NEAR(at(&tb, r, 2), 0.0, 1e-15);
    }
    printf("roll jet damping (%s): p(100 s) = %.9f (closed form %.9f), max rel. error %.2e\n",
           sc->name, at(&tb, tb.rows - 1, 0), 0.5 * exp(mdot * 0.64 * 100 / 500), worst);
    CHECK(tb.rows == 101);
    CHECK(worst < sc->tol);
    tbl_free(&tb);
}

/* A core (2000 kg at station 8, I 6e4) and a lump at the exit station 20 (1000 kg, shed at
 * 5 kg/s with no relative velocity): every mass property and rate as an exact expression. */
static int run_shed(const solver_case *sc, const char *terms, double q0, double V0, table *tb)
{
    char xml[8192];
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"shed\">"
        "<parameters><param name=\"Mc\" value=\"2000\"/><param name=\"sc\" value=\"8\"/>"
        "<param name=\"Ic\" value=\"6e4\"/><param name=\"mu0\" value=\"1000\"/>"
        "<param name=\"se\" value=\"20\"/><param name=\"mdot\" value=\"-5\"/></parameters>"
        "<simulation stop_time=\"100\" output_step=\"1\" %s/>"
        "<block name=\"clock\" type=\"Clock\"/>"
        "<block name=\"m\" type=\"Fcn\"><param name=\"expr\" value=\"Mc + mu0 + mdot*u\"/></block>"
        "<block name=\"x\" type=\"Fcn\"><param name=\"expr\" "
        "value=\"(Mc*sc + (mu0 + mdot*u)*se)/(Mc + mu0 + mdot*u)\"/></block>"
        "<block name=\"xd\" type=\"Fcn\"><param name=\"inputs\" value=\"2\"/><param name=\"expr\" "
        "value=\"mdot*(se - u1)/u2\"/></block>"
        "<block name=\"It\" type=\"Fcn\"><param name=\"inputs\" value=\"2\"/><param name=\"expr\" "
        "value=\"Ic + Mc*(sc - u1)^2 + (mu0 + mdot*u2)*(se - u1)^2\"/></block>"
        "<block name=\"Itd\" type=\"Fcn\"><param name=\"inputs\" value=\"3\"/><param name=\"expr\" "
        "value=\"-2*Mc*(sc - u1)*u3 + mdot*(se - u1)^2 - 2*(mu0 + mdot*u2)*(se - u1)*u3\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"Ixx\" type=\"Constant\"><param name=\"value\" value=\"400\"/></block>"
        "<block name=\"I\" type=\"Mux\"><param name=\"inputs\" value=\"9\"/></block>"
        "<block name=\"Id\" type=\"Mux\"><param name=\"inputs\" value=\"9\"/></block>"
        "<block name=\"md\" type=\"Constant\"><param name=\"value\" value=\"mdot\"/></block>"
        "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOFVariableMass\">"
        "<param name=\"terms\" value=\"%s\"/><param name=\"x_exit\" value=\"se\"/>"
        "<param name=\"omega0\" value=\"[0 %.17g 0]\"/><param name=\"V0\" value=\"[%.17g 0 0]\"/>"
        "</block>"
        "<connect from=\"clock.y\" to=\"m.u\"/><connect from=\"clock.y\" to=\"x.u\"/>"
        "<connect from=\"x.y\" to=\"xd.u1\"/><connect from=\"m.y\" to=\"xd.u2\"/>"
        "<connect from=\"x.y\" to=\"It.u1\"/><connect from=\"clock.y\" to=\"It.u2\"/>"
        "<connect from=\"x.y\" to=\"Itd.u1\"/><connect from=\"clock.y\" to=\"Itd.u2\"/>"
        "<connect from=\"xd.y\" to=\"Itd.u3\"/>"
        "<connect from=\"Ixx.y\" to=\"I.u1\"/><connect from=\"zero.y\" to=\"I.u2\"/>"
        "<connect from=\"zero.y\" to=\"I.u3\"/><connect from=\"zero.y\" to=\"I.u4\"/>"
        "<connect from=\"It.y\" to=\"I.u5\"/><connect from=\"zero.y\" to=\"I.u6\"/>"
        "<connect from=\"zero.y\" to=\"I.u7\"/><connect from=\"zero.y\" to=\"I.u8\"/>"
        "<connect from=\"It.y\" to=\"I.u9\"/>"
        "<connect from=\"zero.y\" to=\"Id.u1\"/><connect from=\"zero.y\" to=\"Id.u2\"/>"
        "<connect from=\"zero.y\" to=\"Id.u3\"/><connect from=\"zero.y\" to=\"Id.u4\"/>"
        "<connect from=\"Itd.y\" to=\"Id.u5\"/><connect from=\"zero.y\" to=\"Id.u6\"/>"
        "<connect from=\"zero.y\" to=\"Id.u7\"/><connect from=\"zero.y\" to=\"Id.u8\"/>"
        "<connect from=\"Itd.y\" to=\"Id.u9\"/>"
        "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"F.y\" to=\"body.M\"/>"
        "<connect from=\"m.y\" to=\"body.m\"/><connect from=\"I.y\" to=\"body.I\"/>"
        "<connect from=\"md.y\" to=\"body.mdot\"/><connect from=\"Id.y\" to=\"body.I_dot\"/>"
        "<connect from=\"x.y\" to=\"body.x_cg\"/><connect from=\"xd.y\" to=\"body.x_cg_dot\"/>"
        "<log signal=\"body.omega\" name=\"w\"/><log signal=\"body.V\" name=\"V\"/>"
        "<log signal=\"body.pos\" name=\"pos\"/><log signal=\"x.y\" name=\"x_cg\"/>"
        "<log signal=\"xd.y\" name=\"x_cg_dot\"/>"
        "</diagram>",
        sc->sim, terms, q0, V0);
    return run_xml(xml, tb);
}

static void test_moving_cg(const solver_case *sc)
{
    table tb;
    /* From rest: the structure stays put, the CG runs aft-to-fore through it at -x_cg'. */
    const double x0 = (2000.0 * 8 + 1000.0 * 20) / 3000.0, xd0 = -5 * (20 - x0) / 3000.0;
    CHECK(run_shed(sc, "full", 0.0, -xd0, &tb));
    double wv = 0, wp = 0;
    for (int r = 0; r < tb.rows; r++) {
        wv = fmax(wv, fabs(at(&tb, r, 3) + at(&tb, r, 10)));
        wp = fmax(wp, fabs(at(&tb, r, 6) + (at(&tb, r, 9) - x0)));
        CHECK_NEAR(at(&tb, r, 1), 0.0, 1e-15);
    }
    printf("moving CG (%s, full): |V_x + x_cg'| max %.2e m/s, |pos_x + (x_cg - x_cg0)| max "
           "%.2e m (CG moved %.6f m)\n",
           sc->name, wv, wp, at(&tb, tb.rows - 1, 9) - x0);
    CHECK(tb.rows == 101);
    CHECK(wv < 1e-12);
    CHECK(wp < 1e-10);
    tbl_free(&tb);
    /* Turning at q0: the body left keeps its rate (full); jet damping alone slows it. */
    static const char *const terms[2] = {"full", "jet_damping"};
    for (int k = 0; k < 2; k++) {
        CHECK(run_shed(sc, terms[k], 0.2, 0.0, &tb));
        double dq = 0;
        for (int r = 0; r < tb.rows; r++) {
            dq = fmax(dq, fabs(at(&tb, r, 1) / 0.2 - 1));
        }
        printf("shed lump turning (%s, %s): max |q/q0 - 1| = %.2e\n", sc->name, terms[k], dq);
        CHECK(tb.rows == 101);
        CHECK(k == 0 ? dq < 1e-12 : dq > 0.1);
        tbl_free(&tb);
    }
}

static void test_table(const solver_case *sc)
{
    static const double tt[4] = {0, 33.3, 70, 150}, mm[4] = {5000, 4300, 3800, 2000};
    static const double xx[4] = {12, 11.6, 11.5, 10.2}, iyy[4] = {9e4, 8.5e4, 8e4, 6e4};
    const double ve = 300 * G0;
    char xml[4096];
    table tb;
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"tab\">"
        "<simulation stop_time=\"160\" output_step=\"0.5\" %s/>"
        "<block name=\"mp\" type=\"MassPropertiesTable\">"
        "<param name=\"times\" value=\"[0 33.3 70 150]\"/>"
        "<param name=\"m\" value=\"[5000 4300 3800 2000]\"/>"
        "<param name=\"x_cg\" value=\"[12 11.6 11.5 10.2]\"/>"
        "<param name=\"I\" value=\"[500 9e4 9.1e4; 450 8.5e4 8.6e4; 420 8e4 8.1e4; 300 6e4 "
        "6.1e4]\"/>"
        "<param name=\"h\" value=\"[3 1; 2 0.8; 1.5 0.5; 0 0]\"/></block>"
        "<block name=\"T\" type=\"Gain\"><param name=\"K\" value=\"-300*9.80665\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"F\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOFVariableMass\">"
        "<param name=\"terms\" value=\"jet_damping\"/><param name=\"x_exit\" value=\"22\"/></block>"
        "<connect from=\"mp.mdot\" to=\"T.u\"/>"
        "<connect from=\"T.y\" to=\"F.u1\"/><connect from=\"zero.y\" to=\"F.u2\"/>"
        "<connect from=\"zero.y\" to=\"F.u3\"/>"
        "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"M.y\" to=\"body.M\"/>"
        "<connect from=\"mp.m\" to=\"body.m\"/><connect from=\"mp.I\" to=\"body.I\"/>"
        "<connect from=\"mp.mdot\" to=\"body.mdot\"/><connect from=\"mp.I_dot\" to=\"body.I_dot\"/>"
        "<connect from=\"mp.x_cg\" to=\"body.x_cg\"/>"
        "<connect from=\"mp.x_cg_dot\" to=\"body.x_cg_dot\"/>"
        "<log signal=\"body.V\" name=\"V\"/><log signal=\"mp.m\" name=\"m\"/>"
        "<log signal=\"mp.x_cg\" name=\"x\"/><log signal=\"mp.I\" name=\"I\"/>"
        "<log signal=\"mp.I_dot\" name=\"Id\"/><log signal=\"mp.h\" name=\"h\"/>"
        "</diagram>",
        sc->sim);
    CHECK(run_xml(xml, &tb));
    CHECK(tb.rows == 321);
    double worst = 0, worst_tab = 0;
    for (int r = 0; r < tb.rows && tb.rows == 321; r++) {
        double t = tb.t[r], m = mm[3], x = xx[3], I = iyy[3], slope = 0;
        for (int k = 0; k < 3; k++) {
            if (t >= tt[k] && t <= tt[k + 1]) {
                double f = (t - tt[k]) / (tt[k + 1] - tt[k]);
                m = mm[k] + f * (mm[k + 1] - mm[k]);
                x = xx[k] + f * (xx[k + 1] - xx[k]);
                I = iyy[k] + f * (iyy[k + 1] - iyy[k]);
                slope = (iyy[k + 1] - iyy[k]) / (tt[k + 1] - tt[k]);
                break;
            }
        }
        worst = fmax(worst, fabs(at(&tb, r, 0) - ve * log(mm[0] / m)) / (ve * log(2.5)));
        worst_tab = fmax(worst_tab, fabs(at(&tb, r, 3) / m - 1));
        worst_tab = fmax(worst_tab, fabs(at(&tb, r, 4) / x - 1));
        worst_tab = fmax(worst_tab, fabs(at(&tb, r, 5 + 4) / I - 1));
        if (t != tt[1] && t != tt[2] && t != tt[3]) { /* the rate is one-sided at a kink */
            worst_tab = fmax(worst_tab, fabs(at(&tb, r, 14 + 4) - slope) / 250.0);
        }
        CHECK(at(&tb, r, 5 + 1) == 0.0 && at(&tb, r, 14 + 1) == 0.0);
    }
    if (tb.rows == 321) {
        CHECK_NEAR(at(&tb, 140, 23), 1.5, 1e-12); /* t = 70: a breakpoint */
        CHECK_NEAR(at(&tb, 140, 24), 0.5, 1e-12);
        CHECK_NEAR(at(&tb, 200, 23), 1.5 * (1 - 30.0 / 80), 1e-12); /* t = 100 */
        CHECK_NEAR(at(&tb, 200, 24), 0.5 * (1 - 30.0 / 80), 1e-12);
        CHECK(at(&tb, 320, 23) == 0.0 && at(&tb, 320, 24) == 0.0);        /* held after the table */
        CHECK_NEAR(at(&tb, 320, 0), ve * log(2.5), 1e-9 * ve * log(2.5)); /* held after 150 s */
    }
    printf("MassPropertiesTable (%s): rocket equation through the throttled burn, max rel. "
           "error %.2e; table columns %.2e\n",
           sc->name, worst, worst_tab);
    CHECK(worst < sc->tol);
    CHECK(worst_tab < 1e-12);
    tbl_free(&tb);
}

/* Bad parameters are refused with an error, not run. */
static void test_bad_input(void)
{
    static const char *const bad[] = {
        "<param name=\"terms\" value=\"some\"/><param name=\"x_exit\" value=\"1\"/>",
        "<param name=\"terms\" value=\"full\"/>",
        "<param name=\"x_exit\" value=\"[1 2]\"/><param name=\"y_exit\" value=\"[1 2 3]\"/>",
    };
    for (int k = 0; k < 3; k++) {
        char xml[4096];
        table tb;
        snprintf(
            xml, sizeof xml,
            "<diagram schema=\"1\" name=\"bad\"><simulation stop_time=\"1\"/>"
            "<block name=\"c3\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
            "<block name=\"c9\" type=\"Constant\"><param name=\"value\" value=\"eye(3)\"/></block>"
            "<block name=\"c1\" type=\"Constant\"><param name=\"value\" value=\"1\"/></block>"
            "<block name=\"b\" type=\"RigidBody6DOFVariableMass\">%s</block>"
            "<connect from=\"c3.y\" to=\"b.F\"/><connect from=\"c3.y\" to=\"b.M\"/>"
            "<connect from=\"c1.y\" to=\"b.m\"/><connect from=\"c9.y\" to=\"b.I\"/>"
            "<connect from=\"c1.y\" to=\"b.mdot\"/><connect from=\"c9.y\" to=\"b.I_dot\"/>"
            "<connect from=\"c1.y\" to=\"b.x_cg\"/><connect from=\"c1.y\" to=\"b.x_cg_dot\"/>"
            "<log signal=\"b.V\"/></diagram>",
            bad[k]);
        memset(&tb, 0, sizeof tb);
        CHECK(!run_xml(xml, &tb));
        tbl_free(&tb);
    }
}

/* A mass computed from the body's own outputs (here a Fcn of V that is always 1000 kg) is
 * ready only after the body's first output() call of each evaluation (docs/design.md,
 * "Sorting"). The run must equal the one with a Constant mass bit for bit, and a mass that is
 * not positive when it is ready must stop the run with a message naming it. */
static void test_mass_after_body(void)
{
    static const char *const mass[] = {
        "<block name=\"m\" type=\"Constant\"><param name=\"value\" value=\"1000\"/></block>",
        "<block name=\"m\" type=\"Fcn\"><param name=\"expr\" value=\"1000 + 0*u(1)\"/>"
        "</block><connect from=\"b.V\" to=\"m.u1\"/>",
        "<block name=\"m\" type=\"Fcn\"><param name=\"expr\" value=\"0*u(1)\"/>"
        "</block><connect from=\"b.V\" to=\"m.u1\"/>",
    };
    table tb[3];
    lb_diag d;
    for (int k = 0; k < 3; k++) {
        char xml[4096];
        snprintf(
            xml, sizeof xml,
            "<diagram schema=\"1\" name=\"after\"><simulation stop_time=\"2\" "
            "output_step=\"0.5\" solver=\"rk4\" step=\"0.01\"/>"
            "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[2000 0 100]\"/>"
            "</block>"
            "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 50 0]\"/>"
            "</block>"
            "<block name=\"I\" type=\"Constant\"><param name=\"value\" value=\"diag([100 800 "
            "800])\"/>"
            "</block>"
            "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"z9\" type=\"Constant\"><param name=\"value\" value=\"zeros(3)\"/>"
            "</block>%s"
            "<block name=\"b\" type=\"RigidBody6DOFVariableMass\">"
            "<param name=\"terms\" value=\"none\"/></block>"
            "<connect from=\"F.y\" to=\"b.F\"/><connect from=\"M.y\" to=\"b.M\"/>"
            "<connect from=\"m.y\" to=\"b.m\"/><connect from=\"I.y\" to=\"b.I\"/>"
            "<connect from=\"z.y\" to=\"b.mdot\"/><connect from=\"z9.y\" to=\"b.I_dot\"/>"
            "<connect from=\"z.y\" to=\"b.x_cg\"/><connect from=\"z.y\" to=\"b.x_cg_dot\"/>"
            "<log signal=\"b.V\"/><log signal=\"b.omega\"/><log signal=\"b.a\"/></diagram>",
            mass[k]);
        memset(&tb[k], 0, sizeof tb[k]);
        memset(&d, 0, sizeof d);
        lb_status st = lb_test_run(xml, NULL, NULL, &tb[k], NULL, &d);
        if (k < 2) {
            CHECK(st == LB_OK);
        } else {
            CHECK(st != LB_OK);
            CHECK(strstr(d.message, "input 'm' is 0 at t = 0: the mass must be > 0") != NULL);
        }
    }
    CHECK(tb[0].rows == 5 && tb[1].rows == tb[0].rows && tb[1].width == tb[0].width);
    int same = tb[0].rows > 0;
    for (int r = 0; r < tb[0].rows && tb[1].rows == tb[0].rows; r++) {
        for (int c = 0; c < tb[0].width; c++) {
            same &= at(&tb[0], r, c) == at(&tb[1], r, c);
        }
    }
    CHECK(same);
    /* The CG acceleration output is F/m, ready in the later call. */
    CHECK(tb[1].rows > 0 && at(&tb[1], tb[1].rows - 1, lb_test_col(&tb[1], "b.a", 0)) == 2.0);
    for (int k = 0; k < 3; k++) {
        tbl_free(&tb[k]);
    }
}

int main(void)
{
    test_mass_after_body();
    for (int s = 0; s < N_SOLVERS; s++) {
        test_rocket_equation(&solvers[s]);
        test_vertical_ascent(&solvers[s]);
        test_jet_damping(&solvers[s]);
        test_moving_cg(&solvers[s]);
        test_table(&solvers[s]);
    }
    test_bad_input();
    return lb_test_report("aero_varmass");
}
