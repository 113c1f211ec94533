/*
 * The integrating (attitude) gyros (docs/physics/sensors.md), reading the attitude of the gyro
 * case: the rigid attitude turned by the local rotation of the elastic line at its station.
 *  - IntegratingGyro, the pitch plane: truth = theta + w'(x_s);
 *  - IntegratingGyro3: the 3-2-1 Euler angles of the case, whose attitude is the body's (a
 *    quaternion) followed by the elastic rotation vector (0, w'(x_s), -v'(x_s)) in body axes.
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/sensor_common.h"

#include <math.h>

enum { I_THETA = 0, I_SLOPE, N_INPUTS };
enum { I3_QUAT = 0, I3_PITCH, I3_YAW, N3_INPUTS };
enum { P_BASE = 0 };

static lb_status integrating_gyro_setup(lb_setup *s)
{
    return lb__aero_sensor_setup(s, P_BASE, I_SLOPE);
}

/* The elastic slope is the local nose-up rotation (conventions.md), so it adds to theta. */
static double integrating_gyro_truth(const lb_block *b)
{
    return b->u[I_THETA][0] + lb__aero_sensor_elastic(b, P_BASE, I_SLOPE);
}

static lb_status integrating_gyro_outputs(lb_block *b)
{
    lb__aero_sensor_outputs(b, P_BASE, b->n_x > 0 ? 0.0 : integrating_gyro_truth(b));
    return LB_OK;
}

static lb_status integrating_gyro_derivatives(lb_block *b)
{
    lb__aero_sensor_derivatives(b, P_BASE, integrating_gyro_truth(b));
    return LB_OK;
}

/* ---- IntegratingGyro3 ------------------------------------------------------------------------ */

static lb_status integrating_gyro3_setup(lb_setup *s)
{
    static const int width[N3_INPUTS] = {4, 0, 0};
    return lb__aero_sensor_setup_axes(s, P_BASE, 3, width);
}

/* The case attitude q_b * q_e, q_e the rotation by the vector e (body axes), then its 3-2-1 Euler
 * angles by the formula RigidBody6DOF.euler uses (so a rigid gyro reads exactly that output). */
static lb_status integrating_gyro3_truth(const lb_block *b, double *e)
{
    const double *p = b->u[I3_QUAT];
    double ev[3] = {0.0, lb__aero_sensor_elastic(b, P_BASE, I3_PITCH),
                    -lb__aero_sensor_elastic(b, P_BASE, I3_YAW)};
    double angle = sqrt(ev[1] * ev[1] + ev[2] * ev[2]);
    double qe[4] = {1.0, 0.0, 0.0, 0.0}, q[4], n, a, bb, c, d, sp;
    if (angle > 0.0) {
        double k = sin(0.5 * angle) / angle;
        qe[0] = cos(0.5 * angle);
        qe[2] = k * ev[1];
        qe[3] = k * ev[2];
    }
    q[0] = p[0] * qe[0] - p[1] * qe[1] - p[2] * qe[2] - p[3] * qe[3];
    q[1] = p[0] * qe[1] + p[1] * qe[0] + p[2] * qe[3] - p[3] * qe[2];
    q[2] = p[0] * qe[2] - p[1] * qe[3] + p[2] * qe[0] + p[3] * qe[1];
    q[3] = p[0] * qe[3] + p[1] * qe[2] - p[2] * qe[1] + p[3] * qe[0];
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 0.0) || !isfinite(n)) {
        b->host->log(b->host->data, LB_LOG_ERROR,
                     "input 'quat' = (%g, %g, %g, %g) at t = %.17g is no attitude (connect "
                     "RigidBody6DOF.quat)",
                     p[0], p[1], p[2], p[3], b->t);
        return LB_ERROR;
    }
    a = q[0] / n;
    bb = q[1] / n;
    c = q[2] / n;
    d = q[3] / n;
    sp = 2.0 * (a * c - d * bb);
    e[0] = atan2(2.0 * (a * bb + c * d), 1.0 - 2.0 * (bb * bb + c * c));
    e[1] = asin(sp > 1.0 ? 1.0 : (sp < -1.0 ? -1.0 : sp));
    e[2] = atan2(2.0 * (a * d + bb * c), 1.0 - 2.0 * (c * c + d * d));
    return LB_OK;
}

