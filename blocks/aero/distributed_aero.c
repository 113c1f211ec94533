/*
 * Distributed aerodynamics (paper eqs. 4-7 in limber's signs; derivation:
 * docs/physics/aerodynamics.md):
 *  - DistributedAero, the pitch plane: normal forces on N segments along the centerline from
 *    local angles of attack, their resultant force and moment about the CG, and the local forces
 *    for FlexBeam;
 *  - DistributedAero3D, both planes: local angles of attack alpha*_i and of sideslip beta*_i
 *    from the body velocity relative to a uniform 3D wind, the body rates and the elastic motion
 *    of a pitch-plane and a yaw-plane FlexBeam; normal and side forces per segment, and the
 *    resultant force and moment vectors for RigidBody6DOF.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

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

/* ---- DistributedAero3D ----------------------------------------------------------------------- */

enum { P3_STATIONS = 0, P3_CN, P3_CN_YAW, P3_SREF, N3_PARAMS };
enum {
    U3_RHO = 0,
    U3_V,
    U3_OMEGA,
    U3_WIND,
    U3_XCG,
    U3_PITCH_WDOT,
    U3_PITCH_SLOPE,
    U3_YAW_WDOT,
    U3_YAW_SLOPE,
    U3_WE_ALPHA,
    U3_WE_BETA,
    N3_INPUTS
};
enum {
    Y3_F_Z = 0,
    Y3_F_Y,
    Y3_F,
    Y3_M,
    Y3_ALPHA_LOCAL,
    Y3_BETA_LOCAL,
    Y3_ALPHA,
    Y3_BETA,
    Y3_V_AIR,
    Y3_QBAR,
    N3_OUTPUTS
};

/* Which inputs each output reads: a bit per input. The air data read only the velocities; each
 * plane's local angles and loads only their own plane's elastic and correction inputs. */
#define IN(i) (1u << (i))
static const unsigned aero3_reads[N3_OUTPUTS] = {
    [Y3_F_Z] = IN(U3_RHO) | IN(U3_V) | IN(U3_OMEGA) | IN(U3_WIND) | IN(U3_XCG) | IN(U3_PITCH_WDOT) |
               IN(U3_PITCH_SLOPE) | IN(U3_WE_ALPHA),
    [Y3_F_Y] = IN(U3_RHO) | IN(U3_V) | IN(U3_OMEGA) | IN(U3_WIND) | IN(U3_XCG) | IN(U3_YAW_WDOT) |
               IN(U3_YAW_SLOPE) | IN(U3_WE_BETA),
    [Y3_F] = ~0u,
    [Y3_M] = ~0u,
    [Y3_ALPHA_LOCAL] = IN(U3_V) | IN(U3_OMEGA) | IN(U3_WIND) | IN(U3_XCG) | IN(U3_PITCH_WDOT) |
                       IN(U3_PITCH_SLOPE) | IN(U3_WE_ALPHA),
    [Y3_BETA_LOCAL] = IN(U3_V) | IN(U3_OMEGA) | IN(U3_WIND) | IN(U3_XCG) | IN(U3_YAW_WDOT) |
                      IN(U3_YAW_SLOPE) | IN(U3_WE_BETA),
    [Y3_ALPHA] = IN(U3_V) | IN(U3_WIND),
    [Y3_BETA] = IN(U3_V) | IN(U3_WIND),
    [Y3_V_AIR] = IN(U3_V) | IN(U3_WIND),
    [Y3_QBAR] = IN(U3_RHO) | IN(U3_V) | IN(U3_WIND),
};
#undef IN

static const lb_param *yaw_cn(const lb_param *params)
{
    return lb_param_numel(&params[P3_CN_YAW]) > 0 ? &params[P3_CN_YAW] : &params[P3_CN];
}

