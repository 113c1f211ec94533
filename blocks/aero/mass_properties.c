/*
 * MassProperties: the mass, CG station and inertia of a vehicle made of a dry structure and K
 * propellant tanks on the centerline, and their rates, from the propellant each tank still holds
 * (its states, drained by the input flow). Each tank's fill depth is an output so a Slosh block
 * can follow it. Derivation: docs/physics/variable-mass.md.
 *
 * The liquid of a tank is settled at its aft end (the thrust pushes it there) and taken as a
 * rigid solid of revolution: a cylinder of radius R, or the bottom cap of a sphere of radius R.
 * Its mass properties come from four integrals over the liquid's slices of radius a(z), z from
 * the tank bottom forward; their derivatives in the depth h are the integrands at h.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846
#define MAX_TANKS 64

enum { P_MDRY = 0, P_XDRY, P_IDRY, P_TANK, P_R, P_XTANK, P_RHO, P_MP0, N_PARAMS };
enum { Y_M = 0, Y_MDOT, Y_XCG, Y_XCGDOT, Y_I, Y_IDOT, Y_H, Y_MP, N_OUT };

typedef struct mp_work {
    int n;                 /* tanks */
    int sphere[MAX_TANKS]; /* 1: spherical tank, 0: cylinder */
    double R[MAX_TANKS], x_b[MAX_TANKS], rho[MAX_TANKS], cap[MAX_TANKS];
} mp_work;

/* The liquid of one tank at depth h: its mass, CG station, axial and transverse inertia about
 * its own CG, and the derivatives of those in the liquid mass. */
typedef struct tank_now {
    double p, h, s, Ja, Jt;
    double ds, dJa, dJt; /* d/dp */
} tank_now;

/* Cross-section a(z)^2 at height z above the tank bottom. */
static double section2(int sphere, double R, double z)
{
    return sphere ? z * (2.0 * R - z) : R * R;
}

/* The slice integrals from 0 to h of a^2, a^2 z, a^4 and a^2 z^2 (closed forms). */
static void slice_integrals(int sphere, double R, double h, double *q)
{
    if (sphere) {
        double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
        q[0] = R * h2 - h3 / 3.0;
        q[1] = 2.0 * R * h3 / 3.0 - h4 / 4.0;
        q[2] = 4.0 * R * R * h3 / 3.0 - R * h4 + h5 / 5.0;
        q[3] = R * h4 / 2.0 - h5 / 5.0;
    } else {
        double R2 = R * R;
        q[0] = R2 * h;
        q[1] = R2 * h * h / 2.0;
        q[2] = R2 * R2 * h;
        q[3] = R2 * h * h * h / 3.0;
    }
}

/* Depth of p kg of liquid: direct for a cylinder; Newton on the cap volume for a sphere (the
 * volume is increasing and convex-then-concave on [0, 2R]; bisection keeps Newton bracketed). */
static double depth_of(const mp_work *w, int k, double p)
{
    double R = w->R[k], c = p / (w->rho[k] * PI);
    if (!w->sphere[k]) {
        return c / (R * R);
    }
    double lo = 0.0, hi = 2.0 * R, h = R;
    for (int it = 0; it < 100; it++) {
        double f = R * h * h - h * h * h / 3.0 - c, df = h * (2.0 * R - h);
        if (f > 0.0) {
            hi = h;
        } else {
            lo = h;
        }
        double next = df > 0.0 ? h - f / df : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) {
            next = 0.5 * (lo + hi);
        }
        if (fabs(next - h) <= 1e-15 * R) {
            return next;
        }
        h = next;
    }
    return h;
}

