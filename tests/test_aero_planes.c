/*
 * Both bending planes (issue 16, item 1): DistributedAero3D, RateGyro3, IntegratingGyro3,
 * Accelerometer3 and a yaw-plane FlexBeam (docs/physics/aerodynamics.md, sensors.md,
 * flex-beam.md), each against a reference made another way:
 *  - beta*_i at a station against a hand computation (a 2-6-3-7 velocity triangle, so
 *    beta = asin(2/7), qbar = 294000 Pa), with the side force and the yaw moment from it;
 *  - the pitch plane of DistributedAero3D against DistributedAero on the same inputs;
 *  - the test vehicle (diagrams/vehicle_pitch.xml) with its aerodynamics, rate gyro and tank
 *    accelerometer replaced by the two-plane blocks (yaw inputs at 0) reproduces today's run;
 *  - a symmetric free flexible vehicle (RigidBody6DOF, two FlexBeams, the 3-axis sensors)
 *    started in yaw equals the same vehicle started in pitch, rotated by -90 deg about x;
 *  - the same vehicle flown in pitch against its model in today's pitch-plane blocks;
 *  - the yaw-plane beam's frequencies against the Euler–Bernoulli beta_n L constants;
 *  - the 3-axis sensors' rigid terms by hand: the gyro case of a body rolled 90 deg turned by a
 *    pitch-plane slope reads a yaw angle; centripetal and Euler terms of the accelerometer.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aero_run.h"
#include "blocks/aero/beam_model.h"
#include "testlib.h"

/* ---- beta* by hand -------------------------------------------------------------------------- */

static const char *aero3_block =
    "<block name=\"aero\" type=\"DistributedAero3D\"><param name=\"stations\" value=\"[2 6 10 "
    "14]\"/>"
    "<param name=\"cn\" value=\"[1.0 0.3 0.1 0.2]\"/><param name=\"cn_yaw\" value=\"[0.5 0.6 0.7 "
    "0.8]\"/><param name=\"S_ref\" value=\"3\"/></block>";

/* DistributedAero3D once with constant inputs (strings); logs everything. */
static int aero3_once(const char *V, const char *omega, const char *wind, const char *pw,
                      const char *ps, const char *yw, const char *ys, const char *wa,
                      const char *wb, table *tb)
{
    char xml[16384];
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"a3\"><simulation stop_time=\"1e-3\" solver=\"rk4\" "
             "step=\"1e-3\"/>"
             "<block name=\"rho\" type=\"Constant\"><param name=\"value\" value=\"1.2\"/></block>"
             "<block name=\"V\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"w\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"wind\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"9\"/></block>"
             "<block name=\"pw\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"ps\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"yw\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"ys\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"wa\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>"
             "<block name=\"wb\" type=\"Constant\"><param name=\"value\" value=\"%s\"/></block>%s"
             "<connect from=\"rho.y\" to=\"aero.rho\"/><connect from=\"V.y\" to=\"aero.V\"/>"
             "<connect from=\"w.y\" to=\"aero.omega\"/><connect from=\"wind.y\" to=\"aero.wind\"/>"
             "<connect from=\"xcg.y\" to=\"aero.x_cg\"/>"
             "<connect from=\"pw.y\" to=\"aero.pitch_w_dot\"/><connect from=\"ps.y\" "
             "to=\"aero.pitch_slope\"/><connect from=\"yw.y\" to=\"aero.yaw_w_dot\"/>"
             "<connect from=\"ys.y\" to=\"aero.yaw_slope\"/><connect from=\"wa.y\" "
             "to=\"aero.We_alpha\"/><connect from=\"wb.y\" to=\"aero.We_beta\"/>"
             "<log signal=\"aero.F_z\"/><log signal=\"aero.F_y\"/><log signal=\"aero.F\"/>"
             "<log signal=\"aero.M\"/><log signal=\"aero.alpha_local\"/>"
             "<log signal=\"aero.beta_local\"/><log signal=\"aero.alpha\"/>"
             "<log signal=\"aero.beta\"/><log signal=\"aero.V_air\"/><log signal=\"aero.qbar\"/>"
             "</diagram>",
             V, omega, wind, pw, ps, yw, ys, wa, wb, aero3_block);
    return run_xml(xml, tb) && tb->rows >= 1 && tb->width == 4 * 4 + 6 + 4;
}

enum { A3_FZ = 0, A3_FY = 4, A3_F = 8, A3_M = 11, A3_AL = 14, A3_BL = 18, A3_ALPHA = 22 };

