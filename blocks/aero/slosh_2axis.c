/*
 * Slosh2Axis: the first slosh mode of one tank free to move in both lateral directions, as a
 * spherical pendulum (exact, or linearised) or a two-axis spring-mass analog, with the same tank
 * formulas as Slosh (slosh_model.c). Outputs the force and moment vectors the sloshing liquid
 * applies to the vehicle. Its motion in one plane is Slosh's model; derivation, signs and the
 * choices made: docs/physics/slosh.md, "Two axes".
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/slosh_model.h"
#include "limber/blockutil.h"

#include <math.h>
#include <string.h>

enum {
    P_STATE0 = LB__SLOSH_P_STATE0,
    P_TABLE = LB__SLOSH_P_TABLE,
    P_RATE0 = LB__SLOSH_N_COMMON,
    P_SMALL,
    P_FRAME,
    N_PARAMS
};
enum { U_H = 0, U_A, U_ALAT, U_OMEGA_DOT, N_IN };
enum { Y_F = 0, Y_M, Y_LOAD_Y, Y_LOAD_Z, Y_STATE, Y_INFO, N_OUT };

/* Below this cosine of the rod's tilt (89.99 degrees) the exact pendulum is declared lost: the
 * axial rate of the bob, sigma . sigma' / cos, would grow without bound. */
static const double MIN_COS_TILT = 1.7e-4;

typedef struct slosh2_work {
    lb__aero_slosh_tank tank;
    int small_angle; /* pendulum only: 1 the linearised equations (two copies of Slosh's) */
    int body_frame;  /* frame="body": the bob's motion in the rotating, accelerating body frame */
} slosh2_work;

static int frame_kind(const char *s)
{
    return strcmp(s, "translating") == 0 ? 0 : (strcmp(s, "body") == 0 ? 1 : -1);
}

/* Whether the rod is (nearly) perpendicular to the tank axis; s2 = |sigma|^2. */
static int pendulum_lost(double s2)
{
    return !(1.0 - s2 >= MIN_COS_TILT * MIN_COS_TILT);
}

static lb_status report_lost(const lb_block *b, double s2)
{
    return lb_block_fail(b->host,
                         "the slosh pendulum swung to %.2f degrees from the tank axis: the "
                         "first-mode analog of a settled liquid does not hold there (is the "
                         "axial acceleration 'a' positive?)",
                         asin(fmin(1.0, sqrt(s2))) * 180.0 / 3.14159265358979323846);
}