static lb_status integrating_gyro3_outputs(lb_block *b)
{
    double truth[3];
    if (b->n_x == 0 && integrating_gyro3_truth(b, truth) != LB_OK) {
        return LB_ERROR;
    }
    lb__aero_sensor_outputs_axes(b, P_BASE, 3, b->n_x == 0 ? truth : NULL);
    return LB_OK;
}

static lb_status integrating_gyro3_derivatives(lb_block *b)
{
    double truth[3];
    if (integrating_gyro3_truth(b, truth) != LB_OK) {
        return LB_ERROR;
    }
    lb__aero_sensor_derivatives_axes(b, P_BASE, 3, truth);
    return LB_OK;
}

/* ---- descriptors ----------------------------------------------------------------------------- */

static const lb_port_decl integrating_gyro_in[] = {
    {"theta", "Rigid-body pitch attitude (rad), nose-up (RigidBodyPitch.theta)."},
    {"slope", "Elastic slope at the gyro station (rad): FlexBeam.slope_s; element `channel` "
              "is read."},
};
static const lb_port_decl integrating_gyro_out[] = {{"y", "Measured pitch attitude (rad)."}};
static const lb_param_decl integrating_gyro_params[] = {LB__AERO_SENSOR_PARAMS};

const lb_block_type lb_block_IntegratingGyro = {
    LB_BLOCK_TYPE_HEADER,
    .name = "IntegratingGyro",
    .version = 1,
    .doc = "An integrating (attitude) gyro at a station: reads theta plus the elastic slope at its "
           "station (from FlexBeam.slope_s), through ideal, first- or second-order dynamics, with "
           "scale factor, bias, seeded band-limited noise and quantization. See "
           "docs/physics/sensors.md.",
    .inputs = integrating_gyro_in,
    .n_inputs = N_INPUTS,
    .outputs = integrating_gyro_out,
    .n_outputs = 1,
    .params = integrating_gyro_params,
    .n_params = LB__AERO_SENSOR_N_PARAMS,
    .setup = integrating_gyro_setup,
    .init = lb__aero_sensor_init,
    .output = integrating_gyro_outputs,
    .derivatives = integrating_gyro_derivatives,
};

static const lb_port_decl integrating_gyro3_in[] = {
    {"quat", "Body attitude quaternion (q0..q3, scalar first, body to inertial): "
             "RigidBody6DOF.quat."},
    {"pitch_slope", "Pitch-plane elastic slope dw/ds at the gyro station (rad): FlexBeam.slope_s "
                    "of the pitch-plane beam; element `channel`."},
    {"yaw_slope", "Yaw-plane elastic slope dv/ds at the gyro station (rad): FlexBeam.slope_s of "
                  "the yaw-plane beam; element `channel`."},
};
static const lb_port_decl integrating_gyro3_out[] = {
    {"y", "Measured 3-2-1 Euler angles (roll, pitch, yaw) of the gyro case (rad)."}};

const lb_block_type lb_block_IntegratingGyro3 = {
    LB_BLOCK_TYPE_HEADER,
    .name = "IntegratingGyro3",
    .version = 1,
    .doc = "A 3-axis attitude gyro at a station of the flexible body: reads the 3-2-1 Euler angles "
           "of its case, the body attitude (quaternion) turned by the local elastic rotation "
           "(0, w', -v') of both bending planes; with no bending it reads RigidBody6DOF.euler. "
           "Each angle goes through ideal, first- or second-order dynamics with scale factor, "
           "bias, its own seeded noise stream and quantization. See docs/physics/sensors.md.",
    .inputs = integrating_gyro3_in,
    .n_inputs = N3_INPUTS,
    .outputs = integrating_gyro3_out,
    .n_outputs = 1,
    .params = integrating_gyro_params,
    .n_params = LB__AERO_SENSOR_N_PARAMS,
    .setup = integrating_gyro3_setup,
    .init = lb__aero_sensor_init,
    .output = integrating_gyro3_outputs,
    .derivatives = integrating_gyro3_derivatives,
};
