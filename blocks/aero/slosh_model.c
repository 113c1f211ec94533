/*
 * First-mode slosh analogs (docs/physics/slosh.md). Shared by the Slosh and Slosh2Axis blocks;
 * the formulas and their sources are in slosh_model.h.
 */
#include "blocks/aero/slosh_model.h"
#include "limber/blockutil.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define PI 3.14159265358979323846

/* omega_1^2 R / g of a spherical tank against the fill fraction h / (2R). The empty limit 1 is
 * exact (a small puddle is a point mass sliding in a bowl of radius R) and the half-full value
 * 1.565 is Budiansky's (1960); the other entries are read from the published curve
 * (Budiansky 1960 as reproduced in SP-106 ch. 2 and Dodge 2000 ch. 3) to about 3 %: see
 * docs/physics/slosh.md, and give the block's 'sphere_table' for design work. */
static const double sphere_fill[] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
static const double sphere_lambda[] = {1.000, 1.040, 1.110, 1.220, 1.370,
                                       1.565, 1.820, 2.180, 2.750, 3.900};
#define N_SPHERE ((int)(sizeof sphere_fill / sizeof sphere_fill[0]))

int lb__aero_sphere_table(const double **fill, const double **lambda)
{
    *fill = sphere_fill;
    *lambda = sphere_lambda;
    return N_SPHERE;
}

static void empty(lb__aero_slosh_mode *out)
{
    out->m_liquid = out->m1 = out->lambda = out->L1 = out->h_mass = out->h_hinge = 0.0;
}

void lb__aero_slosh_cylinder(double R, double h, double rho, lb__aero_slosh_mode *out)
{
    const double xi = LB__AERO_XI1;
    double x, th;
    if (!(h > 0.0) || !(R > 0.0)) {
        empty(out);
        return;
    }
    x = xi * h / R;
    th = tanh(x);
    out->m_liquid = rho * PI * R * R * h;
    out->m1 = out->m_liquid * 2.0 * th / (x * (xi * xi - 1.0));
    out->lambda = xi * th;
    out->L1 = R / out->lambda;
    out->h_mass = h - (2.0 * R / xi) * tanh(0.5 * x);
    out->h_hinge = out->h_mass + out->L1;
}

/* Linear interpolation in a strictly increasing table, held beyond the ends. */
static double interp(const double *xs, const double *ys, int n, double x)
{
    int k = 0;
    if (x <= xs[0]) {
        return ys[0];
    }
    if (x >= xs[n - 1]) {
        return ys[n - 1];
    }
    while (k + 2 < n && x >= xs[k + 1]) {
        k++;
    }
    return ys[k] + (x - xs[k]) / (xs[k + 1] - xs[k]) * (ys[k + 1] - ys[k]);
}

void lb__aero_slosh_sphere(double R, double h, double rho, const double *fill, const double *lam,
                           int n, lb__aero_slosh_mode *out)
{
    double d_cg, ratio;
    if (!(h > 0.0) || !(R > 0.0) || h >= 2.0 * R) {
        empty(out);
        if (h >= 2.0 * R && R > 0.0) {
            out->m_liquid = rho * 4.0 / 3.0 * PI * R * R * R; /* full: nothing sloshes */
        }
        return;
    }
    if (fill == NULL) {
        fill = sphere_fill;
        lam = sphere_lambda;
        n = N_SPHERE;
    }
    out->m_liquid = rho * PI * h * h * (3.0 * R - h) / 3.0;
    out->lambda = interp(fill, lam, n, 0.5 * h / R);
    out->L1 = R / out->lambda;
    out->h_hinge = R;
    out->h_mass = R - out->L1;
    /* The centroid of a spherical segment of depth h lies 3 (2R - h)^2 / (4 (3R - h)) below the
     * centre. Under a tilted acceleration the liquid turns rigidly about the centre, so its CG
     * moves by d_cg per radian; the pendulum reproduces that when m1 L1 = m_T d_cg. */
    d_cg = 3.0 * (2.0 * R - h) * (2.0 * R - h) / (4.0 * (3.0 * R - h));
    ratio = d_cg / out->L1;
    out->m1 = out->m_liquid * (ratio < 1.0 ? ratio : 1.0);
}

double lb__aero_slosh_damping(double R, double a, double nu)
{
    if (!(a > 0.0) || !(R > 0.0) || !(nu > 0.0)) {
        return 0.0;
    }
    return 0.83 * sqrt(nu / sqrt(a * R * R * R));
}

/* ---- Shared by the Slosh and Slosh2Axis blocks ------------------------------------------ */

static int tank_kind(const char *s)
{
    return strcmp(s, "cylinder") == 0 ? 0 : (strcmp(s, "sphere") == 0 ? 1 : -1);
}

