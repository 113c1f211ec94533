/*
 * The spatial vehicle (docs/vehicle-file.md, "The spatial model"): both bending planes, the
 * two-axis slosh and gimbals, the distributed aerodynamics with alpha* and beta*, 3-axis
 * sensors, the variable-mass rigid body fed by its mass properties, and a three-channel
 * autopilot. Library blocks only, wired as docs/physics/aerodynamics.md "Wiring a two-plane
 * vehicle" lists, every number a named parameter.
 *
 * The names of the blocks and ports built here are an interface (the ascent demo linearizes
 * the diagram by them): keep them stable.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/vehicle.h"
#include "tools/vehicle_build.h"

/* The spatial plant's trajectory outports and where they come from. */
static const char *const traj3[] = {"euler", "omega", "quat", "V_body", "V_e",
                                    "pos",   "alpha", "beta", "V",      "altitude",
                                    "qbar",  "mach",  "mass", "x_cg",   "accel"};
static const char *const traj3_from[] = {"body.euler", "body.omega", "body.quat",  "body.V",
                                         "body.V_e",   "body.pos",   "aero.alpha", "aero.beta",
                                         "aero.V_air", "altitude.y", "aero.qbar",  "mach.y",
                                         "mass.m",     "mass.x_cg",  NULL /* specific force */};
enum { N_TRAJ3 = (int)(sizeof traj3 / sizeof traj3[0]) };

/* "[a b; c d]" from n rows of k numbers. */
static void matrix_text(char *buf, size_t size, const double *x, int n, int k)
{
    size_t len = (size_t)snprintf(buf, size, "[");
    for (int i = 0; i < n && len < size; i++) {
        for (int j = 0; j < k && len < size; j++) {
            char num[40];
            vb_shortest(num, sizeof num, x[i * k + j]);
            len += (size_t)snprintf(buf + len, size - len, "%s%s", j ? " " : (i ? "; " : ""), num);
        }
    }
    if (len < size) {
        snprintf(buf + len, size - len, "]");
    }
}

static void put_matrix(vb *B, cJSON *p, const char *key, const double *x, int n, int k)
{
    size_t size = (size_t)n * (size_t)k * 26 + 16;
    char *buf = malloc(size);
    if (buf == NULL) {
        B->nomem = 1;
        return;
    }
    matrix_text(buf, size, x, n, k);
    vb_put_str(B, p, key, buf);
    free(buf);
}

/* The variable-mass models: the mass block's total includes the liquid, and the CG moves. */
static int variable_mass(const vehicle *v)
{
    return v->mass_model != VH_MASS_CONSTANT;
}

static int slosh_on(const vehicle *v)
{
    return !v->rigid && v->n_tanks > 0;
}

/* ---- parameters ---------------------------------------------------------------------------- */

static void parameters3(vb *B, cJSON *p, const vehicle *v)
{
    int ne = v->n_engines, nt = v->n_tanks;
    char buf[4096];
    size_t len;
    vb_parameters(B, p, v);
    if (!v->ascent) {
        vb_put_num(B, p, "theta0", 0);
    }
    if (v->mass_model == VH_MASS_CONSTANT) {
        vb_put_str(B, p, "x_ref", "x_cg"); /* the CG does not move */
        vb_put_num(B, p, "Ixx", v->Ixx);
        if (v->has_Izz) {
            vb_put_num(B, p, "Izz", v->Izz);
        } else {
            vb_put_str(B, p, "Izz", "Iyy");
        }
    } else if (v->mass_model == VH_MASS_TABLE) {
        vb_put_vec(B, p, "mt_times", &v->mt_times);
        vb_put_vec(B, p, "mt_m", &v->mt_m);
        vb_put_vec(B, p, "mt_x_cg", &v->mt_x_cg);
        put_matrix(B, p, "mt_I", v->mt_I.v, v->mt_times.n, 3);
        if (nt > 0) {
            /* the fill depths: one column per tank */
            int n = v->mt_times.n;
            double *h = calloc((size_t)n * (size_t)nt, sizeof(double));
            if (h == NULL) {
                B->nomem = 1;
                return;
            }
            for (int i = 0; i < n; i++) {
                for (int k = 0; k < nt; k++) {
                    h[i * nt + k] = v->tanks[k].fill_table.v[i];
                }
            }
            put_matrix(B, p, "mt_h", h, n, nt);
            free(h);
        }
        vb_put_str(B, p, "x_ref", "mt_x_cg(1)");
    } else {
        vb_put_num(B, p, "m_dry", v->dry_mass);
        vb_put_num(B, p, "x_dry", v->x_dry);
        vb_put_str(
            B, p, "I_dry",
            vb_fmt("[%.17g 0 0; 0 %.17g 0; 0 0 %.17g]", v->I_dry[0], v->I_dry[1], v->I_dry[2]).s);
        vb_put_str(B, p, "x_ref", "x_dry");
        vb_put_num(B, p, "g_std", 9.80665);
        for (int i = 0; i < ne; i++) {
            vb_put_num(B, p, vb_fmt("%s_isp", v->engines[i].name).s, v->engines[i].isp);
        }
        /* the engines' total flow T/(Isp g0), shared by the tanks */
        len = (size_t)snprintf(buf, sizeof buf, "0");
        for (int i = 0; i < ne && len < sizeof buf; i++) {
            const char *e = v->engines[i].name;
            len += (size_t)snprintf(buf + len, sizeof buf - len, " + %s_T/(%s_isp*g_std)", e, e);
        }
        vb_put_str(B, p, "flow_total", buf);
        for (int k = 0; k < nt; k++) {
            const char *t = v->tanks[k].name;
            vb_put_str(B, p, vb_fmt("%s_mp0", t).s,
                       vb_fmt("%s_rho*pi*%s_R^2*%s_h_fill", t, t, t).s);
        }
        len = (size_t)snprintf(buf, sizeof buf, "0");
        for (int k = 0; k < nt && len < sizeof buf; k++) {
            len += (size_t)snprintf(buf + len, sizeof buf - len, " + %s_mp0", v->tanks[k].name);
        }
        vb_put_str(B, p, "mp0_total", buf);
        for (int k = 0; k < nt; k++) {
            const char *t = v->tanks[k].name;
            if (v->tanks[k].has_share) {
                vb_put_num(B, p, vb_fmt("%s_share", t).s, v->tanks[k].share);
            } else {
                /* by default every tank empties at the same time */
                vb_put_str(B, p, vb_fmt("%s_share", t).s, vb_fmt("%s_mp0/mp0_total", t).s);
            }
        }
    }
    for (int i = 0; i < ne; i++) {
        const vh_engine *e = &v->engines[i];
        vb_put_num(B, p, vb_fmt("%s_y_gimbal", e->name).s, e->y_gimbal);
        vb_put_num(B, p, vb_fmt("%s_z_gimbal", e->name).s, e->z_gimbal);
    }
    /* the mixer: [roll pitch yaw] commands to each engine's [delta_y; delta_z]; an engine off
     * the centerline at (y, z) takes the roll command along the tangent (y, z)/|(y, z)|, which
     * gives the roll moment T |(y, z)| delta_roll (docs/vehicle-file.md) */
    len = (size_t)snprintf(buf, sizeof buf, "[");
    for (int i = 0; i < ne && len < sizeof buf; i++) {
        const char *e = v->engines[i].name;
        char rho[256];
        snprintf(rho, sizeof rho, "max(sqrt(%s_y_gimbal^2 + %s_z_gimbal^2), 1e-300)", e, e);
        len += (size_t)snprintf(buf + len, sizeof buf - len,
                                "%s%s_y_gimbal/%s 1 0; %s_z_gimbal/%s 0 1", i ? "; " : "", e, rho,
                                e, rho);
    }
    if (len < sizeof buf) {
        snprintf(buf + len, sizeof buf - len, "]");
    }
    vb_put_str(B, p, "mixer", buf);
    if (v->has_control) {
        vb_put_num(B, p, "KP_yaw", v->KP_yaw);
        vb_put_num(B, p, "KD_yaw", v->KD_yaw);
        vb_put_num(B, p, "KP_roll", v->KP_roll);
        vb_put_num(B, p, "KD_roll", v->KD_roll);
    }
    if (v->mach.n > 0) {
        vb_put_vec(B, p, "mach_breakpoints", &v->mach);
        put_matrix(B, p, "cn_mach", v->cn_table.v, v->mach.n, v->stations.n);
        put_matrix(B, p, "cn_yaw_mach", v->cn_yaw.n > 0 ? v->cn_yaw.v : v->cn_table.v, v->mach.n,
                   v->stations.n);
    } else if (v->cn_yaw.n > 0) {
        vb_put_vec(B, p, "cn_yaw", &v->cn_yaw);
    }
}

