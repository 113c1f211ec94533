/*
 * RateGyro, IntegratingGyro and Accelerometer (docs/physics/sensors.md), through diagrams:
 *  - a free–free beam vibrating in mode 1: a rate gyro at x/L = 0.5 (zero slope) sees no mode-1
 *    rotation, an accelerometer at the node x/L = 0.2242 sees no mode-1 translation, while sensors
 *    at the nose see both (VALIDATION.md);
 *  - the centre of percussion: after a lateral force F at l_c behind the CG, a_z vanishes at
 *    x = I_yy / (m l_c) ahead of the CG (VALIDATION.md), and reads F/m at the CG;
 *  - first- and second-order dynamics against the closed-form step responses (VALIDATION.md);
 *  - scale factor, bias and quantization exactly; the held band-limited noise has variance
 *    sigma_d^2 / h (VALIDATION.md, disturbances), is held over h and is reproducible.
 */
#include <math.h>

#include "aero_run.h"
#include "testlib.h"

static void test_mode1_sensors(void)
{
    enum { N = 40 };
    char st[2048], xml[16384];
    double s[N];
    table tb;
    for (int i = 0; i < N; i++) {
        s[i] = (double)i / (N - 1);
    }
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"mode1\">"
        "<simulation stop_time=\"0.5\" solver=\"rk4\" step=\"1e-3\" output_step=\"1e-3\"/>"
        "<block name=\"load\" type=\"Constant\"><param name=\"value\" "
        "value=\"zeros(1,%d)\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"beam\" type=\"FlexBeam\">"
        "<param name=\"stations\" value=\"%s\"/><param name=\"mass_per_length\" "
        "value=\"ones(1,%d)\"/>"
        "<param name=\"EI\" value=\"ones(1,%d)\"/><param name=\"modes\" value=\"3\"/>"
        "<param name=\"eta0\" value=\"[1 0 0]\"/>"
        "<param name=\"sensor_stations\" value=\"[0.2242 0.5 0.7758 0]\"/></block>"
        "<block name=\"gyro_mid\" type=\"RateGyro\"><param name=\"channel\" value=\"2\"/></block>"
        "<block name=\"gyro_nose\" type=\"RateGyro\"><param name=\"channel\" value=\"4\"/></block>"
        "<block name=\"att_mid\" type=\"IntegratingGyro\"><param name=\"channel\" "
        "value=\"2\"/></block>"
        "<block name=\"acc_node\" type=\"Accelerometer\"><param name=\"x_sensor\" "
        "value=\"0.2242\"/>"
        "<param name=\"x_cg\" value=\"0.5\"/><param name=\"channel\" value=\"1\"/></block>"
        "<block name=\"acc_nose\" type=\"Accelerometer\"><param name=\"x_sensor\" value=\"0\"/>"
        "<param name=\"x_cg\" value=\"0.5\"/><param name=\"channel\" value=\"4\"/></block>"
        "<connect from=\"load.y\" to=\"beam.f\"/>"
        "<connect from=\"zero.y\" to=\"gyro_mid.q\"/><connect from=\"beam.slope_rate_s\" "
        "to=\"gyro_mid.slope_rate\"/>"
        "<connect from=\"zero.y\" to=\"gyro_nose.q\"/><connect from=\"beam.slope_rate_s\" "
        "to=\"gyro_nose.slope_rate\"/>"
        "<connect from=\"zero.y\" to=\"att_mid.theta\"/><connect from=\"beam.slope_s\" "
        "to=\"att_mid.slope\"/>"
        "<connect from=\"zero.y\" to=\"acc_node.a_z\"/><connect from=\"zero.y\" "
        "to=\"acc_node.q_dot\"/>"
        "<connect from=\"beam.w_ddot_s\" to=\"acc_node.w_ddot\"/>"
        "<connect from=\"zero.y\" to=\"acc_nose.a_z\"/><connect from=\"zero.y\" "
        "to=\"acc_nose.q_dot\"/>"
        "<connect from=\"beam.w_ddot_s\" to=\"acc_nose.w_ddot\"/>"
        "<log signal=\"gyro_mid.y\"/><log signal=\"gyro_nose.y\"/><log signal=\"att_mid.y\"/>"
        "<log signal=\"acc_node.y\"/><log signal=\"acc_nose.y\"/>"
        "</diagram>",
        N, vec(st, sizeof st, s, N), N, N);
    CHECK(run_xml(xml, &tb));
    double mid = 0, nose = 0, att = 0, node = 0, anose = 0;
    for (int r = 0; r < tb.rows; r++) {
        mid = fmax(mid, fabs(at(&tb, r, 0)));
        nose = fmax(nose, fabs(at(&tb, r, 1)));
        att = fmax(att, fabs(at(&tb, r, 2)));
        node = fmax(node, fabs(at(&tb, r, 3)));
        anose = fmax(anose, fabs(at(&tb, r, 4)));
    }
    printf("mode 1: gyro |y| max at x/L = 0.5: %.2e (nose %.3g); accelerometer at the node: "
           "%.2e (nose %.3g)\n",
           mid, nose, node, anose);
    CHECK(tb.rows == 501);
    CHECK(nose > 1.0);
    CHECK(anose > 100.0);
    CHECK(mid < 1e-10 * nose); /* zero slope at mid-length, exact by symmetry */
    CHECK(att < 1e-12);
    CHECK(node < 2e-3 * anose); /* the node of the lumped, splined shape is O(h^2) off */
    tbl_free(&tb);
}

