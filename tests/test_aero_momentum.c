/*
 * Momentum of the free vehicle with sloshing tanks (issue 16 item 6; docs/physics/slosh.md,
 * "Rotating frame", and docs/physics/two-plane.md, "What is conserved").
 *
 * A RigidBody6DOF (everything but the slosh masses, a full inertia tensor) carries two
 * Slosh2Axis tanks behind its CG, an exact spherical pendulum (undamped) and a two-axis spring
 * (damped), with frame="body"; each tank reads the specific force at its tank bottom from an
 * ideal Accelerometer3 there. No external load, no gravity. Started tumbling (rates about all
 * three axes) with both tanks swinging in both lateral directions, it runs 100 s. From the
 * logged states the test forms, in the inertial frame,
 *   P = M0 v_O + sum m1 v_bob,    H = R I0 Omega + sum over the body and the bobs of
 *                                     m (r - r_c) x v,   r_c the system's mass centre,
 * and requires both constant to 1e-10 of their size (the test's reference is the exact
 * conservation law of an isolated system: no closed form is needed). The same vehicle with
 * frame="translating" (version 1's slosh, whose rod tension and kinematics leave out the
 * rotating-frame terms) must lose momentum by far more, so the check can fail. Linear momentum
 * and angular momentum about the mass centre are the two invariants of an isolated system;
 * the kinetic energy is not one here (the spring's dashpot dissipates, its stiffness follows the
 * varying settling acceleration).
 */
#include <math.h>

#include "aero_sim.h"
#include "testlib.h"

static const double M0 = 40000.0, X_CG = 22.0;

/* Body and two tanks; 'frame' is the Slosh2Axis frame, 'wd' the signal for its omega_dot port
 * (body.omega_dot; wmux.y, the [omega_dot; omega] that frame="body" takes; or wmux0.y, the same
 * with the rates replaced by zeros), 'a1', 'a2' the signals for the tanks' axial specific force
 * (ax1.y, ax2.y from the accelerometers, or z.y). */