/* ---- the plant ------------------------------------------------------------------------------ */

typedef struct plant3 {
    vb *B;
    cJSON *bl, *cn;
    const vehicle *v;
} plant3;

static cJSON *blk(plant3 *P, const char *name, const char *type)
{
    return vb_block(P->B, P->bl, name, type);
}

static void con(plant3 *P, const char *from, const char *to)
{
    vb_connect(P->B, P->cn, from, to);
}

static void fcn(plant3 *P, const char *name, const char *expr, int inputs)
{
    cJSON *p = blk(P, name, "Fcn");
    if (p != NULL) {
        vb_put_str(P->B, p, "expr", expr);
        if (inputs != 1) {
            vb_put_num(P->B, p, "inputs", inputs);
        }
    }
}

static void gain(plant3 *P, const char *name, const char *K)
{
    cJSON *p = blk(P, name, "Gain");
    if (p != NULL) {
        vb_put_str(P->B, p, "K", K);
    }
}

/* A Gain that is a matrix product whatever K's shape (a row or a column is one too). */
static void gain_matrix(plant3 *P, const char *name, const char *K)
{
    cJSON *p = blk(P, name, "Gain");
    if (p != NULL) {
        vb_put_str(P->B, p, "K", K);
        vb_put_str(P->B, p, "multiplication", "matrix");
    }
}

static void constant(plant3 *P, const char *name, const char *value)
{
    cJSON *p = blk(P, name, "Constant");
    if (p != NULL) {
        vb_put_str(P->B, p, "value", value);
    }
}

static void mux(plant3 *P, const char *name, int inputs)
{
    cJSON *p = blk(P, name, "Mux");
    if (p != NULL) {
        vb_put_num(P->B, p, "inputs", inputs);
    }
}

static void sum(plant3 *P, const char *name, const char *signs)
{
    cJSON *p = blk(P, name, "Sum");
    if (p != NULL) {
        vb_put_str(P->B, p, "signs", signs);
    }
}

static const char *fill_of(const vehicle *v, int k, char *buf, size_t size);

/* The mass properties 'mass' and what the rigid body is given. */
static void mass_block(plant3 *P)
{
    const vehicle *v = P->v;
    vb *B = P->B;
    cJSON *p;
    if (v->mass_model == VH_MASS_CONSTANT) {
        /* a table of two equal rows: constant values with zero rates, under the names the
         * variable-mass models give (the interpolation of equal values is exact) */
        if ((p = blk(P, "mass", "MassPropertiesTable")) != NULL) {
            vb_put_str(B, p, "times", "[0 1]");
            vb_put_str(B, p, "m", v->rigid && v->n_tanks > 0 ? "(M0 + m_slosh)*[1 1]" : "M0*[1 1]");
            vb_put_str(B, p, "x_cg", "x_cg*[1 1]");
            vb_put_str(B, p, "I", "[Ixx Iyy Izz; Ixx Iyy Izz]");
        }
    } else if (v->mass_model == VH_MASS_TABLE) {
        if ((p = blk(P, "mass", "MassPropertiesTable")) != NULL) {
            vb_put_str(B, p, "times", "mt_times");
            vb_put_str(B, p, "m", "mt_m");
            vb_put_str(B, p, "x_cg", "mt_x_cg");
            vb_put_str(B, p, "I", "mt_I");
            if (v->n_tanks > 0) {
                vb_put_str(B, p, "h", "mt_h");
            }
        }
    } else {
        char R[1024], x[1024], rho[1024], mp[1024], flow[1024];
        const char *names[VH_MAX_ITEMS];
        int nt = v->n_tanks;
        for (int k = 0; k < nt; k++) {
            names[k] = v->tanks[k].name;
        }
        vb_name_list(R, sizeof R, names, nt, "_R");
        vb_name_list(x, sizeof x, names, nt, "_x");
        vb_name_list(rho, sizeof rho, names, nt, "_rho");
        vb_name_list(mp, sizeof mp, names, nt, "_mp0");
        {
            size_t len = (size_t)snprintf(flow, sizeof flow, "[");
            for (int k = 0; k < nt && len < sizeof flow; k++) {
                len += (size_t)snprintf(flow + len, sizeof flow - len, "%s%s_share*flow_total",
                                        k ? " " : "", names[k]);
            }
            if (len < sizeof flow) {
                snprintf(flow + len, sizeof flow - len, "]");
            }
        }
        if ((p = blk(P, "mass", "MassProperties")) != NULL) {
            vb_put_str(B, p, "m_dry", "m_dry");
            vb_put_str(B, p, "x_dry", "x_dry");
            vb_put_str(B, p, "I_dry", "I_dry");
            vb_put_str(B, p, "R", R);
            vb_put_str(B, p, "x_tank", x);
            vb_put_str(B, p, "rho_liquid", rho);
            vb_put_str(B, p, "m_p0", mp);
        }
        constant(P, "flow", flow);
        con(P, "flow.y", "mass.flow");
    }
    /* the tanks' fill: the file's depth, or the mass model's */
    for (int k = 0; k < v->n_tanks && slosh_on(v); k++) {
        const char *t = v->tanks[k].name;
        if (!variable_mass(v)) {
            constant(P, vb_fmt("%s_fill", t).s, vb_fmt("%s_h_fill", t).s);
        }
    }
    if (variable_mass(v) && slosh_on(v) && v->n_tanks > 1) {
        if ((p = blk(P, "fill", "Demux")) != NULL) {
            vb_put_num(B, p, "outputs", v->n_tanks);
        }
        con(P, "mass.h", "fill.u");
    }
    /* the rigid body carries the mass without the slosh masses m1 (Slosh2Axis adds them):
     * the constant model's M0 is that already; the variable models' totals include the
     * liquid, so each tank's m1 is taken off */
    if (variable_mass(v) && slosh_on(v)) {
        char signs[VH_MAX_ITEMS + 2];
        signs[0] = '+';
        for (int k = 0; k < v->n_tanks; k++) {
            signs[k + 1] = '-';
        }
        signs[v->n_tanks + 1] = 0;
        sum(P, "m_rigid", signs);
        con(P, "mass.m", "m_rigid.u1");
        for (int k = 0; k < v->n_tanks; k++) {
            const char *t = v->tanks[k].name;
            char fill[64];
            /* m1 of the upright cylinder at the depth h (NASA SP-106, Slosh2Axis's formula,
             * docs/physics/slosh.md), 2 rho pi R^3 tanh(xi1 h/R)/(xi1 (xi1^2 - 1)): a function of
             * the fill alone, so the body's mass does not wait for the slosh block's outputs */
            fcn(P, vb_fmt("%s_slosh_mass", t).s,
                vb_fmt("2*%s_rho*pi*%s_R^3*(exp(2*xi1*u/%s_R) - 1)/(exp(2*xi1*u/%s_R) + 1)/"
                       "(xi1*(xi1^2 - 1))",
                       t, t, t, t)
                    .s,
                1);
            con(P, fill_of(v, k, fill, sizeof fill), vb_fmt("%s_slosh_mass.u", t).s);
            con(P, vb_fmt("%s_slosh_mass.y", t).s, vb_fmt("m_rigid.u%d", k + 2).s);
        }
    }
}

