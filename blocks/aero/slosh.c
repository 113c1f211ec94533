/*
 * Slosh: the first slosh mode of one tank as a pendulum (or spring-mass) analog whose mass,
 * frequency and location follow the fill depth and the axial acceleration (paper 2.5; NASA
 * SP-106). Outputs the force and moment the sloshing liquid applies to the vehicle.
 * Derivation and signs: docs/physics/slosh.md.
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/slosh_model.h"
#include "limber/blockutil.h"

#include <math.h>

enum { P_STATE0 = LB__SLOSH_P_STATE0, P_TABLE = LB__SLOSH_P_TABLE };
enum { U_H = 0, U_A, U_ALAT, U_QDOT };
enum { Y_FX = 0, Y_FZ, Y_MY, Y_LOAD, Y_STATE, Y_INFO, N_OUT };

typedef lb__aero_slosh_tank slosh_work;
typedef lb__aero_slosh_now slosh_now;

static lb_status slosh_setup(lb_setup *s)
{
    const lb_param *p0 = &s->params[P_STATE0];
    if (lb__aero_slosh_check(s) != LB_OK) {
        return LB_ERROR;
    }
    if (lb_param_numel(p0) != 1 || !isfinite(p0->v[0])) {
        return lb_block_fail(s->host, "parameter 'state0' must be a finite scalar");
    }
    for (int i = 0; i < 4; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    for (int o = 0; o < N_OUT; o++) {
        s->out_width[o] = 1;
        /* Nothing depends directly on the accelerations that drive the slosh states. */
        s->feedthrough[o * s->in_cap + U_ALAT] = 0;
        s->feedthrough[o * s->in_cap + U_QDOT] = 0;
    }
    s->out_width[Y_STATE] = 2;
    s->out_width[Y_INFO] = 6;
    s->feedthrough[Y_STATE * s->in_cap + U_H] = 0;
    s->feedthrough[Y_STATE * s->in_cap + U_A] = 0;
    s->n_cstates = 2;
    s->work_size = sizeof(slosh_work);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status slosh_init(lb_block *b)
{
    slosh_work *w = b->work;
    const lb_param *pr = b->params;
    lb__aero_slosh_tank_init(pr, w);
    if (!b->restoring) {
        b->x[0] = pr[P_STATE0].v[0];
        b->x[1] = 0.0;
    }
    return LB_OK;
}

static lb_status slosh_outputs(lb_block *b)
{
    const slosh_work *w = b->work;
    slosh_now n = lb__aero_slosh_at(w, &b->params[P_TABLE], b->u[U_H][0], b->u[U_A][0]);
    double m1 = n.m.m1, Fk, Fc, My;
    if (w->spring) {
        /* Spring m1 w^2 y and dashpot at the slosh mass, plus the axial force -m1 a carried at
         * the mass's lateral offset y. */
        Fk = m1 * n.w2 * b->x[0];
        Fc = m1 * n.zw2 * b->x[1];
        My = -n.r_mass * (Fk + Fc) - m1 * n.a * b->x[0];
    } else {
        /* The rod pulls the hinge toward the bob (m1 a psi), the dashpot acts at the bob. */
        Fk = m1 * n.a * b->x[0];
        Fc = m1 * n.zw2 * n.m.L1 * b->x[1];
        My = -n.r_hinge * Fk - n.r_mass * Fc;
    }
    b->y[Y_FX][0] = -m1 * n.a;
    b->y[Y_FZ][0] = Fk + Fc;
    b->y[Y_MY][0] = My;
    b->y[Y_LOAD][0] = Fk + Fc;
    b->y[Y_STATE][0] = b->x[0];
    b->y[Y_STATE][1] = b->x[1];
    b->y[Y_INFO][0] = sqrt(n.w2);
    b->y[Y_INFO][1] = m1;
    b->y[Y_INFO][2] = n.m.L1;
    b->y[Y_INFO][3] = w->x_tank - n.m.h_hinge;
    b->y[Y_INFO][4] = w->x_tank - n.m.h_mass;
    b->y[Y_INFO][5] = n.zeta;
    return LB_OK;
}

