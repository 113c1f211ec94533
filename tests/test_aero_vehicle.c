/*
 * The test vehicle diagrams/vehicle_pitch.xml (docs/physics/test-vehicle.md): rigid body, two
 * bending modes, a slosh tank, gimballed engine, actuator, rate gyro and distributed aerodynamics
 * closed by a PD law. Checks what the closed loop must do physically:
 *  - the JSON twin gives bit-identical output;
 *  - stability: from an initial angle of attack the oscillatory parts (gyro signal, both bending
 *    modes, the slosh rate) decay, and attitude and angle of attack stay bounded;
 *  - trim: at the end the pitch moments balance (engine + aero + slosh ~ 0) with a near-zero
 *    rate, the engine holding the unstable airframe's aerodynamic moment;
 *  - the variable-step solver gives the same trajectory as rk4;
 *  - without the control law the statically unstable airframe diverges
 *    (mu_alpha > 0, docs/physics/test-vehicle.md).
 */
#include <math.h>

#include "aero_sim.h"
#include "testlib.h"

enum { C_THETA = 0, C_ALPHA, C_Q, C_DELTA, C_GYRO, C_ETA1, C_ETA2, C_PSI, C_PSI_DOT, C_AX, C_QBAR };
enum { C_MY_ENGINE = 11, C_MY_AERO, C_MY_SLOSH };

static const char *const extra_logs[] = {"engine.My", "aero.My", "slosh.My", NULL};

static double span(const table *tb, int col, double t0, double t1)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int r = 0; r < tb->rows; r++) {
        if (tb->t[r] >= t0 && tb->t[r] <= t1) {
            lo = fmin(lo, at(tb, r, col));
            hi = fmax(hi, at(tb, r, col));
        }
    }
    return hi - lo;
}

static void test_closed_loop(void)
{
    table xml, json, vs;
    const char *const dopri[] = {"@solver=dopri5", NULL};
    CHECK(run_file(LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml", NULL, extra_logs, &xml));
    CHECK(run_file(LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.json", NULL, extra_logs, &json));
    CHECK(xml.rows == 1001 && xml.width == 14);
    CHECK(json.rows == xml.rows && json.width == xml.width);
    if (xml.rows != 1001 || xml.width != 14 || json.rows != xml.rows) {
        tbl_free(&xml);
        tbl_free(&json);
        return;
    }
    CHECK(memcmp(xml.v, json.v, sizeof(double) * (size_t)(xml.rows * xml.width)) == 0);

    /* Bounded: the attitude and angle of attack stay within a few times the initial 0.02 rad. */
    for (int r = 0; r < xml.rows; r++) {
        CHECK(fabs(at(&xml, r, C_THETA)) < 0.05 && fabs(at(&xml, r, C_ALPHA)) < 0.05);
    }
    /* Stable: every oscillation has at least halved between the second second and the last. */
    {
        const int cols[] = {C_GYRO, C_ETA1, C_ETA2, C_PSI_DOT, C_Q};
        for (size_t k = 0; k < sizeof cols / sizeof cols[0]; k++) {
            double early = span(&xml, cols[k], 1, 2), late = span(&xml, cols[k], 9, 10);
            printf("column %d: peak-to-peak %.3g in [1, 2] s, %.3g in [9, 10] s\n", cols[k], early,
                   late);
            CHECK(late < 0.5 * early);
        }
    }
    /* Trim at the end: the engine balances the aerodynamic moment of the unstable airframe. */
    {
        int e = xml.rows - 1;
        double me = at(&xml, e, C_MY_ENGINE), ma = at(&xml, e, C_MY_AERO);
        double ms = at(&xml, e, C_MY_SLOSH);
        printf("trim at 10 s: engine %.1f + aero %.1f + slosh %.1f N m, q = %.3g rad/s\n", me, ma,
               ms, at(&xml, e, C_Q));
        CHECK(ma > 0 && me < 0);
        CHECK(fabs(me + ma + ms) < 0.02 * fabs(ma));
        CHECK(fabs(at(&xml, e, C_Q)) < 1e-3);
    }
    /* The adaptive solver agrees with rk4 at h = 1e-3. */
    CHECK(run_file(LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml", dopri, extra_logs, &vs));
    CHECK(vs.rows == xml.rows);
    if (vs.rows == xml.rows) {
        int e = xml.rows - 1;
        CHECK_NEAR(at(&vs, e, C_THETA), at(&xml, e, C_THETA), 1e-6);
        CHECK_NEAR(at(&vs, e, C_ALPHA), at(&xml, e, C_ALPHA), 1e-6);
        CHECK_NEAR(at(&vs, e, C_DELTA), at(&xml, e, C_DELTA), 1e-6);
        CHECK_NEAR(at(&vs, e, C_ETA1), at(&xml, e, C_ETA1), 1e-4);
    }
    tbl_free(&xml);
    tbl_free(&json);
    tbl_free(&vs);
}

static void test_open_loop_diverges(void)
{
    table tb;
    const char *const open[] = {"KP=0", "KD=0", "@stop_time=6", NULL};
    CHECK(run_file(LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml", open, NULL, &tb));
    CHECK(tb.rows == 601);
    if (tb.rows == 601) {
        printf("open loop: theta(6 s) = %.3g rad\n", at(&tb, 600, C_THETA));
        CHECK(fabs(at(&tb, 600, C_THETA)) > 0.5);
        CHECK(at(&tb, 600, C_DELTA) == 0.0);
    }
    tbl_free(&tb);
}

int main(void)
{
    test_closed_loop();
    test_open_loop_diverges();
    return lb_test_report("aero_vehicle");
}