static lb_status slosh2_setup(lb_setup *s)
{
    const lb_param *pr = s->params;
    const int vec[] = {P_STATE0, P_RATE0};
    int body;
    if (lb__aero_slosh_check(s) != LB_OK) {
        return LB_ERROR;
    }
    for (size_t k = 0; k < sizeof vec / sizeof vec[0]; k++) {
        const lb_param *p = &pr[vec[k]];
        int n = lb_param_numel(p);
        if ((n != 1 && n != 2) || !isfinite(p->v[0]) || !isfinite(p->v[n - 1])) {
            return lb_block_fail(s->host,
                                 "parameter '%s' must be a finite scalar or a "
                                 "[y z] pair",
                                 s->type->params[vec[k]].name);
        }
    }
    if (lb_param_numel(&pr[P_SMALL]) != 1 || !isfinite(pr[P_SMALL].v[0])) {
        return lb_block_fail(s->host, "parameter 'small_angle' must be 0 or 1");
    }
    body = frame_kind(pr[P_FRAME].str);
    if (body < 0) {
        return lb_block_fail(s->host,
                             "parameter 'frame' must be \"translating\" or \"body\", got \"%s\"",
                             pr[P_FRAME].str);
    }
    if (body && pr[P_SMALL].v[0] != 0.0 && strcmp(pr[LB__SLOSH_P_MODEL].str, "pendulum") == 0) {
        return lb_block_fail(s->host, "frame=\"body\" takes the exact pendulum or the spring: "
                                      "the rotating-frame terms of a linearised pendulum are not "
                                      "defined (set small_angle to 0)");
    }
    if (s->final) {
        const int widths[N_IN] = {1, 1, 2, body ? 6 : 3};
        for (int i = 0; i < N_IN; i++) {
            s->in_width[i] = widths[i];
        }
    }
    for (int o = 0; o < N_OUT; o++) {
        s->out_width[o] = 1;
        /* frame="translating": nothing depends directly on the accelerations that drive the
         * slosh states (the exact pendulum's rod tension leaves out the lateral specific force,
         * a second-order term, for this reason: docs/physics/slosh.md). frame="body": the force
         * on the vehicle is the bob's whole inertia force, which the accelerations set (a
         * constraint force: the slosh and the rigid body form an algebraic loop). */
        if (!body || o == Y_INFO) {
            s->feedthrough[o * s->in_cap + U_ALAT] = 0;
            s->feedthrough[o * s->in_cap + U_OMEGA_DOT] = 0;
        }
    }
    s->out_width[Y_F] = 3;
    s->out_width[Y_M] = 3;
    s->out_width[Y_STATE] = 4;
    s->out_width[Y_INFO] = 6;
    s->feedthrough[Y_STATE * s->in_cap + U_H] = 0;
    s->feedthrough[Y_STATE * s->in_cap + U_A] = 0;
    s->n_cstates = 4;
    s->work_size = sizeof(slosh2_work);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status slosh2_init(lb_block *b)
{
    slosh2_work *w = b->work;
    const lb_param *pr = b->params;
    lb__aero_slosh_tank_init(pr, &w->tank);
    w->small_angle = pr[P_SMALL].v[0] != 0.0;
    w->body_frame = frame_kind(pr[P_FRAME].str) == 1;
    if (!b->restoring) {
        for (int k = 0; k < 2; k++) {
            b->x[k] = lb_param_bcast(&pr[P_STATE0], k);
            b->x[2 + k] = lb_param_bcast(&pr[P_RATE0], k);
        }
        if (!w->tank.spring && !w->small_angle &&
            pendulum_lost(b->x[0] * b->x[0] + b->x[1] * b->x[1])) {
            return lb_block_fail(b->host, "parameter 'state0': the components of the rod's "
                                          "direction, sin(tilt) [cos(azimuth) sin(azimuth)], "
                                          "must have a norm below 1");
        }
    }
    return LB_OK;
}

/* r x f for 3-vectors. */
static void cross(const double *r, const double *f, double *out)
{
    out[0] = r[1] * f[2] - r[2] * f[1];
    out[1] = r[2] * f[0] - r[0] * f[2];
    out[2] = r[0] * f[1] - r[1] * f[0];
}

/* The exact spherical pendulum: rod tension along e at the hinge, dashpot at the bob. */
static lb_status pendulum_outputs(const lb_block *b, const lb__aero_slosh_now *n, double *F,
                                  double *M)
{
    const double *x = b->x;
    double m1 = n->m.m1, L = n->m.L1;
    double s2 = x[0] * x[0] + x[1] * x[1], ex, ex_dot, v2, N, c;
    double e[3], e_dot[3], Fk[3], Fc[3], r_h[3], r_b[3], Mk[3], Mc[3];
    if (!(m1 > 0.0) || !(L > 0.0)) {
        F[0] = F[1] = F[2] = M[0] = M[1] = M[2] = 0.0;
        return LB_OK;
    }
    if (pendulum_lost(s2)) {
        return report_lost(b, s2);
    }
    ex = -sqrt(1.0 - s2);
    ex_dot = -(x[0] * x[2] + x[1] * x[3]) / ex;
    v2 = x[2] * x[2] + x[3] * x[3] + ex_dot * ex_dot;
    /* Tension from the bob's radial equation, N = m1 (L |e'|^2 - f . e), with f . e taken as
     * a e_x: the lateral specific force's share (second order) is left out so that the outputs
     * do not depend on a_lat (no algebraic loop through the rigid body). */
    N = m1 * (L * v2 - n->a * ex);
    c = m1 * n->zw2 * L;
    e[0] = ex, e[1] = x[0], e[2] = x[1];
    e_dot[0] = ex_dot, e_dot[1] = x[2], e_dot[2] = x[3];
    r_h[0] = n->r_hinge, r_h[1] = 0.0, r_h[2] = 0.0;
    for (int k = 0; k < 3; k++) {
        Fk[k] = N * e[k];
        Fc[k] = c * e_dot[k];
        r_b[k] = r_h[k] + L * e[k];
        F[k] = Fk[k] + Fc[k];
    }
    cross(r_h, Fk, Mk);
    cross(r_b, Fc, Mc);
    for (int k = 0; k < 3; k++) {
        M[k] = Mk[k] + Mc[k];
    }
    return LB_OK;
}

/* frame="body" (docs/physics/slosh.md, "Rotating frame"): the bob's motion relative to the body,
 * which turns at Omega and accelerates, from Newton's law for the bob alone,
 *   m1 (f_p + 2 Omega x rho' + rho'') = (forces of the body on the bob),
 * with f_p the specific force of the body point where the bob is, from the tank bottom's
 * f_t = (a, a_lat) by rigid-body kinematics, f_p = f_t + Omega' x d + Omega x (Omega x d), d the
 * bob's position from the tank bottom and rho' its velocity in the body frame. The force on the
 * vehicle is then minus the force on the bob, -m1 (f_p + 2 Omega x rho' + rho''), exactly, and
 * its moment about x_cg is rho x F with rho the bob's position from x_cg: every force between
 * the two acts through the bob (the rod also through the hinge). Writes the outputs F, M and the
 * integrated accelerations acc[2] (sigma'' or the displacements'). */
static lb_status body_frame(const lb_block *b, const lb__aero_slosh_now *n, double *F, double *M,
                            double *acc)
{
    const slosh2_work *w = b->work;
    const double *x = b->x, *wd = b->u[U_OMEGA_DOT], *om = b->u[U_OMEGA_DOT] + 3;
    const double m1 = n->m.m1, L = n->m.L1;
    const double ft[3] = {b->u[U_A][0], b->u[U_ALAT][0], b->u[U_ALAT][1]};
    double d[3], rho[3], vrel[3], e[3], e_dot[3], t1[3], t2[3], g[3];
    F[0] = F[1] = F[2] = M[0] = M[1] = M[2] = acc[0] = acc[1] = 0.0;
    if (!(m1 > 0.0) || (!w->tank.spring && !(L > 0.0))) {
        return LB_OK; /* an empty tank: nothing sloshes */
    }
    if (w->tank.spring) {
        /* The bob at the slosh-mass station, displaced laterally by (y, z); axially it moves
         * with the body. */
        d[0] = n->m.h_mass, d[1] = x[0], d[2] = x[1];
        vrel[0] = 0.0, vrel[1] = x[2], vrel[2] = x[3];
    } else {
        /* The rod e (unit, from the hinge to the bob) and its rate e', as the translating
         * frame's pendulum has them. */
        double s2 = x[0] * x[0] + x[1] * x[1];
        if (pendulum_lost(s2)) {
            return report_lost(b, s2);
        }
        e[0] = -sqrt(1.0 - s2), e[1] = x[0], e[2] = x[1];
        e_dot[0] = -(x[0] * x[2] + x[1] * x[3]) / e[0], e_dot[1] = x[2], e_dot[2] = x[3];
        for (int k = 0; k < 3; k++) {
            d[k] = L * e[k];
            vrel[k] = L * e_dot[k];
        }
        d[0] += n->m.h_hinge;
    }
    /* g = f_p + 2 Omega x rho': what the bob's specific force would be without relative
     * acceleration. */
    cross(om, d, t1);
    cross(om, t1, t2);
    cross(wd, d, t1);
    for (int k = 0; k < 3; k++) {
        g[k] = ft[k] + t1[k] + t2[k];
    }
    cross(om, vrel, t1);
    for (int k = 0; k < 3; k++) {
        g[k] += 2.0 * t1[k];
        rho[k] = d[k];
    }
    rho[0] += n->r_hinge - n->m.h_hinge; /* from x_cg: the tank bottom is at x_cg - x_tank */
    if (w->tank.spring) {
        /* Lateral: spring and dashpot; axial: the constraint force m1 g_x that holds the bob's
         * station. */
        for (int k = 0; k < 2; k++) {
            acc[k] = -g[1 + k] - n->w2 * x[k] - n->zw2 * x[2 + k];
            F[1 + k] = m1 * (n->w2 * x[k] + n->zw2 * x[2 + k]);
        }
        F[0] = -m1 * g[0];
    } else {
        /* Tension N from the bob's radial equation, dashpot on the relative velocity L e'
         * (the sums in the translating frame's order: with no rates and no lateral or angular
         * acceleration the two frames integrate the same numbers). */
        double v2 = x[2] * x[2] + x[3] * x[3] + e_dot[0] * e_dot[0]; /* |e'|^2 */
        double ge = e[0] * g[0] + e[1] * g[1] + e[2] * g[2], N = m1 * (L * v2 - ge);
        for (int k = 0; k < 2; k++) {
            acc[k] = -(g[1 + k] - x[k] * ge) / L - v2 * x[k] - n->zw2 * x[2 + k];
        }
        for (int k = 0; k < 3; k++) {
            F[k] = N * e[k] + m1 * n->zw2 * vrel[k];
        }
    }
    cross(rho, F, M);
    return LB_OK;
}

static lb_status slosh2_outputs(lb_block *b)
{
    const slosh2_work *w = b->work;
    lb__aero_slosh_now n =
        lb__aero_slosh_at(&w->tank, &b->params[P_TABLE], b->u[U_H][0], b->u[U_A][0]);
    double m1 = n.m.m1, *F = b->y[Y_F], *M = b->y[Y_M], acc[2];
    if (w->body_frame) {
        if (body_frame(b, &n, F, M, acc) != LB_OK) {
            return LB_ERROR;
        }
    } else if (w->tank.spring || w->small_angle) {
        /* Two copies of Slosh's equations, one per lateral axis; the y axis is the z axis turned
         * by +90 degrees about x (z -> -y, y -> z), so its moment enters M_z with the sign
         * that rotation gives. */
        double Fk[2], Fc[2];
        for (int k = 0; k < 2; k++) {
            if (w->tank.spring) {
                Fk[k] = m1 * n.w2 * b->x[k];
                Fc[k] = m1 * n.zw2 * b->x[2 + k];
            } else {
                Fk[k] = m1 * n.a * b->x[k];
                Fc[k] = m1 * n.zw2 * n.m.L1 * b->x[2 + k];
            }
        }
        F[0] = -m1 * n.a;
        F[1] = Fk[0] + Fc[0];
        F[2] = Fk[1] + Fc[1];
        M[0] = 0.0;
        if (w->tank.spring) {
            M[1] = -n.r_mass * (Fk[1] + Fc[1]) - m1 * n.a * b->x[1];
            M[2] = n.r_mass * (Fk[0] + Fc[0]) + m1 * n.a * b->x[0];
        } else {
            M[1] = -n.r_hinge * Fk[1] - n.r_mass * Fc[1];
            M[2] = n.r_hinge * Fk[0] + n.r_mass * Fc[0];
        }
    } else if (pendulum_outputs(b, &n, F, M) != LB_OK) {
        return LB_ERROR;
    }
    b->y[Y_LOAD_Y][0] = F[1];
    b->y[Y_LOAD_Z][0] = F[2];
    for (int k = 0; k < 4; k++) {
        b->y[Y_STATE][k] = b->x[k];
    }
    b->y[Y_INFO][0] = sqrt(n.w2);
    b->y[Y_INFO][1] = m1;
    b->y[Y_INFO][2] = n.m.L1;
    b->y[Y_INFO][3] = w->tank.x_tank - n.m.h_hinge;
    b->y[Y_INFO][4] = w->tank.x_tank - n.m.h_mass;
    b->y[Y_INFO][5] = n.zeta;
    return LB_OK;
}

static lb_status slosh2_derivatives(lb_block *b)
{
    const slosh2_work *w = b->work;
    lb__aero_slosh_now n =
        lb__aero_slosh_at(&w->tank, &b->params[P_TABLE], b->u[U_H][0], b->u[U_A][0]);
    const double *x = b->x, *wd = b->u[U_OMEGA_DOT];
    double L = n.m.L1, a_m[2];
    /* Lateral specific force at the slosh mass's station: the tank bottom's plus the angular
     * acceleration's share over the height h_mass, (p', q', r') x (h_mass, 0, 0). */
    a_m[0] = b->u[U_ALAT][0] + wd[2] * n.m.h_mass;
    a_m[1] = b->u[U_ALAT][1] - wd[1] * n.m.h_mass;
    b->dx[0] = x[2];
    b->dx[1] = x[3];
    if (w->body_frame) {
        double F[3], M[3];
        return body_frame(b, &n, F, M, b->dx + 2);
    }
    if (w->tank.spring || w->small_angle) {
        for (int k = 0; k < 2; k++) {
            double forcing = w->tank.spring ? a_m[k] : (L > 0.0 ? a_m[k] / L : 0.0);
            b->dx[2 + k] = -n.w2 * x[k] - n.zw2 * x[2 + k] - forcing;
        }
    } else if (L > 0.0) {
        /* e'' = -(f - e (e . f)) / L - |e'|^2 e - 2 zeta omega e', lateral components, with the
         * specific force f = (a, a_m) of the tank frame. */
        double s2 = x[0] * x[0] + x[1] * x[1], ex, ex_dot, v2, ef;
        if (pendulum_lost(s2)) {
            return report_lost(b, s2);
        }
        ex = -sqrt(1.0 - s2);
        ex_dot = -(x[0] * x[2] + x[1] * x[3]) / ex;
        v2 = x[2] * x[2] + x[3] * x[3] + ex_dot * ex_dot;
        ef = ex * n.a + x[0] * a_m[0] + x[1] * a_m[1];
        for (int k = 0; k < 2; k++) {
            b->dx[2 + k] = -(a_m[k] - x[k] * ef) / L - v2 * x[k] - n.zw2 * x[2 + k];
        }
    } else {
        /* An empty tank: nothing sloshes (Slosh does the same). */
        b->dx[2] = b->dx[3] = 0.0;
    }
    return LB_OK;
}

static const lb_port_decl slosh2_in[] = {
    {"h", "Fill depth above the tank bottom, m (0: empty)."},
    {"a", "Axial specific force (thrust acceleration), m/s^2, positive forward."},
    {"a_lat", "Lateral specific force [y, z] at the tank-bottom station x_tank, m/s^2 (the "
              "acceleration there minus gravity), width 2."},
    {"omega_dot", "Angular acceleration (p', q', r'), rad/s^2, width 3 (RigidBody6DOF's "
                  "omega_dot); frame=\"translating\" does not use p'. frame=\"body\": width 6, "
                  "[p' q' r' p q r], the rates (RigidBody6DOF's omega) after the "
                  "accelerations."},
};
static const lb_port_decl slosh2_out[] = {
    {"F", "Force of the slosh mass on the vehicle, body axes, N (width 3)."},
    {"M", "Its moment about x_cg, body axes, N m (width 3)."},
    {"load_y", "Lateral load along +y for a yaw-plane FlexBeam (= F(2)), N; apply at x_tank."},
    {"load_z", "Lateral load along +z for a pitch-plane FlexBeam (= F(3)), N; apply at x_tank."},
    {"state", "[sigma_y, sigma_z, sigma_y', sigma_z']: pendulum, the lateral components of the "
              "rod's unit vector (small_angle: the two rod angles, rad); spring, the "
              "displacements [y, z, y', z'] (m)."},
    {"info", "[omega1 (rad/s), m1 (kg), L1 (m), hinge station, slosh-mass station, zeta]."},
};
static const lb_param_decl slosh2_params[] = {
    {"tank", LB_PARAM_STRING, "cylinder", "\"cylinder\" (upright, flat bottom) or \"sphere\"."},
    {"model", LB_PARAM_STRING, "pendulum",
     "\"pendulum\" (spherical pendulum) or \"spring\" "
     "(two-axis spring-mass)."},
    {"R", LB_PARAM_REAL, NULL, "Tank radius, m."},
    {"x_tank", LB_PARAM_REAL, NULL, "Station of the tank bottom (its aft end), m from the nose."},
    {"x_cg", LB_PARAM_REAL, NULL, "Station of the CG the moment is taken about, m."},
    {"rho_liquid", LB_PARAM_REAL, "1000", "Liquid density, kg/m^3."},
    {"damping", LB_PARAM_REAL, "", "Damping ratio zeta; empty: 0.83 sqrt(nu / sqrt(a R^3))."},
    {"viscosity", LB_PARAM_REAL, "1e-6", "Kinematic viscosity nu, m^2/s (empirical damping)."},
    {"state0", LB_PARAM_REAL, "0",
     "Initial [sigma_y sigma_z] (pendulum: sin(tilt) times the tilt's direction; small_angle: "
     "the angles, rad) or [y z] (spring, m); a scalar sets both."},
    {"sphere_table", LB_PARAM_REAL, "",
     "Sphere only: [fill fractions h/(2R); omega^2 R / a], 2 x n; empty: the built-in table."},
    {"rate0", LB_PARAM_REAL, "0", "Initial rates of state0's components, 1/s (or m/s)."},
    {"small_angle", LB_PARAM_REAL, "0",
     "Pendulum: 1 the linearised equations (in each plane exactly Slosh's), 0 the exact "
     "spherical pendulum."},
    {"frame", LB_PARAM_STRING, "translating",
     "\"translating\": the tank frame translates (the rates enter through omega_dot only; as "
     "version 1); \"body\": the bob moves in the rotating body frame (centrifugal, Coriolis "
     "and Euler terms; omega_dot takes [omega_dot; omega]; a and a_lat the whole specific force "
     "at x_tank, e.g. Accelerometer3) and the force on the vehicle is exactly the bob's inertia "
     "force (an algebraic loop with the rigid body); exact pendulum or spring."},
};

const lb_block_type lb_block_Slosh2Axis = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Slosh2Axis",
    .version = 2,
    .doc = "First-mode liquid slosh in one tank free to move in both lateral directions (paper "
           "2.5): a spherical pendulum (exact, or linearised with small_angle) or a two-axis "
           "spring-mass analog, with Slosh's tank formulas (mass m1, omega1^2 = lambda a / R, "
           "length L1 = R / lambda and locations from the fill depth h and axial acceleration "
           "a). Inputs also the lateral specific force [y, z] at the tank and the angular "
           "acceleration; outputs the force and moment vectors on the vehicle (whose rigid "
           "body must not include m1). In one plane it is Slosh. frame=\"body\" adds the "
           "rotating-frame terms and makes the reaction on the vehicle exactly the bob's "
           "(momentum conserved). See docs/physics/slosh.md.",
    .inputs = slosh2_in,
    .n_inputs = N_IN,
    .outputs = slosh2_out,
    .n_outputs = N_OUT,
    .params = slosh2_params,
    .n_params = N_PARAMS,
    .setup = slosh2_setup,
    .init = slosh2_init,
    .output = slosh2_outputs,
    .derivatives = slosh2_derivatives,
};
