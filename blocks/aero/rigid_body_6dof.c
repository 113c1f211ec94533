/*
 * RigidBody6DOF: paper eqs. (1)–(2) in body axes with a quaternion attitude and the inertial
 * position (docs/physics/rigid-body.md). The dynamics core (lb__aero_rb6_*) is shared with
 * RigidBody6DOFVariableMass, which takes the mass and inertia as inputs.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { X_V = 0, X_W = 3, X_Q = 6, X_P = 10 };
enum { O_V = 0, O_OMEGA, O_QUAT, O_POS, O_EULER, O_VE, O_A, O_VDOT, O_OMEGA_DOT };
enum { IC_V0 = 0, IC_OMEGA0, IC_EULER0, IC_POS0, IC_KQUAT };

/* A drift of |q| beyond this is reset at the next major step (rare: the k_quat term keeps it far
 * smaller), so variable-step solvers are seldom restarted. */
#define QUAT_RESET_TOL 1e-9

int lb__aero_inv3(const double *A, double *inv)
{
    double c00 = A[4] * A[8] - A[5] * A[7], c01 = A[5] * A[6] - A[3] * A[8],
           c02 = A[3] * A[7] - A[4] * A[6];
    double det = A[0] * c00 + A[1] * c01 + A[2] * c02;
    double scale = fabs(A[0]) + fabs(A[4]) + fabs(A[8]);
    if (!(fabs(det) > 1e-14 * scale * scale * scale)) {
        return 0;
    }
    inv[0] = c00 / det;
    inv[1] = (A[2] * A[7] - A[1] * A[8]) / det;
    inv[2] = (A[1] * A[5] - A[2] * A[4]) / det;
    inv[3] = c01 / det;
    inv[4] = (A[0] * A[8] - A[2] * A[6]) / det;
    inv[5] = (A[2] * A[3] - A[0] * A[5]) / det;
    inv[6] = c02 / det;
    inv[7] = (A[1] * A[6] - A[0] * A[7]) / det;
    inv[8] = (A[0] * A[4] - A[1] * A[3]) / det;
    return 1;
}

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void mat3_vec(const double *A, const double *v, double *out)
{
    for (int i = 0; i < 3; i++) {
        out[i] = A[3 * i] * v[0] + A[3 * i + 1] * v[1] + A[3 * i + 2] * v[2];
    }
}

/* Body-to-inertial rotation of the (not necessarily unit) quaternion q: R(q / |q|). */
static void quat_rotate(const double *q, const double *v, double *out)
{
    double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    double s = 2.0 / n2;
    double R[9] = {
        1 - s * (q[2] * q[2] + q[3] * q[3]), s * (q[1] * q[2] - q[0] * q[3]),
        s * (q[1] * q[3] + q[0] * q[2]),     s * (q[1] * q[2] + q[0] * q[3]),
        1 - s * (q[1] * q[1] + q[3] * q[3]), s * (q[2] * q[3] - q[0] * q[1]),
        s * (q[1] * q[3] - q[0] * q[2]),     s * (q[2] * q[3] + q[0] * q[1]),
        1 - s * (q[1] * q[1] + q[2] * q[2]),
    };
    mat3_vec(R, v, out);
}

/* Aerospace 3-2-1 Euler angles (roll, pitch, yaw) of the normalized quaternion. */
static void quat_to_euler(const double *q, double *e)
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double a = q[0] / n, b = q[1] / n, c = q[2] / n, d = q[3] / n;
    double sp = 2.0 * (a * c - d * b);
    e[0] = atan2(2.0 * (a * b + c * d), 1.0 - 2.0 * (b * b + c * c));
    e[1] = asin(sp > 1.0 ? 1.0 : (sp < -1.0 ? -1.0 : sp));
    e[2] = atan2(2.0 * (a * d + b * c), 1.0 - 2.0 * (c * c + d * d));
}