static void tank_state(const mp_work *w, int k, double p_in, tank_now *t)
{
    double q[4], R = w->R[k], rp = w->rho[k] * PI;
    memset(t, 0, sizeof *t);
    t->s = w->x_b[k];
    if (!(p_in > 0.0)) {
        return; /* empty: nothing, and no rates */
    }
    t->p = p_in;
    t->h = depth_of(w, k, p_in);
    slice_integrals(w->sphere[k], R, t->h, q);
    double mass = rp * q[0], zc = q[1] / q[0];
    double Jpole = rp * (0.25 * q[2] + q[3]); /* transverse, about the bottom plane */
    t->p = mass;
    t->s = w->x_b[k] - zc; /* z forward, stations aft */
    t->Ja = 0.5 * rp * q[2];
    t->Jt = Jpole - mass * zc * zc;
    /* d/dh of the integrals are the integrands at h and dp/dh = rho pi a(h)^2, so d/dp of
     * z_c = (int a^2 z) / (int a^2) is (h - z_c) / p and so on; written without dividing by
     * a(h)^2, which vanishes for a full sphere. */
    double a2 = section2(w->sphere[k], R, t->h), hz = t->h - zc;
    t->ds = -hz / mass;
    t->dJa = 0.5 * a2;
    t->dJt = 0.25 * a2 + hz * hz;
}

static int parse_kinds(const char *s, int *sphere, int n)
{
    int k = 0;
    while (*s) {
        size_t len;
        while (*s == ' ' || *s == ',') {
            s++;
        }
        len = strcspn(s, " ,");
        if (len == 0) {
            break;
        }
        if (k >= MAX_TANKS) {
            return -1;
        }
        if (len == 8 && strncmp(s, "cylinder", 8) == 0) {
            sphere[k++] = 0;
        } else if (len == 6 && strncmp(s, "sphere", 6) == 0) {
            sphere[k++] = 1;
        } else {
            return -1;
        }
        s += len;
    }
    if (k == 1) {
        for (int i = 1; i < n; i++) {
            sphere[i] = sphere[0];
        }
        return n;
    }
    return k;
}

static lb_status mp_setup(lb_setup *s)
{
    const lb_param *p = s->params;
    int n = lb_param_numel(&p[P_R]), sphere[MAX_TANKS];
    if (lb_param_numel(&p[P_MDRY]) != 1 || !(p[P_MDRY].v[0] > 0.0)) {
        return lb_block_fail(s->host, "parameter 'm_dry' must be a positive scalar (kg)");
    }
    if (lb_param_numel(&p[P_XDRY]) != 1 || !isfinite(p[P_XDRY].v[0])) {
        return lb_block_fail(s->host, "parameter 'x_dry' must be a finite scalar (station, m)");
    }
    const lb_param *I = &p[P_IDRY];
    if (I->rows != 3 || I->cols != 3) {
        return lb_block_fail(s->host, "parameter 'I_dry' must be a 3 x 3 matrix (kg m^2)");
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            if (!isfinite(I->v[3 * i + j]) ||
                fabs(I->v[3 * i + j] - I->v[3 * j + i]) > 1e-12 * fabs(I->v[3 * i + i])) {
                return lb_block_fail(s->host, "parameter 'I_dry' must be finite and symmetric");
            }
        }
    }
    if (!lb_param_is_vector(&p[P_R]) || n > MAX_TANKS) {
        return lb_block_fail(s->host, "parameter 'R' must be a vector of 1 to %d tank radii (m)",
                             MAX_TANKS);
    }
    if (parse_kinds(p[P_TANK].str, sphere, n) != n) {
        return lb_block_fail(s->host,
                             "parameter 'tank' must be \"cylinder\" or \"sphere\" (every tank), "
                             "or one of them per tank (%d), got \"%s\"",
                             n, p[P_TANK].str);
    }
    if (lb_param_numel(&p[P_XTANK]) != n) {
        return lb_block_fail(s->host, "parameter 'x_tank' must have one station per tank (%d)", n);
    }
    if (lb_setup_check_bcast(s, P_RHO, n) != LB_OK || lb_setup_check_bcast(s, P_MP0, n) != LB_OK) {
        return LB_ERROR;
    }
    for (int k = 0; k < n; k++) {
        double R = p[P_R].v[k], rho = lb_param_bcast(&p[P_RHO], k);
        double m0 = lb_param_bcast(&p[P_MP0], k), cap = rho * 4.0 / 3.0 * PI * R * R * R;
        if (!(R > 0.0) || !isfinite(R) || !(rho > 0.0) || !isfinite(rho) ||
            !isfinite(p[P_XTANK].v[k])) {
            return lb_block_fail(s->host,
                                 "tank %d: 'R' and 'rho_liquid' must be positive and 'x_tank' "
                                 "finite",
                                 k + 1);
        }
        if (!(m0 >= 0.0) || !isfinite(m0) || (sphere[k] && m0 > cap * (1.0 + 1e-12))) {
            return lb_block_fail(s->host, "tank %d: 'm_p0' must be finite, >= 0%s (got %g kg)",
                                 k + 1, sphere[k] ? " and fit the sphere" : "", m0);
        }
    }
    if (s->final && s->in_width[0] != n) {
        s->in_width[0] = n;
    }
    static const int width[N_OUT] = {1, 1, 1, 1, 9, 9, 0, 0};
    for (int o = 0; o < N_OUT; o++) {
        s->out_width[o] = width[o] ? width[o] : n;
        /* The rates follow the flow; the properties follow the states only. */
        s->feedthrough[o * s->in_cap] =
            (unsigned char)(o == Y_MDOT || o == Y_XCGDOT || o == Y_IDOT);
    }
    s->n_cstates = n;
    s->work_size = sizeof(mp_work);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status mp_init(lb_block *b)
{
    mp_work *w = b->work;
    const lb_param *p = b->params;
    w->n = lb_param_numel(&p[P_R]);
    parse_kinds(p[P_TANK].str, w->sphere, w->n);
    for (int k = 0; k < w->n; k++) {
        w->R[k] = p[P_R].v[k];
        w->x_b[k] = p[P_XTANK].v[k];
        w->rho[k] = lb_param_bcast(&p[P_RHO], k);
        w->cap[k] = w->sphere[k] ? w->rho[k] * 4.0 / 3.0 * PI * pow(w->R[k], 3) : INFINITY;
        if (!b->restoring) {
            b->x[k] = lb_param_bcast(&p[P_MP0], k);
        }
    }
    return LB_OK;
}