static void test_beta_hand(void)
{
    table tb;
    /* V - wind = (600, 150, 300) - (0, -50, 0) = (600, 200, 300), |V_a| = 700 (2-3-6-7), so
     * beta = asin(200/700) = asin(2/7), alpha = atan(300/600), qbar = 1.2 * 700^2 / 2 = 294000 Pa.
     * Station 2 m with x_cg = 9 m: r = 7 m ahead of the CG. r = 0.1 rad/s: r_i r / V = 0.001;
     * v_dot = 1.4 m/s: 1.4 / 700 = 0.002; v' = 0.003; We_beta = 0.004: beta* = asin(2/7) + 0.010.
     * The pitch rate 0.2 rad/s gives alpha* = atan(1/2) - 7 * 0.2 / 700 = atan(1/2) - 0.002. */
    CHECK(aero3_once("[600 150 300]", "[0.05 0.2 0.1]", "[0 -50 0]", "0", "0", "[1.4 0 0 0]",
                     "[0.003 0 0 0]", "0", "[0.004 0 0 0]", &tb));
    if (tb.rows >= 1) {
        double beta = asin(2.0 / 7.0), b1 = beta + 0.010, a1 = atan(0.5) - 0.002;
        /* The other stations, r = 3, -1, -5 m: beta + r 0.1 / 700. */
        double b[4] = {b1, beta + 3 * 0.1 / 700, beta - 1 * 0.1 / 700, beta - 5 * 0.1 / 700};
        double cy[4] = {0.5, 0.6, 0.7, 0.8}, r[4] = {7, 3, -1, -5}, Fy = 0, Mz = 0;
        printf("beta* at station 2: %.15f (hand %.15f), F_y = %.6f N\n", at(&tb, 0, A3_BL), b1,
               at(&tb, 0, A3_FY));
        CHECK_NEAR(at(&tb, 0, A3_ALPHA + 1), beta, 1e-15);
        CHECK_NEAR(at(&tb, 0, A3_ALPHA), atan(0.5), 1e-15);
        CHECK_NEAR(at(&tb, 0, A3_ALPHA + 2), 700.0, 1e-12);
        CHECK_NEAR(at(&tb, 0, A3_ALPHA + 3), 294000.0, 1e-9);
        CHECK_NEAR(at(&tb, 0, A3_AL), a1, 1e-15);
        for (int i = 0; i < 4; i++) {
            /* F_y,i = -qbar S cn_yaw,i beta*_i, a positive sideslip pushes to -y. */
            double F = -294000.0 * 3.0 * cy[i] * b[i];
            CHECK_NEAR(at(&tb, 0, A3_BL + i), b[i], 1e-15);
            CHECK_NEAR(at(&tb, 0, A3_FY + i), F, 1e-12 * fabs(F));
            Fy += F;
            Mz += r[i] * F; /* M_z = r_x F_y */
        }
        CHECK(at(&tb, 0, A3_FY) < 0);
        CHECK_NEAR(at(&tb, 0, A3_F + 0), 0.0, 0.0);
        CHECK_NEAR(at(&tb, 0, A3_F + 1), Fy, 1e-12 * fabs(Fy));
        CHECK_NEAR(at(&tb, 0, A3_M + 2), Mz, 1e-12 * fabs(Fy) * 7);
    }
    tbl_free(&tb);
    /* Each yaw term alone: the rate term + r_i r / V raises beta* ahead of the CG (a nose-right
     * rate moves the nose to +y, the air meets it from the right); V along x only. */
    CHECK(aero3_once("[250 0 0]", "[0 0 0.2]", "[0 0 0]", "0", "0", "0", "0", "0", "0", &tb));
    if (tb.rows >= 1) {
        const double st[4] = {2, 6, 10, 14};
        for (int i = 0; i < 4; i++) {
            CHECK_NEAR(at(&tb, 0, A3_BL + i), (9 - st[i]) * 0.2 / 250, 1e-15);
            CHECK_NEAR(at(&tb, 0, A3_AL + i), 0.0, 0.0);
        }
        CHECK(at(&tb, 0, A3_BL) > 0 && at(&tb, 0, A3_BL + 3) < 0);
    }
    tbl_free(&tb);
    /* A wind equal to the body velocity: no airspeed, no load, no NaN. */
    CHECK(aero3_once("[30 4 -2]", "[0 0.1 0.2]", "[30 4 -2]", "0", "0", "0", "0", "0", "0", &tb));
    if (tb.rows >= 1) {
        for (int k = 0; k < tb.width; k++) {
            CHECK(isfinite(at(&tb, 0, k)));
        }
        CHECK_NEAR(at(&tb, 0, A3_F + 2), 0.0, 0.0);
        CHECK_NEAR(at(&tb, 0, A3_ALPHA + 3), 0.0, 0.0);
    }
    tbl_free(&tb);
}

/* The pitch plane of DistributedAero3D against DistributedAero on the same (pitch) inputs. */
static void test_pitch_matches_distributed_aero(void)
{
    table tb;
    const char *xml =
        "<diagram schema=\"1\" name=\"same\"><simulation stop_time=\"1e-3\" solver=\"rk4\" "
        "step=\"1e-3\"/>"
        "<block name=\"rho\" type=\"Constant\"><param name=\"value\" value=\"0.9\"/></block>"
        "<block name=\"V3\" type=\"Constant\"><param name=\"value\" value=\"[240 0 7]\"/></block>"
        "<block name=\"w3\" type=\"Constant\"><param name=\"value\" value=\"[0 0.15 0]\"/></block>"
        "<block name=\"z3\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"9\"/></block>"
        "<block name=\"wd\" type=\"Constant\"><param name=\"value\" value=\"[1.5 -0.5 0.25 "
        "2.0]\"/></block>"
        "<block name=\"sl\" type=\"Constant\"><param name=\"value\" value=\"[0.01 -0.02 0.003 "
        "0.004]\"/></block>"
        "<block name=\"we\" type=\"Constant\"><param name=\"value\" value=\"[0.001 0.002 -0.003 "
        "0.004]\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"V\" type=\"Constant\"><param name=\"value\" value=\"sqrt(240^2 + "
        "7^2)\"/></block>"
        "<block name=\"al\" type=\"Constant\"><param name=\"value\" value=\"atan2(7, "
        "240)\"/></block>"
        "<block name=\"q\" type=\"Constant\"><param name=\"value\" value=\"0.15\"/></block>"
        "<block name=\"qbar\" type=\"DynamicPressure\"/>"
        "<block name=\"a2\" type=\"DistributedAero\"><param name=\"stations\" value=\"[2 6 10 "
        "14]\"/>"
        "<param name=\"cn\" value=\"[1.0 0.3 0.1 0.2]\"/><param name=\"S_ref\" value=\"3\"/>"
        "<param name=\"x_cg\" value=\"9\"/></block>"
        "<block name=\"aero\" type=\"DistributedAero3D\"><param name=\"stations\" value=\"[2 6 10 "
        "14]\"/>"
        "<param name=\"cn\" value=\"[1.0 0.3 0.1 0.2]\"/><param name=\"S_ref\" "
        "value=\"3\"/></block>"
        "<connect from=\"rho.y\" to=\"aero.rho qbar.rho\"/><connect from=\"V3.y\" to=\"aero.V\"/>"
        "<connect from=\"w3.y\" to=\"aero.omega\"/><connect from=\"z3.y\" to=\"aero.wind\"/>"
        "<connect from=\"xcg.y\" to=\"aero.x_cg\"/>"
        "<connect from=\"wd.y\" to=\"aero.pitch_w_dot a2.w_dot\"/>"
        "<connect from=\"sl.y\" to=\"aero.pitch_slope a2.slope\"/>"
        "<connect from=\"we.y\" to=\"aero.We_alpha a2.We\"/>"
        "<connect from=\"zero.y\" to=\"aero.yaw_w_dot aero.yaw_slope aero.We_beta\"/>"
        "<connect from=\"V.y\" to=\"qbar.V a2.V\"/><connect from=\"qbar.q\" to=\"a2.qbar\"/>"
        "<connect from=\"al.y\" to=\"a2.alpha\"/><connect from=\"q.y\" to=\"a2.q\"/>"
        "<log signal=\"a2.F\"/><log signal=\"a2.Fz\"/><log signal=\"a2.My\"/>"
        "<log signal=\"a2.alpha_local\"/>"
        "<log signal=\"aero.F_z\"/><log signal=\"aero.F\"/><log signal=\"aero.M\"/>"
        "<log signal=\"aero.alpha_local\"/><log signal=\"aero.F_y\"/></diagram>";
    CHECK(run_xml(xml, &tb));
    CHECK(tb.rows >= 1 && tb.width == 10 + 4 + 3 + 3 + 4 + 4);
    if (tb.rows >= 1 && tb.width == 28) {
        double scale = fabs(at(&tb, 0, 5)) + fabs(at(&tb, 0, 4));
        for (int i = 0; i < 4; i++) {
            CHECK_NEAR(at(&tb, 0, 10 + i), at(&tb, 0, i), 1e-13 * scale);
            CHECK_NEAR(at(&tb, 0, 20 + i), at(&tb, 0, 6 + i), 1e-15);
            CHECK_NEAR(at(&tb, 0, 24 + i), 0.0, 0.0); /* no sideslip: no side force */
        }
        CHECK_NEAR(at(&tb, 0, 16), at(&tb, 0, 4), 1e-13 * scale);
        CHECK_NEAR(at(&tb, 0, 18), at(&tb, 0, 5), 1e-13 * scale);
        CHECK(fabs(at(&tb, 0, 4)) > 1e3);
    }
    tbl_free(&tb);
}