static int run_free_vehicle(const char *frame, const char *wd, const char *a1, const char *a2,
                            double stop, double step, table *tb)
{
    return run_xmlf(
        tb,
        "<diagram schema=\"1\" name=\"free\"><simulation stop_time=\"%g\" solver=\"rk4\" "
        "step=\"%g\" output_step=\"0.1\" loop_rtol=\"1e-14\" loop_atol=\"1e-14\"/>"
        "<block name=\"h\" type=\"Constant\"><param name=\"value\" value=\"2\"/></block>"
        "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"%g\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOF\"><param name=\"mass\" value=\"%g\"/>"
        "<param name=\"inertia\" value=\"[1.5e5 2e3 -1e3; 2e3 5e6 3e3; -1e3 3e3 5.4e6]\"/>"
        "<param name=\"V0\" value=\"[40 2 -3]\"/><param name=\"omega0\" value=\"[0.12 0.35 "
        "-0.28]\"/><param name=\"euler0\" value=\"[0.1 0.2 0.3]\"/>"
        "<param name=\"pos0\" value=\"[5 -3 2]\"/></block>"
        "<block name=\"s1\" type=\"Slosh2Axis\"><param name=\"R\" value=\"1.5\"/>"
        "<param name=\"x_tank\" value=\"30\"/><param name=\"x_cg\" value=\"%g\"/>"
        "<param name=\"damping\" value=\"0\"/><param name=\"state0\" value=\"[0.25 -0.15]\"/>"
        "<param name=\"rate0\" value=\"[0.3 0.4]\"/><param name=\"frame\" value=\"%s\"/>"
        "</block>"
        "<block name=\"s2\" type=\"Slosh2Axis\"><param name=\"model\" value=\"spring\"/>"
        "<param name=\"R\" value=\"1.2\"/><param name=\"x_tank\" value=\"36\"/>"
        "<param name=\"x_cg\" value=\"%g\"/><param name=\"damping\" value=\"0.05\"/>"
        "<param name=\"state0\" value=\"[-0.1 0.15]\"/><param name=\"rate0\" "
        "value=\"[0.2 -0.1]\"/><param name=\"frame\" value=\"%s\"/></block>"
        "<block name=\"acc1\" type=\"Accelerometer3\"><param name=\"x_sensor\" value=\"30\"/>"
        "</block><block name=\"acc2\" type=\"Accelerometer3\"><param name=\"x_sensor\" "
        "value=\"36\"/></block>"
        "<block name=\"ax1\" type=\"Gain\"><param name=\"K\" value=\"[1 0 0]\"/><param "
        "name=\"multiplication\" value=\"matrix\"/></block>"
        "<block name=\"lat1\" type=\"Gain\"><param name=\"K\" value=\"[0 1 0; 0 0 1]\"/></block>"
        "<block name=\"ax2\" type=\"Gain\"><param name=\"K\" value=\"[1 0 0]\"/><param "
        "name=\"multiplication\" value=\"matrix\"/></block>"
        "<block name=\"lat2\" type=\"Gain\"><param name=\"K\" value=\"[0 1 0; 0 0 1]\"/></block>"
        "<block name=\"wmux\" type=\"Mux\"/><block name=\"wmux0\" type=\"Mux\"/>"
        "<block name=\"z3\" type=\"Constant\"><param name=\"value\" value=\"[0; 0; 0]\"/>"
        "</block><connect from=\"z3.y\" to=\"wmux0.u2\"/>"
        "<block name=\"Fsum\" type=\"Sum\"/><block name=\"Msum\" type=\"Sum\"/>"
        "<connect from=\"h.y\" to=\"s1.h s2.h\"/>"
        "<connect from=\"z.y\" to=\"acc1.pitch_w_ddot acc1.yaw_w_ddot acc2.pitch_w_ddot "
        "acc2.yaw_w_ddot\"/><connect from=\"xcg.y\" to=\"acc1.x_cg acc2.x_cg\"/>"
        "<connect from=\"body.a\" to=\"acc1.a acc2.a\"/>"
        "<connect from=\"body.omega\" to=\"acc1.omega acc2.omega wmux.u2\"/>"
        "<connect from=\"body.omega_dot\" to=\"acc1.omega_dot acc2.omega_dot wmux.u1 wmux0.u1\"/>"
        "<connect from=\"acc1.y\" to=\"ax1.u lat1.u\"/><connect from=\"acc2.y\" to=\"ax2.u "
        "lat2.u\"/>"
        "<connect from=\"%s\" to=\"s1.a\"/><connect from=\"lat1.y\" to=\"s1.a_lat\"/>"
        "<connect from=\"%s\" to=\"s2.a\"/><connect from=\"lat2.y\" to=\"s2.a_lat\"/>"
        "<connect from=\"%s\" to=\"s1.omega_dot s2.omega_dot\"/>"
        "<connect from=\"s1.F\" to=\"Fsum.u1\"/><connect from=\"s2.F\" to=\"Fsum.u2\"/>"
        "<connect from=\"s1.M\" to=\"Msum.u1\"/><connect from=\"s2.M\" to=\"Msum.u2\"/>"
        "<connect from=\"Fsum.y\" to=\"body.F\"/><connect from=\"Msum.y\" to=\"body.M\"/>"
        "<log signal=\"body.V\"/><log signal=\"body.omega\"/><log signal=\"body.quat\"/>"
        "<log signal=\"body.pos\"/><log signal=\"s1.state\"/><log signal=\"s1.info\"/>"
        "<log signal=\"s2.state\"/><log signal=\"s2.info\"/></diagram>",
        stop, step, X_CG, M0, X_CG, frame, X_CG, frame, a1, a2, wd);
}

/* Columns of run_free_vehicle. */
enum { C_V = 0, C_W = 3, C_Q = 6, C_POS = 10, C_S1 = 13, C_I1 = 17, C_S2 = 23, C_I2 = 27 };
enum { N_COLS = 33 };

