/*
 * GimbaledEngine (docs/physics/engine.md): the static force and moment with exact trigonometry
 * and the small-angle form, the inertial components of eq. 11, the tail-wags-dog zero found from
 * a stepped sine on the gimbal driven through an Actuator (VALIDATION.md: 30.4997 rad/s for
 * T = 1e6 N, m_E = 1000 kg, l_E = 1 m, I_E,cg = 500 kg m^2, l_c = 20 m), and the centre of
 * percussion on a RigidBodyPitch (VALIDATION.md: a_z = 0 at I_yy / (m l_c) ahead of the CG).
 *
 * GimbaledEngine2Axis (docs/physics/engine.md, "Two axes"): at delta_z = 0 on the centerline it
 * equals GimbaledEngine (1e-12) in every form; off the axis with both angles, its force and
 * moment against a hand computation of r x F from the thrust line (1, -tan dz, tan dy) and of
 * the inertial terms; the response to a configuration turned by +90 degrees about x is the
 * response turned (1e-12); two and four engines around the axis, mixed by a Gain matrix, give
 * the roll moment 2 rho T sin(d) and 4 rho T d_roll of the hand computation.
 */
#include <math.h>

#include "aero_sim.h"
#include "testlib.h"

/* One evaluation of the engine on constant inputs: outputs Fx, Fz, My, load in out[0..3]. */
static int engine_once(const char *params, double T, double d, double dd, double out[4])
{
    table tb;
    int ok = run_xmlf(&tb,
                      "<diagram schema=\"1\" name=\"e\"><simulation stop_time=\"1e-3\" "
                      "solver=\"rk4\" step=\"1e-3\"/>"
                      "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"%.17g\"/>"
                      "</block><block name=\"d\" type=\"Constant\"><param name=\"value\" "
                      "value=\"%.17g\"/></block><block name=\"dd\" type=\"Constant\"><param "
                      "name=\"value\" value=\"%.17g\"/></block>"
                      "<block name=\"eng\" type=\"GimbaledEngine\">%s</block>"
                      "<connect from=\"T.y\" to=\"eng.T\"/><connect from=\"d.y\" to=\"eng.delta\"/>"
                      "<connect from=\"dd.y\" to=\"eng.delta_ddot\"/>"
                      "<log signal=\"eng.Fx\"/><log signal=\"eng.Fz\"/><log signal=\"eng.My\"/>"
                      "<log signal=\"eng.load\"/></diagram>",
                      T, d, dd, params);
    ok = ok && tb.rows >= 1;
    for (int k = 0; k < 4; k++) {
        out[k] = ok ? at(&tb, 0, k) : NAN;
    }
    tbl_free(&tb);
    return ok;
}

#define GEOM "<param name=\"x_gimbal\" value=\"30\"/><param name=\"x_cg\" value=\"10\"/>"
#define INERTIA                                                                                    \
    "<param name=\"m_engine\" value=\"1000\"/><param name=\"l_h\" value=\"1\"/>"                   \
    "<param name=\"J_engine\" value=\"500\"/>"

static void test_static(void)
{
    double y[4], T = 1e6, d = 0.3, l = 20;
    /* Exact trigonometry (paper 2.10): F_x = T cos d, F_z = T sin d, M_y = T l_CG sin d. */
    CHECK(engine_once(GEOM, T, d, 0, y));
    CHECK_NEAR(y[0], T * cos(d), 1e-6);
    CHECK_NEAR(y[1], T * sin(d), 1e-6);
    CHECK_NEAR(y[2], T * l * sin(d), 1e-5);
    CHECK_NEAR(y[3], y[1], 0);
    /* The small-angle form: F_x = T, F_z = T d, M_y = T l_CG d. */
    CHECK(engine_once(GEOM "<param name=\"small_angle\" value=\"1\"/>", T, d, 0, y));
    CHECK_NEAR(y[0], T, 0);
    CHECK_NEAR(y[1], T * d, 1e-6);
    CHECK_NEAR(y[2], T * l * d, 1e-5);
}