static const char *body_mass(const vehicle *v)
{
    return variable_mass(v) && slosh_on(v) ? "m_rigid.y" : "mass.m";
}

static const char *fill_of(const vehicle *v, int k, char *buf, size_t size)
{
    if (!variable_mass(v)) {
        snprintf(buf, size, "%s_fill.y", v->tanks[k].name);
    } else if (v->n_tanks == 1) {
        snprintf(buf, size, "mass.h");
    } else {
        snprintf(buf, size, "fill.y%d", k + 1);
    }
    return buf;
}

/* The aerodynamics: DistributedAero3D 'aero', with its coefficients constant, or against Mach
 * (the block's cn = 1 gives the loads per unit coefficient, which two ScheduledGains on the
 * Mach number scale station by station; their resultant about x_ref by two Gains). The
 * distributed loads are then <aero_Fz>, <aero_Fy>, the resultant <aero_F>, <aero_M>. */
static void aerodynamics(plant3 *P, const char **Fz, const char **Fy, const char **F,
                         const char **M, int *M_about_ref)
{
    const vehicle *v = P->v;
    vb *B = P->B;
    cJSON *p;
    int n = v->stations.n;
    if ((p = blk(P, "aero", "DistributedAero3D")) != NULL) {
        vb_put_str(B, p, "stations", "stations");
        if (v->mach.n > 0) {
            vb_put_num(B, p, "cn", 1);
        } else {
            vb_put_str(B, p, "cn", "cn");
            if (v->cn_yaw.n > 0) {
                vb_put_str(B, p, "cn_yaw", "cn_yaw");
            }
        }
        vb_put_str(B, p, "S_ref", "S_ref");
    }
    constant(P, "no_gust", "0");
    con(P, "atm.rho", "aero.rho");
    con(P, "body.V", "aero.V");
    con(P, "body.omega", "aero.omega");
    con(P, "wind_b.y", "aero.wind");
    con(P, "mass.x_cg", "aero.x_cg");
    con(P, "no_gust.y", "aero.We_alpha");
    con(P, "no_gust.y", "aero.We_beta");
    if (v->rigid) {
        con(P, "no_bend.y", "aero.pitch_w_dot");
        con(P, "no_bend.y", "aero.pitch_slope");
        con(P, "no_bend.y", "aero.yaw_w_dot");
        con(P, "no_bend.y", "aero.yaw_slope");
    } else {
        con(P, "beam_pitch.w_dot", "aero.pitch_w_dot");
        con(P, "beam_pitch.slope", "aero.pitch_slope");
        con(P, "beam_yaw.w_dot", "aero.yaw_w_dot");
        con(P, "beam_yaw.slope", "aero.yaw_slope");
    }
    fcn(P, "mach", "u1/u2", 2);
    con(P, "aero.V_air", "mach.u1");
    con(P, "atm.a", "mach.u2");
    if (v->mach.n == 0) {
        *Fz = "aero.F_z";
        *Fy = "aero.F_y";
        *F = "aero.F";
        *M = "aero.M";
        *M_about_ref = 0;
        return;
    }
    for (int k = 0; k < 2; k++) {
        const char *name = k ? "aero_Fy" : "aero_Fz";
        if ((p = blk(P, name, "ScheduledGain")) != NULL) {
            vb_put_str(B, p, "breakpoints", "mach_breakpoints");
            vb_put_str(B, p, "gains", k ? "cn_yaw_mach" : "cn_mach");
            vb_put_str(B, p, "schedule", "input");
        }
        con(P, k ? "aero.F_y" : "aero.F_z", vb_fmt("%s.u1", name).s);
        con(P, "mach.y", vb_fmt("%s.u2", name).s);
    }
    /* [F_y; F_z] (2N) to the resultant (0, sum F_y, sum F_z) and its moment about x_ref,
     * (0, -sum r_i F_z,i, sum r_i F_y,i) with r_i = x_ref - s_i (the CG shift comes after) */
    mux(P, "aero_yz", 2);
    con(P, "aero_Fy.y", "aero_yz.u1");
    con(P, "aero_Fz.y", "aero_yz.u2");
    gain_matrix(P, "aero_F",
                vb_fmt("[zeros(1, %d); ones(1, %d) zeros(1, %d); zeros(1, %d) ones(1, %d)]", 2 * n,
                       n, n, n, n)
                    .s);
    gain_matrix(P, "aero_M",
                vb_fmt("[zeros(1, %d); zeros(1, %d) stations - x_ref*ones(1, %d); "
                       "x_ref*ones(1, %d) - stations zeros(1, %d)]",
                       2 * n, n, n, n, n)
                    .s);
    con(P, "aero_yz.y", "aero_F.u");
    con(P, "aero_yz.y", "aero_M.u");
    *Fz = "aero_Fz.y";
    *Fy = "aero_Fy.y";
    *F = "aero_F.y";
    *M = "aero_M.y";
    *M_about_ref = 1;
}

