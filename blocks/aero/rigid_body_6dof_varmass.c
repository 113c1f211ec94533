/*
 * RigidBody6DOFVariableMass: RigidBody6DOF for a vehicle that ejects mass through its nozzles,
 * with the mass properties as inputs (m, I, their rates, the CG station and its rate) and the
 * variable-mass terms of the control-volume equations (docs/physics/variable-mass.md):
 *
 *   m dV/dt = F - m Omega x V + 2 mdot Omega x e                 - 2 mdot rho_c'
 *   I dOmega/dt = M - Omega x (I Omega) + mdot e x (Omega x e)   - I' Omega - mdot e x rho_c'
 *                                         ^ terms="jet_damping"   ^ terms="full" adds these
 *
 * with mdot = dm/dt (< 0 while burning), e the nozzle exit relative to the CG and rho_c' the
 * velocity of the CG relative to the structure, both in body axes. The thrust mdot u_e and its
 * moment are the engine's (inputs F and M). terms="none" is eqs. (1)-(2) with the current m and
 * I, what this type did before version 2.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { I_F = 0, I_M, I_MASS, I_INERTIA, I_MDOT, I_IDOT, I_XCG, I_XCGDOT, N_INPUTS };
enum { P_IC = 0, P_TERMS = LB__AERO_RB6_N_IC, P_XEXIT, P_YEXIT, P_ZEXIT, N_PARAMS };
enum { TERMS_NONE = 0, TERMS_JET = 1, TERMS_FULL = 2 };

/* Work: the terms chosen and the nozzle exits (K of them, at most MAX_EXITS). */
#define MAX_EXITS 64
typedef struct rb6v_work {
    int terms;
    int n_exit;
    double exit_yz[MAX_EXITS][2]; /* body y, z of each exit (m) */
    double exit_s[MAX_EXITS];     /* station of each exit (m from the nose) */
} rb6v_work;

static int terms_kind(const char *s)
{
    if (strcmp(s, "none") == 0) {
        return TERMS_NONE;
    }
    if (strcmp(s, "jet_damping") == 0) {
        return TERMS_JET;
    }
    return strcmp(s, "full") == 0 ? TERMS_FULL : -1;
}

/* The exits' stations and lateral offsets: x_exit a vector of K stations; y_exit, z_exit
 * scalars (every exit) or K values. */
static lb_status check_exits(const lb_setup *s, int terms, int *n_exit)
{
    const lb_param *x = &s->params[P_XEXIT];
    int k = lb_param_numel(x);
    *n_exit = 0;
    if (k == 0) {
        if (terms != TERMS_NONE) {
            return lb_block_fail(s->host,
                                 "parameter 'x_exit' (the station of each nozzle exit, m) is "
                                 "required with terms=\"%s\"",
                                 s->params[P_TERMS].str);
        }
        return LB_OK;
    }
    if (!lb_param_is_vector(x) || k > MAX_EXITS) {
        return lb_block_fail(s->host, "parameter 'x_exit' must be a vector of 1 to %d stations",
                             MAX_EXITS);
    }
    for (int p = P_YEXIT; p <= P_ZEXIT; p++) {
        if (lb_setup_check_bcast(s, p, k) != LB_OK) {
            return LB_ERROR;
        }
    }
    for (int p = P_XEXIT; p <= P_ZEXIT; p++) {
        for (int i = 0; i < lb_param_numel(&s->params[p]); i++) {
            if (!isfinite(s->params[p].v[i])) {
                return lb_block_fail(s->host, "parameter '%s' must be finite",
                                     lb_setup_param_name(s, p));
            }
        }
    }
    *n_exit = k;
    return LB_OK;
}

static lb_status rb6v_setup(lb_setup *s)
{
    static const int width[N_INPUTS] = {3, 3, 1, 9, 1, 9, 1, 1};
    int terms = terms_kind(s->params[P_TERMS].str), n_exit;
    if (terms < 0) {
        return lb_block_fail(s->host,
                             "parameter 'terms' must be \"none\", \"jet_damping\" or \"full\", "
                             "got \"%s\"",
                             s->params[P_TERMS].str);
    }
    if (check_exits(s, terms, &n_exit) != LB_OK) {
        return LB_ERROR;
    }
    for (int i = I_MASS; i < N_INPUTS; i++) {
        if (s->final && s->in_width[i] != width[i]) {
            s->in_width[i] = width[i];
        }
    }
    s->work_size = sizeof(rb6v_work);
    return lb__aero_rb6_setup(s, P_IC);
}