/* Eq. 11 with J_d about the hinge = J_cg + m l_h^2: M_d = (m l_h l_CG + J_cg + m l_h^2) d''.
 * momentum model: F_d = m l_h d''; paper model: F_d = M_d / l_CG. */
static void test_dynamic(void)
{
    double y[4], dd = 2.0, Md = (1000.0 * 1 * 20 + 500 + 1000) * dd;
    CHECK(engine_once(GEOM INERTIA, 0, 0, dd, y));
    CHECK_NEAR(y[0], 0, 0);
    CHECK_NEAR(y[1], 1000.0 * 1 * dd, 1e-9);
    CHECK_NEAR(y[2], Md, 1e-9);
    CHECK(engine_once(GEOM INERTIA "<param name=\"force_model\" value=\"paper\"/>", 0, 0, dd, y));
    CHECK_NEAR(y[1], Md / 20, 1e-9);
    CHECK_NEAR(y[2], Md, 1e-9);
}

/* Steady-state projection c = <M_y, delta> / <delta, delta> over the last half second of a sine
 * at w on the actuator command: T l_c - w^2 I_tot, whose zero is the tail-wags-dog frequency. */
static double twd_projection(double w)
{
    table tb;
    double num = 0, den = 0;
    int ok = run_xmlf(&tb,
                      "<diagram schema=\"1\" name=\"twd\"><simulation stop_time=\"1.5\" "
                      "solver=\"rk4\" step=\"1e-4\" output_step=\"1e-4\"/>"
                      "<block name=\"cmd\" type=\"Sine\"><param name=\"amplitude\" value=\"0.01\"/>"
                      "<param name=\"frequency\" value=\"%.17g\"/></block>"
                      "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"1e6\"/>"
                      "</block>"
                      "<block name=\"act\" type=\"Actuator\"><param name=\"wn\" value=\"300\"/>"
                      "<param name=\"zeta\" value=\"0.7\"/></block>"
                      "<block name=\"eng\" type=\"GimbaledEngine\">" GEOM INERTIA "</block>"
                      "<connect from=\"cmd.y\" to=\"act.u\"/><connect from=\"T.y\" to=\"eng.T\"/>"
                      "<connect from=\"act.delta\" to=\"eng.delta\"/>"
                      "<connect from=\"act.delta_ddot\" to=\"eng.delta_ddot\"/>"
                      "<log signal=\"act.delta\"/><log signal=\"eng.My\"/></diagram>",
                      w);
    for (int r = 0; ok && r < tb.rows; r++) {
        if (tb.t[r] >= 1.0) {
            num += at(&tb, r, 1) * at(&tb, r, 0);
            den += at(&tb, r, 0) * at(&tb, r, 0);
        }
    }
    tbl_free(&tb);
    return ok && den > 0 ? num / den : NAN;
}

static void test_tail_wags_dog(void)
{
    /* VALIDATION.md: w^2 = T l_c / (m_E l_E l_c + I_G), I_G = 500 + 1000 * 1^2 about the gimbal. */
    const double w_ref = sqrt(1e6 * 20 / (1000.0 * 1 * 20 + 1500));
    double w_prev = 0, c_prev = 0, w_zero = NAN;
    CHECK_NEAR(w_ref, 30.4997, 5e-5);
    for (double w = 27.0; w <= 34.0 + 1e-9; w += 1.0) {
        double c = twd_projection(w);
        CHECK(isfinite(c));
        if (w > 27.0 && c_prev > 0 && c <= 0) {
            w_zero = w_prev + (w - w_prev) * c_prev / (c_prev - c);
        }
        w_prev = w;
        c_prev = c;
    }
    printf("tail-wags-dog zero: %.6f rad/s (formula %.6f, error %.3g %%)\n", w_zero, w_ref,
           100 * fabs(w_zero - w_ref) / w_ref);
    CHECK(fabs(w_zero - w_ref) <= 0.005 * w_ref);
    /* Below the zero the thrust wins (moment in phase with delta), above it the inertia. */
    CHECK(twd_projection(20.0) > 0);
    CHECK(twd_projection(40.0) < 0);
}