static const double I0[9] = {1.5e5, 2e3, -1e3, 2e3, 5e6, 3e3, -1e3, 3e3, 5.4e6};

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* v_e = R(q) v_b, q scalar first (normalized here). */
static void rotate(const double *q, const double *v, double *out)
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double a = q[0] / n, b = q[1] / n, c = q[2] / n, d = q[3] / n;
    double R[9] = {a * a + b * b - c * c - d * d, 2 * (b * c - a * d),
                   2 * (b * d + a * c),           2 * (b * c + a * d),
                   a * a - b * b + c * c - d * d, 2 * (c * d - a * b),
                   2 * (b * d - a * c),           2 * (c * d + a * b),
                   a * a - b * b - c * c + d * d};
    for (int i = 0; i < 3; i++) {
        out[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
    }
}

/* A bob's position from the body CG and its velocity relative to the body, body axes, from the
 * logged state and info. Pendulum: rod e = (-sqrt(1 - |s|^2), s) from the hinge; spring: the
 * slosh-mass station displaced by (y, z). */
static void bob(const table *tb, int r, int cs, int ci, int pendulum, double *rho, double *vr)
{
    double sy = at(tb, r, cs), sz = at(tb, r, cs + 1), vy = at(tb, r, cs + 2),
           vz = at(tb, r, cs + 3);
    if (pendulum) {
        double L = at(tb, r, ci + 2), ex = -sqrt(1 - sy * sy - sz * sz);
        rho[0] = X_CG - at(tb, r, ci + 3) + L * ex;
        rho[1] = L * sy, rho[2] = L * sz;
        vr[0] = -L * (sy * vy + sz * vz) / ex;
        vr[1] = L * vy, vr[2] = L * vz;
    } else {
        rho[0] = X_CG - at(tb, r, ci + 4);
        rho[1] = sy, rho[2] = sz;
        vr[0] = 0, vr[1] = vy, vr[2] = vz;
    }
}

/* Inertial linear momentum P and angular momentum H about the system's mass centre at row r;
 * rel: the momentum of the bobs' motion relative to the body, sum m1 |v_rel| (a scale). */
static void momenta(const table *tb, int r, double *P, double *H, double *rel)
{
    double q[4], V[3], W[3], pos[3], IW[3], m[3], r_[3][3], v_[3][3], rc[3] = {0, 0, 0}, Mt = 0;
    for (int k = 0; k < 4; k++) {
        q[k] = at(tb, r, C_Q + k);
    }
    for (int k = 0; k < 3; k++) {
        V[k] = at(tb, r, C_V + k);
        W[k] = at(tb, r, C_W + k);
        pos[k] = at(tb, r, C_POS + k);
    }
    /* Body 0, bobs 1 and 2: inertial positions and velocities. */
    m[0] = M0, m[1] = at(tb, r, C_I1 + 1), m[2] = at(tb, r, C_I2 + 1);
    rotate(q, V, v_[0]);
    for (int k = 0; k < 3; k++) {
        r_[0][k] = pos[k];
    }
    *rel = 0;
    for (int j = 1; j <= 2; j++) {
        double rho[3], vr[3], wr[3], vb[3], rho_e[3];
        bob(tb, r, j == 1 ? C_S1 : C_S2, j == 1 ? C_I1 : C_I2, j == 1, rho, vr);
        cross(W, rho, wr);
        for (int k = 0; k < 3; k++) {
            vb[k] = V[k] + wr[k] + vr[k];
        }
        rotate(q, vb, v_[j]);
        rotate(q, rho, rho_e);
        for (int k = 0; k < 3; k++) {
            r_[j][k] = pos[k] + rho_e[k];
        }
        *rel += m[j] * sqrt(vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]);
    }
    for (int j = 0; j < 3; j++) {
        Mt += m[j];
        for (int k = 0; k < 3; k++) {
            rc[k] += m[j] * r_[j][k];
        }
    }
    for (int k = 0; k < 3; k++) {
        rc[k] /= Mt;
        P[k] = m[0] * v_[0][k] + m[1] * v_[1][k] + m[2] * v_[2][k];
    }
    for (int i = 0; i < 3; i++) {
        IW[i] = I0[3 * i] * W[0] + I0[3 * i + 1] * W[1] + I0[3 * i + 2] * W[2];
    }
    rotate(q, IW, H);
    for (int j = 0; j < 3; j++) {
        double d[3], c[3];
        for (int k = 0; k < 3; k++) {
            d[k] = r_[j][k] - rc[k];
        }
        cross(d, v_[j], c);
        for (int k = 0; k < 3; k++) {
            H[k] += m[j] * c[k];
        }
    }
}