/* The propellant rate of tank k: the flow drawn, none from an empty tank. */
static double drain(const lb_block *b, int k)
{
    return b->x[k] > 0.0 ? -b->u[0][k] : 0.0;
}

static lb_status mp_outputs(lb_block *b)
{
    const mp_work *w = b->work;
    const lb_param *p = b->params;
    const double m_dry = p[P_MDRY].v[0], x_dry = p[P_XDRY].v[0];
    tank_now t[MAX_TANKS];
    double m = m_dry, ms = m_dry * x_dry, mdot = 0.0, msdot = 0.0;
    for (int k = 0; k < w->n; k++) {
        double pd = drain(b, k);
        tank_state(w, k, b->x[k] < w->cap[k] ? b->x[k] : w->cap[k], &t[k]);
        m += t[k].p;
        ms += t[k].p * t[k].s;
        mdot += pd;
        msdot += pd * (t[k].s + t[k].p * t[k].ds);
        b->y[Y_H][k] = t[k].h;
        b->y[Y_MP][k] = t[k].p;
    }
    double x_cg = ms / m, x_cg_dot = (msdot - mdot * x_cg) / m;
    /* About the system CG: the parts' own inertias plus p d^2 about y and z, d = x_cg - s. */
    double d = x_cg - x_dry;
    double Ia = 0.0, It = m_dry * d * d, Ia_dot = 0.0, It_dot = 2.0 * m_dry * d * x_cg_dot;
    for (int k = 0; k < w->n; k++) {
        double pd = drain(b, k), dk = x_cg - t[k].s, dk_dot = x_cg_dot - t[k].ds * pd;
        Ia += t[k].Ja;
        It += t[k].Jt + t[k].p * dk * dk;
        Ia_dot += t[k].dJa * pd;
        It_dot += t[k].dJt * pd + pd * dk * dk + 2.0 * t[k].p * dk * dk_dot;
    }
    const double *Id = p[P_IDRY].v;
    for (int i = 0; i < 9; i++) {
        b->y[Y_I][i] = Id[i];
        b->y[Y_IDOT][i] = 0.0;
    }
    b->y[Y_I][0] += Ia;
    b->y[Y_I][4] += It;
    b->y[Y_I][8] += It;
    b->y[Y_IDOT][0] = Ia_dot;
    b->y[Y_IDOT][4] = It_dot;
    b->y[Y_IDOT][8] = It_dot;
    b->y[Y_M][0] = m;
    b->y[Y_MDOT][0] = mdot;
    b->y[Y_XCG][0] = x_cg;
    b->y[Y_XCGDOT][0] = x_cg_dot;
    return LB_OK;
}