/* Centre of percussion, with RigidBodyPitch feeding two accelerometers. */
static void test_centre_of_percussion(void)
{
    /* m = 1000 kg, Iyy = 2e5 kg m^2, a lateral force F = 5000 N at l_c = 20 m behind the CG
     * (My = F l_c, conventions.md): x_cop = Iyy / (m l_c) = 10 m ahead of the CG, i.e. station
     * 30 - 10 = 20 m with the CG at station 30. */
    const char *xml =
        "<diagram schema=\"1\" name=\"cop\">"
        "<simulation stop_time=\"0.1\" solver=\"rk4\" step=\"1e-3\" output_step=\"0.01\"/>"
        "<block name=\"Fx\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"Fz\" type=\"Step\"><param name=\"after\" value=\"5000\"/></block>"
        "<block name=\"My\" type=\"Gain\"><param name=\"K\" value=\"20\"/></block>"
        "<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
        "<block name=\"body\" type=\"RigidBodyPitch\"><param name=\"mass\" value=\"1000\"/>"
        "<param name=\"Iyy\" value=\"2e5\"/></block>"
        "<block name=\"cop\" type=\"Accelerometer\"><param name=\"x_sensor\" value=\"20\"/>"
        "<param name=\"x_cg\" value=\"30\"/></block>"
        "<block name=\"cg\" type=\"Accelerometer\"><param name=\"x_sensor\" value=\"30\"/>"
        "<param name=\"x_cg\" value=\"30\"/></block>"
        "<connect from=\"Fx.y\" to=\"body.Fx\"/><connect from=\"Fz.y\" to=\"body.Fz\"/>"
        "<connect from=\"Fz.y\" to=\"My.u\"/><connect from=\"My.y\" to=\"body.My\"/>"
        "<connect from=\"body.a_z\" to=\"cop.a_z\"/><connect from=\"body.q_dot\" to=\"cop.q_dot\"/>"
        "<connect from=\"zero.y\" to=\"cop.w_ddot\"/>"
        "<connect from=\"body.a_z\" to=\"cg.a_z\"/><connect from=\"body.q_dot\" to=\"cg.q_dot\"/>"
        "<connect from=\"zero.y\" to=\"cg.w_ddot\"/>"
        "<log signal=\"cop.y\"/><log signal=\"cg.y\"/>"
        "</diagram>";
    table tb;
    CHECK(run_xml(xml, &tb));
    CHECK(tb.rows == 11);
    if (tb.rows > 1) {
        CHECK_NEAR(at(&tb, 1, 0), 0.0, 1e-12);
        CHECK_NEAR(at(&tb, 1, 1), 5.0, 1e-12);
    }
    tbl_free(&tb);
}

/* A rate gyro driven by q from `source`, read with the given sensor parameters. */
static int run_gyro(const char *source, const char *params, double stop, double out_step, table *tb)
{
    char xml[4096];
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"gyro\">"
             "<simulation stop_time=\"%g\" solver=\"rk4\" step=\"1e-3\" output_step=\"%g\"/>"
             "%s<block name=\"zero\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>"
             "<block name=\"g\" type=\"RateGyro\">%s</block>"
             "<connect from=\"src.y\" to=\"g.q\"/><connect from=\"zero.y\" to=\"g.slope_rate\"/>"
             "<log signal=\"g.y\"/><log signal=\"src.y\"/>"
             "</diagram>",
             stop, out_step, source, params);
    return run_xml(xml, tb);
}

