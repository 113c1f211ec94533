/*
 * GimbaledEngine: the force and moment a gimballed engine applies to the vehicle in the pitch
 * plane (paper 2.10 and eq. 11): the static thrust component with exact trigonometry (or the
 * small-angle form), plus the inertial reaction of the swinging engine driven by delta''.
 * Derivation, signs and the tail-wags-dog check: docs/physics/engine.md.
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/engine_model.h"
#include "limber/blockutil.h"

#include <math.h>
#include <string.h>

enum { U_T = 0, U_DELTA, U_DDOT };
enum { Y_FX = 0, Y_FZ, Y_MY, Y_LOAD };

typedef lb__aero_engine_arm engine_work;

static int force_kind(const char *s)
{
    if (strcmp(s, "momentum") == 0) {
        return 0;
    }
    if (strcmp(s, "paper") == 0) {
        return 1;
    }
    return -1;
}

static lb_status scalar_param(const lb_setup *s, int index, int nonneg)
{
    const lb_param *p = &s->params[index];
    if (lb_param_numel(p) != 1 || !isfinite(p->v[0]) || (nonneg && p->v[0] < 0.0)) {
        return lb_block_fail(s->host, "parameter '%s' must be a finite%s scalar",
                             s->type->params[index].name, nonneg ? " non-negative" : "");
    }
    return LB_OK;
}

lb_status lb__aero_engine_check(const lb_setup *s)
{
    const lb_param *pr = s->params;
    for (int k = LB__ENGINE_P_XG; k <= LB__ENGINE_P_SMALL; k++) {
        if (scalar_param(s, k, k >= LB__ENGINE_P_MD) != LB_OK) {
            return LB_ERROR;
        }
    }
    if (force_kind(pr[LB__ENGINE_P_FORCE].str) < 0) {
        return lb_block_fail(s->host,
                             "parameter 'force_model' must be \"momentum\" or \"paper\", got "
                             "\"%s\"",
                             pr[LB__ENGINE_P_FORCE].str);
    }
    if (force_kind(pr[LB__ENGINE_P_FORCE].str) == 1 &&
        pr[LB__ENGINE_P_XG].v[0] - pr[LB__ENGINE_P_XCG].v[0] == 0.0) {
        return lb_block_fail(s->host, "force_model \"paper\" divides by l_CG = x_gimbal - x_cg, "
                                      "which is zero");
    }
    return LB_OK;
}

void lb__aero_engine_arm_init(const lb_param *pr, lb__aero_engine_arm *w)
{
    double md = pr[LB__ENGINE_P_MD].v[0], lh = pr[LB__ENGINE_P_LH].v[0];
    w->l_cg = pr[LB__ENGINE_P_XG].v[0] - pr[LB__ENGINE_P_XCG].v[0];
    w->mlh = md * lh;
    w->I_hinge = pr[LB__ENGINE_P_JD].v[0] + md * lh * lh;
    w->small_angle = pr[LB__ENGINE_P_SMALL].v[0] != 0.0;
    w->paper_force = force_kind(pr[LB__ENGINE_P_FORCE].str) == 1;
}

static lb_status engine_setup(lb_setup *s)
{
    if (lb__aero_engine_check(s) != LB_OK) {
        return LB_ERROR;
    }
    for (int i = 0; i < 3; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    for (int o = 0; o < 4; o++) {
        s->out_width[o] = 1;
    }
    /* The axial force does not depend on the gimbal acceleration. */
    s->feedthrough[Y_FX * s->in_cap + U_DDOT] = 0;
    s->work_size = sizeof(engine_work);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status engine_init(lb_block *b)
{
    lb__aero_engine_arm_init(b->params, b->work);
    return LB_OK;
}

static lb_status engine_outputs(lb_block *b)
{
    const engine_work *w = b->work;
    double T = b->u[U_T][0], d = b->u[U_DELTA][0], dd = b->u[U_DDOT][0];
    double c = w->small_angle ? 1.0 : cos(d), sn = w->small_angle ? d : sin(d);
    /* Inertial reaction of the engine swinging about its hinge (eq. 11 with J_d taken about the
     * hinge: J_d + m_d l_h^2), and the lateral force through the hinge. */
    double Md = (w->mlh * w->l_cg + w->I_hinge) * dd;
    double Fd = w->paper_force ? Md / w->l_cg : w->mlh * dd;
    double Fz = T * sn + Fd;
    b->y[Y_FX][0] = T * c;
    b->y[Y_FZ][0] = Fz;
    b->y[Y_MY][0] = T * w->l_cg * sn + Md;
    b->y[Y_LOAD][0] = Fz;
    return LB_OK;
}

static const lb_port_decl engine_in[] = {
    {"T", "Thrust, N."},
    {"delta", "Gimbal angle, rad (positive: thrust component along +z, nose-up moment)."},
    {"delta_ddot", "Gimbal angular acceleration, rad/s^2 (the Actuator's delta_ddot)."},
};
static const lb_port_decl engine_out[] = {
    {"Fx", "Force on the vehicle along body x, N."},
    {"Fz", "Force on the vehicle along body z, N."},
    {"My", "Pitch moment about the CG, N m (positive nose-up)."},
    {"load", "Lateral load at the gimbal station for FlexBeam (= Fz, along +z), N."},
};
static const lb_param_decl engine_params[] = {
    {"x_gimbal", LB_PARAM_REAL, NULL, "Station of the gimbal (hinge), m from the nose."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the vehicle CG, m; l_CG = x_gimbal - x_cg."},
    {"m_engine", LB_PARAM_REAL, "0", "Mass of the swinging engine m_d, kg."},
    {"l_h", LB_PARAM_REAL, "0", "Distance from the hinge aft to the engine's CG l_h, m."},
    {"J_engine", LB_PARAM_REAL, "0", "Engine pitch inertia about its own CG J_d, kg m^2."},
    {"small_angle", LB_PARAM_REAL, "0",
     "1: the linear form F_x = T, F_z = T delta, M_y = T l_CG delta."},
    {"force_model", LB_PARAM_STRING, "momentum",
     "Lateral inertial force: \"momentum\" (m_d l_h delta'', the engine CG's reaction; the "
     "rest of M_d is a couple) or \"paper\" (F_d = M_d / l_CG, eq. 11)."},
};

const lb_block_type lb_block_GimbaledEngine = {
    LB_BLOCK_TYPE_HEADER,
    .name = "GimbaledEngine",
    .version = 1,
    .doc = "A gimballed engine in the pitch plane (paper 2.10, eq. 11): F_x = T cos delta, "
           "F_z = T sin delta + F_d, M_y = T l_CG sin delta + M_d with l_CG = x_gimbal - x_cg, "
           "M_d = (m_d l_h l_CG + J_d + m_d l_h^2) delta'' and F_d = m_d l_h delta'' (or M_d / "
           "l_CG with force_model \"paper\"). delta'' should come from the Actuator's "
           "delta_ddot output. 'load' is F_z for FlexBeam's point load at the gimbal. "
           "See docs/physics/engine.md.",
    .inputs = engine_in,
    .n_inputs = 3,
    .outputs = engine_out,
    .n_outputs = 4,
    .params = engine_params,
    .n_params = 7,
    .setup = engine_setup,
    .init = engine_init,
    .output = engine_outputs,
};