/* The case attitude of integrating gyro i as a quaternion, outport <G>_quat: the body's q turned
 * by the elastic rotation (0, w', -v') at its station, as IntegratingGyro3 turns it before it
 * takes Euler angles (blocks/aero/integrating_gyro.c). The autopilot reads this: Euler angles
 * lose half the digits of the pitch near the vertical (asin near 1), where an ascent starts. */
static void case_quaternion(plant3 *P, int i)
{
    const vehicle *v = P->v;
    const char *n = v->sensors[i].name;
    int c = v->rigid ? 1 : i + 1;
    char a[64], e0[80], e2[200], e3[200];
    static const char *const comp[] = {
        "%s*u1(1) - %s*u1(3) - %s*u1(4)", "%s*u1(2) + %s*u1(3) - %s*u1(4)",
        "%s*u1(1) - %s*u1(2) + %s*u1(3)", "%s*u1(1) + %s*u1(2) + %s*u1(4)"};
    snprintf(a, sizeof a, "sqrt(u2(%d)^2 + u3(%d)^2)", c, c);
    snprintf(e0, sizeof e0, "cos(%s/2)", a);
    snprintf(e2, sizeof e2, "(sin(%s/2)/max(%s, 1e-300)*u2(%d))", a, a, c);
    snprintf(e3, sizeof e3, "(-sin(%s/2)/max(%s, 1e-300)*u3(%d))", a, a, c);
    mux(P, vb_fmt("%s_quat", n).s, 4);
    for (int k = 0; k < 4; k++) {
        char name[VH_NAME + 8];
        vb_text expr;
        snprintf(name, sizeof name, "%s_q%d", n, k);
        /* (p0, p1, p2, p3) x (e0, 0, e2, e3) */
        if (k == 0) {
            expr = vb_fmt(comp[0], e0, e2, e3);
        } else if (k == 1) {
            expr = vb_fmt(comp[1], e0, e3, e2);
        } else if (k == 2) {
            expr = vb_fmt(comp[2], e2, e3, e0);
        } else {
            expr = vb_fmt(comp[3], e3, e2, e0);
        }
        fcn(P, name, expr.s, 3);
        con(P, "body.quat", vb_fmt("%s.u1", name).s);
        con(P, v->rigid ? "no_bend.y" : "beam_pitch.slope_s", vb_fmt("%s.u2", name).s);
        con(P, v->rigid ? "no_bend.y" : "beam_yaw.slope_s", vb_fmt("%s.u3", name).s);
        con(P, vb_fmt("%s.y", name).s, vb_fmt("%s_quat.u%d", n, k + 1).s);
    }
    con(P, vb_fmt("%s_quat.y", n).s, vb_fmt("%s_quat", n).s);
}