static void euler_to_quat(const double *e, double *q)
{
    double cr = cos(0.5 * e[0]), sr = sin(0.5 * e[0]);
    double cp = cos(0.5 * e[1]), sp = sin(0.5 * e[1]);
    double cy = cos(0.5 * e[2]), sy = sin(0.5 * e[2]);
    q[0] = cr * cp * cy + sr * sp * sy;
    q[1] = sr * cp * cy - cr * sp * sy;
    q[2] = cr * sp * cy + sr * cp * sy;
    q[3] = cr * cp * sy - sr * sp * cy;
}

lb_status lb__aero_rb6_setup(lb_setup *s, int ic_base)
{
    for (int k = IC_V0; k <= IC_POS0; k++) {
        if (lb_param_numel(&s->params[ic_base + k]) != 3) {
            return lb_block_fail(s->host, "parameter '%s' must have 3 values",
                                 s->type->params[ic_base + k].name);
        }
    }
    if (lb_param_numel(&s->params[ic_base + IC_KQUAT]) != 1 ||
        !(s->params[ic_base + IC_KQUAT].v[0] >= 0.0)) {
        return lb_block_fail(s->host, "parameter 'k_quat' must be a scalar >= 0 (1/s)");
    }
    for (int i = 0; i < 2; i++) {
        if (s->final && s->in_width[i] != 3) {
            s->in_width[i] = 3;
        }
    }
    for (int o = 0; o < LB__AERO_RB6_N_OUT; o++) {
        s->out_width[o] = o == O_QUAT ? 4 : 3;
        for (int i = 0; i < s->n_in; i++) {
            s->feedthrough[o * s->in_cap + i] = (unsigned char)(o >= O_A);
        }
    }
    s->n_cstates = LB__AERO_RB6_NX;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

lb_status lb__aero_rb6_init(lb_block *b, int ic_base)
{
    const lb_param *p = b->params;
    if (b->restoring) {
        return LB_OK;
    }
    memcpy(b->x + X_V, p[ic_base + IC_V0].v, 3 * sizeof(double));
    memcpy(b->x + X_W, p[ic_base + IC_OMEGA0].v, 3 * sizeof(double));
    euler_to_quat(p[ic_base + IC_EULER0].v, b->x + X_Q);
    memcpy(b->x + X_P, p[ic_base + IC_POS0].v, 3 * sizeof(double));
    return LB_OK;
}

void lb__aero_rb6_eval(const lb_block *b, int ic_base, const lb__aero_rb6_mass *mp, double *dx,
                       double *v_dot, double *omega_dot)
{
    const double *x = b->x, *F = b->u[0], *M = b->u[1];
    const double *V = x + X_V, *W = x + X_W, *q = x + X_Q;
    const double m = mp->m;
    double wxv[3], Iw[3], gyro[3], rhs[3];
    cross(W, V, wxv);
    mat3_vec(mp->I, W, Iw);
    cross(W, Iw, gyro);
    for (int i = 0; i < 3; i++) {
        v_dot[i] = F[i] / m - wxv[i]; /* eq. (1) */
        rhs[i] = M[i] - gyro[i];      /* eq. (2) */
    }
    if (mp->F_add) {
        /* Kept apart from eq. (1) so that the constant-mass type's arithmetic is unchanged. */
        for (int i = 0; i < 3; i++) {
            v_dot[i] += mp->F_add[i] / m;
            rhs[i] += mp->M_add[i];
        }
    }
    mat3_vec(mp->I_inv, rhs, omega_dot);
    if (!dx) {
        return;
    }
    double k = b->params[ic_base + IC_KQUAT].v[0];
    double drift = k * (1.0 - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
    memcpy(dx + X_V, v_dot, 3 * sizeof(double));
    memcpy(dx + X_W, omega_dot, 3 * sizeof(double));
    /* q' = q (x) (0, Omega) / 2, plus k (1 - |q|^2) q which makes |q| = 1 attracting. */
    dx[X_Q + 0] = 0.5 * (-q[1] * W[0] - q[2] * W[1] - q[3] * W[2]) + drift * q[0];
    dx[X_Q + 1] = 0.5 * (q[0] * W[0] + q[2] * W[2] - q[3] * W[1]) + drift * q[1];
    dx[X_Q + 2] = 0.5 * (q[0] * W[1] - q[1] * W[2] + q[3] * W[0]) + drift * q[2];
    dx[X_Q + 3] = 0.5 * (q[0] * W[2] + q[1] * W[1] - q[2] * W[0]) + drift * q[3];
    quat_rotate(q, V, dx + X_P);
}

void lb__aero_rb6_outputs(lb_block *b, int ic_base, const lb__aero_rb6_mass *mp)
{
    const double *x = b->x;
    memcpy(b->y[O_V], x + X_V, 3 * sizeof(double));
    memcpy(b->y[O_OMEGA], x + X_W, 3 * sizeof(double));
    memcpy(b->y[O_QUAT], x + X_Q, 4 * sizeof(double));
    memcpy(b->y[O_POS], x + X_P, 3 * sizeof(double));
    quat_to_euler(x + X_Q, b->y[O_EULER]);
    quat_rotate(x + X_Q, x + X_V, b->y[O_VE]);
    lb__aero_rb6_eval(b, ic_base, mp, NULL, b->y[O_VDOT], b->y[O_OMEGA_DOT]);
    for (int i = 0; i < 3; i++) {
        b->y[O_A][i] = b->u[0][i] / mp->m; /* = dV/dt + Omega x V, the CG acceleration */
    }
    if (mp->F_add) {
        for (int i = 0; i < 3; i++) {
            b->y[O_A][i] += mp->F_add[i] / mp->m;
        }
    }
}

lb_status lb__aero_rb6_update(lb_block *b)
{
    double *q = b->x + X_Q;
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (fabs(n - 1.0) > QUAT_RESET_TOL && n > 0.0) {
        for (int i = 0; i < 4; i++) {
            q[i] /= n;
        }
        b->x_changed = 1;
    }
    return LB_OK;
}

/* ---- the constant-mass type ------------------------------------------------------------------ */

enum { P_MASS = 0, P_INERTIA, P_IC, N_PARAMS = P_IC + LB__AERO_RB6_N_IC };

static lb_status rb6_setup(lb_setup *s)
{
    const lb_param *m = &s->params[P_MASS], *I = &s->params[P_INERTIA];
    double inv[9];
    if (lb_param_numel(m) != 1 || !(m->v[0] > 0.0)) {
        return lb_block_fail(s->host, "parameter 'mass' must be a positive scalar (kg)");
    }
    if (I->rows != 3 || I->cols != 3 || !lb__aero_inv3(I->v, inv)) {
        return lb_block_fail(s->host, "parameter 'inertia' must be a nonsingular 3 x 3 matrix");
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            if (fabs(I->v[3 * i + j] - I->v[3 * j + i]) > 1e-12 * fabs(I->v[3 * i + i])) {
                return lb_block_fail(s->host, "parameter 'inertia' must be symmetric");
            }
        }
    }
    s->work_size = 9 * sizeof(double);
    return lb__aero_rb6_setup(s, P_IC);
}

static lb_status rb6_init(lb_block *b)
{
    lb__aero_inv3(b->params[P_INERTIA].v, b->work); /* checked nonsingular in setup */
    return lb__aero_rb6_init(b, P_IC);
}

static lb__aero_rb6_mass rb6_mass(const lb_block *b)
{
    lb__aero_rb6_mass mp = {b->params[P_MASS].v[0], b->params[P_INERTIA].v, b->work, NULL, NULL};
    return mp;
}

static lb_status rb6_outputs(lb_block *b)
{
    lb__aero_rb6_mass mp = rb6_mass(b);
    lb__aero_rb6_outputs(b, P_IC, &mp);
    return LB_OK;
}

static lb_status rb6_derivatives(lb_block *b)
{
    double v_dot[3], w_dot[3];
    lb__aero_rb6_mass mp = rb6_mass(b);
    lb__aero_rb6_eval(b, P_IC, &mp, b->dx, v_dot, w_dot);
    return LB_OK;
}

static const lb_port_decl rb6_in[] = {
    {"F", "Total external force in body axes (N), 3 values."},
    {"M", "Total external moment about the CG in body axes (N m), 3 values."},
};

const lb_port_decl lb__aero_rb6_out[LB__AERO_RB6_N_OUT] = {
    {"V", "Body-axis velocity of the CG (m/s)."},
    {"omega", "Body rates (p, q, r) (rad/s)."},
    {"quat", "Attitude quaternion (q0, q1, q2, q3), scalar first, body to inertial."},
    {"pos", "Inertial position of the CG (m), NED-like (z down)."},
    {"euler", "3-2-1 Euler angles (roll, pitch, yaw) (rad)."},
    {"V_e", "Inertial velocity of the CG (m/s)."},
    {"a", "CG acceleration in body axes, F/m = dV/dt + Omega x V (m/s^2)."},
    {"V_dot", "dV/dt, the body-axis derivative of V, eq. (1) (m/s^2)."},
    {"omega_dot", "Angular acceleration dOmega/dt, eq. (2) (rad/s^2)."},
};

static const lb_param_decl rb6_params[] = {
    {"mass", LB_PARAM_REAL, NULL, "Mass (kg)."},
    {"inertia", LB_PARAM_REAL, NULL, "Inertia tensor about the CG in body axes, 3 x 3 (kg m^2)."},
    {"V0", LB_PARAM_REAL, "[0 0 0]", "Initial body velocity (m/s)."},
    {"omega0", LB_PARAM_REAL, "[0 0 0]", "Initial body rates (rad/s)."},
    {"euler0", LB_PARAM_REAL, "[0 0 0]", "Initial 3-2-1 Euler angles (roll, pitch, yaw) (rad)."},
    {"pos0", LB_PARAM_REAL, "[0 0 0]", "Initial inertial position (m)."},
    {"k_quat", LB_PARAM_REAL, "1",
     "Gain (1/s) of the k (1 - |q|^2) q term that keeps the quaternion normalized."},
};

static const char *const rb6_example_params[] = {
    "mass",   "2",           "inertia", "[1 0 0; 0 2 0; 0 0 3]", "V0", "[10 1 2]",
    "omega0", "[0.1 1 0.2]", "euler0",  "[0.1 0.2 0.3]",
};

static const lb_ext_example rb6_example = {sizeof(lb_ext_example), rb6_example_params, 5};

/* Example parameters for the conformance suite (the required ones have no default). */
static const void *rb6_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &rb6_example : NULL;
}

const lb_block_type lb_block_RigidBody6DOF = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RigidBody6DOF",
    .version = 1,
    .doc = "A rigid body in six degrees of freedom (paper eqs. 1-2): body velocity, body rates, "
           "a scalar-first body-to-inertial quaternion kept normalized, and the inertial position "
           "(z down). Inputs the total force and the moment about the CG in body axes (no gravity "
           "built in). Outputs the states, 3-2-1 Euler angles, the inertial velocity and the "
           "accelerations. See docs/physics/rigid-body.md.",
    .inputs = rb6_in,
    .n_inputs = 2,
    .outputs = lb__aero_rb6_out,
    .n_outputs = LB__AERO_RB6_N_OUT,
    .params = rb6_params,
    .n_params = N_PARAMS,
    .setup = rb6_setup,
    .init = rb6_init,
    .output = rb6_outputs,
    .derivatives = rb6_derivatives,
    .update = lb__aero_rb6_update,
    .extension = rb6_extension,
};