static double norm3(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Largest |P(t) - P(0)| / |P(0)| and the same for H over the rows; rel_max: the largest
 * relative-motion momentum, tilt_max: the pendulum's largest sin(tilt). */
static void drift(const table *tb, double *dP, double *dH, double *rel_max, double *tilt_max)
{
    double P0[3], H0[3], rel;
    momenta(tb, 0, P0, H0, &rel);
    *dP = *dH = 0;
    *rel_max = rel;
    *tilt_max = 0;
    for (int r = 0; r < tb->rows; r++) {
        double P[3], H[3], eP[3], eH[3];
        momenta(tb, r, P, H, &rel);
        for (int k = 0; k < 3; k++) {
            eP[k] = P[k] - P0[k];
            eH[k] = H[k] - H0[k];
        }
        *dP = fmax(*dP, norm3(eP) / norm3(P0));
        *dH = fmax(*dH, norm3(eH) / norm3(H0));
        *rel_max = fmax(*rel_max, rel);
        *tilt_max = fmax(*tilt_max, hypot(at(tb, r, C_S1), at(tb, r, C_S1 + 1)));
    }
}

static void test_conserved(void)
{
    table tb;
    CHECK(run_free_vehicle("body", "wmux.y", "ax1.y", "ax2.y", 100, 1e-3, &tb));
    CHECK(tb.rows == 1001 && tb.width == N_COLS);
    if (tb.rows == 1001 && tb.width == N_COLS) {
        double dP, dH, rel, tilt, P0[3], H0[3];
        momenta(&tb, 0, P0, H0, &rel);
        drift(&tb, &dP, &dH, &rel, &tilt);
        printf("frame=\"body\", 100 s: |P| = %.6g kg m/s, |H| = %.6g kg m^2/s; largest relative "
               "change of P %.3g, of H %.3g (limit 1e-10); P's change against the bobs' relative "
               "momentum (up to %.4g kg m/s) %.3g; pendulum tilt up to %.3g rad, spring "
               "stiffness omega1 %.4g..%.4g rad/s\n",
               norm3(P0), norm3(H0), dP, dH, rel, dP * norm3(P0) / rel, asin(tilt),
               at(&tb, 0, C_I2), at(&tb, tb.rows - 1, C_I2));
        CHECK(dP <= 1e-10);
        CHECK(dH <= 1e-10);
        /* The slosh really moved and exchanged momentum with the body. */
        CHECK(rel > 1e-3 * norm3(P0));
        CHECK(tilt > 0.2);
    }
    tbl_free(&tb);
}

/* The check above can fail: the same vehicle in frame="body" with the rates fed as zeros, which
 * leaves out the centrifugal and Coriolis terms of the bobs' motion and nothing else, must lose
 * momentum by far more than the limit. (Version 1's frame="translating" cannot fly this vehicle
 * at all: without thrust its pendulum feels no settling force, a = 0, and is flung past 90
 * degrees: the run stops with that error.) */
static void test_terms_off_fails(void)
{
    table tb;
    CHECK(run_free_vehicle("body", "wmux0.y", "ax1.y", "ax2.y", 100, 1e-3, &tb));
    CHECK(tb.rows == 1001 && tb.width == N_COLS);
    if (tb.rows == 1001 && tb.width == N_COLS) {
        double dP, dH, rel, tilt;
        drift(&tb, &dP, &dH, &rel, &tilt);
        printf("frame=\"body\" with the rates zeroed (no centrifugal, no Coriolis terms), 100 s: "
               "largest relative change of P %.3g, of H %.3g\n",
               dP, dH);
        CHECK(dP > 1e-6 && dH > 1e-6);
    }
    tbl_free(&tb);
    /* Version 1: flung past 90 degrees, an error naming the cause, not numbers. */
    CHECK(!run_free_vehicle("translating", "body.omega_dot", "z.y", "z.y", 100, 1e-3, &tb));
    tbl_free(&tb);
}

int main(void)
{
    test_conserved();
    test_terms_off_fails();
    return lb_test_report("aero_momentum");
}