static int model_kind(const char *s)
{
    return strcmp(s, "pendulum") == 0 ? 0 : (strcmp(s, "spring") == 0 ? 1 : -1);
}

lb_status lb__aero_slosh_check(const lb_setup *s)
{
    const lb_param *pr = s->params;
    const int scalars[] = {LB__SLOSH_P_R, LB__SLOSH_P_XTANK, LB__SLOSH_P_XCG, LB__SLOSH_P_RHO,
                           LB__SLOSH_P_NU};
    if (tank_kind(pr[LB__SLOSH_P_TANK].str) < 0 || model_kind(pr[LB__SLOSH_P_MODEL].str) < 0) {
        return lb_block_fail(s->host, "parameter 'tank' must be \"cylinder\" or \"sphere\" and "
                                      "'model' \"pendulum\" or \"spring\"");
    }
    for (size_t k = 0; k < sizeof scalars / sizeof scalars[0]; k++) {
        const lb_param *p = &pr[scalars[k]];
        if (lb_param_numel(p) != 1 || !isfinite(p->v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[scalars[k]].name);
        }
    }
    if (!(pr[LB__SLOSH_P_R].v[0] > 0.0) || !(pr[LB__SLOSH_P_RHO].v[0] > 0.0) ||
        !(pr[LB__SLOSH_P_NU].v[0] > 0.0)) {
        return lb_block_fail(s->host, "parameters 'R', 'rho_liquid' and 'viscosity' must be > 0");
    }
    if (lb_param_numel(&pr[LB__SLOSH_P_DAMPING]) > 1 ||
        (lb_param_numel(&pr[LB__SLOSH_P_DAMPING]) == 1 && !(pr[LB__SLOSH_P_DAMPING].v[0] >= 0.0))) {
        return lb_block_fail(s->host, "parameter 'damping' must be empty (empirical) or a "
                                      "damping ratio >= 0");
    }
    if (lb_param_numel(&pr[LB__SLOSH_P_TABLE]) > 0) {
        const lb_param *t = &pr[LB__SLOSH_P_TABLE];
        if (t->rows != 2 || t->cols < 2) {
            return lb_block_fail(s->host, "parameter 'sphere_table' must be 2 x n: fill "
                                          "fractions h/(2R), then omega^2 R / a");
        }
        for (int k = 0; k < t->cols; k++) {
            if (!(t->v[t->cols + k] > 0.0) || (k > 0 && !(t->v[k] > t->v[k - 1]))) {
                return lb_block_fail(s->host, "parameter 'sphere_table': fill fractions must "
                                              "increase and omega^2 R / a be > 0");
            }
        }
    }
    return LB_OK;
}

void lb__aero_slosh_tank_init(const lb_param *pr, lb__aero_slosh_tank *w)
{
    w->sphere = tank_kind(pr[LB__SLOSH_P_TANK].str) == 1;
    w->spring = model_kind(pr[LB__SLOSH_P_MODEL].str) == 1;
    w->R = pr[LB__SLOSH_P_R].v[0];
    w->x_tank = pr[LB__SLOSH_P_XTANK].v[0];
    w->x_cg = pr[LB__SLOSH_P_XCG].v[0];
    w->rho = pr[LB__SLOSH_P_RHO].v[0];
    w->nu = pr[LB__SLOSH_P_NU].v[0];
    w->zeta = lb_param_numel(&pr[LB__SLOSH_P_DAMPING]) == 1 ? pr[LB__SLOSH_P_DAMPING].v[0] : -1.0;
}

lb__aero_slosh_now lb__aero_slosh_at(const lb__aero_slosh_tank *w, const lb_param *table, double h,
                                     double a)
{
    lb__aero_slosh_now n;
    n.a = a > 0.0 ? a : 0.0;
    if (w->sphere) {
        int cols = table->cols;
        int given = lb_param_numel(table) > 0;
        lb__aero_slosh_sphere(w->R, h, w->rho, given ? table->v : NULL,
                              given ? table->v + cols : NULL, cols, &n.m);
    } else {
        lb__aero_slosh_cylinder(w->R, h, w->rho, &n.m);
    }
    n.w2 = n.m.lambda * n.a / w->R;
    n.zeta = w->zeta >= 0.0 ? w->zeta : lb__aero_slosh_damping(w->R, n.a, w->nu);
    n.zw2 = 2.0 * n.zeta * sqrt(n.w2);
    n.r_hinge = w->x_cg - (w->x_tank - n.m.h_hinge);
    n.r_mass = w->x_cg - (w->x_tank - n.m.h_mass);
    return n;
}
