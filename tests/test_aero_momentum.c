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
static int run_vehicle(const char *frame, const char *wd, const char *a1, const char *a2,
                       const char *extra, double stop, double step, table *tb)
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
        "<log signal=\"s2.state\"/><log signal=\"s2.info\"/>%s</diagram>",
        stop, step, X_CG, M0, X_CG, frame, X_CG, frame, a1, a2, wd, extra);
}

static int run_free_vehicle(const char *frame, const char *wd, const char *a1, const char *a2,
                            double stop, double step, table *tb)
{
    return run_vehicle(frame, wd, a1, a2, "", stop, step, tb);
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

/* ---- The flexible vehicle: the same body and tanks with a FlexBeam in each plane. ----
 *
 * Each beam (free-free, 16 stations 7..37 m, lumped masses 500, 1000 x 14, 500 kg: 15 t that are
 * part of M0 and I0 at their undeformed places, EI 2e8 N m^2, 4 modes, undamped) takes the two
 * tanks' loads at x_tank as point loads (load_z -> pitch beam, load_y -> yaw beam), as the
 * assembler wires them; nothing else loads it (no aerodynamics, no engine). The tanks stay as in
 * the rigid test: their accelerometers read the rigid body only, so the hinges sit on the
 * undeformed axis. The pitch beam's w is along +z, the yaw beam's v along +y; their slopes (+w'
 * about +y, -v' about +z) enter no momentum (point masses, no rotary inertia) and are not used.
 * Bending starts from modal displacements and rates scaled by A. */
enum { NB = 16, C_BP = N_COLS, C_BY = N_COLS + 2 * NB, N_FCOLS = N_COLS + 4 * NB };

static double beam_station(int i)
{
    return 7.0 + 2.0 * i;
}

static double beam_mass(int i)
{
    return (i == 0 || i == NB - 1) ? 500.0 : 1000.0;
}

static int run_flex_vehicle(double A, table *tb)
{
    char extra[4096], zeros[128];
    size_t n = (size_t)snprintf(zeros, sizeof zeros, "[0");
    for (int i = 1; i < NB; i++) {
        n += (size_t)snprintf(zeros + n, sizeof zeros - n, "; 0");
    }
    snprintf(zeros + n, sizeof zeros - n, "]");
    snprintf(
        extra, sizeof extra,
        "<block name=\"bp\" type=\"FlexBeam\"><param name=\"stations\" value=\"7:2:37\"/>"
        "<param name=\"masses\" value=\"[500 1000 1000 1000 1000 1000 1000 1000 1000 1000 1000 "
        "1000 1000 1000 1000 500]\"/><param name=\"EI\" value=\"[2e8 2e8 2e8 2e8 2e8 2e8 2e8 "
        "2e8 2e8 2e8 2e8 2e8 2e8 2e8 2e8 2e8]\"/>"
        "<param name=\"modes\" value=\"4\"/><param name=\"load_stations\" value=\"[30 36]\"/>"
        "<param name=\"eta0\" value=\"[%.17g %.17g %.17g %.17g]\"/>"
        "<param name=\"eta_dot0\" value=\"[%.17g %.17g %.17g %.17g]\"/></block>"
        "<block name=\"by\" type=\"FlexBeam\"><param name=\"stations\" value=\"7:2:37\"/>"
        "<param name=\"masses\" value=\"[500 1000 1000 1000 1000 1000 1000 1000 1000 1000 1000 "
        "1000 1000 1000 1000 500]\"/><param name=\"EI\" value=\"[2e8 2e8 2e8 2e8 2e8 2e8 2e8 "
        "2e8 2e8 2e8 2e8 2e8 2e8 2e8 2e8 2e8]\"/>"
        "<param name=\"modes\" value=\"4\"/><param name=\"load_stations\" value=\"[30 36]\"/>"
        "<param name=\"eta0\" value=\"[%.17g %.17g %.17g %.17g]\"/>"
        "<param name=\"eta_dot0\" value=\"[%.17g %.17g %.17g %.17g]\"/></block>"
        "<block name=\"zN\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
        "<block name=\"lp\" type=\"Mux\"><param name=\"inputs\" value=\"[%d 1 1]\"/></block>"
        "<block name=\"ly\" type=\"Mux\"><param name=\"inputs\" value=\"[%d 1 1]\"/></block>"
        "<connect from=\"zN.y\" to=\"lp.u1 ly.u1\"/>"
        "<connect from=\"s1.load_z\" to=\"lp.u2\"/><connect from=\"s2.load_z\" to=\"lp.u3\"/>"
        "<connect from=\"s1.load_y\" to=\"ly.u2\"/><connect from=\"s2.load_y\" to=\"ly.u3\"/>"
        "<connect from=\"lp.y\" to=\"bp.f\"/><connect from=\"ly.y\" to=\"by.f\"/>"
        "<log signal=\"bp.w\"/><log signal=\"bp.w_dot\"/><log signal=\"by.w\"/>"
        "<log signal=\"by.w_dot\"/>",
        A * 1.0, A * 0.6, A * -0.4, A * 0.3, A * 8.0, A * -10.0, A * 12.0, A * -15.0, A * -0.7,
        A * 0.5, A * 0.4, A * -0.2, A * 12.0, A * 9.0, A * -20.0, A * 10.0, zeros, NB, NB);
    return run_vehicle("body", "wmux.y", "ax1.y", "ax2.y", extra, 100, 1e-3, tb);
}

/* The flexible vehicle's momenta at row r: momenta() for the body and the bobs, plus each beam
 * mass at its deformed place r_i + d_i moving with V + Omega x (r_i + d_i) + d_i' instead of at
 * r_i (where M0 and I0 count it). H2: the second-order part of the beams' angular momentum,
 * sum m_i [d_i x d_i' + d_i x (Omega x d_i)], inertial; Kd = sum m |d|^2, Kv = sum m |d'|^2
 * (= |eta|^2 and |eta'|^2 of both planes: the modes are mass-normalized). */
static void flex_momenta(const table *tb, int r, double *P, double *H, double *H2, double *Kd,
                         double *Kv, double *Wn)
{
    double q[4], V[3], W[3], pos[3], rel, rc[3] = {0, 0, 0}, Mt, dc[3] = {0, 0, 0}, h2[3] = {0},
                                          Pb[3] = {0}, Hb[3] = {0};
    momenta(tb, r, P, H, &rel);
    Mt = M0 + at(tb, r, C_I1 + 1) + at(tb, r, C_I2 + 1);
    for (int k = 0; k < 4; k++) {
        q[k] = at(tb, r, C_Q + k);
    }
    for (int k = 0; k < 3; k++) {
        V[k] = at(tb, r, C_V + k);
        W[k] = at(tb, r, C_W + k);
        pos[k] = at(tb, r, C_POS + k);
    }
    /* The system's mass centre as momenta() has it (body CG and bobs). */
    {
        double rho[3], vr[3], rho_e[3];
        for (int k = 0; k < 3; k++) {
            rc[k] = M0 * pos[k];
        }
        for (int j = 1; j <= 2; j++) {
            bob(tb, r, j == 1 ? C_S1 : C_S2, j == 1 ? C_I1 : C_I2, j == 1, rho, vr);
            rotate(q, rho, rho_e);
            for (int k = 0; k < 3; k++) {
                rc[k] += at(tb, r, (j == 1 ? C_I1 : C_I2) + 1) * (pos[k] + rho_e[k]);
            }
        }
        for (int k = 0; k < 3; k++) {
            rc[k] /= Mt;
        }
    }
    *Kd = *Kv = 0;
    for (int i = 0; i < NB; i++) {
        double m = beam_mass(i), x0[3] = {X_CG - beam_station(i), 0, 0},
               d[3] = {0, at(tb, r, C_BY + i), at(tb, r, C_BP + i)},
               dd[3] = {0, at(tb, r, C_BY + NB + i), at(tb, r, C_BP + NB + i)}, x1[3], wx0[3],
               wx1[3], v0[3], v1[3], e0[3], e1[3], ve0[3], ve1[3], c0[3], c1[3], wd[3], dwd[3],
               ddd[3];
        for (int k = 0; k < 3; k++) {
            x1[k] = x0[k] + d[k];
        }
        cross(W, x0, wx0);
        cross(W, x1, wx1);
        for (int k = 0; k < 3; k++) {
            v0[k] = V[k] + wx0[k];
            v1[k] = V[k] + wx1[k] + dd[k];
        }
        rotate(q, x0, e0);
        rotate(q, x1, e1);
        rotate(q, v0, ve0);
        rotate(q, v1, ve1);
        for (int k = 0; k < 3; k++) {
            e0[k] += pos[k] - rc[k];
            e1[k] += pos[k] - rc[k];
        }
        cross(e0, ve0, c0);
        cross(e1, ve1, c1);
        cross(W, d, wd);
        cross(d, wd, dwd);
        cross(d, dd, ddd);
        for (int k = 0; k < 3; k++) {
            Pb[k] += m * (ve1[k] - ve0[k]);
            Hb[k] += m * (c1[k] - c0[k]);
            h2[k] += m * (ddd[k] + dwd[k]);
        }
        rotate(q, d, e0);
        for (int k = 0; k < 3; k++) {
            dc[k] += m * e0[k] / Mt;
        }
        *Kd += m * (d[1] * d[1] + d[2] * d[2]);
        *Kv += m * (dd[1] * dd[1] + dd[2] * dd[2]);
    }
    for (int k = 0; k < 3; k++) {
        P[k] += Pb[k];
    }
    /* About the mass centre moved by the beams' sum m_i d_i (zero to rounding: mean axes). */
    {
        double c[3];
        cross(dc, P, c);
        for (int k = 0; k < 3; k++) {
            H[k] += Hb[k] - c[k];
        }
    }
    rotate(q, h2, H2);
    *Wn = norm3(W);
}

typedef struct {
    double dP, dH, dHlin, bound, Kd_max, Pbeam_max;
} flex_drift;

/* Over the rows: the largest relative change of P, of H and of H - H2 (what the linear beam
 * model leaves when its second-order terms are taken out), and the bound on the change of H that
 * the second-order terms allow: |H2(t) - H2(0)| <= B(t) + B(0), B = sqrt(Kd Kv) + |Omega| Kd
 * (Cauchy-Schwarz on sum m |d| |d'|, and |d x (Omega x d)| <= |Omega| |d|^2), relative to |H0|. */
static flex_drift flex_drift_of(const table *tb)
{
    flex_drift f = {0, 0, 0, 0, 0, 0};
    double P0[3], H0[3], H20[3], Kd, Kv, Wn, B0, Bmax = 0;
    flex_momenta(tb, 0, P0, H0, H20, &Kd, &Kv, &Wn);
    B0 = sqrt(Kd * Kv) + Wn * Kd;
    for (int r = 0; r < tb->rows; r++) {
        double P[3], H[3], H2[3], eP[3], eH[3], eL[3], Pr[3], Hr[3], rel;
        flex_momenta(tb, r, P, H, H2, &Kd, &Kv, &Wn);
        momenta(tb, r, Pr, Hr, &rel);
        for (int k = 0; k < 3; k++) {
            eP[k] = P[k] - P0[k];
            eH[k] = H[k] - H0[k];
            eL[k] = (H[k] - H2[k]) - (H0[k] - H20[k]);
            Pr[k] = P[k] - Pr[k];
        }
        f.dP = fmax(f.dP, norm3(eP) / norm3(P0));
        f.dH = fmax(f.dH, norm3(eH) / norm3(H0));
        f.dHlin = fmax(f.dHlin, norm3(eL) / norm3(H0));
        f.Kd_max = fmax(f.Kd_max, Kd);
        f.Pbeam_max = fmax(f.Pbeam_max, norm3(Pr));
        Bmax = fmax(Bmax, sqrt(Kd * Kv) + Wn * Kd);
    }
    f.bound = (B0 + Bmax) / norm3(H0);
    return f;
}

/* Issue 16 item 6 for the flexible vehicle, and what the linear beam model conserves. Linear
 * momentum: exactly (the beams' sum m_i (Omega x d_i + d_i') is zero by mean axes), so to 1e-10
 * like the rigid vehicle. Angular momentum: the beams' first-order terms sum m_i [r_i x d_i' +
 * r_i x (Omega x d_i) + d_i x (Omega x r_i)] vanish for the same reason (r_i is along x, and
 * sum m_i w_i = sum m_i s_i w_i = 0 in each plane), so H - H2 must hold to 1e-10; H itself drifts
 * by the change of H2, which the model leaves out: second order in the bending amplitude. The
 * test measures the drift at A, A/2, A/4 and requires the ratio 4 per halving within 10 % (the
 * slosh loads also force the beams, independently of A; the cross term of that forced bending
 * with the started one is first order in A and shifts the ratio, measured 0.1 % and 0.2 % here;
 * a first-order drift would give 2), and each drift below the bound B(t) + B(0) of
 * flex_drift_of. A = 0 (only the slosh-forced bending) is run to show that part. */
static void test_flexible(void)
{
    static const double amp[4] = {8.0, 4.0, 2.0, 0.0};
    flex_drift f[4];
    int ok = 1;
    for (int j = 0; j < 4; j++) {
        table tb;
        int ran = run_flex_vehicle(amp[j], &tb);
        CHECK(ran && tb.rows == 1001 && tb.width == N_FCOLS);
        if (!(ran && tb.rows == 1001 && tb.width == N_FCOLS)) {
            ok = 0;
            tbl_free(&tb);
            continue;
        }
        f[j] = flex_drift_of(&tb);
        printf("flexible, A = %g (nose deflection %.3g m at t = 0), 100 s: largest relative change "
               "of P %.3g (the beams' part of P up to %.3g kg m/s), of H %.3g, of H - H2 %.3g; "
               "bound on H's %.3g; sum m|d|^2 up to %.3g kg m^2\n",
               amp[j], hypot(at(&tb, 0, C_BP), at(&tb, 0, C_BY)), f[j].dP, f[j].Pbeam_max, f[j].dH,
               f[j].dHlin, f[j].bound, f[j].Kd_max);
        CHECK(f[j].dP <= 1e-10);
        CHECK(f[j].dHlin <= 1e-10);
        CHECK(f[j].dH <= f[j].bound);
        tbl_free(&tb);
    }
    if (ok) {
        double r1 = f[0].dH / f[1].dH, r2 = f[1].dH / f[2].dH;
        printf("flexible: H's drift ratio A/(A/2) %.4f, (A/2)/(A/4) %.4f (second order: 4); "
               "slosh-forced bending alone (A = 0) %.3g\n",
               r1, r2, f[3].dH);
        CHECK(fabs(r1 - 4) <= 0.4 && fabs(r2 - 4) <= 0.4);
        /* The second-order drift is real: no 1e-10 statement holds for H of a bending vehicle. */
        CHECK(f[2].dH > 1e-6);
    }
}

int main(void)
{
    test_conserved();
    test_terms_off_fails();
    test_flexible();
    return lb_test_report("aero_momentum");
}
