/*
 * GimbaledEngine2Axis: the force and moment vectors a gimballed engine that turns in two axes
 * (delta_y, delta_z, paper 2.10) applies to the vehicle, with its hinge anywhere on the aft
 * cross-section (several engines around the axis give roll control), plus the inertial
 * reaction of the swinging engine in both planes (eq. 11). With delta_z = 0 on the centerline
 * it is GimbaledEngine. Derivation and signs: docs/physics/engine.md, "Two axes".
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/engine_model.h"
#include "limber/blockutil.h"

#include <math.h>

enum { P_YG = LB__ENGINE_N_COMMON, P_ZG, N_PARAMS };
enum { U_T = 0, U_DY, U_DZ, U_DDY, U_DDZ, N_IN };
enum { Y_F = 0, Y_M, Y_LOAD_Y, Y_LOAD_Z, N_OUT };

typedef struct engine2_work {
    lb__aero_engine_arm arm;
    double r[3]; /* the hinge in body axes relative to the CG: (-l_CG, y_gimbal, z_gimbal) */
} engine2_work;

static lb_status engine2_setup(lb_setup *s)
{
    if (lb__aero_engine_check(s) != LB_OK) {
        return LB_ERROR;
    }
    for (int k = P_YG; k <= P_ZG; k++) {
        const lb_param *p = &s->params[k];
        if (lb_param_numel(p) != 1 || !isfinite(p->v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[k].name);
        }
    }
    for (int i = 0; i < N_IN; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    s->out_width[Y_F] = 3;
    s->out_width[Y_M] = 3;
    s->out_width[Y_LOAD_Y] = 1;
    s->out_width[Y_LOAD_Z] = 1;
    /* Each plane's lateral load depends on its own gimbal only. */
    s->feedthrough[Y_LOAD_Y * s->in_cap + U_DDY] = 0;
    s->feedthrough[Y_LOAD_Z * s->in_cap + U_DDZ] = 0;
    s->work_size = sizeof(engine2_work);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status engine2_init(lb_block *b)
{
    engine2_work *w = b->work;
    lb__aero_engine_arm_init(b->params, &w->arm);
    w->r[0] = -w->arm.l_cg;
    w->r[1] = b->params[P_YG].v[0];
    w->r[2] = b->params[P_ZG].v[0];
    return LB_OK;
}

static lb_status engine2_outputs(lb_block *b)
{
    const engine2_work *w = b->work;
    const lb__aero_engine_arm *a = &w->arm;
    const double *r = w->r;
    double T = b->u[U_T][0], dy = b->u[U_DY][0], dz = b->u[U_DZ][0];
    double ddy = b->u[U_DDY][0], ddz = b->u[U_DDZ][0];
    double d[3], Fs[3], Fd[3], Mdy, Mdz, *F = b->y[Y_F], *M = b->y[Y_M];
    if (a->small_angle) {
        d[0] = 1.0, d[1] = -dz, d[2] = dy;
    } else {
        /* The thrust line whose projections on the x-z and x-y planes make the angles delta_y
         * and -delta_z with the axis: direction (1, -tan dz, tan dy), normalised, written with
         * cosines so that it is defined up to 90 degrees in either plane. */
        double cy = cos(dy), sy = sin(dy), cz = cos(dz), sz = sin(dz);
        double norm = sqrt(cy * cy + sy * sy * cz * cz);
        if (!(norm > 1e-12)) {
            return lb_block_fail(b->host,
                                 "gimbal angles delta_y = %g and delta_z = %g rad leave "
                                 "no thrust direction (both at 90 degrees)",
                                 dy, dz);
        }
        d[0] = cy * cz / norm, d[1] = -cy * sz / norm, d[2] = sy * cz / norm;
    }
    /* Inertial reaction of the engine swinging about its hinge in each plane (eq. 11 with J_d
     * about the hinge), and its lateral force through the hinge; the yaw plane is the pitch
     * plane turned by +90 degrees about x (z -> -y), hence the sign of F_d,y. */
    Mdy = (a->mlh * a->l_cg + a->I_hinge) * ddy;
    Mdz = (a->mlh * a->l_cg + a->I_hinge) * ddz;
    Fd[0] = 0.0;
    Fd[1] = a->paper_force ? -Mdz / a->l_cg : -a->mlh * ddz;
    Fd[2] = a->paper_force ? Mdy / a->l_cg : a->mlh * ddy;
    for (int k = 0; k < 3; k++) {
        Fs[k] = T * d[k];
        F[k] = Fs[k] + Fd[k];
    }
    /* M = r x F_static + (r x F_d + the couple that makes the plane moments M_d): the couple
     * has no roll component, so the dynamic roll moment is that of F_d at the hinge. */
    M[0] = r[1] * Fs[2] - r[2] * Fs[1] + (r[1] * Fd[2] - r[2] * Fd[1]);
    M[1] = r[2] * Fs[0] + T * a->l_cg * d[2] + Mdy;
    M[2] = -r[1] * Fs[0] + T * a->l_cg * (-d[1]) + Mdz;
    b->y[Y_LOAD_Y][0] = F[1];
    b->y[Y_LOAD_Z][0] = F[2];
    return LB_OK;
}

static const lb_port_decl engine2_in[] = {
    {"T", "Thrust, N."},
    {"delta_y", "Pitch gimbal angle, rad (positive: thrust component along +z, nose-up "
                "moment M_y)."},
    {"delta_z", "Yaw gimbal angle, rad (positive: thrust component along -y, nose-right "
                "moment M_z)."},
    {"delta_y_ddot", "Pitch gimbal angular acceleration, rad/s^2 (its Actuator's delta_ddot)."},
    {"delta_z_ddot", "Yaw gimbal angular acceleration, rad/s^2 (its Actuator's delta_ddot)."},
};
static const lb_port_decl engine2_out[] = {
    {"F", "Force on the vehicle in body axes, N (width 3)."},
    {"M", "Moment about the CG in body axes, N m (width 3): roll, pitch (nose-up), yaw "
          "(nose-right)."},
    {"load_y", "Lateral load at the gimbal station along +y for a yaw-plane FlexBeam (= F(2)), "
               "N."},
    {"load_z", "Lateral load at the gimbal station along +z for a pitch-plane FlexBeam "
               "(= F(3)), N."},
};
static const lb_param_decl engine2_params[] = {
    {"x_gimbal", LB_PARAM_REAL, NULL, "Station of the gimbal (hinge), m from the nose."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the vehicle CG, m; l_CG = x_gimbal - x_cg."},
    {"m_engine", LB_PARAM_REAL, "0", "Mass of the swinging engine m_d, kg."},
    {"l_h", LB_PARAM_REAL, "0", "Distance from the hinge aft to the engine's CG l_h, m."},
    {"J_engine", LB_PARAM_REAL, "0",
     "Engine transverse inertia about its own CG J_d, kg m^2 (the same in both planes)."},
    {"small_angle", LB_PARAM_REAL, "0",
     "1: the linear form F = T (1, -delta_z, delta_y), M = r x F."},
    {"force_model", LB_PARAM_STRING, "momentum",
     "Lateral inertial force: \"momentum\" (m_d l_h delta'', the engine CG's reaction; the "
     "rest of M_d is a couple) or \"paper\" (F_d = M_d / l_CG, eq. 11)."},
    {"y_gimbal", LB_PARAM_REAL, "0", "Body-y offset of the hinge from the centerline, m (right)."},
    {"z_gimbal", LB_PARAM_REAL, "0", "Body-z offset of the hinge from the centerline, m (down)."},
};

const lb_block_type lb_block_GimbaledEngine2Axis = {
    LB_BLOCK_TYPE_HEADER,
    .name = "GimbaledEngine2Axis",
    .version = 1,
    .doc = "A gimballed engine turning in two axes (paper 2.10, eq. 11), its hinge at station "
           "x_gimbal and offset (y_gimbal, z_gimbal) from the centerline: thrust T along the "
           "line whose pitch-plane angle is delta_y and yaw-plane angle delta_z (positive "
           "delta_z: thrust along -y, nose-right moment), F = T d + F_d, M = r x T d + the "
           "inertial moments M_d = (m_d l_h l_CG + J_d + m_d l_h^2) delta'' in each plane and "
           "the roll moment of F_d at the hinge. Off-axis engines give roll moments; a Gain "
           "matrix mixes roll, pitch and yaw commands into each engine's delta_y, delta_z. "
           "With delta_z = 0 on the centerline it is GimbaledEngine. See "
           "docs/physics/engine.md.",
    .inputs = engine2_in,
    .n_inputs = N_IN,
    .outputs = engine2_out,
    .n_outputs = N_OUT,
    .params = engine2_params,
    .n_params = N_PARAMS,
    .setup = engine2_setup,
    .init = engine2_init,
    .output = engine2_outputs,
};
