/*
 * The accelerometers at station x_sensor (docs/physics/sensors.md), r = x_cg - x_sensor ahead of
 * the CG, reading the CG acceleration, the rigid lever-arm terms and the local elastic
 * acceleration:
 *  - Accelerometer, body z in the pitch plane: truth = a_z - q' r + w''(x_sensor);
 *  - Accelerometer3, three body axes: truth = a + Omega' x rho + Omega x (Omega x rho)
 *    + (0, v'', w''), rho = (r, 0, 0), v the yaw-plane and w the pitch-plane elastic line.
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/sensor_common.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <string.h>

#include <math.h>

enum { I_AZ = 0, I_Q_DOT, I_W_DDOT, N_INPUTS };
enum { P_X_SENSOR = 0, P_X_CG, P_BASE, N_PARAMS = P_BASE + LB__AERO_SENSOR_N_PARAMS };
/* Accelerometer3: the CG is an input (it moves as propellant burns), the station a parameter. */
enum { I3_A = 0, I3_OMEGA, I3_OMEGA_DOT, I3_X_CG, I3_PITCH, I3_YAW, N3_INPUTS };
enum { P3_X_SENSOR = 0, P3_BASE, N3_PARAMS = P3_BASE + LB__AERO_SENSOR_N_PARAMS };

static lb_status check_stations(const lb_setup *s, int last)
{
    for (int p = P_X_SENSOR; p <= last; p++) {
        if (lb_param_numel(&s->params[p]) != 1 || !isfinite(s->params[p].v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar (a station, m)",
                                 s->type->params[p].name);
        }
    }
    return LB_OK;
}

static lb_status accelerometer_setup(lb_setup *s)
{
    if (check_stations(s, P_X_CG) != LB_OK) {
        return LB_ERROR;
    }
    return lb__aero_sensor_setup(s, P_BASE, I_W_DDOT);
}

/* A point r = x_cg - x_sensor ahead of the CG: (q' e_y) x (r e_x) = -q' r e_z. */
static double accelerometer_truth(const lb_block *b)
{
    double r = b->params[P_X_CG].v[0] - b->params[P_X_SENSOR].v[0];
    return b->u[I_AZ][0] - b->u[I_Q_DOT][0] * r + lb__aero_sensor_elastic(b, P_BASE, I_W_DDOT);
}

static lb_status accelerometer_outputs(lb_block *b)
{
    lb__aero_sensor_outputs(b, P_BASE, b->n_x > 0 ? 0.0 : accelerometer_truth(b));
    return LB_OK;
}

static lb_status accelerometer_derivatives(lb_block *b)
{
    lb__aero_sensor_derivatives(b, P_BASE, accelerometer_truth(b));
    return LB_OK;
}

/* ---- Accelerometer3 -------------------------------------------------------------------------- */

static lb_status accelerometer3_setup(lb_setup *s)
{
    static const int width[N3_INPUTS] = {3, 3, 3, 1, 0, 0};
    if (check_stations(s, P3_X_SENSOR) != LB_OK) {
        return LB_ERROR;
    }
    return lb__aero_sensor_setup_axes(s, P3_BASE, 3, width);
}

/* rho = (l, 0, 0), l = x_cg - x_sensor: with the rates (p, q, r), Omega' x rho = (0, r' l, -q' l)
 * and Omega x (Omega x rho) = (-(q^2 + r^2) l, p q l, p r l). The z row keeps the single-axis
 * Accelerometer's order of operations, so in the pitch plane (p = 0) the two read the same bits. */
static void accelerometer3_truth(const lb_block *b, double *truth)
{
    const double *a = b->u[I3_A], *w = b->u[I3_OMEGA], *wd = b->u[I3_OMEGA_DOT];
    double l = b->u[I3_X_CG][0] - b->params[P3_X_SENSOR].v[0];
    truth[0] = a[0] - (w[1] * w[1] + w[2] * w[2]) * l;
    truth[1] = a[1] + wd[2] * l + w[0] * w[1] * l + lb__aero_sensor_elastic(b, P3_BASE, I3_YAW);
    truth[2] = a[2] - wd[1] * l + w[0] * w[2] * l + lb__aero_sensor_elastic(b, P3_BASE, I3_PITCH);
}

static lb_status accelerometer3_outputs(lb_block *b)
{
    double truth[3];
    if (b->n_x == 0) {
        accelerometer3_truth(b, truth);
    }
    lb__aero_sensor_outputs_axes(b, P3_BASE, 3, b->n_x == 0 ? truth : NULL);
    return LB_OK;
}

static lb_status accelerometer3_derivatives(lb_block *b)
{
    double truth[3];
    accelerometer3_truth(b, truth);
    lb__aero_sensor_derivatives_axes(b, P3_BASE, 3, truth);
    return LB_OK;
}

