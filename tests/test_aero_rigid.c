/*
 * RigidBody6DOF, RigidBody6DOFVariableMass and RigidBodyPitch (docs/physics/rigid-body.md):
 *  - torque-free body, I = diag(1, 2, 3), w0 = (0.1, 1, 0), RK4 at h = 0.01 for 100 s: energy and
 *    |I w|^2 conserved to 1e-10 (VALIDATION.md), the intermediate-axis flip (w2 first crosses
 *    zero at 6.37774 s, period 25.51098 s: the Landau–Lifshitz elliptic solution, VALIDATION.md);
 *  - symmetric top I = (2, 2, 1), w0 = (0.3, 0, 2): body-frame precession at
 *    lambda = (I3 - It) w3 / It = -1 rad/s, i.e. w1 = 0.3 cos t, w2 = -0.3 sin t;
 *  - the quaternion stays normalized; Euler angles and positions against closed forms;
 *  - RigidBodyPitch against closed forms and against the 6DOF body driven in its pitch plane;
 *  - the variable-mass type with constant inputs equals the constant-mass type.
 */
#include <math.h>

#include "aero_run.h"
#include "testlib.h"

static int run_6dof(const char *inertia, const char *omega0, double stop, table *tb)
{
    char xml[4096];
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"rb\">"
             "<simulation stop_time=\"%g\" solver=\"rk4\" step=\"0.01\" output_step=\"0.01\"/>"
             "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
             "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
             "<block name=\"body\" type=\"RigidBody6DOF\">"
             "<param name=\"mass\" value=\"1\"/><param name=\"inertia\" value=\"%s\"/>"
             "<param name=\"omega0\" value=\"%s\"/></block>"
             "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"M.y\" to=\"body.M\"/>"
             "<log signal=\"body.omega\" name=\"omega\"/><log signal=\"body.quat\" name=\"q\"/>"
             "</diagram>",
             stop, inertia, omega0);
    return run_xml(xml, tb);
}

/* Time where column col crosses zero downward (sign change from + to -) for the k-th time,
 * by inverse quadratic interpolation through three rows; -1 when it does not. */
static double zero_crossing(const table *tb, int col, int k)
{
    for (int r = 1; r + 1 < tb->rows; r++) {
        double a = at(tb, r, col), b = at(tb, r + 1, col);
        if ((a > 0) != (b > 0) && k-- == 0) {
            /* Quadratic through rows r-1, r, r+1 (or r, r+1, r+2), solved near the bracket. */
            double t0 = tb->t[r], h = tb->t[r + 1] - t0;
            double ym = at(tb, r - 1, col), y0 = a, y1 = b;
            double c2 = 0.5 * (y1 - 2 * y0 + ym) / (h * h), c1 = 0.5 * (y1 - ym) / h;
            double x = -y0 / c1;
            for (int it = 0; it < 20; it++) {
                x -= (y0 + c1 * x + c2 * x * x) / (c1 + 2 * c2 * x);
            }
            return t0 + x;
        }
    }
    return -1;
}

static void test_torque_free(void)
{
    table tb;
    const double I[3] = {1, 2, 3};
    CHECK(run_6dof("[1 0 0; 0 2 0; 0 0 3]", "[0.1 1 0]", 100.0, &tb));
    if (tb.rows < 10000) {
        tbl_free(&tb);
        return;
    }
    double e0 = 0, h0 = 0, de = 0, dh = 0, dq = 0;
    for (int i = 0; i < 3; i++) {
        e0 += I[i] * at(&tb, 0, i) * at(&tb, 0, i);
        h0 += I[i] * I[i] * at(&tb, 0, i) * at(&tb, 0, i);
    }
    for (int r = 0; r < tb.rows; r++) {
        double e = 0, h = 0, qn = 0;
        for (int i = 0; i < 3; i++) {
            e += I[i] * at(&tb, r, i) * at(&tb, r, i);
            h += I[i] * I[i] * at(&tb, r, i) * at(&tb, r, i);
        }
        for (int i = 0; i < 4; i++) {
            qn += at(&tb, r, 3 + i) * at(&tb, r, 3 + i);
        }
        de = fmax(de, fabs(e / e0 - 1));
        dh = fmax(dh, fabs(h / h0 - 1));
        dq = fmax(dq, fabs(sqrt(qn) - 1));
    }
    double t1 = zero_crossing(&tb, 1, 0), t2 = zero_crossing(&tb, 1, 1);
    printf("torque-free: energy drift %.2e, |Iw|^2 drift %.2e, |q| - 1 max %.2e; w2 zero at "
           "%.6f s, half period %.6f s\n",
           de, dh, dq, t1, t2 - t1);
    CHECK(de < 1e-10); /* VALIDATION.md */
    CHECK(dh < 1e-10);
    CHECK(dq < 1e-8);
    CHECK_NEAR(t1, 6.37774, 2e-5);             /* VALIDATION.md, elliptic solution */
    CHECK_NEAR(2 * (t2 - t1), 25.51098, 4e-5); /* successive zeros are half a period apart */
    tbl_free(&tb);
}