static void plant3d(vb *B, cJSON *top, const vehicle *v)
{
    const char *in[] = {"delta_c", "wind"};
    const char *out[N_TRAJ3 + 2 * VH_MAX_ITEMS];
    char quat_out[VH_MAX_ITEMS][VH_NAME + 8];
    int ne = v->n_engines, nt = v->n_tanks, ns = v->n_sensors, n_out = 0;
    int slosh = slosh_on(v), varm = variable_mass(v);
    const char *specific = v->ascent ? "specific.y" : "body.a";
    const char *x_cg_par = varm ? "x_ref" : "x_cg";
    const char *aFz, *aFy, *aF, *aM;
    int aero_ref = 0;
    char list[4096], buf[64];
    cJSON *p;
    plant3 P = {B, NULL, NULL, v};

    for (int i = 0; i < N_TRAJ3; i++) {
        out[n_out++] = traj3[i];
    }
    for (int i = 0; i < ns; i++) {
        out[n_out++] = v->sensors[i].name;
    }
    for (int i = 0; i < ns; i++) {
        if (v->sensors[i].kind == VH_INTEGRATING_GYRO) {
            snprintf(quat_out[i], sizeof quat_out[i], "%s_quat", v->sensors[i].name);
            out[n_out++] = quat_out[i];
        }
    }
    vb_subsystem(B, top, "vehicle", in, 2, out, n_out, &P.bl, &P.cn);
    if (P.bl == NULL || P.cn == NULL) {
        return;
    }

    /* the rigid body and its mass properties */
    if ((p = blk(&P, "body", "RigidBody6DOFVariableMass")) != NULL) {
        static const char *const terms[] = {"none", "jet_damping", "full"};
        const char *names[VH_MAX_ITEMS];
        vb_put_str(B, p, "V0", "[V0 0 V0*tan(alpha0)]");
        vb_put_str(B, p, "euler0", "[0 theta0 0]");
        vb_put_str(B, p, "terms", terms[v->terms]);
        for (int i = 0; i < ne; i++) {
            names[i] = v->engines[i].name;
        }
        /* the nozzle exits: at the gimbals, on the engines' offsets */
        vb_name_list(list, sizeof list, names, ne, "_x_gimbal");
        vb_put_str(B, p, "x_exit", list);
        vb_name_list(list, sizeof list, names, ne, "_y_gimbal");
        vb_put_str(B, p, "y_exit", list);
        vb_name_list(list, sizeof list, names, ne, "_z_gimbal");
        vb_put_str(B, p, "z_exit", list);
    }
    mass_block(&P);
    con(&P, body_mass(v), "body.m");
    con(&P, "mass.I", "body.I");
    con(&P, "mass.mdot", "body.mdot");
    con(&P, "mass.I_dot", "body.I_dot");
    con(&P, "mass.x_cg", "body.x_cg");
    con(&P, "mass.x_cg_dot", "body.x_cg_dot");

    /* the force and moment sums: engines, aerodynamics, tanks, then gravity or the axial
     * balance; the moments of the blocks whose x_cg is a parameter are taken about x_ref and
     * moved to the moving CG once (moment_shift) */
    {
        int nf = ne + 1 + (slosh ? nt : 0) + 1;
        int nm = ne + 1 + (slosh ? nt : 0) + (varm ? 1 : 0);
        memset(buf, '+', sizeof buf);
        buf[nf] = 0;
        sum(&P, "F_sum", buf);
        memset(buf, '+', sizeof buf);
        buf[nm] = 0;
        sum(&P, "M_sum", buf);
    }
    con(&P, "F_sum.y", "body.F");
    con(&P, "M_sum.y", "body.M");

    /* air data, wind, aerodynamics */
    fcn(&P, "altitude", "h0 - u(3)", 1);
    con(&P, "body.pos", "altitude.u");
    blk(&P, "atm", "Atmosphere");
    con(&P, "altitude.y", "atm.h");
    /* the inport wind is inertial (x_e, y_e, z_e down); the aerodynamics take it in body axes:
     * R(q)' w, R(q) the body-to-inertial rotation of the quaternion */
    fcn(&P, "wind_bx",
        "((u1(1)^2 + u1(2)^2 - u1(3)^2 - u1(4)^2)*u2(1) + 2*(u1(2)*u1(3) + u1(1)*u1(4))*u2(2) + "
        "2*(u1(2)*u1(4) - u1(1)*u1(3))*u2(3))/(u1(1)^2 + u1(2)^2 + u1(3)^2 + u1(4)^2)",
        2);
    fcn(&P, "wind_by",
        "(2*(u1(2)*u1(3) - u1(1)*u1(4))*u2(1) + (u1(1)^2 - u1(2)^2 + u1(3)^2 - u1(4)^2)*u2(2) + "
        "2*(u1(3)*u1(4) + u1(1)*u1(2))*u2(3))/(u1(1)^2 + u1(2)^2 + u1(3)^2 + u1(4)^2)",
        2);
    fcn(&P, "wind_bz",
        "(2*(u1(2)*u1(4) + u1(1)*u1(3))*u2(1) + 2*(u1(3)*u1(4) - u1(1)*u1(2))*u2(2) + "
        "(u1(1)^2 - u1(2)^2 - u1(3)^2 + u1(4)^2)*u2(3))/(u1(1)^2 + u1(2)^2 + u1(3)^2 + u1(4)^2)",
        2);
    mux(&P, "wind_b", 3);
    for (int k = 0; k < 3; k++) {
        const char *c = k == 0 ? "wind_bx" : k == 1 ? "wind_by" : "wind_bz";
        con(&P, "body.quat", vb_fmt("%s.u1", c).s);
        con(&P, "wind", vb_fmt("%s.u2", c).s);
        con(&P, vb_fmt("%s.y", c).s, vb_fmt("wind_b.u%d", k + 1).s);
    }
    if (v->rigid) {
        constant(&P, "no_bend", "0");
    }
    aerodynamics(&P, &aFz, &aFy, &aF, &aM, &aero_ref);

    /* gravity (ascent) or the axial balance (frozen) */
    if (v->ascent) {
        /* g in body axes, R(q)' (0, 0, g0) with q normalised (the body keeps |q| = 1 only to
         * its k_quat term); the weight of the rigid mass; the sensors and the tanks read the
         * specific force a - g */
        fcn(&P, "gravity_x", "g0*2*(u(2)*u(4) - u(1)*u(3))/(u(1)^2 + u(2)^2 + u(3)^2 + u(4)^2)", 1);
        fcn(&P, "gravity_y", "g0*2*(u(3)*u(4) + u(1)*u(2))/(u(1)^2 + u(2)^2 + u(3)^2 + u(4)^2)", 1);
        fcn(&P, "gravity_z",
            "g0*(u(1)^2 - u(2)^2 - u(3)^2 + u(4)^2)/(u(1)^2 + u(2)^2 + u(3)^2 + u(4)^2)", 1);
        mux(&P, "gravity_b", 3);
        for (int k = 0; k < 3; k++) {
            const char *c = k == 0 ? "gravity_x" : k == 1 ? "gravity_y" : "gravity_z";
            con(&P, "body.quat", vb_fmt("%s.u", c).s);
            con(&P, vb_fmt("%s.y", c).s, vb_fmt("gravity_b.u%d", k + 1).s);
        }
        if ((p = blk(&P, "weight", "Product")) != NULL) {
            vb_put_str(B, p, "ops", "**");
        }
        con(&P, body_mass(v), "weight.u1");
        con(&P, "gravity_b.y", "weight.u2");
        con(&P, "weight.y", vb_fmt("F_sum.u%d", ne + 2 + (slosh ? nt : 0)).s);
        sum(&P, "specific", "+-");
        con(&P, "body.a", "specific.u1");
        con(&P, "gravity_b.y", "specific.u2");
    } else {
        /* V and qbar held: -T M0/(M0 + m_slosh) along x (all of T when the liquid is rigid) */
        gain_matrix(&P, "axial_balance",
                    v->rigid || nt == 0 ? "[-1; 0; 0]" : "[-M0/(M0 + m_slosh); 0; 0]");
        if (ne > 1) {
            memset(buf, '+', sizeof buf);
            buf[ne] = 0;
            sum(&P, "thrust_total", buf);
            for (int i = 0; i < ne; i++) {
                con(&P, vb_fmt("%s_thrust.y", v->engines[i].name).s,
                    vb_fmt("thrust_total.u%d", i + 1).s);
            }
            con(&P, "thrust_total.y", "axial_balance.u");
        } else {
            con(&P, vb_fmt("%s_thrust.y", v->engines[0].name).s, "axial_balance.u");
        }
        con(&P, "axial_balance.y", vb_fmt("F_sum.u%d", ne + 2 + (slosh ? nt : 0)).s);
    }
    con(&P, aF, vb_fmt("F_sum.u%d", ne + 1).s);
    con(&P, aM, vb_fmt("M_sum.u%d", ne + 1).s);

    /* the elastic lines: one FlexBeam per plane, the same data (docs/physics/flex-beam.md) */
    if (!v->rigid) {
        char loads[1024];
        {
            size_t len = (size_t)snprintf(loads, sizeof loads, "[%d", v->stations.n);
            for (int i = 0; i < ne + nt; i++) {
                len += (size_t)snprintf(loads + len, sizeof loads - len, " 1");
            }
            snprintf(loads + len, sizeof loads - len, "]");
        }
        for (int plane = 0; plane < 2; plane++) {
            const char *beam = plane ? "beam_yaw" : "beam_pitch";
            const char *lmux = plane ? "loads_yaw" : "loads_pitch";
            const char *ld = plane ? "load_y" : "load_z";
            char sens[1024];
            if ((p = blk(&P, beam, "FlexBeam")) != NULL) {
                int m = 0;
                const char *snames[2 * VH_MAX_ITEMS];
                vb_beam_params(B, p, v);
                for (int i = 0; i < ns; i++) {
                    snames[m++] = v->sensors[i].name;
                }
                for (int i = 0; i < nt; i++) {
                    snames[m++] = v->tanks[i].name;
                }
                if (m > 0) {
                    vb_name_list(sens, sizeof sens, snames, m, "_x");
                    vb_put_str(B, p, "sensor_stations", sens);
                }
            }
            if ((p = blk(&P, lmux, "Mux")) != NULL) {
                vb_put_str(B, p, "inputs", loads);
            }
            con(&P, plane ? aFy : aFz, vb_fmt("%s.u1", lmux).s);
            for (int i = 0; i < ne; i++) {
                con(&P, vb_fmt("%s.%s", v->engines[i].name, ld).s, vb_fmt("%s.u%d", lmux, i + 2).s);
            }
            for (int i = 0; i < nt; i++) {
                con(&P, vb_fmt("%s.%s", v->tanks[i].name, ld).s,
                    vb_fmt("%s.u%d", lmux, ne + i + 2).s);
            }
            con(&P, vb_fmt("%s.y", lmux).s, vb_fmt("%s.f", beam).s);
        }
    }

    /* propulsion: per engine a thrust, a two-axis gimbal and an actuator per axis, the
     * autopilot's [roll pitch yaw] mixed into each engine's angles */
    gain_matrix(&P, "mixer", "mixer");
    con(&P, "delta_c", "mixer.u");
    if ((p = blk(&P, "mixer_split", "Demux")) != NULL) {
        vb_put_num(B, p, "outputs", 2 * ne);
    }
    con(&P, "mixer.y", "mixer_split.u");
    for (int i = 0; i < ne; i++) {
        const char *e = v->engines[i].name;
        constant(&P, vb_fmt("%s_thrust", e).s, vb_fmt("%s_T", e).s);
        if ((p = blk(&P, e, "GimbaledEngine2Axis")) != NULL) {
            vb_put_str(B, p, "x_gimbal", vb_fmt("%s_x_gimbal", e).s);
            vb_put_str(B, p, "x_cg", x_cg_par);
            vb_put_str(B, p, "m_engine", vb_fmt("%s_m", e).s);
            vb_put_str(B, p, "l_h", vb_fmt("%s_l_h", e).s);
            vb_put_str(B, p, "J_engine", vb_fmt("%s_J", e).s);
            vb_put_str(B, p, "y_gimbal", vb_fmt("%s_y_gimbal", e).s);
            vb_put_str(B, p, "z_gimbal", vb_fmt("%s_z_gimbal", e).s);
        }
        for (int ax = 0; ax < 2; ax++) {
            char name[VH_NAME + 8];
            snprintf(name, sizeof name, "%s_act_%c", e, ax ? 'z' : 'y');
            if ((p = blk(&P, name, "Actuator")) != NULL) {
                vb_put_str(B, p, "wn", vb_fmt("%s_wn", e).s);
                vb_put_str(B, p, "zeta", vb_fmt("%s_zeta", e).s);
                vb_put_str(B, p, "lower", vb_fmt("-%s_delta_max", e).s);
                vb_put_str(B, p, "upper", vb_fmt("%s_delta_max", e).s);
                vb_put_str(B, p, "rate_limit", vb_fmt("%s_rate_max", e).s);
            }
            con(&P, vb_fmt("mixer_split.y%d", 2 * i + ax + 1).s, vb_fmt("%s.u", name).s);
            con(&P, vb_fmt("%s.delta", name).s, vb_fmt("%s.delta_%c", e, ax ? 'z' : 'y').s);
            con(&P, vb_fmt("%s.delta_ddot", name).s,
                vb_fmt("%s.delta_%c_ddot", e, ax ? 'z' : 'y').s);
        }
        con(&P, vb_fmt("%s_thrust.y", e).s, vb_fmt("%s.T", e).s);
        con(&P, vb_fmt("%s.F", e).s, vb_fmt("F_sum.u%d", i + 1).s);
        con(&P, vb_fmt("%s.M", e).s, vb_fmt("M_sum.u%d", i + 1).s);
    }

    /* the moving CG: the engines' and tanks' moments (and the Mach-table aerodynamics') are
     * about x_ref; M_cg = M_ref + (x_cg - x_ref, 0, 0) x F_ref */
    if (varm) {
        int nref = ne + (slosh ? nt : 0) + (aero_ref ? 1 : 0), k = 1;
        memset(buf, '+', sizeof buf);
        buf[nref] = 0;
        sum(&P, "F_ref", buf);
        for (int i = 0; i < ne; i++) {
            con(&P, vb_fmt("%s.F", v->engines[i].name).s, vb_fmt("F_ref.u%d", k++).s);
        }
        for (int i = 0; i < nt && slosh; i++) {
            con(&P, vb_fmt("%s.F", v->tanks[i].name).s, vb_fmt("F_ref.u%d", k++).s);
        }
        if (aero_ref) {
            con(&P, aF, vb_fmt("F_ref.u%d", k++).s);
        }
        fcn(&P, "cg_offset", "u - x_ref", 1);
        con(&P, "mass.x_cg", "cg_offset.u");
        gain_matrix(&P, "lever", "[0 0 0; 0 0 -1; 0 1 0]");
        con(&P, "F_ref.y", "lever.u");
        if ((p = blk(&P, "moment_shift", "Product")) != NULL) {
            vb_put_str(B, p, "ops", "**");
        }
        con(&P, "cg_offset.y", "moment_shift.u1");
        con(&P, "lever.y", "moment_shift.u2");
        con(&P, "moment_shift.y", vb_fmt("M_sum.u%d", ne + 2 + (slosh ? nt : 0)).s);
    }

    /* slosh: the axial specific force from the thrust, the lateral one from an ideal
     * Accelerometer3 at the tank bottom, the body's angular acceleration */
    if (slosh) {
        char thrust_F[VH_NAME + 16];
        if (ne > 1) {
            memset(buf, '+', sizeof buf);
            buf[ne] = 0;
            sum(&P, "thrust_F", buf);
            for (int i = 0; i < ne; i++) {
                con(&P, vb_fmt("%s.F", v->engines[i].name).s, vb_fmt("thrust_F.u%d", i + 1).s);
            }
            snprintf(thrust_F, sizeof thrust_F, "thrust_F.y");
        } else {
            snprintf(thrust_F, sizeof thrust_F, "%s.F", v->engines[0].name);
        }
        if (varm) {
            fcn(&P, "a_axial", "u1(1)/u2", 2);
            con(&P, thrust_F, "a_axial.u1");
            con(&P, "mass.m", "a_axial.u2");
        } else {
            fcn(&P, "a_axial", "u(1)/(M0 + m_slosh)", 1);
            con(&P, thrust_F, "a_axial.u");
        }
    }
    for (int i = 0; i < nt && slosh; i++) {
        const vh_tank *t = &v->tanks[i];
        const char *k = t->name;
        char fill[64];
        if ((p = blk(&P, vb_fmt("%s_acc", k).s, "Accelerometer3")) != NULL) {
            vb_put_str(B, p, "x_sensor", vb_fmt("%s_x", k).s);
            vb_put_num(B, p, "channel", ns + i + 1);
        }
        con(&P, specific, vb_fmt("%s_acc.a", k).s);
        con(&P, "body.omega", vb_fmt("%s_acc.omega", k).s);
        con(&P, "body.omega_dot", vb_fmt("%s_acc.omega_dot", k).s);
        con(&P, "mass.x_cg", vb_fmt("%s_acc.x_cg", k).s);
        con(&P, "beam_pitch.w_ddot_s", vb_fmt("%s_acc.pitch_w_ddot", k).s);
        con(&P, "beam_yaw.w_ddot_s", vb_fmt("%s_acc.yaw_w_ddot", k).s);
        gain_matrix(&P, vb_fmt("%s_lat", k).s, "[0 1 0; 0 0 1]");
        con(&P, vb_fmt("%s_acc.y", k).s, vb_fmt("%s_lat.u", k).s);
        if ((p = blk(&P, k, "Slosh2Axis")) != NULL) {
            vb_put_str(B, p, "R", vb_fmt("%s_R", k).s);
            vb_put_str(B, p, "x_tank", vb_fmt("%s_x", k).s);
            vb_put_str(B, p, "x_cg", x_cg_par);
            vb_put_str(B, p, "rho_liquid", vb_fmt("%s_rho", k).s);
            if (t->has_damping) {
                vb_put_str(B, p, "damping", vb_fmt("%s_zeta", k).s);
            }
            if (!t->spherical) {
                vb_put_num(B, p, "small_angle", 1);
            }
        }
        con(&P, fill_of(v, i, fill, sizeof fill), vb_fmt("%s.h", k).s);
        con(&P, "a_axial.y", vb_fmt("%s.a", k).s);
        con(&P, vb_fmt("%s_lat.y", k).s, vb_fmt("%s.a_lat", k).s);
        con(&P, "body.omega_dot", vb_fmt("%s.omega_dot", k).s);
        con(&P, vb_fmt("%s.F", k).s, vb_fmt("F_sum.u%d", ne + 2 + i).s);
        con(&P, vb_fmt("%s.M", k).s, vb_fmt("M_sum.u%d", ne + 2 + i).s);
    }

    /* sensors at their stations of both elastic lines */
    for (int i = 0; i < ns; i++) {
        const vh_sensor *s = &v->sensors[i];
        static const char *const types[] = {"RateGyro3", "IntegratingGyro3", "Accelerometer3"};
        static const char *const pitch_in[] = {"pitch_slope_rate", "pitch_slope", "pitch_w_ddot"};
        static const char *const yaw_in[] = {"yaw_slope_rate", "yaw_slope", "yaw_w_ddot"};
        static const char *const beam_out[] = {"slope_rate_s", "slope_s", "w_ddot_s"};
        const char *n = s->name;
        if ((p = blk(&P, n, types[s->kind])) != NULL) {
            if (s->kind == VH_ACCELEROMETER) {
                vb_put_str(B, p, "x_sensor", vb_fmt("%s_x", n).s);
            }
            if (s->bandwidth > 0) {
                vb_put_num(B, p, "bandwidth", s->bandwidth);
                vb_put_num(B, p, "damping", s->damping);
            }
            if (!v->rigid) {
                vb_put_num(B, p, "channel", i + 1);
            }
        }
        if (s->kind == VH_RATE_GYRO) {
            con(&P, "body.omega", vb_fmt("%s.omega", n).s);
        } else if (s->kind == VH_INTEGRATING_GYRO) {
            con(&P, "body.quat", vb_fmt("%s.quat", n).s);
        } else {
            con(&P, specific, vb_fmt("%s.a", n).s);
            con(&P, "body.omega", vb_fmt("%s.omega", n).s);
            con(&P, "body.omega_dot", vb_fmt("%s.omega_dot", n).s);
            con(&P, "mass.x_cg", vb_fmt("%s.x_cg", n).s);
        }
        con(&P, v->rigid ? "no_bend.y" : vb_fmt("beam_pitch.%s", beam_out[s->kind]).s,
            vb_fmt("%s.%s", n, pitch_in[s->kind]).s);
        con(&P, v->rigid ? "no_bend.y" : vb_fmt("beam_yaw.%s", beam_out[s->kind]).s,
            vb_fmt("%s.%s", n, yaw_in[s->kind]).s);
        con(&P, vb_fmt("%s.y", n).s, n);
        if (s->kind == VH_INTEGRATING_GYRO) {
            case_quaternion(&P, i);
        }
    }

    /* the trajectory out */
    for (int i = 0; i < N_TRAJ3; i++) {
        con(&P, traj3_from[i] != NULL ? traj3_from[i] : specific, traj3[i]);
    }
}