static void test_dynamics(void)
{
    const char *step = "<block name=\"src\" type=\"Step\"/>";
    table tb;
    double worst = 0;
    CHECK(run_gyro(step, "<param name=\"bandwidth\" value=\"10\"/>", 1.0, 0.01, &tb));
    for (int r = 0; r < tb.rows; r++) {
        worst = fmax(worst, fabs(at(&tb, r, 0) - (1 - exp(-10 * tb.t[r]))));
    }
    CHECK(tb.rows == 101);
    CHECK(worst < 1e-9); /* first-order lag, RK4 at h = 1e-3 */
    tbl_free(&tb);
    worst = 0;
    CHECK(run_gyro(
        step, "<param name=\"bandwidth\" value=\"10\"/><param name=\"damping\" value=\"0.5\"/>",
        1.0, 0.01, &tb));
    for (int r = 0; r < tb.rows; r++) {
        /* VALIDATION.md: 1 - exp(-zeta wn t) / sqrt(1 - zeta^2) sin(wd t + acos zeta). */
        double z = 0.5, wn = 10, wd = wn * sqrt(1 - z * z), t = tb.t[r];
        double ref = 1 - exp(-z * wn * t) / sqrt(1 - z * z) * sin(wd * t + acos(z));
        worst = fmax(worst, fabs(at(&tb, r, 0) - ref));
    }
    CHECK(tb.rows == 101);
    CHECK(worst < 1e-9);
    tbl_free(&tb);
}

static void test_reading_chain(void)
{
    const char *ramp = "<block name=\"src\" type=\"Ramp\"/>";
    table tb;
    int bad = 0;
    CHECK(run_gyro(
        ramp,
        "<param name=\"scale_factor\" value=\"1.02\"/><param name=\"bias\" value=\"0.01\"/>"
        "<param name=\"quantization\" value=\"0.05\"/>",
        2.0, 0.01, &tb));
    for (int r = 0; r < tb.rows; r++) {
        double t = at(&tb, r, 1);
        bad += at(&tb, r, 0) != 0.05 * round((1.02 * t + 0.01) / 0.05);
    }
    CHECK(tb.rows == 201);
    CHECK(bad == 0);
    tbl_free(&tb);
}

static void test_noise(void)
{
    const char *zero =
        "<block name=\"src\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>";
    const char *p = "<param name=\"noise_density\" value=\"0.1\"/>"
                    "<param name=\"noise_sample_time\" value=\"0.01\"/>";
    table a, b;
    double sum = 0, sq = 0;
    int n = 0, held = 1, same = 1;
    CHECK(run_gyro(zero, p, 100.0, 0.005, &a));
    CHECK(run_gyro(zero, p, 100.0, 0.005, &b));
    for (int r = 0; r + 1 < a.rows; r += 2) {
        /* Rows 2k and 2k + 1 (t = 0.01 k and 0.01 k + 0.005) lie in the same hold period. */
        held &= at(&a, r, 0) == at(&a, r + 1, 0);
        sum += at(&a, r, 0);
        sq += at(&a, r, 0) * at(&a, r, 0);
        n++;
    }
    for (int r = 0; r < a.rows && r < b.rows; r++) {
        same &= at(&a, r, 0) == at(&b, r, 0);
    }
    double mean = sum / n, var = sq / n - mean * mean;
    printf("noise: %d samples, mean %.4f, variance %.4f (expected sigma_d^2 / h = 1)\n", n, mean,
           var);
    CHECK(a.rows == 20001 && b.rows == a.rows);
    CHECK(held);
    CHECK(same);
    CHECK(fabs(mean) < 4.0 / sqrt(n)); /* 4 standard errors */
    CHECK_NEAR(var, 1.0, 4.0 * sqrt(2.0 / n));
    tbl_free(&a);
    tbl_free(&b);
}

int main(void)
{
    test_mode1_sensors();
    test_centre_of_percussion();
    test_dynamics();
    test_reading_chain();
    test_noise();
    return lb_test_report("aero_sensors");
}
