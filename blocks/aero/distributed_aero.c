/*
 * DistributedAero: normal forces on N segments along the centerline from local angles of attack
 * (paper eq. 7 in limber's signs), their resultant force and moment about the CG (eqs. 4-6
 * discretized), and the local forces for FlexBeam. Derivation: docs/physics/aerodynamics.md.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"

#include <math.h>

enum { P_STATIONS = 0, P_CN, P_SREF, P_XCG };
enum { U_QBAR = 0, U_V, U_ALPHA, U_Q, U_WDOT, U_SLOPE, U_WE };
enum { Y_F = 0, Y_FZ, Y_MY, Y_ALPHA };

/* Below this airspeed (m/s) the rate terms of the local angle of attack are dropped: they divide
 * by V, and the forces vanish with the dynamic pressure anyway. */
#define V_MIN 1e-9

static lb_status aero_setup(lb_setup *s)
{
    int n = lb_param_numel(&s->params[P_STATIONS]);
    if (lb_setup_check_increasing(s, P_STATIONS) != LB_OK ||
        lb_setup_check_bcast(s, P_CN, n) != LB_OK) {
        return LB_ERROR;
    }
    if (lb_param_numel(&s->params[P_SREF]) != 1 || !(s->params[P_SREF].v[0] > 0.0) ||
        lb_param_numel(&s->params[P_XCG]) != 1) {
        return lb_block_fail(s->host, "parameters 'S_ref' (> 0) and 'x_cg' must be scalars");
    }
    if (s->final) {
        for (int i = U_QBAR; i <= U_Q; i++) {
            if (s->in_width[i] != 1) {
                s->in_width[i] = 1;
            }
        }
        /* The elastic inputs and the correction take one value per station, or a scalar
         * (a Constant 0 for a rigid or undisturbed vehicle) broadcast to every station. */
        for (int i = U_WDOT; i <= U_WE; i++) {
            if (s->in_width[i] != 1 && s->in_width[i] != n) {
                s->in_width[i] = n;
            }
        }
    }
    s->out_width[Y_F] = n;
    s->out_width[Y_FZ] = 1;
    s->out_width[Y_MY] = 1;
    s->out_width[Y_ALPHA] = n;
    /* The local angles of attack do not depend on the dynamic pressure. */
    s->feedthrough[Y_ALPHA * s->in_cap + U_QBAR] = 0;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static double input_at(const lb_block *b, int port, int i)
{
    return b->in_width[port] == 1 ? b->u[port][0] : b->u[port][i];
}

static lb_status aero_outputs(lb_block *b)
{
    const lb_param *st = &b->params[P_STATIONS], *cn = &b->params[P_CN];
    int n = b->out_width[Y_F];
    double qS = b->u[U_QBAR][0] * b->params[P_SREF].v[0];
    double V = b->u[U_V][0], alpha = b->u[U_ALPHA][0], q = b->u[U_Q][0];
    double x_cg = b->params[P_XCG].v[0];
    double inv_v = fabs(V) > V_MIN ? 1.0 / V : 0.0;
    double Fz = 0.0, My = 0.0;
    for (int i = 0; i < n; i++) {
        double r = x_cg - st->v[i]; /* body-x of the segment: positive ahead of the CG */
        double a = alpha - r * q * inv_v + input_at(b, U_WDOT, i) * inv_v +
                   input_at(b, U_SLOPE, i) + input_at(b, U_WE, i);
        /* The normal force of a positive local angle of attack points up, along -z. */
        double F = -qS * lb_param_bcast(cn, i) * a;
        b->y[Y_ALPHA][i] = a;
        b->y[Y_F][i] = F;
        Fz += F;
        My -= r * F; /* M_y = r_z F_x - r_x F_z with the force on the centerline */
    }
    b->y[Y_FZ][0] = Fz;
    b->y[Y_MY][0] = My;
    return LB_OK;
}

static const lb_port_decl aero_in[] = {
    {"qbar", "Dynamic pressure, Pa."},
    {"V", "Airspeed, m/s."},
    {"alpha", "Rigid-body angle of attack, rad (positive nose-up)."},
    {"q", "Pitch rate theta', rad/s (positive nose-up)."},
    {"w_dot", "Elastic lateral velocity at each station (FlexBeam), m/s along +z; or a scalar."},
    {"slope", "Elastic slope dw/ds at each station (FlexBeam), rad; or a scalar."},
    {"We", "Correction of the local angle of attack at each station (the disturbance W_e of "
           "eqs. 8-10, as an angle in rad); or a scalar. Connect a Constant 0 when unused."},
};
static const lb_port_decl aero_out[] = {
    {"F", "Local normal force on each segment, N along +z (for FlexBeam's station loads)."},
    {"Fz", "Resultant normal force along body z, N (eq. 4)."},
    {"My", "Pitch moment about the CG, N m, positive nose-up (eqs. 5-6)."},
    {"alpha_local", "Local angle of attack of each segment, rad."},
};
static const lb_param_decl aero_params[] = {
    {"stations", LB_PARAM_REAL, NULL,
     "Segment stations, m from the nose (strictly increasing), N of them."},
    {"cn", LB_PARAM_REAL, NULL,
     "Normal-force coefficient slope of each segment C_n,i (per rad, referred to S_ref; their "
     "sum is the vehicle's C_N,alpha). A scalar is used for every segment."},
    {"S_ref", LB_PARAM_REAL, "1", "Reference area, m^2."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the CG, m from the nose."},
};

const lb_block_type lb_block_DistributedAero = {
    LB_BLOCK_TYPE_HEADER,
    .name = "DistributedAero",
    .version = 1,
    .doc = "Distributed normal-force aerodynamics (paper eqs. 4-7). At each segment i "
           "(station s_i, r_i = x_cg - s_i ahead of the CG) the local angle of attack is "
           "alpha_i = alpha - r_i q / V + w_dot_i / V + slope_i + We_i and the local force "
           "F_i = -qbar S_ref cn_i alpha_i along +z; outputs F (for FlexBeam), the resultant "
           "Fz = sum F_i and the moment about the CG My = -sum r_i F_i. "
           "See docs/physics/aerodynamics.md.",
    .inputs = aero_in,
    .n_inputs = 7,
    .outputs = aero_out,
    .n_outputs = 4,
    .params = aero_params,
    .n_params = 4,
    .setup = aero_setup,
    .output = aero_outputs,
};
