/*
 * RigidBodyPitch: the pitch-plane (x–z) restriction of paper eqs. (1)–(2) for longitudinal
 * studies (docs/physics/rigid-body.md). Body axes x forward, z down; theta and q nose-up.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <string.h>

#include <math.h>

enum { P_MASS = 0, P_IYY, P_U0, P_W0, P_Q0, P_THETA0, P_X0, P_Z0, N_PARAMS };
enum { I_FX = 0, I_FZ, I_MY, N_INPUTS };
enum {
    O_U = 0,
    O_W,
    O_Q,
    O_THETA,
    O_ALPHA,
    O_V,
    O_XE,
    O_ZE,
    O_AX,
    O_AZ,
    O_U_DOT,
    O_W_DOT,
    O_Q_DOT,
    N_OUTPUTS
};
enum { X_U = 0, X_W, X_Q, X_THETA, X_XE, X_ZE, N_STATES };

static lb_status pitch_setup(lb_setup *s)
{
    for (int p = P_MASS; p <= P_IYY; p++) {
        if (lb_param_numel(&s->params[p]) != 1 || !(s->params[p].v[0] > 0.0)) {
            return lb_block_fail(s->host, "parameter '%s' must be a positive scalar",
                                 s->type->params[p].name);
        }
    }
    for (int p = P_U0; p < N_PARAMS; p++) {
        if (lb_param_numel(&s->params[p]) != 1) {
            return lb_block_fail(s->host, "parameter '%s' must be a scalar",
                                 s->type->params[p].name);
        }
    }
    for (int i = 0; i < N_INPUTS; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    for (int o = 0; o < N_OUTPUTS; o++) {
        s->out_width[o] = 1;
        for (int i = 0; i < N_INPUTS; i++) {
            /* The accelerations are the only outputs the loads reach without integration. */
            s->feedthrough[o * s->in_cap + i] = (unsigned char)(o >= O_AX);
        }
    }
    s->n_cstates = N_STATES;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status pitch_init(lb_block *b)
{
    if (!b->restoring) {
        for (int i = 0; i < N_STATES; i++) {
            b->x[i] = b->params[P_U0 + i].v[0];
        }
    }
    return LB_OK;
}

/* Eq. (1) in the x–z plane, Omega x V = (q w, 0, -q u): u' = Fx/m - q w, w' = Fz/m + q u. */
static void pitch_accel(const lb_block *b, double *u_dot, double *w_dot, double *q_dot)
{
    double m = b->params[P_MASS].v[0], iyy = b->params[P_IYY].v[0];
    const double *x = b->x;
    *u_dot = b->u[I_FX][0] / m - x[X_Q] * x[X_W];
    *w_dot = b->u[I_FZ][0] / m + x[X_Q] * x[X_U];
    *q_dot = b->u[I_MY][0] / iyy; /* eq. (2): I_yy q' = M_y, no gyroscopic term in the plane */
}

static lb_status pitch_outputs(lb_block *b)
{
    const double *x = b->x;
    double m = b->params[P_MASS].v[0];
    double u_dot, w_dot, q_dot;
    b->y[O_U][0] = x[X_U];
    b->y[O_W][0] = x[X_W];
    b->y[O_Q][0] = x[X_Q];
    b->y[O_THETA][0] = x[X_THETA];
    b->y[O_ALPHA][0] = atan2(x[X_W], x[X_U]);
    b->y[O_V][0] = hypot(x[X_U], x[X_W]);
    b->y[O_XE][0] = x[X_XE];
    b->y[O_ZE][0] = x[X_ZE];
    pitch_accel(b, &u_dot, &w_dot, &q_dot);
    /* The CG acceleration in body axes is F/m = dV/dt + Omega x V. */
    b->y[O_AX][0] = b->u[I_FX][0] / m;
    b->y[O_AZ][0] = b->u[I_FZ][0] / m;
    b->y[O_U_DOT][0] = u_dot;
    b->y[O_W_DOT][0] = w_dot;
    b->y[O_Q_DOT][0] = q_dot;
    return LB_OK;
}