/* ---- the autopilot ------------------------------------------------------------------------- */

/* Three channels, delta_c = -(KP e + KD w_f/(s + w_f) omega_m) per axis (roll, pitch, yaw),
 * e the rotation from the commanded attitude (theta_c, psi_c, no roll) to the measured one in
 * body axes: the rotation vector of q_c* q_m, exact in any attitude (in one plane it is
 * theta_m - theta_c, today's pitch law). q_m (att_m) is the attitude gyro's case quaternion,
 * or the body's. */
static void autopilot3(vb *B, cJSON *top, cJSON *conns, const vehicle *v)
{
    const char *in[] = {"theta_c", "psi_c", "rate_m", "att_m"};
    const char *out[] = {"delta_c"};
    cJSON *bl, *cn, *p;
    plant3 P = {B, NULL, NULL, v};
    static const char *const qc[] = {"cos(u1/2)*cos(u2/2)", "-sin(u1/2)*sin(u2/2)",
                                     "sin(u1/2)*cos(u2/2)", "cos(u1/2)*sin(u2/2)"};
    /* q_c* (x) q_m, u1 = q_c, u2 = q_m */
    static const char *const qe[] = {"u1(1)*u2(1) + u1(2)*u2(2) + u1(3)*u2(3) + u1(4)*u2(4)",
                                     "u1(1)*u2(2) - u1(2)*u2(1) - u1(3)*u2(4) + u1(4)*u2(3)",
                                     "u1(1)*u2(3) + u1(2)*u2(4) - u1(3)*u2(1) - u1(4)*u2(2)",
                                     "u1(1)*u2(4) - u1(2)*u2(3) + u1(3)*u2(2) - u1(4)*u2(1)"};
    static const char *const axis[] = {"err_roll", "err_pitch", "err_yaw"};
    vb_subsystem(B, top, "autopilot", in, 4, out, 1, &bl, &cn);
    if (bl == NULL || cn == NULL) {
        return;
    }
    P.bl = bl;
    P.cn = cn;
    mux(&P, "q_c", 4);
    mux(&P, "q_err", 4);
    mux(&P, "att_error", 3);
    for (int k = 0; k < 4; k++) {
        char n[16];
        snprintf(n, sizeof n, "q_c%d", k);
        fcn(&P, n, qc[k], 2);
        con(&P, "theta_c", vb_fmt("%s.u1", n).s);
        con(&P, "psi_c", vb_fmt("%s.u2", n).s);
        con(&P, vb_fmt("%s.y", n).s, vb_fmt("q_c.u%d", k + 1).s);
        snprintf(n, sizeof n, "q_err%d", k);
        fcn(&P, n, qe[k], 2);
        con(&P, "q_c.y", vb_fmt("%s.u1", n).s);
        con(&P, "att_m", vb_fmt("%s.u2", n).s);
        con(&P, vb_fmt("%s.y", n).s, vb_fmt("q_err.u%d", k + 1).s);
    }
    /* the rotation vector 2 atan2(|v|, |w|) sign(w) v/|v| of the error quaternion (w, v); the
     * sign of w picks the short way (q and -q are one attitude) */
    for (int k = 0; k < 3; k++) {
        fcn(&P, axis[k],
            vb_fmt("2*atan2(sqrt(u(2)^2 + u(3)^2 + u(4)^2), abs(u(1)))/"
                   "max(sqrt(u(2)^2 + u(3)^2 + u(4)^2), 1e-300)*u(1)/max(abs(u(1)), 1e-300)*"
                   "u(%d)",
                   k + 2)
                .s,
            1);
        con(&P, "q_err.y", vb_fmt("%s.u", axis[k]).s);
        con(&P, vb_fmt("%s.y", axis[k]).s, vb_fmt("att_error.u%d", k + 1).s);
    }
    /* the bending filter w_f/(s + w_f) on each rate */
    if ((p = blk(&P, "bending_filter", "StateSpace")) != NULL) {
        vb_put_str(B, p, "A", "-w_f*eye(3)");
        vb_put_str(B, p, "B", "w_f*eye(3)");
        vb_put_str(B, p, "C", "eye(3)");
        vb_put_str(B, p, "D", "zeros(3)");
    }
    gain(&P, "kp", "[KP_roll KP KP_yaw]");
    gain(&P, "kd", "[KD_roll KD KD_yaw]");
    sum(&P, "law", "--");
    con(&P, "rate_m", "bending_filter.u");
    con(&P, "att_error.y", "kp.u");
    con(&P, "bending_filter.y", "kd.u");
    con(&P, "kp.y", "law.u1");
    con(&P, "kd.y", "law.u2");
    con(&P, "law.y", "delta_c");

    vb_connect(B, conns, "program.theta_c", "autopilot.theta_c");
    vb_connect(B, conns, "program.psi_c", "autopilot.psi_c");
    vb_connect(B, conns, vb_fmt("vehicle.%s", v->sensors[v->rate_sensor].name).s,
               "autopilot.rate_m");
    vb_connect(B, conns,
               v->attitude_sensor >= 0
                   ? vb_fmt("vehicle.%s_quat", v->sensors[v->attitude_sensor].name).s
                   : "vehicle.quat",
               "autopilot.att_m");
    vb_connect(B, conns, "autopilot.delta_c", "vehicle.delta_c");
}