/* Centre of percussion: a thrust-vector step (static force only) on a RigidBodyPitch of mass m
 * and inertia I. An accelerometer I / (m l_c) ahead of the CG reads zero right after the step;
 * one at the CG reads T delta / m. */
static void test_centre_of_percussion(void)
{
    table tb;
    const double m = 5e4, I = 4e6, T = 1e6, d = 0.01, lc = 20, x_cg = 10;
    const double x_cop = x_cg - I / (m * lc); /* station: ahead of the CG */
    int ok = run_xmlf(&tb,
                      "<diagram schema=\"1\" name=\"cop\"><simulation stop_time=\"0.2\" "
                      "solver=\"rk4\" step=\"1e-3\" output_step=\"1e-3\"/>"
                      "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"%g\"/>"
                      "</block><block name=\"d\" type=\"Step\"><param name=\"time\" value=\"0.1\"/>"
                      "<param name=\"after\" value=\"%g\"/></block>"
                      "<block name=\"dd\" type=\"Constant\"><param name=\"value\" value=\"0\"/>"
                      "</block><block name=\"zero\" type=\"Constant\"><param name=\"value\" "
                      "value=\"0\"/></block>"
                      "<block name=\"eng\" type=\"GimbaledEngine\">" GEOM "</block>"
                      "<block name=\"body\" type=\"RigidBodyPitch\"><param name=\"mass\" "
                      "value=\"%g\"/><param name=\"Iyy\" value=\"%g\"/><param name=\"u0\" "
                      "value=\"100\"/></block>"
                      "<block name=\"acc_cop\" type=\"Accelerometer\"><param name=\"x_sensor\" "
                      "value=\"%.17g\"/><param name=\"x_cg\" value=\"%g\"/></block>"
                      "<block name=\"acc_cg\" type=\"Accelerometer\"><param name=\"x_sensor\" "
                      "value=\"%g\"/><param name=\"x_cg\" value=\"%g\"/></block>"
                      "<connect from=\"T.y\" to=\"eng.T\"/><connect from=\"d.y\" to=\"eng.delta\"/>"
                      "<connect from=\"dd.y\" to=\"eng.delta_ddot\"/>"
                      "<connect from=\"eng.Fx\" to=\"body.Fx\"/><connect from=\"eng.Fz\" "
                      "to=\"body.Fz\"/><connect from=\"eng.My\" to=\"body.My\"/>"
                      "<connect from=\"body.a_z\" to=\"acc_cop.a_z acc_cg.a_z\"/>"
                      "<connect from=\"body.q_dot\" to=\"acc_cop.q_dot acc_cg.q_dot\"/>"
                      "<connect from=\"zero.y\" to=\"acc_cop.w_ddot acc_cg.w_ddot\"/>"
                      "<log signal=\"acc_cop.y\"/><log signal=\"acc_cg.y\"/></diagram>",
                      T, d, m, I, x_cop, x_cg, x_cg, x_cg);
    CHECK(ok);
    for (int r = 0; ok && r < tb.rows; r++) {
        if (tb.t[r] > 0.1 + 1e-9 && tb.t[r] < 0.12) {
            CHECK_NEAR(at(&tb, r, 0), 0, 1e-9 * T * d / m);
            CHECK_NEAR(at(&tb, r, 1), T * sin(d) / m, 1e-9);
        }
    }
    tbl_free(&tb);
}