static lb_status slosh_derivatives(lb_block *b)
{
    const slosh_work *w = b->work;
    slosh_now n = lb__aero_slosh_at(w, &b->params[P_TABLE], b->u[U_H][0], b->u[U_A][0]);
    /* Lateral acceleration of the slosh mass's station: the tank station's plus the pitch
     * acceleration's share over the height h_mass (points ahead move along -z nose-up). */
    double a_mass = b->u[U_ALAT][0] - b->u[U_QDOT][0] * n.m.h_mass;
    double forcing = w->spring ? a_mass : (n.m.L1 > 0.0 ? a_mass / n.m.L1 : 0.0);
    b->dx[0] = b->x[1];
    b->dx[1] = -n.w2 * b->x[0] - n.zw2 * b->x[1] - forcing;
    return LB_OK;
}

static const lb_port_decl slosh_in[] = {
    {"h", "Fill depth above the tank bottom, m (0: empty)."},
    {"a", "Axial specific force (thrust acceleration), m/s^2, positive forward."},
    {"a_lat", "Lateral specific force at the tank-bottom station x_tank, m/s^2 along +z (the "
              "acceleration there minus gravity)."},
    {"q_dot", "Pitch angular acceleration, rad/s^2."},
};
static const lb_port_decl slosh_out[] = {
    {"Fx", "Axial force of the slosh mass on the vehicle, -m1 a, N."},
    {"Fz", "Lateral force on the vehicle, N along +z."},
    {"My", "Pitch moment about x_cg, N m, positive nose-up."},
    {"load", "Lateral load for FlexBeam (= Fz), N along +z."},
    {"state", "[psi, psi'] (pendulum, rad) or [y, y'] (spring, m)."},
    {"info", "[omega1 (rad/s), m1 (kg), L1 (m), hinge station, slosh-mass station, zeta]."},
};
static const lb_param_decl slosh_params[] = {
    {"tank", LB_PARAM_STRING, "cylinder", "\"cylinder\" (upright, flat bottom) or \"sphere\"."},
    {"model", LB_PARAM_STRING, "pendulum",
     "\"pendulum\" (angle states) or \"spring\" "
     "(displacement states)."},
    {"R", LB_PARAM_REAL, NULL, "Tank radius, m."},
    {"x_tank", LB_PARAM_REAL, NULL, "Station of the tank bottom (its aft end), m from the nose."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the CG the moment is taken about, m."},
    {"rho_liquid", LB_PARAM_REAL, "1000", "Liquid density, kg/m^3."},
    {"damping", LB_PARAM_REAL, "", "Damping ratio zeta; empty: 0.83 sqrt(nu / sqrt(a R^3))."},
    {"viscosity", LB_PARAM_REAL, "1e-6", "Kinematic viscosity nu, m^2/s (empirical damping)."},
    {"state0", LB_PARAM_REAL, "0", "Initial psi (rad, pendulum) or y (m, spring)."},
    {"sphere_table", LB_PARAM_REAL, "",
     "Sphere only: [fill fractions h/(2R); omega^2 R / a], 2 x n; empty: the built-in table."},
};

const lb_block_type lb_block_Slosh = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Slosh",
    .version = 1,
    .doc = "First-mode liquid slosh in one tank (paper 2.5) as a pendulum or spring-mass analog: "
           "mass m1, frequency omega1^2 = lambda a / R, pendulum length L1 = R / lambda and "
           "locations from the fill depth h and axial acceleration a (upright cylinder: NASA "
           "SP-106 formulas; sphere: tabulated). Inputs also the lateral acceleration at the "
           "tank and the pitch acceleration; outputs the force and moment on the vehicle (whose "
           "rigid body must not include m1). See docs/physics/slosh.md.",
    .inputs = slosh_in,
    .n_inputs = 4,
    .outputs = slosh_out,
    .n_outputs = N_OUT,
    .params = slosh_params,
    .n_params = 10,
    .setup = slosh_setup,
    .init = slosh_init,
    .output = slosh_outputs,
    .derivatives = slosh_derivatives,
};