static lb_status aero3_setup(lb_setup *s)
{
    static const int fixed[U3_PITCH_WDOT] = {1, 3, 3, 3, 1};
    int n = lb_param_numel(&s->params[P3_STATIONS]);
    if (lb_setup_check_increasing(s, P3_STATIONS) != LB_OK ||
        lb_setup_check_bcast(s, P3_CN, n) != LB_OK ||
        (lb_param_numel(&s->params[P3_CN_YAW]) > 0 &&
         lb_setup_check_bcast(s, P3_CN_YAW, n) != LB_OK)) {
        return LB_ERROR;
    }
    if (lb_param_numel(&s->params[P3_SREF]) != 1 || !(s->params[P3_SREF].v[0] > 0.0)) {
        return lb_block_fail(s->host, "parameter 'S_ref' must be a scalar > 0");
    }
    if (s->final) {
        for (int i = 0; i < N3_INPUTS; i++) {
            /* Air data and rates have fixed widths; the elastic inputs and the corrections one
             * value per station or a scalar (a Constant 0) for every station. */
            int w = i < U3_PITCH_WDOT ? fixed[i] : (s->in_width[i] == 1 ? 1 : n);
            if (s->in_width[i] != w) {
                s->in_width[i] = w;
            }
        }
    }
    for (int o = 0; o < N3_OUTPUTS; o++) {
        s->out_width[o] = o == Y3_F || o == Y3_M ? 3 : (o <= Y3_BETA_LOCAL ? n : 1);
        for (int i = 0; i < N3_INPUTS; i++) {
            s->feedthrough[o * s->in_cap + i] = (unsigned char)((aero3_reads[o] >> i) & 1u);
        }
    }
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status aero3_outputs(lb_block *b)
{
    const lb_param *st = &b->params[P3_STATIONS], *cn = &b->params[P3_CN];
    const lb_param *cy = yaw_cn(b->params);
    const double *vb = b->u[U3_V], *w = b->u[U3_OMEGA], *wind = b->u[U3_WIND];
    int n = b->out_width[Y3_F_Z];
    double va[3] = {vb[0] - wind[0], vb[1] - wind[1], vb[2] - wind[2]};
    double V2 = va[0] * va[0] + va[1] * va[1] + va[2] * va[2], V = sqrt(V2);
    double qbar = 0.5 * b->u[U3_RHO][0] * V2, qS = qbar * b->params[P3_SREF].v[0];
    double alpha = atan2(va[2], va[0]), beta = 0.0, sb;
    double inv_v = fabs(V) > V_MIN ? 1.0 / V : 0.0;
    double x_cg = b->u[U3_XCG][0], q = w[1], r = w[2];
    double Fz = 0.0, Fy = 0.0, My = 0.0, Mz = 0.0;
    if (V > 0.0) {
        sb = va[1] / V;
        beta = asin(sb > 1.0 ? 1.0 : (sb < -1.0 ? -1.0 : sb));
    }
    for (int i = 0; i < n; i++) {
        double ri = x_cg - st->v[i]; /* body-x of the segment: positive ahead of the CG */
        /* Pitch plane: as DistributedAero. Yaw plane: the point moves along +y at v + r ri +
         * v_dot_i, and a positive slope dv/ds turns the centerline nose-left, which increases
         * the local sideslip. */
        double a = alpha - ri * q * inv_v + input_at(b, U3_PITCH_WDOT, i) * inv_v +
                   input_at(b, U3_PITCH_SLOPE, i) + input_at(b, U3_WE_ALPHA, i);
        double bt = beta + ri * r * inv_v + input_at(b, U3_YAW_WDOT, i) * inv_v +
                    input_at(b, U3_YAW_SLOPE, i) + input_at(b, U3_WE_BETA, i);
        /* A positive local angle of attack pushes up (-z); a positive sideslip to the left (-y). */
        double F = -qS * lb_param_bcast(cn, i) * a;
        double S = -qS * lb_param_bcast(cy, i) * bt;
        b->y[Y3_ALPHA_LOCAL][i] = a;
        b->y[Y3_BETA_LOCAL][i] = bt;
        b->y[Y3_F_Z][i] = F;
        b->y[Y3_F_Y][i] = S;
        Fz += F;
        Fy += S;
        My -= ri * F; /* M = r x F with r = (ri, 0, 0): M_y = -ri F_z, M_z = ri F_y */
        Mz += ri * S;
    }
    b->y[Y3_F][0] = 0.0;
    b->y[Y3_F][1] = Fy;
    b->y[Y3_F][2] = Fz;
    b->y[Y3_M][0] = 0.0;
    b->y[Y3_M][1] = My;
    b->y[Y3_M][2] = Mz;
    b->y[Y3_ALPHA][0] = alpha;
    b->y[Y3_BETA][0] = beta;
    b->y[Y3_V_AIR][0] = V;
    b->y[Y3_QBAR][0] = qbar;
    return LB_OK;
}

static const lb_port_decl aero3_in[] = {
    {"rho", "Air density, kg/m^3 (Atmosphere.rho)."},
    {"V", "CG velocity in body axes, m/s, 3 values (RigidBody6DOF.V)."},
    {"omega", "Body rates (p, q, r), rad/s (RigidBody6DOF.omega)."},
    {"wind", "Wind (velocity of the air mass) in body axes, m/s, 3 values, uniform over the body; "
             "a Constant [0 0 0] in still air."},
    {"x_cg", "Station of the CG, m from the nose (a Constant when it does not move)."},
    {"pitch_w_dot", "Pitch-plane elastic velocity along +z at each station (FlexBeam.w_dot of the "
                    "pitch-plane beam), m/s; or a scalar."},
    {"pitch_slope", "Pitch-plane elastic slope dw/ds at each station (FlexBeam.slope of the "
                    "pitch-plane beam), rad; or a scalar."},
    {"yaw_w_dot", "Yaw-plane elastic velocity along +y at each station (FlexBeam.w_dot of the "
                  "yaw-plane beam), m/s; or a scalar."},
    {"yaw_slope", "Yaw-plane elastic slope dv/ds at each station (FlexBeam.slope of the yaw-plane "
                  "beam), rad; or a scalar."},
    {"We_alpha", "Correction of the local angle of attack at each station (the disturbance W_e of "
                 "eqs. 8-10, rad); or a scalar. A Constant 0 when unused."},
    {"We_beta", "Correction of the local sideslip angle at each station (rad); or a scalar. A "
                "Constant 0 when unused."},
};
static const lb_port_decl aero3_out[] = {
    {"F_z", "Local normal force of each segment, N along +z (the pitch-plane FlexBeam's station "
            "loads)."},
    {"F_y", "Local side force of each segment, N along +y (the yaw-plane FlexBeam's station "
            "loads)."},
    {"F", "Resultant force in body axes (0, sum F_y, sum F_z), N (RigidBody6DOF.F)."},
    {"M", "Moment about the CG in body axes (0, M_y, M_z), N m (RigidBody6DOF.M)."},
    {"alpha_local", "Local angle of attack alpha*_i of each segment, rad."},
    {"beta_local", "Local sideslip angle beta*_i of each segment, rad."},
    {"alpha", "Angle of attack atan2(w_a, u_a) of the air-relative CG velocity, rad."},
    {"beta", "Sideslip angle asin(v_a / |V_a|), rad."},
    {"V_air", "Airspeed |V - wind|, m/s."},
    {"qbar", "Dynamic pressure rho |V - wind|^2 / 2, Pa."},
};
static const lb_param_decl aero3_params[] = {
    {"stations", LB_PARAM_REAL, NULL,
     "Segment stations, m from the nose (strictly increasing), N of them."},
    {"cn", LB_PARAM_REAL, NULL,
     "Normal-force coefficient slope of each segment C_n,i in the pitch plane (per rad, on "
     "S_ref; their sum is C_N,alpha). A scalar is used for every segment."},
    {"cn_yaw", LB_PARAM_REAL, "",
     "Side-force coefficient slope of each segment in the yaw plane (per rad, on S_ref; a "
     "positive value gives a force along -y for a positive sideslip). Empty: the same as cn (an "
     "axisymmetric body)."},
    {"S_ref", LB_PARAM_REAL, "1", "Reference area, m^2."},
};

static const char *const aero3_example_params[] = {"stations", "[0 1 2]", "cn", "[0.5 0.1 0.2]"};
static const lb_ext_example aero3_example = {sizeof(lb_ext_example), aero3_example_params, 2};

/* Example parameters for the conformance suite (the required ones have no default). */
static const void *aero3_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &aero3_example : NULL;
}