/* ---- the test vehicle with the two-plane blocks ---------------------------------------------- */

/* Replace the first occurrence of from in *text (malloc'd) by to; 0 when from is missing. */
static int replace(char **text, const char *from, const char *to)
{
    char *p = strstr(*text, from), *out;
    size_t a, nf = strlen(from), nt = strlen(to), n = strlen(*text);
    if (!p) {
        fprintf(stderr, "vehicle_pitch.xml: '%s' not found\n", from);
        return 0;
    }
    a = (size_t)(p - *text);
    out = malloc(n - nf + nt + 1);
    memcpy(out, *text, a);
    memcpy(out + a, to, nt);
    memcpy(out + a + nt, p + nf, n - a - nf + 1);
    free(*text);
    *text = out;
    return 1;
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *s;
    long n;
    if (!f) {
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    s = malloc((size_t)n + 1);
    if (fread(s, 1, (size_t)n, f) != (size_t)n) {
        n = 0;
    }
    s[n] = '\0';
    fclose(f);
    return s;
}

/* The same vehicle, its DistributedAero, RateGyro and Accelerometer swapped for the two-plane
 * types fed from RigidBodyPitch through Mux blocks: V = (u, 0, w), omega = (0, q, 0), every yaw
 * input 0; the pitch-plane outputs picked out by Demux. */
static char *vehicle_two_plane(void)
{
    char *x = read_text(LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml");
    int ok = x != NULL;
    static const char *const edits[][2] = {
        {"<block name=\"aero\" type=\"DistributedAero\">\n"
         "    <param name=\"stations\" value=\"stations\"/><param name=\"cn\" value=\"cn\"/>\n"
         "    <param name=\"S_ref\" value=\"S_ref\"/><param name=\"x_cg\" value=\"x_cg\"/>\n"
         "  </block>",
         "<block name=\"aero\" type=\"DistributedAero3D\">"
         "<param name=\"stations\" value=\"stations\"/><param name=\"cn\" value=\"cn\"/>"
         "<param name=\"S_ref\" value=\"S_ref\"/></block>"
         "<block name=\"V3\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
         "<block name=\"w3\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
         "<block name=\"a3\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
         "<block name=\"wd3\" type=\"Mux\"><param name=\"inputs\" value=\"3\"/></block>"
         "<block name=\"still\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
         "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"x_cg\"/></block>"
         "<block name=\"F3\" type=\"Demux\"><param name=\"outputs\" value=\"3\"/></block>"
         "<block name=\"M3\" type=\"Demux\"><param name=\"outputs\" value=\"3\"/></block>"
         "<block name=\"g3\" type=\"Demux\"><param name=\"outputs\" value=\"3\"/></block>"
         "<block name=\"acc3\" type=\"Demux\"><param name=\"outputs\" value=\"3\"/></block>"
         "<connect from=\"body.u\" to=\"V3.u1\"/><connect from=\"no_gust.y\" to=\"V3.u2 w3.u1 "
         "w3.u3 a3.u2 wd3.u1 wd3.u3 aero.yaw_w_dot aero.yaw_slope aero.We_beta\"/>"
         "<block name=\"no_yaw\" type=\"Constant\"><param name=\"value\" value=\"[0 0]\"/></block>"
         "<connect from=\"no_yaw.y\" to=\"gyro.yaw_slope_rate a_tank.yaw_w_ddot\"/>"
         "<connect from=\"body.w\" to=\"V3.u3\"/>"
         "<connect from=\"body.a_x\" to=\"a3.u1\"/>"
         "<connect from=\"body.a_z\" to=\"a3.u3\"/><connect from=\"body.q_dot\" to=\"wd3.u2\"/>"
         "<connect from=\"V3.y\" to=\"aero.V\"/><connect from=\"w3.y\" to=\"aero.omega gyro.omega "
         "a_tank.omega\"/><connect from=\"still.y\" to=\"aero.wind\"/>"
         "<connect from=\"xcg.y\" to=\"aero.x_cg a_tank.x_cg\"/><connect from=\"atm.rho\" "
         "to=\"aero.rho\"/><connect from=\"aero.F\" to=\"F3.u\"/><connect from=\"aero.M\" "
         "to=\"M3.u\"/><connect from=\"a3.y\" to=\"a_tank.a\"/><connect from=\"wd3.y\" "
         "to=\"a_tank.omega_dot\"/><connect from=\"gyro.y\" to=\"g3.u\"/>"
         "<connect from=\"a_tank.y\" to=\"acc3.u\"/>"},
        {"<block name=\"a_tank\" type=\"Accelerometer\">\n"
         "    <param name=\"x_sensor\" value=\"x_tank\"/><param name=\"x_cg\" value=\"x_cg\"/>",
         "<block name=\"a_tank\" type=\"Accelerometer3\">"
         "<param name=\"x_sensor\" value=\"x_tank\"/>"},
        {"type=\"RateGyro\"", "type=\"RateGyro3\""},
        {"<connect from=\"aero.Fz\" to=\"Fz.u2\"/>", "<connect from=\"F3.y3\" to=\"Fz.u2\"/>"},
        {"<connect from=\"aero.My\" to=\"My.u2\"/>", "<connect from=\"M3.y2\" to=\"My.u2\"/>"},
        {"<connect from=\"aero.F\" to=\"loads.u1\"/>",
         "<connect from=\"aero.F_z\" to=\"loads.u1\"/>"},
        {"to=\"qbar.V aero.V\"", "to=\"qbar.V\""},
        {"<connect from=\"qbar.q\" to=\"aero.qbar\"/>", ""},
        {"<connect from=\"body.alpha\" to=\"aero.alpha\"/>", ""},
        {"to=\"aero.q gyro.q\"", "to=\"w3.u2\""},
        {"to=\"aero.w_dot\"", "to=\"aero.pitch_w_dot\""},
        {"to=\"aero.slope\"", "to=\"aero.pitch_slope\""},
        {"to=\"aero.We\"", "to=\"aero.We_alpha\""},
        {"<connect from=\"body.a_z\" to=\"a_tank.a_z\"/>", ""},
        {"to=\"a_tank.q_dot slosh.q_dot\"", "to=\"slosh.q_dot\""},
        {"to=\"a_tank.w_ddot\"", "to=\"a_tank.pitch_w_ddot\""},
        {"<connect from=\"a_tank.y\" to=\"slosh.a_lat\"/>",
         "<connect from=\"acc3.y3\" to=\"slosh.a_lat\"/>"},
        {"to=\"gyro.slope_rate\"", "to=\"gyro.pitch_slope_rate\""},
        {"<connect from=\"gyro.y\" to=\"bending_filter.u theta_m.u\"/>",
         "<connect from=\"g3.y2\" to=\"bending_filter.u theta_m.u\"/>"},
        {"<log signal=\"gyro.y\" name=\"q_gyro\"/>", "<log signal=\"g3.y2\" name=\"q_gyro\"/>"},
    };
    for (size_t k = 0; ok && k < sizeof edits / sizeof edits[0]; k++) {
        ok = replace(&x, edits[k][0], edits[k][1]);
    }
    if (!ok) {
        free(x);
        return NULL;
    }
    return x;
}

static void test_vehicle_pitch_plane(void)
{
    table today, two;
    char *xml = vehicle_two_plane();
    CHECK(xml != NULL);
    if (!xml) {
        return;
    }
    CHECK(lb_test_run(NULL, LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml", NULL, &today, NULL,
                      NULL) == LB_OK);
    CHECK(run_xml(xml, &two));
    CHECK(today.rows == 1001 && two.rows == today.rows && two.width == today.width);
    if (today.rows == 1001 && two.rows == today.rows && two.width == today.width) {
        double worst = 0, worst_rel = 0;
        for (int c = 0; c < today.width; c++) {
            double peak = 0, diff = 0;
            for (int r = 0; r < today.rows; r++) {
                peak = fmax(peak, fabs(at(&today, r, c)));
                diff = fmax(diff, fabs(at(&two, r, c) - at(&today, r, c)));
            }
            worst = fmax(worst, diff);
            worst_rel = fmax(worst_rel, diff / (peak > 0 ? peak : 1));
            printf("  column %d: peak %.3g, largest difference %.3g\n", c, peak, diff);
            /* 1e-12 of the signal, or absolute for the small residuals (a_x: thrust less the
             * axial balance, 1e-3 m/s^2 from two 18 m/s^2 terms). */
            CHECK(diff <= 1e-12 * (peak > 1 ? peak : 1));
        }
        printf("test vehicle, two-plane blocks vs today: largest difference %.3g (%.3g of the "
               "signal's peak) over %d columns, 10 s\n",
               worst, worst_rel, today.width);
    }
    tbl_free(&today);
    tbl_free(&two);
    free(xml);
}

/* ---- the symmetric vehicle: yaw = pitch rotated ---------------------------------------------- */

enum { SN = 40 };
static const double SYM_L = 30, SYM_MU = 1000, SYM_EI = 2e8;

/* A free flexible vehicle with both planes: V0 and the initial modal coordinates of each beam. */
static int run_symmetric(const char *V0, const char *etaP, const char *etaY, table *tb)
{
    char st[2048], *xml = malloc(65536);
    double s[SN];
    int ok;
    for (int i = 0; i < SN; i++) {
        s[i] = SYM_L * i / (SN - 1);
    }
    vec(st, sizeof st, s, SN);
    snprintf(
        xml, 65536,
        "<diagram schema=\"1\" name=\"sym\"><parameters>"
        "<param name=\"st\" value=\"%s\"/><param name=\"mu\" value=\"%.17g\"/>"
        "<param name=\"EI\" value=\"%.17g\"/><param name=\"L\" value=\"%.17g\"/></parameters>"
        "<simulation stop_time=\"2\" solver=\"rk4\" step=\"1e-3\" output_step=\"0.01\"/>"
        "<block name=\"rho\" type=\"Constant\"><param name=\"value\" value=\"0.4\"/></block>"
        "<block name=\"still\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"L/2\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"body\" type=\"RigidBody6DOF\"><param name=\"mass\" value=\"mu*L\"/>"
        "<param name=\"inertia\" value=\"diag([1e4 mu*L^3/12 mu*L^3/12])\"/>"
        "<param name=\"V0\" value=\"%s\"/></block>"
        "<block name=\"aero\" type=\"DistributedAero3D\"><param name=\"stations\" value=\"st\"/>"
        "<param name=\"cn\" value=\"[0.5 0.02*ones(1,36) 0.1 0.3 0.6]\"/>"
        "<param name=\"S_ref\" value=\"7\"/></block>"
        "<block name=\"bp\" type=\"FlexBeam\"><param name=\"stations\" value=\"st\"/>"
        "<param name=\"mass_per_length\" value=\"mu*ones(1,%d)\"/>"
        "<param name=\"EI\" value=\"EI*ones(1,%d)\"/><param name=\"modes\" value=\"3\"/>"
        "<param name=\"modal_damping\" value=\"0.01\"/><param name=\"eta0\" value=\"%s\"/>"
        "<param name=\"sensor_stations\" value=\"[3 20]\"/></block>"
        "<block name=\"by\" type=\"FlexBeam\"><param name=\"stations\" value=\"st\"/>"
        "<param name=\"mass_per_length\" value=\"mu*ones(1,%d)\"/>"
        "<param name=\"EI\" value=\"EI*ones(1,%d)\"/><param name=\"modes\" value=\"3\"/>"
        "<param name=\"modal_damping\" value=\"0.01\"/><param name=\"eta0\" value=\"%s\"/>"
        "<param name=\"sensor_stations\" value=\"[3 20]\"/></block>"
        "<block name=\"gyro\" type=\"RateGyro3\"/>"
        "<block name=\"att\" type=\"IntegratingGyro3\"/>"
        "<block name=\"acc\" type=\"Accelerometer3\"><param name=\"x_sensor\" value=\"20\"/>"
        "<param name=\"channel\" value=\"2\"/></block>"
        "<connect from=\"rho.y\" to=\"aero.rho\"/><connect from=\"still.y\" to=\"aero.wind\"/>"
        "<connect from=\"xcg.y\" to=\"aero.x_cg acc.x_cg\"/>"
        "<connect from=\"zero.y\" to=\"aero.We_alpha aero.We_beta\"/>"
        "<connect from=\"body.V\" to=\"aero.V\"/><connect from=\"body.omega\" to=\"aero.omega "
        "gyro.omega acc.omega\"/><connect from=\"aero.F\" to=\"body.F\"/>"
        "<connect from=\"aero.M\" to=\"body.M\"/>"
        "<connect from=\"aero.F_z\" to=\"bp.f\"/><connect from=\"aero.F_y\" to=\"by.f\"/>"
        "<connect from=\"bp.w_dot\" to=\"aero.pitch_w_dot\"/><connect from=\"bp.slope\" "
        "to=\"aero.pitch_slope\"/><connect from=\"by.w_dot\" to=\"aero.yaw_w_dot\"/>"
        "<connect from=\"by.slope\" to=\"aero.yaw_slope\"/>"
        "<connect from=\"bp.slope_rate_s\" to=\"gyro.pitch_slope_rate\"/>"
        "<connect from=\"by.slope_rate_s\" to=\"gyro.yaw_slope_rate\"/>"
        "<connect from=\"body.quat\" to=\"att.quat\"/><connect from=\"bp.slope_s\" "
        "to=\"att.pitch_slope\"/><connect from=\"by.slope_s\" to=\"att.yaw_slope\"/>"
        "<connect from=\"body.a\" to=\"acc.a\"/><connect from=\"body.omega_dot\" "
        "to=\"acc.omega_dot\"/><connect from=\"bp.w_ddot_s\" to=\"acc.pitch_w_ddot\"/>"
        "<connect from=\"by.w_ddot_s\" to=\"acc.yaw_w_ddot\"/>"
        "<log signal=\"body.V\"/><log signal=\"body.omega\"/><log signal=\"body.euler\"/>"
        "<log signal=\"aero.F\"/><log signal=\"aero.M\"/><log signal=\"gyro.y\"/>"
        "<log signal=\"att.y\"/><log signal=\"acc.y\"/><log signal=\"body.pos\"/>"
        "<log signal=\"aero.alpha\"/><log signal=\"aero.beta\"/>"
        "<log signal=\"bp.eta\"/><log signal=\"by.eta\"/>"
        "<log signal=\"bp.omega\"/><log signal=\"by.omega\"/></diagram>",
        st, SYM_MU, SYM_EI, SYM_L, V0, SN, SN, etaP, SN, SN, etaY);
    ok = run_xml(xml, tb);
    free(xml);
    return ok;
}

enum {
    SY_VEC = 0,
    SY_N_VEC = 9,
    SY_ALPHA = 27,
    SY_BETA,
    SY_ETAP,
    SY_ETAY = 32,
    SY_OMP = 35,
    SY_OMY = 38,
    SY_WIDTH = 41
};

static void test_symmetric_planes(void)
{
    table p, y;
    /* Pitch: alpha0 = 0.02 (w0 = V tan alpha0) and mode 1 of the pitch beam; yaw: the same
     * rotated by -90 deg about x, i.e. (x, y, z) -> (x, z, -y): the velocity (u, 0, w) becomes
     * (u, w, 0), a deflection along +z one along +y. */
    CHECK(run_symmetric("[300 0 300*tan(0.02)]", "[1 0 0]", "0", &p));
    CHECK(run_symmetric("[300 300*tan(0.02) 0]", "0", "[1 0 0]", &y));
    CHECK(p.rows == 201 && y.rows == p.rows && p.width == SY_WIDTH && y.width == SY_WIDTH);
    if (p.rows == 201 && y.rows == p.rows && p.width == SY_WIDTH && y.width == SY_WIDTH) {
        double worst = 0;
        for (int v = 0; v < SY_N_VEC; v++) {
            /* Every 3-vector (velocity, rates, Euler angles as a small rotation, force, moment,
             * the sensors, position) maps by T(x, y, z) = (x, z, -y): yaw = T pitch. */
            double peak = 0, diff = 0;
            int c = SY_VEC + 3 * v;
            for (int r = 0; r < p.rows; r++) {
                double T[3] = {at(&p, r, c), at(&p, r, c + 2), -at(&p, r, c + 1)};
                for (int k = 0; k < 3; k++) {
                    peak = fmax(peak, fabs(at(&p, r, c + k)));
                    diff = fmax(diff, fabs(at(&y, r, c + k) - T[k]));
                }
            }
            printf("symmetric vehicle: vector %d, |yaw - T pitch| = %.3g (peak %.3g)\n", v, diff,
                   peak);
            CHECK(peak > 0);
            CHECK(diff <= 1e-12 * peak);
            worst = fmax(worst, diff / peak);
        }
        for (int r = 0; r < p.rows; r++) {
            CHECK_NEAR(at(&y, r, SY_BETA), at(&p, r, SY_ALPHA), 1e-12 * 0.02);
            CHECK_NEAR(at(&y, r, SY_ALPHA), at(&p, r, SY_BETA), 1e-12 * 0.02);
            for (int k = 0; k < 3; k++) {
                CHECK_NEAR(at(&y, r, SY_ETAY + k), at(&p, r, SY_ETAP + k), 1e-12);
                CHECK_NEAR(at(&y, r, SY_ETAP + k), at(&p, r, SY_ETAY + k), 1e-12);
            }
        }
        /* The run is not trivial: the yaw-plane bending rings and the sideslip moves. */
        {
            double ring = 0;
            for (int r = 100; r < y.rows; r++) {
                ring = fmax(ring, fabs(at(&y, r, SY_ETAY)));
            }
            CHECK(ring > 0.5);
        }
        CHECK(fabs(at(&p, p.rows - 1, SY_ALPHA) - 0.02) > 1e-4);
        printf("symmetric vehicle: yaw plane = rotated pitch plane to %.3g (relative), 2 s\n",
               worst);
        /* The yaw-plane beam (loaded along +y) against Euler–Bernoulli: omega_n = (beta_n L)^2
         * sqrt(EI / (mu L^4)), within the N = 40 lumping error (flex-beam.md). */
        for (int k = 0; k < 3; k++) {
            double b = lb__aero_beam_beta_l(0, k + 1);
            double ref = b * b * sqrt(SYM_EI / (SYM_MU * pow(SYM_L, 4)));
            printf("yaw beam mode %d: %.5f rad/s, Euler-Bernoulli %.5f\n", k + 1,
                   at(&y, 0, SY_OMY + k), ref);
            CHECK_NEAR(at(&y, 0, SY_OMY + k) / ref, 1.0, 6e-3);
            CHECK(at(&y, 0, SY_OMY + k) == at(&y, 0, SY_OMP + k));
        }
    }
    tbl_free(&p);
    tbl_free(&y);
}

/* The same vehicle's pitch plane written with today's pitch-plane blocks: RigidBodyPitch,
 * DistributedAero (qbar from DynamicPressure), one FlexBeam, the single-axis sensors. */
static int run_pitch_only(table *tb)
{
    char st[2048], *xml = malloc(65536);
    double s[SN];
    int ok;
    for (int i = 0; i < SN; i++) {
        s[i] = SYM_L * i / (SN - 1);
    }
    vec(st, sizeof st, s, SN);
    snprintf(
        xml, 65536,
        "<diagram schema=\"1\" name=\"pitch\"><parameters>"
        "<param name=\"st\" value=\"%s\"/><param name=\"mu\" value=\"%.17g\"/>"
        "<param name=\"EI\" value=\"%.17g\"/><param name=\"L\" value=\"%.17g\"/></parameters>"
        "<simulation stop_time=\"2\" solver=\"rk4\" step=\"1e-3\" output_step=\"0.01\"/>"
        "<block name=\"rho\" type=\"Constant\"><param name=\"value\" value=\"0.4\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"body\" type=\"RigidBodyPitch\"><param name=\"mass\" value=\"mu*L\"/>"
        "<param name=\"Iyy\" value=\"mu*L^3/12\"/><param name=\"u0\" value=\"300\"/>"
        "<param name=\"w0\" value=\"300*tan(0.02)\"/></block>"
        "<block name=\"qbar\" type=\"DynamicPressure\"/>"
        "<block name=\"aero\" type=\"DistributedAero\"><param name=\"stations\" value=\"st\"/>"
        "<param name=\"cn\" value=\"[0.5 0.02*ones(1,36) 0.1 0.3 0.6]\"/>"
        "<param name=\"S_ref\" value=\"7\"/><param name=\"x_cg\" value=\"L/2\"/></block>"
        "<block name=\"bp\" type=\"FlexBeam\"><param name=\"stations\" value=\"st\"/>"
        "<param name=\"mass_per_length\" value=\"mu*ones(1,%d)\"/>"
        "<param name=\"EI\" value=\"EI*ones(1,%d)\"/><param name=\"modes\" value=\"3\"/>"
        "<param name=\"modal_damping\" value=\"0.01\"/><param name=\"eta0\" value=\"[1 0 0]\"/>"
        "<param name=\"sensor_stations\" value=\"[3 20]\"/></block>"
        "<block name=\"gyro\" type=\"RateGyro\"/>"
        "<block name=\"att\" type=\"IntegratingGyro\"/>"
        "<block name=\"acc\" type=\"Accelerometer\"><param name=\"x_sensor\" value=\"20\"/>"
        "<param name=\"x_cg\" value=\"L/2\"/><param name=\"channel\" value=\"2\"/></block>"
        "<connect from=\"rho.y\" to=\"qbar.rho\"/><connect from=\"body.V\" to=\"qbar.V aero.V\"/>"
        "<connect from=\"qbar.q\" to=\"aero.qbar\"/><connect from=\"body.alpha\" "
        "to=\"aero.alpha\"/><connect from=\"body.q\" to=\"aero.q gyro.q\"/>"
        "<connect from=\"zero.y\" to=\"aero.We body.Fx\"/>"
        "<connect from=\"aero.Fz\" to=\"body.Fz\"/><connect from=\"aero.My\" to=\"body.My\"/>"
        "<connect from=\"aero.F\" to=\"bp.f\"/><connect from=\"bp.w_dot\" to=\"aero.w_dot\"/>"
        "<connect from=\"bp.slope\" to=\"aero.slope\"/>"
        "<connect from=\"bp.slope_rate_s\" to=\"gyro.slope_rate\"/>"
        "<connect from=\"body.theta\" to=\"att.theta\"/><connect from=\"bp.slope_s\" "
        "to=\"att.slope\"/><connect from=\"body.a_z\" to=\"acc.a_z\"/>"
        "<connect from=\"body.q_dot\" to=\"acc.q_dot\"/><connect from=\"bp.w_ddot_s\" "
        "to=\"acc.w_ddot\"/>"
        "<log signal=\"body.u\"/><log signal=\"body.w\"/><log signal=\"body.q\"/>"
        "<log signal=\"body.theta\"/><log signal=\"aero.Fz\"/><log signal=\"aero.My\"/>"
        "<log signal=\"gyro.y\"/><log signal=\"att.y\"/><log signal=\"acc.y\"/>"
        "<log signal=\"body.x_e\"/><log signal=\"body.z_e\"/><log signal=\"bp.eta\"/></diagram>",
        st, SYM_MU, SYM_EI, SYM_L, SN, SN);
    ok = run_xml(xml, tb);
    free(xml);
    return ok;
}

/* The two-plane vehicle flown in pitch against today's pitch-plane model of it. */
static void test_two_plane_vs_pitch_model(void)
{
    table p, o;
    /* Columns of the two-plane run (run_symmetric) matching each of run_pitch_only's. */
    static const int col[14] = {0,  2,  4,  7,  11,      13,          16,
                                19, 23, 24, 26, SY_ETAP, SY_ETAP + 1, SY_ETAP + 2};
    CHECK(run_symmetric("[300 0 300*tan(0.02)]", "[1 0 0]", "0", &p));
    CHECK(run_pitch_only(&o));
    CHECK(o.rows == 201 && p.rows == o.rows && o.width == 14 && p.width == SY_WIDTH);
    if (o.rows == 201 && p.rows == o.rows && o.width == 14 && p.width == SY_WIDTH) {
        double worst = 0;
        for (int c = 0; c < 14; c++) {
            double peak = 0, diff = 0;
            for (int r = 0; r < o.rows; r++) {
                peak = fmax(peak, fabs(at(&o, r, c)));
                diff = fmax(diff, fabs(at(&p, r, col[c]) - at(&o, r, c)));
            }
            CHECK(peak > 0);
            CHECK(diff <= 1e-9 * peak);
            worst = fmax(worst, diff / peak);
        }
        printf("two-plane vehicle in pitch vs the pitch-plane model: %.3g of the peak, 2 s\n",
               worst);
    }
    tbl_free(&p);
    tbl_free(&o);
}

/* ---- the 3-axis sensors' rigid terms --------------------------------------------------------- */

static void test_sensors3_hand(void)
{
    table tb;
    /* Rolled 90 deg (q = (cos 45, sin 45, 0, 0)): R_x(90) R_y(e) = R_z(e) R_x(90), so a
     * pitch-plane slope e = 0.01 turns the case about the inertial vertical: it reads
     * (90 deg, 0, 0.01) where adding e to the pitch angle would read (90 deg, 0.01, 0).
     * Accelerometer at 2 m ahead of the CG (x_cg 5, x_sensor 3) with Omega = (0.3, 0.4, 0.5),
     * Omega' = (0, 0.2, -0.1), a = (1, 2, 3), elastic (v'', w'') = (0.9, 0.7):
     *   x: 1 - (0.4^2 + 0.5^2) 2 = 0.18;  y: 2 + (-0.1) 2 + 0.3 0.4 2 + 0.9 = 2.94;
     *   z: 3 - 0.2 2 + 0.3 0.5 2 + 0.7 = 3.6.
     * Rate gyro with slope rates (pitch 0.05, yaw 0.07): (0.3, 0.45, 0.43). */
    const char *xml =
        "<diagram schema=\"1\" name=\"s3\"><simulation stop_time=\"1e-3\" solver=\"rk4\" "
        "step=\"1e-3\"/>"
        "<block name=\"quat\" type=\"Constant\"><param name=\"value\" value=\"[cos(pi/4) sin(pi/4) "
        "0 0]\"/></block>"
        "<block name=\"e\" type=\"Constant\"><param name=\"value\" value=\"[0.01 0.05 "
        "0.7]\"/></block>"
        "<block name=\"ey\" type=\"Constant\"><param name=\"value\" value=\"[0 0.07 "
        "0.9]\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"a\" type=\"Constant\"><param name=\"value\" value=\"[1 2 3]\"/></block>"
        "<block name=\"w\" type=\"Constant\"><param name=\"value\" value=\"[0.3 0.4 "
        "0.5]\"/></block>"
        "<block name=\"wd\" type=\"Constant\"><param name=\"value\" value=\"[0 0.2 "
        "-0.1]\"/></block>"
        "<block name=\"xcg\" type=\"Constant\"><param name=\"value\" value=\"5\"/></block>"
        "<block name=\"att\" type=\"IntegratingGyro3\"/>"
        "<block name=\"gyro\" type=\"RateGyro3\"><param name=\"channel\" value=\"2\"/></block>"
        "<block name=\"acc\" type=\"Accelerometer3\"><param name=\"x_sensor\" value=\"3\"/>"
        "<param name=\"channel\" value=\"3\"/></block>"
        "<block name=\"accb\" type=\"Accelerometer3\"><param name=\"x_sensor\" value=\"3\"/>"
        "<param name=\"channel\" value=\"3\"/><param name=\"bias\" value=\"[0.1 0.2 0.3]\"/>"
        "<param name=\"scale_factor\" value=\"2\"/></block>"
        "<connect from=\"quat.y\" to=\"att.quat\"/><connect from=\"e.y\" to=\"att.pitch_slope "
        "gyro.pitch_slope_rate acc.pitch_w_ddot accb.yaw_w_ddot\"/>"
        "<connect from=\"zero.y\" to=\"att.yaw_slope\"/>"
        "<connect from=\"ey.y\" to=\"gyro.yaw_slope_rate acc.yaw_w_ddot accb.pitch_w_ddot\"/>"
        "<connect from=\"w.y\" to=\"gyro.omega acc.omega accb.omega\"/>"
        "<connect from=\"a.y\" to=\"acc.a accb.a\"/><connect from=\"wd.y\" to=\"acc.omega_dot "
        "accb.omega_dot\"/><connect from=\"xcg.y\" to=\"acc.x_cg accb.x_cg\"/>"
        "<log signal=\"att.y\"/><log signal=\"gyro.y\"/><log signal=\"acc.y\"/>"
        "<log signal=\"accb.y\"/></diagram>";
    CHECK(run_xml(xml, &tb));
    CHECK(tb.rows >= 1 && tb.width == 12);
    if (tb.rows >= 1 && tb.width == 12) {
        const double att[3] = {AERO_PI / 2, 0.0, 0.01}, gyro[3] = {0.3, 0.45, 0.43};
        const double acc[3] = {0.18, 2.94, 3.6};
        /* accb swaps the elastic inputs: y 2 - 0.2 + 0.24 + 0.7 = 2.74, z 3 - 0.4 + 0.3 + 0.9 =
         * 3.8; then 2 (.) + bias. */
        const double accb[3] = {2 * 0.18 + 0.1, 2 * 2.74 + 0.2, 2 * 3.8 + 0.3};
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(at(&tb, 0, k), att[k], 1e-15);
            CHECK_NEAR(at(&tb, 0, 3 + k), gyro[k], 1e-15);
            CHECK_NEAR(at(&tb, 0, 6 + k), acc[k], 1e-14);
            CHECK_NEAR(at(&tb, 0, 9 + k), accb[k], 1e-14);
        }
    }
    tbl_free(&tb);
}

/* The three axes draw independent noise, each held like the single-axis sensors'. */
static void test_sensors3_noise(void)
{
    table tb;
    const char *xml =
        "<diagram schema=\"1\" name=\"n3\"><simulation stop_time=\"20\" solver=\"rk4\" "
        "step=\"1e-3\" output_step=\"0.01\"/>"
        "<block name=\"z3\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0]\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"g\" type=\"RateGyro3\"><param name=\"noise_density\" value=\"0.1\"/>"
        "<param name=\"noise_sample_time\" value=\"0.01\"/></block>"
        "<connect from=\"z3.y\" to=\"g.omega\"/><connect from=\"zero.y\" to=\"g.pitch_slope_rate "
        "g.yaw_slope_rate\"/>"
        "<log signal=\"g.y\"/></diagram>";
    CHECK(run_xml(xml, &tb));
    CHECK(tb.rows == 2001 && tb.width == 3);
    if (tb.rows == 2001 && tb.width == 3) {
        double s[3] = {0}, c01 = 0, c12 = 0;
        for (int r = 0; r < tb.rows; r++) {
            for (int k = 0; k < 3; k++) {
                s[k] += at(&tb, r, k) * at(&tb, r, k);
            }
            c01 += at(&tb, r, 0) * at(&tb, r, 1);
            c12 += at(&tb, r, 1) * at(&tb, r, 2);
        }
        /* Variance sigma_d^2 / h = 1 per axis; correlations near 0 (4 / sqrt(n)). */
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(s[k] / tb.rows, 1.0, 4.0 * sqrt(2.0 / tb.rows));
        }
        CHECK(fabs(c01 / tb.rows) < 4.0 / sqrt(tb.rows));
        CHECK(fabs(c12 / tb.rows) < 4.0 / sqrt(tb.rows));
    }
    tbl_free(&tb);
}