/* One evaluation of GimbaledEngine2Axis on constant inputs: F (3), M (3), load_y, load_z. */
static int engine2_once(const char *params, double T, double dy, double dz, double ddy, double ddz,
                        double out[8])
{
    table tb;
    int ok = run_xmlf(&tb,
                      "<diagram schema=\"1\" name=\"e2\"><simulation stop_time=\"1e-3\" "
                      "solver=\"rk4\" step=\"1e-3\"/>"
                      "<block name=\"c\" type=\"Constant\"><param name=\"value\" "
                      "value=\"[%.17g; %.17g; %.17g; %.17g; %.17g]\"/></block>"
                      "<block name=\"dm\" type=\"Demux\"><param name=\"outputs\" value=\"5\"/>"
                      "</block><block name=\"eng\" type=\"GimbaledEngine2Axis\">%s</block>"
                      "<connect from=\"c.y\" to=\"dm.u\"/><connect from=\"dm.y1\" to=\"eng.T\"/>"
                      "<connect from=\"dm.y2\" to=\"eng.delta_y\"/><connect from=\"dm.y3\" "
                      "to=\"eng.delta_z\"/><connect from=\"dm.y4\" to=\"eng.delta_y_ddot\"/>"
                      "<connect from=\"dm.y5\" to=\"eng.delta_z_ddot\"/>"
                      "<log signal=\"eng.F\"/><log signal=\"eng.M\"/><log signal=\"eng.load_y\"/>"
                      "<log signal=\"eng.load_z\"/></diagram>",
                      T, dy, dz, ddy, ddz, params);
    ok = ok && tb.rows >= 1 && tb.width == 8;
    for (int k = 0; k < 8; k++) {
        out[k] = ok ? at(&tb, 0, k) : NAN;
    }
    tbl_free(&tb);
    return ok;
}

/* delta_z = 0, hinge on the axis: GimbaledEngine's Fx, Fz, My in F(1), F(3), M(2), the rest 0. */
static void test_2axis_single_plane(void)
{
    const char *forms[] = {GEOM INERTIA, GEOM INERTIA "<param name=\"small_angle\" value=\"1\"/>",
                           GEOM INERTIA "<param name=\"force_model\" value=\"paper\"/>",
                           GEOM INERTIA "<param name=\"small_angle\" value=\"1\"/><param "
                                        "name=\"force_model\" value=\"paper\"/>"};
    const double d[] = {0.3, -0.2, 1e-3, 0.0}, dd[] = {2.0, -1.3, 0.0, 5.0};
    double worst = 0;
    for (size_t f = 0; f < sizeof forms / sizeof forms[0]; f++) {
        for (size_t k = 0; k < sizeof d / sizeof d[0]; k++) {
            double y1[4], y2[8];
            CHECK(engine_once(forms[f], 1e6, d[k], dd[k], y1));
            CHECK(engine2_once(forms[f], 1e6, d[k], 0, dd[k], 0, y2));
            CHECK_NEAR(y2[0], y1[0], 1e-12 * fabs(y1[0]));
            CHECK_NEAR(y2[2], y1[1], 1e-12 * fmax(fabs(y1[1]), 1e-300));
            CHECK_NEAR(y2[4], y1[2], 1e-12 * fmax(fabs(y1[2]), 1e-300));
            CHECK_NEAR(y2[7], y1[3], 1e-12 * fmax(fabs(y1[3]), 1e-300));
            CHECK(y2[1] == 0 && y2[3] == 0 && y2[5] == 0 && y2[6] == 0);
            worst = fmax(worst, fabs(y2[4] - y1[2]) / fmax(fabs(y1[2]), 1e-300));
            worst = fmax(worst, fabs(y2[2] - y1[1]) / fmax(fabs(y1[1]), 1e-300));
        }
    }
    printf("GimbaledEngine2Axis at delta_z = 0: worst relative difference to GimbaledEngine "
           "%.3g\n",
           worst);
}

/* Both angles, hinge off the axis: F = T d + F_d and M = r x T d + M_d by hand. */
#define OFFAXIS                                                                                    \
    GEOM INERTIA "<param name=\"y_gimbal\" value=\"0.4\"/><param name=\"z_gimbal\" "               \
                 "value=\"-0.3\"/>"