static lb_status rb6v_init(lb_block *b)
{
    rb6v_work *w = b->work;
    const lb_param *p = b->params;
    w->terms = terms_kind(p[P_TERMS].str);
    w->n_exit = lb_param_numel(&p[P_XEXIT]);
    for (int k = 0; k < w->n_exit; k++) {
        w->exit_s[k] = p[P_XEXIT].v[k];
        w->exit_yz[k][0] = lb_param_bcast(&p[P_YEXIT], k);
        w->exit_yz[k][1] = lb_param_bcast(&p[P_ZEXIT], k);
    }
    return lb__aero_rb6_init(b, P_IC);
}

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The variable-mass force and moment (docs/physics/variable-mass.md) at the current state. The
 * flow mdot is shared equally by the exits. */
static void variable_mass_terms(const lb_block *b, double *F_add, double *M_add)
{
    const rb6v_work *w = b->work;
    const double *W = b->x + 3; /* Omega, LB__AERO_RB6 state layout */
    const double mdot = b->u[I_MDOT][0], x_cg = b->u[I_XCG][0];
    const double share = mdot / w->n_exit;
    /* The CG moves aft-to-fore as x_cg (a station, positive aft) decreases: body-x velocity
     * -x_cg'. */
    const double rho_c_dot[3] = {-b->u[I_XCGDOT][0], 0.0, 0.0};
    double e_mean[3] = {0.0, 0.0, 0.0};
    memset(M_add, 0, 3 * sizeof(double));
    for (int k = 0; k < w->n_exit; k++) {
        /* Body coordinates of the exit relative to the CG: r(s) = x_cg - s (conventions.md). */
        const double e[3] = {x_cg - w->exit_s[k], w->exit_yz[k][0], w->exit_yz[k][1]};
        double wxe[3], jet[3];
        cross(W, e, wxe);
        cross(e, wxe, jet);
        for (int i = 0; i < 3; i++) {
            M_add[i] += share * jet[i]; /* jet damping: mdot e x (Omega x e) */
            e_mean[i] += e[i] / w->n_exit;
        }
    }
    double wxe[3];
    cross(W, e_mean, wxe);
    for (int i = 0; i < 3; i++) {
        F_add[i] = 2.0 * mdot * wxe[i]; /* Coriolis force of the flow leaving the turning body */
    }
    if (w->terms != TERMS_FULL) {
        return;
    }
    const double *Idot = b->u[I_IDOT];
    double exr[3];
    cross(e_mean, rho_c_dot, exr);
    for (int i = 0; i < 3; i++) {
        double idw = Idot[3 * i] * W[0] + Idot[3 * i + 1] * W[1] + Idot[3 * i + 2] * W[2];
        F_add[i] -= 2.0 * mdot * rho_c_dot[i];
        M_add[i] -= idw + mdot * exr[i];
    }
}

/* The mass properties of this evaluation: 0 when the inputs m and I are not a positive mass
 * and an invertible inertia. */
static int mass_props(const lb_block *b, double *I_inv, double *F_add, double *M_add,
                      lb__aero_rb6_mass *mp)
{
    const rb6v_work *w = b->work;
    mp->m = b->u[I_MASS][0];
    mp->I = b->u[I_INERTIA];
    mp->I_inv = I_inv;
    mp->F_add = NULL;
    mp->M_add = NULL;
    if (!(mp->m > 0.0) || !lb__aero_inv3(b->u[I_INERTIA], I_inv)) {
        return 0;
    }
    if (w->terms != TERMS_NONE) {
        variable_mass_terms(b, F_add, M_add);
        mp->F_add = F_add;
        mp->M_add = M_add;
    }
    return 1;
}

/* The emission list may call output() before m and I are ready (docs/design.md, "Sorting":
 * the velocity, rate and attitude outputs depend on the states only, and what computes the
 * mass may need them). The outputs that need the mass are then NaN, and the later call, once
 * the inputs are there, overwrites them; a mass that is still not physical then is reported by
 * derivatives(), which runs after every output of the evaluation. */
static lb_status rb6v_outputs(lb_block *b)
{
    double I_inv[9], F_add[3], M_add[3];
    lb__aero_rb6_mass mp;
    if (!mass_props(b, I_inv, F_add, M_add, &mp)) {
        mp.m = NAN;
        for (int k = 0; k < 9; k++) {
            I_inv[k] = NAN;
        }
    }
    lb__aero_rb6_outputs(b, P_IC, &mp);
    return LB_OK;
}