/* ---- the document ---------------------------------------------------------------------------- */

cJSON *vehicle_diagram_spatial(const vehicle *v)
{
    vb B = {0};
    cJSON *doc = cJSON_CreateObject(), *blocks, *conns, *logs, *p;
    if (doc == NULL) {
        return NULL;
    }
    vb_put_num(&B, doc, "schema", 1);
    vb_put_str(&B, doc, "name", v->name);
    p = vb_ok(&B, cJSON_AddObjectToObject(doc, "parameters"));
    if (p != NULL) {
        parameters3(&B, p, v);
    }
    vb_settings(&B, doc, v);
    blocks = vb_ok(&B, cJSON_AddObjectToObject(doc, "blocks"));
    conns = vb_ok(&B, cJSON_AddArrayToObject(doc, "connections"));
    logs = vb_ok(&B, cJSON_AddArrayToObject(doc, "log"));
    if (blocks == NULL || conns == NULL || logs == NULL || B.nomem) {
        cJSON_Delete(doc);
        return NULL;
    }
    plant3d(&B, blocks, v);
    /* still air: a zero inertial wind for the user to replace */
    if ((p = vb_block(&B, blocks, "wind", "Constant")) != NULL) {
        vb_put_str(&B, p, "value", "[0 0 0]");
    }
    vb_connect(&B, conns, "wind.y", "vehicle.wind");
    if (v->has_control) {
        vb_program(&B, blocks, conns, v);
        autopilot3(&B, blocks, conns, v);
    } else {
        if ((p = vb_block(&B, blocks, "gimbal_command", "Constant")) != NULL) {
            vb_put_str(&B, p, "value", "[0 0 0]");
        }
        vb_connect(&B, conns, "gimbal_command.y", "vehicle.delta_c");
        if (v->has_program) {
            vb_program(&B, blocks, conns, v);
        }
    }
    {
        static const char *const traj[] = {"euler",    "omega", "alpha", "beta", "V",
                                           "altitude", "qbar",  "mach",  "mass", "x_cg"};
        for (size_t i = 0; i < sizeof traj / sizeof traj[0]; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s", traj[i]).s, traj[i]);
        }
        for (int i = 0; i < v->n_engines; i++) {
            const char *e = v->engines[i].name;
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s_act_y.delta", e).s,
                          vb_fmt("%s_delta_y", e).s);
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s_act_z.delta", e).s,
                          vb_fmt("%s_delta_z", e).s);
        }
        for (int i = 0; i < v->n_sensors; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s", v->sensors[i].name).s, v->sensors[i].name);
        }
        if (!v->rigid) {
            vb_log_signal(&B, logs, "vehicle.beam_pitch.eta", "eta_pitch");
            vb_log_signal(&B, logs, "vehicle.beam_yaw.eta", "eta_yaw");
            for (int i = 0; i < v->n_tanks; i++) {
                vb_log_signal(&B, logs, vb_fmt("vehicle.%s.state", v->tanks[i].name).s,
                              vb_fmt("%s_state", v->tanks[i].name).s);
            }
        }
        if (v->has_control || v->has_program) {
            vb_log_signal(&B, logs, "program.theta_c", "theta_c");
            vb_log_signal(&B, logs, "program.psi_c", "psi_c");
        }
    }
    if (B.nomem) {
        cJSON_Delete(doc);
        return NULL;
    }
    return doc;
}