const lb_block_type lb_block_DistributedAero3D = {
    LB_BLOCK_TYPE_HEADER,
    .name = "DistributedAero3D",
    .version = 1,
    .doc = "Distributed aerodynamics in both bending planes (paper eq. 7 for alpha* and beta*). "
           "From the air-relative CG velocity V - wind (uniform 3D wind, body axes): alpha, beta, "
           "airspeed and qbar = rho |V - wind|^2 / 2. At each segment i (r_i = x_cg - s_i ahead "
           "of the CG) alpha*_i = alpha - r_i q / V + w_dot_i / V + w'_i + We_alpha,i and "
           "beta*_i = beta + r_i r / V + v_dot_i / V + v'_i + We_beta,i (w, v the pitch- and "
           "yaw-plane elastic lines); F_z,i = -qbar S_ref cn_i alpha*_i, F_y,i = -qbar S_ref "
           "cn_yaw,i beta*_i; the resultant F = (0, sum F_y, sum F_z) and the moment about the CG "
           "M = (0, -sum r_i F_z,i, sum r_i F_y,i). See docs/physics/aerodynamics.md.",
    .inputs = aero3_in,
    .n_inputs = N3_INPUTS,
    .outputs = aero3_out,
    .n_outputs = N3_OUTPUTS,
    .params = aero3_params,
    .n_params = N3_PARAMS,
    .setup = aero3_setup,
    .output = aero3_outputs,
    .extension = aero3_extension,
};