static void test_2axis_hand(void)
{
    const double T = 1e6, dy = 0.2, dz = -0.15, ddy = 1.5, ddz = -0.7, l = 20;
    const double r[3] = {-l, 0.4, -0.3}, mlh = 1000.0 * 1, Ih = 500 + 1000.0 * 1 * 1;
    double y[8], n = sqrt(1 + tan(dy) * tan(dy) + tan(dz) * tan(dz));
    double d[3] = {1 / n, -tan(dz) / n, tan(dy) / n}, F[3], M[3];
    for (int paper = 0; paper < 2; paper++) {
        /* The inertial part: the engine CG's reaction (momentum) or M_d / l_CG (paper) at the
         * hinge, plus the couple that completes M_d = (m l_h l + I_h) delta'' in each plane. */
        double Mdy = (mlh * l + Ih) * ddy, Mdz = (mlh * l + Ih) * ddz;
        double Fd[3] = {0, paper ? -Mdz / l : -mlh * ddz, paper ? Mdy / l : mlh * ddy};
        for (int k = 0; k < 3; k++) {
            F[k] = T * d[k] + Fd[k];
        }
        M[0] = r[1] * F[2] - r[2] * F[1];
        M[1] = r[2] * T * d[0] - r[0] * T * d[2] + Mdy;
        M[2] = r[0] * T * d[1] - r[1] * T * d[0] + Mdz;
        CHECK(
            engine2_once(paper ? OFFAXIS "<param name=\"force_model\" value=\"paper\"/>" : OFFAXIS,
                         T, dy, dz, ddy, ddz, y));
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(y[k], F[k], 1e-12 * T);
            CHECK_NEAR(y[3 + k], M[k], 1e-12 * T * l);
        }
        CHECK(y[6] == y[1] && y[7] == y[2]);
    }
    /* The small-angle form: F = T (1, -dz, dy) + F_d. */
    CHECK(engine2_once(OFFAXIS "<param name=\"small_angle\" value=\"1\"/>", T, dy, dz, 0, 0, y));
    CHECK_NEAR(y[0], T, 0);
    CHECK_NEAR(y[1], -T * dz, 1e-9);
    CHECK_NEAR(y[2], T * dy, 1e-9);
    CHECK_NEAR(y[3], 0.4 * T * dy + 0.3 * (-T * dz), 1e-6);
    CHECK_NEAR(y[4], -0.3 * T + l * T * dy, 1e-6);
    CHECK_NEAR(y[5], l * T * dz - 0.4 * T, 1e-6);
    /* Both gimbals at 90 degrees leave no thrust line: an error, not a number. A hinge offset
     * must be a scalar. */
    CHECK(!engine2_once(GEOM, T, 2 * atan(1.0), 2 * atan(1.0), 0, 0, y));
    CHECK(!engine2_once(GEOM "<param name=\"y_gimbal\" value=\"[1 2]\"/>", T, 0, 0, 0, 0, y));
}

/* Turning the whole configuration by +90 degrees about x, (x, y, z) -> (x, -z, y): the hinge
 * (y, z) -> (-z, y), the thrust line (delta_y, delta_z) -> (-delta_z, delta_y), likewise the
 * accelerations; the force and moment turn the same way. */
static void test_2axis_rotated(void)
{
    const double T = 8e5, dy = 0.12, dz = 0.05, ddy = -3.0, ddz = 1.1;
    double y[8], yr[8], worst = 0;
    for (int paper = 0; paper < 2; paper++) {
        char p1[512], p2[512];
        const char *fm = paper ? "<param name=\"force_model\" value=\"paper\"/>" : "";
        snprintf(p1, sizeof p1,
                 GEOM INERTIA "%s<param name=\"y_gimbal\" value=\"0.4\"/>"
                              "<param name=\"z_gimbal\" value=\"-0.3\"/>",
                 fm);
        snprintf(p2, sizeof p2,
                 GEOM INERTIA "%s<param name=\"y_gimbal\" value=\"0.3\"/>"
                              "<param name=\"z_gimbal\" value=\"0.4\"/>",
                 fm);
        CHECK(engine2_once(p1, T, dy, dz, ddy, ddz, y));
        CHECK(engine2_once(p2, T, -dz, dy, -ddz, ddy, yr));
        for (int v = 0; v < 2; v++) {
            const double *a = y + 3 * v, *b = yr + 3 * v;
            double s = v == 0 ? T : T * 20;
            CHECK_NEAR(b[0], a[0], 1e-12 * s);
            CHECK_NEAR(b[1], -a[2], 1e-12 * s);
            CHECK_NEAR(b[2], a[1], 1e-12 * s);
            worst = fmax(worst, fmax(fabs(b[1] + a[2]), fabs(b[2] - a[1])) / s);
        }
    }
    printf("GimbaledEngine2Axis turned 90 degrees about x: worst difference %.3g of T (l_CG T)\n",
           worst);
}