static lb_status pitch_derivatives(lb_block *b)
{
    const double *x = b->x;
    double c = cos(x[X_THETA]), s = sin(x[X_THETA]);
    pitch_accel(b, &b->dx[X_U], &b->dx[X_W], &b->dx[X_Q]);
    b->dx[X_THETA] = x[X_Q];
    /* Body to inertial (x_e forward-horizontal, z_e down), theta nose-up. */
    b->dx[X_XE] = x[X_U] * c + x[X_W] * s;
    b->dx[X_ZE] = -x[X_U] * s + x[X_W] * c;
    return LB_OK;
}

static const lb_port_decl pitch_in[] = {
    {"Fx", "Total force along body x (N), forward positive."},
    {"Fz", "Total force along body z (N), down positive."},
    {"My", "Pitch moment about the CG (N m), nose-up positive."},
};

static const lb_port_decl pitch_out[] = {
    {"u", "Body-x velocity (m/s)."},
    {"w", "Body-z velocity (m/s)."},
    {"q", "Pitch rate (rad/s), nose-up."},
    {"theta", "Pitch attitude (rad), nose-up from the inertial horizontal."},
    {"alpha", "Angle of attack atan2(w, u) (rad)."},
    {"V", "Airspeed |V| (m/s) (no wind: the inertial speed)."},
    {"x_e", "Inertial horizontal position of the CG (m)."},
    {"z_e", "Inertial vertical position of the CG (m), down positive."},
    {"a_x", "CG acceleration along body x, Fx/m = u' + q w (m/s^2)."},
    {"a_z", "CG acceleration along body z, Fz/m = w' - q u (m/s^2)."},
    {"u_dot", "du/dt (m/s^2), the body-axis derivative."},
    {"w_dot", "dw/dt (m/s^2), the body-axis derivative."},
    {"q_dot", "Pitch angular acceleration (rad/s^2)."},
};

static const lb_param_decl pitch_params[] = {
    {"mass", LB_PARAM_REAL, NULL, "Mass (kg)."},
    {"Iyy", LB_PARAM_REAL, NULL, "Pitch moment of inertia about the CG (kg m^2)."},
    {"u0", LB_PARAM_REAL, "0", "Initial u (m/s)."},
    {"w0", LB_PARAM_REAL, "0", "Initial w (m/s)."},
    {"q0", LB_PARAM_REAL, "0", "Initial q (rad/s)."},
    {"theta0", LB_PARAM_REAL, "0", "Initial theta (rad)."},
    {"x0", LB_PARAM_REAL, "0", "Initial x_e (m)."},
    {"z0", LB_PARAM_REAL, "0", "Initial z_e (m)."},
};

static const char *const pitch_example_params[] = {
    "mass", "10", "Iyy", "20", "u0", "50", "w0", "2", "q0", "0.1",
};

static const lb_ext_example pitch_example = {sizeof(lb_ext_example), pitch_example_params, 5};

/* Example parameters for the conformance suite (the required ones have no default). */
static const void *pitch_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &pitch_example : NULL;
}

const lb_block_type lb_block_RigidBodyPitch = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RigidBodyPitch",
    .version = 1,
    .doc = "A rigid body in the pitch plane (paper eqs. 1-2 restricted to x-z): states u, w, q, "
           "theta, x_e, z_e; inputs the body-axis forces Fx, Fz and the pitch moment My about the "
           "CG (gravity is not built in: add it as a force). Outputs the states, alpha, airspeed "
           "and the accelerations. See docs/physics/rigid-body.md.",
    .inputs = pitch_in,
    .n_inputs = N_INPUTS,
    .outputs = pitch_out,
    .n_outputs = N_OUTPUTS,
    .params = pitch_params,
    .n_params = N_PARAMS,
    .setup = pitch_setup,
    .init = pitch_init,
    .output = pitch_outputs,
    .derivatives = pitch_derivatives,
    .extension = pitch_extension,
};