static lb_status rb6v_derivatives(lb_block *b)
{
    double I_inv[9], F_add[3], M_add[3], v_dot[3], w_dot[3];
    lb__aero_rb6_mass mp;
    if (!mass_props(b, I_inv, F_add, M_add, &mp)) {
        const double *I = b->u[I_INERTIA];
        if (!(mp.m > 0.0)) {
            return lb_block_fail(b->host, "input 'm' is %g at t = %.17g: the mass must be > 0",
                                 mp.m, b->t);
        }
        return lb_block_fail(b->host,
                             "input 'I' is not an invertible inertia at t = %.17g: [%g %g %g; "
                             "%g %g %g; %g %g %g]",
                             b->t, I[0], I[1], I[2], I[3], I[4], I[5], I[6], I[7], I[8]);
    }
    lb__aero_rb6_eval(b, P_IC, &mp, b->dx, v_dot, w_dot);
    return LB_OK;
}

static const lb_port_decl rb6v_in[] = {
    {"F", "Total external force in body axes (N), 3 values, thrust included."},
    {"M", "Total external moment about the CG in body axes (N m), 3 values, the thrust's "
          "included."},
    {"m", "Current mass (kg), > 0."},
    {"I", "Current inertia tensor about the CG in body axes, 9 values row-major (kg m^2)."},
    {"mdot", "dm/dt (kg/s), negative while burning (MassProperties.mdot)."},
    {"I_dot", "dI/dt, 9 values row-major (kg m^2/s) (MassProperties.I_dot); used by "
              "terms=\"full\"."},
    {"x_cg", "Current CG station (m from the nose, positive aft) (MassProperties.x_cg)."},
    {"x_cg_dot", "dx_cg/dt (m/s) (MassProperties.x_cg_dot); used by terms=\"full\"."},
};

static const lb_param_decl rb6v_params[] = {
    {"V0", LB_PARAM_REAL, "[0 0 0]", "Initial body velocity of the CG (m/s)."},
    {"omega0", LB_PARAM_REAL, "[0 0 0]", "Initial body rates (rad/s)."},
    {"euler0", LB_PARAM_REAL, "[0 0 0]", "Initial 3-2-1 Euler angles (roll, pitch, yaw) (rad)."},
    {"pos0", LB_PARAM_REAL, "[0 0 0]", "Initial inertial position of the CG (m)."},
    {"k_quat", LB_PARAM_REAL, "1",
     "Gain (1/s) of the k (1 - |q|^2) q term that keeps the quaternion normalized."},
    {"terms", LB_PARAM_STRING, "full",
     "Variable-mass terms: \"none\" (eqs. 1-2 with the current m and I, as version 1), "
     "\"jet_damping\" (adds the jet-damping moment and the Coriolis force of the flow), "
     "\"full\" (adds -dI/dt Omega and the moving-CG terms)."},
    {"x_exit", LB_PARAM_REAL, "",
     "Station of each nozzle exit (m from the nose), K values sharing mdot equally; required "
     "unless terms=\"none\"."},
    {"y_exit", LB_PARAM_REAL, "0", "Body y of each exit (m): a scalar or K values."},
    {"z_exit", LB_PARAM_REAL, "0", "Body z of each exit (m): a scalar or K values."},
};

static const char *const rb6v_example_params[] = {
    "x_exit", "[12 12]", "y_exit", "[0.5 -0.5]", "omega0", "[0.1 0.2 -0.3]",
};

static const lb_ext_example rb6v_example = {sizeof(lb_ext_example), rb6v_example_params, 3};

/* Example parameters for the conformance suite (x_exit has no default). */
static const void *rb6v_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &rb6v_example : NULL;
}

const lb_block_type lb_block_RigidBody6DOFVariableMass = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RigidBody6DOFVariableMass",
    .version = 2,
    .doc = "RigidBody6DOF for a body that ejects mass through nozzle exits at stations x_exit: "
           "the mass properties are inputs (m, I, mdot, I_dot, x_cg, x_cg_dot, as MassProperties "
           "outputs them) and the variable-mass terms of the control-volume equations are "
           "modelled, chosen by terms: jet damping and the Coriolis force of the flow "
           "(\"jet_damping\"), plus -dI/dt Omega and the moving-CG terms (\"full\", the "
           "default), or none (eqs. 1-2 with the current m and I, version 1). Thrust is an "
           "input force. See docs/physics/variable-mass.md.",
    .inputs = rb6v_in,
    .n_inputs = N_INPUTS,
    .outputs = lb__aero_rb6_out,
    .n_outputs = LB__AERO_RB6_N_OUT,
    .params = rb6v_params,
    .n_params = N_PARAMS,
    .setup = rb6v_setup,
    .init = rb6v_init,
    .output = rb6v_outputs,
    .derivatives = rb6v_derivatives,
    .update = lb__aero_rb6_update,
    .extension = rb6v_extension,
};