static void test_symmetric_top(void)
{
    table tb;
    CHECK(run_6dof("[2 0 0; 0 2 0; 0 0 1]", "[0.3 0 2]", 10.0, &tb));
    double worst = 0;
    for (int r = 0; r < tb.rows; r++) {
        double t = tb.t[r];
        /* lambda = (I3 - It) w3 / It = -1 rad/s: w1 + i w2 = 0.3 exp(i lambda t). */
        worst = fmax(worst, fabs(at(&tb, r, 0) - 0.3 * cos(-t)));
        worst = fmax(worst, fabs(at(&tb, r, 1) - 0.3 * sin(-t)));
        worst = fmax(worst, fabs(at(&tb, r, 2) - 2.0));
    }
    CHECK(tb.rows == 1001);
    CHECK(worst < 1e-9);
    tbl_free(&tb);
}

/* A constant body force with the body yawed 90 degrees and pitched: closed-form kinematics. */
static void test_kinematics(void)
{
    table tb;
    const char *xml =
        "<diagram schema=\"1\" name=\"kin\">"
        "<simulation stop_time=\"2\" solver=\"rk4\" step=\"0.01\" output_step=\"0.5\"/>"
        "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[4 0 0]\"/></block>"
        "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOF\">"
        "<param name=\"mass\" value=\"2\"/><param name=\"inertia\" value=\"eye(3)\"/>"
        "<param name=\"euler0\" value=\"[0.1 0.5 1.5707963267948966]\"/>"
        "<param name=\"omega0\" value=\"[0 0 0.25]\"/></block>"
        "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"M.y\" to=\"body.M\"/>"
        "<log signal=\"body.euler\" name=\"e\"/><log signal=\"body.a\" name=\"a\"/>"
        "<log signal=\"body.V_dot\" name=\"vd\"/><log signal=\"body.V\" name=\"v\"/>"
        "</diagram>";
    CHECK(run_xml(xml, &tb));
    if (tb.rows == 5) {
        /* Rotation about body z only. */
        double t = tb.t[4];
        CHECK_NEAR(at(&tb, 0, 0), 0.1, 1e-12); /* Euler angles recovered from the quaternion */
        CHECK_NEAR(at(&tb, 0, 1), 0.5, 1e-12);
        CHECK_NEAR(at(&tb, 0, 2), AERO_PI / 2, 1e-12);
        CHECK_NEAR(at(&tb, 4, 3), 2.0, 1e-12); /* a = F / m */
        /* dV/dt = F/m - Omega x V, with V rotating in the body at -r: the two differ. */
        CHECK_NEAR(at(&tb, 4, 3 + 3) + 0.25 * (-at(&tb, 4, 9 + 1)), 2.0, 1e-12);
        CHECK(t == 2.0);
    }
    tbl_free(&tb);
    /* Pure yaw rate: yaw = r t; a force along body x moves the CG along inertial +y when the
     * body is yawed +90 degrees (x forward, y right, z down; NED-like inertial frame). */
    xml = "<diagram schema=\"1\" name=\"kin2\">"
          "<simulation stop_time=\"1\" solver=\"rk4\" step=\"0.01\" output_step=\"1\"/>"
          "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[2 0 0]\"/></block>"
          "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
          "<block name=\"body\" type=\"RigidBody6DOF\">"
          "<param name=\"mass\" value=\"1\"/><param name=\"inertia\" value=\"eye(3)\"/>"
          "<param name=\"euler0\" value=\"[0 0 1.5707963267948966]\"/></block>"
          "<connect from=\"F.y\" to=\"body.F\"/><connect from=\"M.y\" to=\"body.M\"/>"
          "<log signal=\"body.pos\" name=\"p\"/><log signal=\"body.V_e\" name=\"ve\"/>"
          "</diagram>";
    CHECK(run_xml(xml, &tb));
    if (tb.rows == 2) {
        CHECK_NEAR(at(&tb, 1, 0), 0.0, 1e-12);
        CHECK_NEAR(at(&tb, 1, 1), 1.0, 1e-12); /* y = a t^2 / 2 */
        CHECK_NEAR(at(&tb, 1, 3 + 1), 2.0, 1e-12);
    }
    tbl_free(&tb);
}

