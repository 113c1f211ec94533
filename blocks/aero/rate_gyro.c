/*
 * The rate gyros (docs/physics/sensors.md), reading the rigid body rate plus the local rotation
 * rate of the elastic line at the gyro's station:
 *  - RateGyro, one axis in the pitch plane: truth = q + w'_t(x_s);
 *  - RateGyro3, three body axes: truth = (p, q + w'_t(x_s), r - v'_t(x_s)), w the pitch-plane
 *    and v the yaw-plane elastic line (a positive yaw-plane slope dv/ds turns the centerline
 *    nose-left, a negative rotation about +z: conventions.md).
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/sensor_common.h"

enum { I_Q = 0, I_SLOPE_RATE, N_INPUTS };
enum { I3_OMEGA = 0, I3_PITCH, I3_YAW, N3_INPUTS };
enum { P_BASE = 0 };

static lb_status rate_gyro_setup(lb_setup *s)
{
    return lb__aero_sensor_setup(s, P_BASE, I_SLOPE_RATE);
}

/* The elastic slope is the local nose-up rotation (conventions.md), so its rate adds to q. */
static double rate_gyro_truth(const lb_block *b)
{
    return b->u[I_Q][0] + lb__aero_sensor_elastic(b, P_BASE, I_SLOPE_RATE);
}

static lb_status rate_gyro_outputs(lb_block *b)
{
    lb__aero_sensor_outputs(b, P_BASE, b->n_x > 0 ? 0.0 : rate_gyro_truth(b));
    return LB_OK;
}

static lb_status rate_gyro_derivatives(lb_block *b)
{
    lb__aero_sensor_derivatives(b, P_BASE, rate_gyro_truth(b));
    return LB_OK;
}

/* ---- RateGyro3 ------------------------------------------------------------------------------- */

static lb_status rate_gyro3_setup(lb_setup *s)
{
    static const int width[N3_INPUTS] = {3, 0, 0};
    return lb__aero_sensor_setup_axes(s, P_BASE, 3, width);
}

static void rate_gyro3_truth(const lb_block *b, double *truth)
{
    const double *w = b->u[I3_OMEGA];
    truth[0] = w[0];
    truth[1] = w[1] + lb__aero_sensor_elastic(b, P_BASE, I3_PITCH);
    truth[2] = w[2] - lb__aero_sensor_elastic(b, P_BASE, I3_YAW);
}

static lb_status rate_gyro3_outputs(lb_block *b)
{
    double truth[3];
    if (b->n_x == 0) {
        rate_gyro3_truth(b, truth);
    }
    lb__aero_sensor_outputs_axes(b, P_BASE, 3, b->n_x == 0 ? truth : NULL);
    return LB_OK;
}

static lb_status rate_gyro3_derivatives(lb_block *b)
{
    double truth[3];
    rate_gyro3_truth(b, truth);
    lb__aero_sensor_derivatives_axes(b, P_BASE, 3, truth);
    return LB_OK;
}

/* ---- descriptors ----------------------------------------------------------------------------- */

static const lb_port_decl rate_gyro_in[] = {
    {"q", "Rigid-body pitch rate (rad/s), nose-up (RigidBodyPitch.q)."},
    {"slope_rate", "Elastic slope rate at the gyro station (rad/s): FlexBeam.slope_rate_s; "
                   "element `channel` is read."},
};
static const lb_port_decl rate_gyro_out[] = {{"y", "Measured pitch rate (rad/s)."}};
static const lb_param_decl rate_gyro_params[] = {LB__AERO_SENSOR_PARAMS};

const lb_block_type lb_block_RateGyro = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RateGyro",
    .version = 1,
    .doc = "A pitch rate gyro at a station: reads q plus the elastic slope rate at its station "
           "(from FlexBeam.slope_rate_s), through ideal, first- or second-order dynamics, with "
           "scale factor, bias, seeded band-limited noise and quantization. See "
           "docs/physics/sensors.md.",
    .inputs = rate_gyro_in,
    .n_inputs = N_INPUTS,
    .outputs = rate_gyro_out,
    .n_outputs = 1,
    .params = rate_gyro_params,
    .n_params = LB__AERO_SENSOR_N_PARAMS,
    .setup = rate_gyro_setup,
    .init = lb__aero_sensor_init,
    .output = rate_gyro_outputs,
    .derivatives = rate_gyro_derivatives,
};

static const lb_port_decl rate_gyro3_in[] = {
    {"omega", "Rigid-body rates (p, q, r) in body axes (rad/s): RigidBody6DOF.omega."},
    {"pitch_slope_rate", "Pitch-plane elastic slope rate dw'/dt at the gyro station (rad/s): "
                         "FlexBeam.slope_rate_s of the pitch-plane beam; element `channel`."},
    {"yaw_slope_rate", "Yaw-plane elastic slope rate dv'/dt at the gyro station (rad/s): "
                       "FlexBeam.slope_rate_s of the yaw-plane beam; element `channel`."},
};
static const lb_port_decl rate_gyro3_out[] = {
    {"y", "Measured body rates (p, q + dw'/dt, r - dv'/dt) of the gyro case (rad/s)."}};

const lb_block_type lb_block_RateGyro3 = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RateGyro3",
    .version = 1,
    .doc = "A 3-axis rate gyro at a station of the flexible body: reads the body rates plus the "
           "local rotation rates of both bending planes, (p, q + dw'/dt, r - dv'/dt) (the "
           "pitch-plane slope turns the centerline nose-up, the yaw-plane slope nose-left), each "
           "axis through ideal, first- or second-order dynamics with scale factor, bias, its own "
           "seeded band-limited noise stream and quantization. See docs/physics/sensors.md.",
    .inputs = rate_gyro3_in,
    .n_inputs = N3_INPUTS,
    .outputs = rate_gyro3_out,
    .n_outputs = 1,
    .params = rate_gyro_params,
    .n_params = LB__AERO_SENSOR_N_PARAMS,
    .setup = rate_gyro3_setup,
    .init = lb__aero_sensor_init,
    .output = rate_gyro3_outputs,
    .derivatives = rate_gyro3_derivatives,
};
