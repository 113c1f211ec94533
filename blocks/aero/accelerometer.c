/*
 * Accelerometer: a normal (body-z) accelerometer at station x_sensor, reading the CG acceleration,
 * the lever-arm term of the pitch angular acceleration and the local elastic acceleration
 * (docs/physics/sensors.md): truth = a_z - q' (x_cg - x_sensor) + w''(x_sensor).
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/sensor_common.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <string.h>

#include <math.h>

enum { I_AZ = 0, I_Q_DOT, I_W_DDOT, N_INPUTS };
enum { P_X_SENSOR = 0, P_X_CG, P_BASE, N_PARAMS = P_BASE + LB__AERO_SENSOR_N_PARAMS };

static lb_status accelerometer_setup(lb_setup *s)
{
    for (int p = P_X_SENSOR; p <= P_X_CG; p++) {
        if (lb_param_numel(&s->params[p]) != 1 || !isfinite(s->params[p].v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar (a station, m)",
                                 s->type->params[p].name);
        }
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
    "x_sensor", "2",
    "x_cg", "5",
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