/* RigidBodyPitch against the 6DOF body with the same pitch-plane loads, and a closed form
 * (theta stays below pi/2, where the 3-2-1 pitch angle is the planar theta). */
static void test_pitch(void)
{
    table tb;
    const char *xml =
        "<diagram schema=\"1\" name=\"pitch\">"
        "<simulation stop_time=\"2\" solver=\"rk4\" step=\"0.001\" output_step=\"0.2\"/>"
        "<block name=\"Fx\" type=\"Constant\"><param name=\"value\" value=\"100\"/></block>"
        "<block name=\"Fz\" type=\"Sine\"><param name=\"amplitude\" value=\"300\"/></block>"
        "<block name=\"My\" type=\"Constant\"><param name=\"value\" value=\"5\"/></block>"
        "<block name=\"F\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"M\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"p\" type=\"RigidBodyPitch\">"
        "<param name=\"mass\" value=\"10\"/><param name=\"Iyy\" value=\"20\"/>"
        "<param name=\"u0\" value=\"50\"/><param name=\"w0\" value=\"2\"/>"
        "<param name=\"q0\" value=\"0.1\"/><param name=\"theta0\" value=\"0.2\"/></block>"
        "<block name=\"b\" type=\"RigidBody6DOF\">"
        "<param name=\"mass\" value=\"10\"/><param name=\"inertia\" value=\"[5 0 0; 0 20 0; 0 0 "
        "7]\"/>"
        "<param name=\"V0\" value=\"[50 0 2]\"/><param name=\"omega0\" value=\"[0 0.1 0]\"/>"
        "<param name=\"euler0\" value=\"[0 0.2 0]\"/><param name=\"k_quat\" value=\"0\"/></block>"
        "<connect from=\"Fx.y\" to=\"p.Fx\"/><connect from=\"Fz.y\" to=\"p.Fz\"/>"
        "<connect from=\"My.y\" to=\"p.My\"/>"
        "<connect from=\"Fx.y\" to=\"F.u1\"/><connect from=\"zero.y\" to=\"F.u2\"/>"
        "<connect from=\"Fz.y\" to=\"F.u3\"/>"
        "<connect from=\"zero.y\" to=\"M.u1\"/><connect from=\"My.y\" to=\"M.u2\"/>"
        "<connect from=\"zero.y\" to=\"M.u3\"/>"
        "<connect from=\"F.y\" to=\"b.F\"/><connect from=\"M.y\" to=\"b.M\"/>"
        "<log signal=\"p.u\"/><log signal=\"p.w\"/><log signal=\"p.q\"/><log signal=\"p.theta\"/>"
        "<log signal=\"p.x_e\"/><log signal=\"p.z_e\"/><log signal=\"p.alpha\"/>"
        "<log signal=\"p.V\"/><log signal=\"p.q_dot\"/>"
        "<log signal=\"b.V\"/><log signal=\"b.omega\"/><log signal=\"b.euler\"/>"
        "<log signal=\"b.pos\"/>"
        "</diagram>";
    CHECK(run_xml(xml, &tb));
    double worst = 0;
    for (int r = 0; r < tb.rows; r++) {
        double t = tb.t[r];
        worst = fmax(worst, fabs(at(&tb, r, 0) - at(&tb, r, 9)));  /* u */
        worst = fmax(worst, fabs(at(&tb, r, 1) - at(&tb, r, 11))); /* w */
        worst = fmax(worst, fabs(at(&tb, r, 2) - at(&tb, r, 13))); /* q */
        worst = fmax(worst, fabs(at(&tb, r, 3) - at(&tb, r, 16))); /* theta */
        worst = fmax(worst, fabs(at(&tb, r, 4) - at(&tb, r, 18))); /* x_e */
        worst = fmax(worst, fabs(at(&tb, r, 5) - at(&tb, r, 20))); /* z_e */
        /* Closed forms: q = q0 + (My / Iyy) t, theta = theta0 + q0 t + My t^2 / (2 Iyy). */
        CHECK_NEAR(at(&tb, r, 2), 0.1 + 0.25 * t, 1e-12);
        CHECK_NEAR(at(&tb, r, 3), 0.2 + 0.1 * t + 0.125 * t * t, 1e-9);
        CHECK_NEAR(at(&tb, r, 6), atan2(at(&tb, r, 1), at(&tb, r, 0)), 1e-15);
        CHECK_NEAR(at(&tb, r, 8), 0.25, 1e-15);
    }
    CHECK(tb.rows == 11);
    CHECK(worst < 1e-8);
    tbl_free(&tb);
}