/* ---- descriptors ----------------------------------------------------------------------------- */

static const lb_port_decl accelerometer_in[] = {
    {"a_z", "CG acceleration along body z (m/s^2), down positive: RigidBodyPitch.a_z (Fz/m); "
            "subtract gravity first if Fz includes it, to read specific force."},
    {"q_dot", "Pitch angular acceleration (rad/s^2): RigidBodyPitch.q_dot."},
    {"w_ddot", "Elastic acceleration at the station (m/s^2): FlexBeam.w_ddot_s; element "
               "`channel` is read."},
};
static const lb_port_decl accelerometer_out[] = {
    {"y", "Measured acceleration along body z (m/s^2)."}};
static const lb_param_decl accelerometer_params[] = {
    {"x_sensor", LB_PARAM_REAL, NULL, "Station of the accelerometer (m from the nose, aft)."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the CG (m from the nose, aft)."},
    LB__AERO_SENSOR_PARAMS,
};

static const char *const accelerometer_example_params[] = {
    "x_sensor",
    "2",
    "x_cg",
    "5",
};

static const lb_ext_example accelerometer_example = {sizeof(lb_ext_example),
                                                     accelerometer_example_params, 2};

/* Example parameters for the conformance suite (the required ones have no default). */
static const void *accelerometer_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &accelerometer_example : NULL;
}

const lb_block_type lb_block_Accelerometer = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Accelerometer",
    .version = 1,
    .doc = "A normal accelerometer (body z) at station x_sensor in the pitch plane: reads "
           "a_z - q' (x_cg - x_sensor) + w''(x_sensor), the elastic part from FlexBeam.w_ddot_s, "
           "through ideal, first- or second-order dynamics, with scale factor, bias, seeded "
           "band-limited noise and quantization. See docs/physics/sensors.md.",
    .inputs = accelerometer_in,
    .n_inputs = N_INPUTS,
    .outputs = accelerometer_out,
    .n_outputs = 1,
    .params = accelerometer_params,
    .n_params = N_PARAMS,
    .setup = accelerometer_setup,
    .init = lb__aero_sensor_init,
    .output = accelerometer_outputs,
    .derivatives = accelerometer_derivatives,
    .extension = accelerometer_extension,
};

static const lb_port_decl accelerometer3_in[] = {
    {"a", "CG acceleration in body axes (m/s^2): RigidBody6DOF.a (F/m); subtract gravity first "
          "if F includes it, to read specific force."},
    {"omega", "Body rates (p, q, r) (rad/s): RigidBody6DOF.omega."},
    {"omega_dot", "Angular acceleration (rad/s^2): RigidBody6DOF.omega_dot."},
    {"x_cg", "Station of the CG (m from the nose, aft); a Constant when the CG is fixed."},
    {"pitch_w_ddot", "Pitch-plane elastic acceleration along +z at the station (m/s^2): "
                     "FlexBeam.w_ddot_s of the pitch-plane beam; element `channel`."},
    {"yaw_w_ddot", "Yaw-plane elastic acceleration along +y at the station (m/s^2): "
                   "FlexBeam.w_ddot_s of the yaw-plane beam; element `channel`."},
};
static const lb_port_decl accelerometer3_out[] = {
    {"y", "Measured acceleration along body x, y, z (m/s^2)."}};
static const lb_param_decl accelerometer3_params[] = {
    {"x_sensor", LB_PARAM_REAL, NULL, "Station of the accelerometer (m from the nose, aft)."},
    LB__AERO_SENSOR_PARAMS,
};

static const char *const accelerometer3_example_params[] = {"x_sensor", "2"};

static const lb_ext_example accelerometer3_example = {sizeof(lb_ext_example),
                                                      accelerometer3_example_params, 1};

static const void *accelerometer3_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &accelerometer3_example : NULL;
}

const lb_block_type lb_block_Accelerometer3 = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Accelerometer3",
    .version = 1,
    .doc = "A 3-axis accelerometer at station x_sensor of the flexible body: reads "
           "a + Omega' x rho + Omega x (Omega x rho) + (0, v'', w'') with rho = (x_cg - x_sensor, "
           "0, 0), the elastic parts from the yaw- and pitch-plane FlexBeam.w_ddot_s, each axis "
           "through ideal, first- or second-order dynamics with scale factor, bias, its own "
           "seeded noise stream and quantization. See docs/physics/sensors.md.",
    .inputs = accelerometer3_in,
    .n_inputs = N3_INPUTS,
    .outputs = accelerometer3_out,
    .n_outputs = 1,
    .params = accelerometer3_params,
    .n_params = N3_PARAMS,
    .setup = accelerometer3_setup,
    .init = lb__aero_sensor_init,
    .output = accelerometer3_outputs,
    .derivatives = accelerometer3_derivatives,
    .extension = accelerometer3_extension,
};