/* Engines around the axis: rho = 1.5 m, T = 1e6 N each, l_CG = 20 m. */
static void test_roll(void)
{
    const double T = 1e6, rho = 1.5, l = 20, dr = 0.02, dp = 0.01, dyaw = -0.015, dd = 3.0;
    table tb;
    /* Two engines at y = +-rho, delta_y = +-delta from one roll command (Gain [1; -1]); the
     * roll acceleration command drives delta_y'' the same way. */
    CHECK(run_xmlf(&tb,
                   "<diagram schema=\"1\" name=\"roll2\"><simulation stop_time=\"1e-3\" "
                   "solver=\"rk4\" step=\"1e-3\"/>"
                   "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"%g\"/>"
                   "</block><block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/>"
                   "</block><block name=\"cmd\" type=\"Constant\"><param name=\"value\" "
                   "value=\"%.17g\"/></block><block name=\"acc\" type=\"Constant\"><param "
                   "name=\"value\" value=\"%.17g\"/></block>"
                   "<block name=\"mix\" type=\"Gain\"><param name=\"K\" value=\"[1; -1]\"/><param "
                   "name=\"multiplication\" value=\"matrix\"/></block>"
                   "<block name=\"mixa\" type=\"Gain\"><param name=\"K\" value=\"[1; -1]\"/><param "
                   "name=\"multiplication\" value=\"matrix\"/></block>"
                   "<block name=\"d\" type=\"Demux\"/><block name=\"da\" type=\"Demux\"/>"
                   "<block name=\"e1\" type=\"GimbaledEngine2Axis\">" GEOM INERTIA
                   "<param name=\"y_gimbal\" value=\"%g\"/></block>"
                   "<block name=\"e2\" type=\"GimbaledEngine2Axis\">" GEOM INERTIA
                   "<param name=\"y_gimbal\" value=\"-%g\"/></block>"
                   "<block name=\"F\" type=\"Sum\"/><block name=\"M\" type=\"Sum\"/>"
                   "<connect from=\"T.y\" to=\"e1.T e2.T\"/><connect from=\"cmd.y\" to=\"mix.u\"/>"
                   "<connect from=\"acc.y\" to=\"mixa.u\"/><connect from=\"mix.y\" to=\"d.u\"/>"
                   "<connect from=\"mixa.y\" to=\"da.u\"/>"
                   "<connect from=\"d.y1\" to=\"e1.delta_y\"/><connect from=\"d.y2\" "
                   "to=\"e2.delta_y\"/><connect from=\"da.y1\" to=\"e1.delta_y_ddot\"/>"
                   "<connect from=\"da.y2\" to=\"e2.delta_y_ddot\"/><connect from=\"z.y\" "
                   "to=\"e1.delta_z e2.delta_z e1.delta_z_ddot e2.delta_z_ddot\"/>"
                   "<connect from=\"e1.F\" to=\"F.u1\"/><connect from=\"e2.F\" to=\"F.u2\"/>"
                   "<connect from=\"e1.M\" to=\"M.u1\"/><connect from=\"e2.M\" to=\"M.u2\"/>"
                   "<log signal=\"F.y\"/><log signal=\"M.y\"/></diagram>",
                   T, dr, dd, rho, rho));
    if (tb.rows >= 1 && tb.width == 6) {
        /* By hand: each engine's F_z = +-(T sin d + m l_h d'') at y = +-rho, so the roll moment
         * is 2 rho (T sin d + m l_h d''); the pitch moments and lateral forces cancel. */
        double Mx = 2 * rho * (T * sin(dr) + 1000.0 * 1 * dd);
        printf("two engines: roll moment %.6f N m (hand %.6f)\n", at(&tb, 0, 3), Mx);
        CHECK_NEAR(at(&tb, 0, 3), Mx, 1e-12 * Mx);
        CHECK_NEAR(at(&tb, 0, 0), 2 * T * cos(dr), 1e-12 * T);
        CHECK_NEAR(at(&tb, 0, 2), 0, 1e-12 * T);
        CHECK_NEAR(at(&tb, 0, 4), 0, 1e-12 * T * l);
        CHECK(at(&tb, 0, 1) == 0 && at(&tb, 0, 5) == 0);
    } else {
        CHECK(0);
    }
    tbl_free(&tb);

    /* Four engines in a cross, (rho, 0), (0, rho), (-rho, 0), (0, -rho), mixed from
     * [d_roll; d_pitch; d_yaw] by the matrix of docs/physics/engine.md. */
    for (int small = 1; small >= 0; small--) {
        CHECK(run_xmlf(
            &tb,
            "<diagram schema=\"1\" name=\"roll4\"><simulation stop_time=\"1e-3\" "
            "solver=\"rk4\" step=\"1e-3\"/>"
            "<block name=\"T\" type=\"Constant\"><param name=\"value\" value=\"%g\"/></block>"
            "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"cmd\" type=\"Constant\"><param name=\"value\" "
            "value=\"[%.17g; %.17g; %.17g]\"/></block>"
            "<block name=\"mix\" type=\"Gain\"><param name=\"K\" value=\"[1 1 0; 0 1 0; -1 1 0; "
            "0 1 0; 0 0 1; 1 0 1; 0 0 1; -1 0 1]\"/></block>"
            "<block name=\"d\" type=\"Demux\"><param name=\"outputs\" value=\"8\"/></block>"
            "<block name=\"e1\" type=\"GimbaledEngine2Axis\">" GEOM "<param name=\"small_angle\" "
            "value=\"%d\"/><param name=\"y_gimbal\" value=\"%g\"/></block>"
            "<block name=\"e2\" type=\"GimbaledEngine2Axis\">" GEOM "<param name=\"small_angle\" "
            "value=\"%d\"/><param name=\"z_gimbal\" value=\"%g\"/></block>"
            "<block name=\"e3\" type=\"GimbaledEngine2Axis\">" GEOM "<param name=\"small_angle\" "
            "value=\"%d\"/><param name=\"y_gimbal\" value=\"-%g\"/></block>"
            "<block name=\"e4\" type=\"GimbaledEngine2Axis\">" GEOM "<param name=\"small_angle\" "
            "value=\"%d\"/><param name=\"z_gimbal\" value=\"-%g\"/></block>"
            "<block name=\"F\" type=\"Sum\"><param name=\"signs\" value=\"++++\"/></block>"
            "<block name=\"M\" type=\"Sum\"><param name=\"signs\" value=\"++++\"/></block>"
            "<connect from=\"T.y\" to=\"e1.T e2.T e3.T e4.T\"/>"
            "<connect from=\"cmd.y\" to=\"mix.u\"/><connect from=\"mix.y\" to=\"d.u\"/>"
            "<connect from=\"d.y1\" to=\"e1.delta_y\"/><connect from=\"d.y2\" to=\"e2.delta_y\"/>"
            "<connect from=\"d.y3\" to=\"e3.delta_y\"/><connect from=\"d.y4\" to=\"e4.delta_y\"/>"
            "<connect from=\"d.y5\" to=\"e1.delta_z\"/><connect from=\"d.y6\" to=\"e2.delta_z\"/>"
            "<connect from=\"d.y7\" to=\"e3.delta_z\"/><connect from=\"d.y8\" to=\"e4.delta_z\"/>"
            "<connect from=\"z.y\" to=\"e1.delta_y_ddot e2.delta_y_ddot e3.delta_y_ddot "
            "e4.delta_y_ddot e1.delta_z_ddot e2.delta_z_ddot e3.delta_z_ddot e4.delta_z_ddot\"/>"
            "<connect from=\"e1.F\" to=\"F.u1\"/><connect from=\"e2.F\" to=\"F.u2\"/>"
            "<connect from=\"e3.F\" to=\"F.u3\"/><connect from=\"e4.F\" to=\"F.u4\"/>"
            "<connect from=\"e1.M\" to=\"M.u1\"/><connect from=\"e2.M\" to=\"M.u2\"/>"
            "<connect from=\"e3.M\" to=\"M.u3\"/><connect from=\"e4.M\" to=\"M.u4\"/>"
            "<log signal=\"F.y\"/><log signal=\"M.y\"/></diagram>",
            T, dr, dp, dyaw, small, rho, small, rho, small, rho, small, rho));
        if (tb.rows >= 1 && tb.width == 6) {
            double Fh[3] = {0, 0, 0}, Mh[3] = {0, 0, 0};
            if (small) {
                /* Linear: M = (4 rho T d_roll, 4 l T d_pitch, 4 l T d_yaw). */
                Fh[0] = 4 * T, Fh[1] = -4 * T * dyaw, Fh[2] = 4 * T * dp;
                Mh[0] = 4 * rho * T * dr, Mh[1] = 4 * l * T * dp, Mh[2] = 4 * l * T * dyaw;
            } else {
                /* Exact: sum r_i x T d_i with d_i = (1, -tan dz_i, tan dy_i) / norm. */
                const double pos[4][2] = {{rho, 0}, {0, rho}, {-rho, 0}, {0, -rho}};
                const double ang[4][2] = {
                    {dp + dr, dyaw}, {dp, dyaw + dr}, {dp - dr, dyaw}, {dp, dyaw - dr}};
                for (int e = 0; e < 4; e++) {
                    double ty = tan(ang[e][0]), tz = tan(ang[e][1]),
                           n = sqrt(1 + ty * ty + tz * tz);
                    double f[3] = {T / n, -T * tz / n, T * ty / n},
                           rr[3] = {-l, pos[e][0], pos[e][1]};
                    for (int k = 0; k < 3; k++) {
                        Fh[k] += f[k];
                    }
                    Mh[0] += rr[1] * f[2] - rr[2] * f[1];
                    Mh[1] += rr[2] * f[0] - rr[0] * f[2];
                    Mh[2] += rr[0] * f[1] - rr[1] * f[0];
                }
            }
            printf("four engines (%s): M = [%.6f %.6f %.6f] N m (hand [%.6f %.6f %.6f])\n",
                   small ? "small angle" : "exact", at(&tb, 0, 3), at(&tb, 0, 4), at(&tb, 0, 5),
                   Mh[0], Mh[1], Mh[2]);
            for (int k = 0; k < 3; k++) {
                CHECK_NEAR(at(&tb, 0, k), Fh[k], 1e-12 * T);
                CHECK_NEAR(at(&tb, 0, 3 + k), Mh[k], 1e-12 * T * l);
            }
            /* Roll really comes from the off-axis engines: about 4 rho T d_roll. */
            CHECK(fabs(at(&tb, 0, 3) - 4 * rho * T * dr) < 0.01 * 4 * rho * T * dr);
        } else {
            CHECK(0);
        }
        tbl_free(&tb);
    }
}

int main(void)
{
    test_static();
    test_dynamic();
    test_tail_wags_dog();
    test_centre_of_percussion();
    test_2axis_single_plane();
    test_2axis_hand();
    test_2axis_rotated();
    test_roll();
    return lb_test_report("aero_engine");
}