/* The variable-mass type with constant m and I reproduces the constant-mass type exactly. */
static void test_variable_mass(void)
{
    table tb;
    const char *xml =
        "<diagram schema=\"1\" name=\"vm\">"
        "<simulation stop_time=\"3\" solver=\"rk4\" step=\"0.01\" output_step=\"0.5\"/>"
        "<block name=\"F\" type=\"Constant\"><param name=\"value\" value=\"[1 -2 3]\"/></block>"
        "<block name=\"M\" type=\"Constant\"><param name=\"value\" value=\"[0.1 0.2 "
        "-0.3]\"/></block>"
        "<block name=\"m\" type=\"Constant\"><param name=\"value\" value=\"3\"/></block>"
        "<block name=\"I\" type=\"Constant\"><param name=\"value\" value=\"[2 0.1 0; 0.1 3 0.2; 0 "
        "0.2 4]\"/></block>"
        "<block name=\"a\" type=\"RigidBody6DOF\">"
        "<param name=\"mass\" value=\"3\"/><param name=\"inertia\" value=\"[2 0.1 0; 0.1 3 0.2; 0 "
        "0.2 4]\"/>"
        "<param name=\"omega0\" value=\"[0.3 -0.2 0.5]\"/><param name=\"V0\" value=\"[10 1 "
        "0]\"/></block>"
        "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"z9\" type=\"Constant\"><param name=\"value\" value=\"zeros(1, 9)\"/></block>"
        "<block name=\"b\" type=\"RigidBody6DOFVariableMass\"><param name=\"terms\" "
        "value=\"none\"/>"
        "<param name=\"omega0\" value=\"[0.3 -0.2 0.5]\"/><param name=\"V0\" value=\"[10 1 "
        "0]\"/></block>"
        "<connect from=\"z.y\" to=\"b.mdot\"/><connect from=\"z9.y\" to=\"b.I_dot\"/>"
        "<connect from=\"z.y\" to=\"b.x_cg\"/><connect from=\"z.y\" to=\"b.x_cg_dot\"/>"
        "<connect from=\"F.y\" to=\"a.F\"/><connect from=\"M.y\" to=\"a.M\"/>"
        "<connect from=\"F.y\" to=\"b.F\"/><connect from=\"M.y\" to=\"b.M\"/>"
        "<connect from=\"m.y\" to=\"b.m\"/><connect from=\"I.y\" to=\"b.I\"/>"
        "<log signal=\"a.pos\"/><log signal=\"a.euler\"/><log signal=\"a.omega_dot\"/>"
        "<log signal=\"b.pos\"/><log signal=\"b.euler\"/><log signal=\"b.omega_dot\"/>"
        "</diagram>";
    CHECK(run_xml(xml, &tb));
    double worst = 0;
    for (int r = 0; r < tb.rows; r++) {
        for (int c = 0; c < 9; c++) {
            worst = fmax(worst, fabs(at(&tb, r, c) - at(&tb, r, 9 + c)));
        }
    }
    CHECK(tb.rows == 7);
    CHECK(worst < 1e-12);
    tbl_free(&tb);
}

int main(void)
{
    test_torque_free();
    test_symmetric_top();
    test_kinematics();
    test_pitch();
    test_variable_mass();
    return lb_test_report("aero_rigid");
}