/* Bad parameters and widths: a positioned message naming the block, no run. */
static void test_bad_input(void)
{
    static const struct {
        const char *block, *expect;
    } cases[] = {
        {"<block name=\"b\" type=\"DistributedAero3D\"><param name=\"stations\" value=\"[0 1 2]\"/>"
         "<param name=\"cn\" value=\"1\"/><param name=\"cn_yaw\" value=\"[1 2]\"/></block>",
         "cn_yaw"},
        {"<block name=\"b\" type=\"DistributedAero3D\"><param name=\"stations\" value=\"[0 2 1]\"/>"
         "<param name=\"cn\" value=\"1\"/></block>",
         "stations"},
        {"<block name=\"b\" type=\"Accelerometer3\"><param name=\"x_sensor\" value=\"[1 2]\"/>"
         "</block>",
         "x_sensor"},
        {"<block name=\"b\" type=\"RateGyro3\"><param name=\"bias\" value=\"[1 2]\"/></block>",
         "bias"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char xml[4096], msg[1024];
        lb_diag d;
        table tb;
        snprintf(xml, sizeof xml,
                 "<diagram schema=\"1\" name=\"bad\"><simulation stop_time=\"1e-3\"/>%s</diagram>",
                 cases[k].block);
        lb_diag_clear(&d);
        CHECK(lb_test_run(xml, NULL, NULL, &tb, NULL, &d) != LB_OK);
        lb_diag_format(&d, msg, sizeof msg);
        CHECK(strstr(msg, cases[k].expect) != NULL && strstr(msg, "'b'") != NULL);
        tbl_free(&tb);
    }
    /* A scalar where the rates need 3 values: the width error names both ends. */
    {
        char msg[1024];
        lb_diag d;
        table tb;
        const char *xml =
            "<diagram schema=\"1\" name=\"bad\"><simulation stop_time=\"1e-3\"/>"
            "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"g\" type=\"RateGyro3\"/>"
            "<connect from=\"z.y\" to=\"g.omega g.pitch_slope_rate g.yaw_slope_rate\"/></diagram>";
        lb_diag_clear(&d);
        CHECK(lb_test_run(xml, NULL, NULL, &tb, NULL, &d) != LB_OK);
        lb_diag_format(&d, msg, sizeof msg);
        CHECK(strstr(msg, "g.omega") != NULL && strstr(msg, "width 3") != NULL);
        printf("bad width: %s\n", msg);
        tbl_free(&tb);
    }
    /* A zero quaternion is no attitude: the run stops with a message, not NaN readings. */
    {
        char msg[1024];
        lb_diag d;
        table tb;
        const char *xml =
            "<diagram schema=\"1\" name=\"bad\"><simulation stop_time=\"1e-3\"/>"
            "<block name=\"q\" type=\"Constant\"><param name=\"value\" value=\"[0 0 0 "
            "0]\"/></block>"
            "<block name=\"z\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
            "<block name=\"g\" type=\"IntegratingGyro3\"/>"
            "<connect from=\"q.y\" to=\"g.quat\"/>"
            "<connect from=\"z.y\" to=\"g.pitch_slope g.yaw_slope\"/><log "
            "signal=\"g.y\"/></diagram>";
        lb_diag_clear(&d);
        CHECK(lb_test_run(xml, NULL, NULL, &tb, NULL, &d) != LB_OK);
        lb_diag_format(&d, msg, sizeof msg);
        CHECK(strstr(msg, "'quat'") != NULL && strstr(msg, "no attitude") != NULL);
        printf("zero quaternion: %s\n", msg);
        tbl_free(&tb);
    }
}

int main(void)
{
    test_beta_hand();
    test_pitch_matches_distributed_aero();
    test_vehicle_pitch_plane();
    test_symmetric_planes();
    test_two_plane_vs_pitch_model();
    test_sensors3_hand();
    test_sensors3_noise();
    test_bad_input();
    return lb_test_report("aero_planes");
}