static lb_status mp_derivatives(lb_block *b)
{
    const mp_work *w = b->work;
    for (int k = 0; k < w->n; k++) {
        b->dx[k] = drain(b, k);
    }
    return LB_OK;
}

static const lb_port_decl mp_in[] = {
    {"flow", "Propellant mass flow drawn from each tank (kg/s, >= 0 while burning), K values; "
             "an empty tank gives nothing."},
};

static const lb_port_decl mp_out[] = {
    {"m", "Total mass (kg)."},
    {"mdot", "dm/dt (kg/s), negative while burning."},
    {"x_cg", "CG station (m from the nose, positive aft)."},
    {"x_cg_dot", "dx_cg/dt (m/s)."},
    {"I", "Inertia tensor about the CG in body axes, 9 values row-major (kg m^2)."},
    {"I_dot", "dI/dt, 9 values row-major (kg m^2/s)."},
    {"h", "Liquid depth above each tank bottom (m), K values: Slosh's input h."},
    {"m_p", "Propellant left in each tank (kg), K values."},
};

static const lb_param_decl mp_params[] = {
    {"m_dry", LB_PARAM_REAL, NULL, "Dry (structure, engines, payload) mass (kg)."},
    {"x_dry", LB_PARAM_REAL, NULL, "Station of the dry CG (m from the nose)."},
    {"I_dry", LB_PARAM_REAL, NULL,
     "Dry inertia tensor about the dry CG in body axes, 3 x 3 (kg m^2)."},
    {"tank", LB_PARAM_STRING, "cylinder",
     "Tank shapes: \"cylinder\" or \"sphere\" for every tank, or one word per tank."},
    {"R", LB_PARAM_REAL, NULL, "Radius of each tank (m), K values (K = number of tanks)."},
    {"x_tank", LB_PARAM_REAL, NULL,
     "Station of each tank bottom, its aft end (m from the nose), K values."},
    {"rho_liquid", LB_PARAM_REAL, "1000", "Propellant density (kg/m^3), scalar or K values."},
    {"m_p0", LB_PARAM_REAL, NULL, "Initial propellant in each tank (kg), scalar or K values."},
};

static const char *const mp_example_params[] = {
    "m_dry",  "1000",
    "x_dry",  "10",
    "I_dry",  "[200 0 0; 0 9000 0; 0 0 9000]",
    "tank",   "cylinder sphere",
    "R",      "[1 0.8]",
    "x_tank", "[14 8]",
    "m_p0",   "[3000 1500]",
};

static const lb_ext_example mp_example = {sizeof(lb_ext_example), mp_example_params, 7};

static const void *mp_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &mp_example : NULL;
}

const lb_block_type lb_block_MassProperties = {
    LB_BLOCK_TYPE_HEADER,
    .name = "MassProperties",
    .version = 1,
    .doc = "Mass, CG station, inertia about the CG and their rates for a dry structure plus K "
           "centerline propellant tanks (cylinders or spheres, liquid settled aft, treated as a "
           "rigid solid), from the propellant each tank holds; its states are drained by the "
           "input flow. Outputs the fill depth of each tank for Slosh and every input "
           "RigidBody6DOFVariableMass needs. See docs/physics/variable-mass.md.",
    .inputs = mp_in,
    .n_inputs = 1,
    .outputs = mp_out,
    .n_outputs = N_OUT,
    .params = mp_params,
    .n_params = N_PARAMS,
    .setup = mp_setup,
    .init = mp_init,
    .output = mp_outputs,
    .derivatives = mp_derivatives,
    .extension = mp_extension,
};
