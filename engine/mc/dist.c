/*
 * Distributions and random streams of Monte Carlo campaigns (limber/mc.h; docs/montecarlo.md).
 */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/mc.h"
#include "limber/random.h"

/* A truncated normal is drawn by rejection: the interval must hold at least this much of the
 * normal's probability (so a draw takes at most 1000 tries on average), and after MAX_TRIES
 * refusals (probability below (1 - 1e-3)^1e5 = e^-100) the draw gives up as NAN. */
#define TRUNC_MIN_MASS 1e-3
#define TRUNC_MAX_TRIES 100000

static const struct {
    const char *name, *form;
    lb_mc_dist_kind kind;
} kinds[] = {
    {"normal", "normal(mu,sigma)", LB_MC_DIST_NORMAL},
    {"uniform", "uniform(a,b)", LB_MC_DIST_UNIFORM},
    {"list", "list(v1,v2,...)", LB_MC_DIST_LIST},
    {"truncnormal", "truncnormal(mu,sigma,a,b)", LB_MC_DIST_TRUNCNORMAL},
    {"lognormal", "lognormal(mu,sigma)", LB_MC_DIST_LOGNORMAL},
    {"discrete", "discrete(v1,v2,...)", LB_MC_DIST_DISCRETE},
};
enum { N_KINDS = sizeof kinds / sizeof kinds[0] };

int lb_mc_dist_kind_of(const char *name, size_t len, lb_mc_dist_kind *kind)
{
    for (int k = 0; k < N_KINDS; k++) {
        if (len == strlen(kinds[k].name) && memcmp(name, kinds[k].name, len) == 0) {
            *kind = kinds[k].kind;
            return 1;
        }
    }
    return 0;
}

const char *lb_mc_dist_form(lb_mc_dist_kind kind)
{
    for (int k = 0; k < N_KINDS; k++) {
        if (kinds[k].kind == kind) {
            return kinds[k].form;
        }
    }
    return "?";
}

const char *lb_mc_dist_forms(void)
{
    return "normal(mu,sigma), uniform(a,b), list(v1,v2,...), truncnormal(mu,sigma,a,b), "
           "lognormal(mu,sigma) or discrete(v1,v2,...)";
}

int lb_mc_dist_is_normal_family(lb_mc_dist_kind kind)
{
    return kind == LB_MC_DIST_NORMAL || kind == LB_MC_DIST_LOGNORMAL;
}

/* P(a <= X <= b) for X standard normal, without cancellation in either tail. */
static double normal_mass(double a, double b)
{
    if (a > 0) {
        return 0.5 * (erfc(a / sqrt(2.0)) - erfc(b / sqrt(2.0)));
    }
    if (b < 0) {
        return 0.5 * (erfc(-b / sqrt(2.0)) - erfc(-a / sqrt(2.0)));
    }
    return 1.0 - 0.5 * (erfc(-a / sqrt(2.0)) + erfc(b / sqrt(2.0)));
}

int lb_mc_dist_check(const lb_mc_dist *d, char *err, size_t size)
{
    int want = d->kind == LB_MC_DIST_TRUNCNORMAL ? 4 : 2;
    if (d->kind == LB_MC_DIST_LIST || d->kind == LB_MC_DIST_DISCRETE) {
        if (d->n == 0) {
            snprintf(err, size, "%s needs at least one number",
                     d->kind == LB_MC_DIST_LIST ? "list" : "discrete");
            return 2;
        }
        for (int k = 0; d->w && k < d->n; k++) {
            if (!(d->w[k] >= 0) || !isfinite(d->w[k])) {
                snprintf(err, size,
                         "discrete: weight %d must be finite and not negative, got %.17g", k + 1,
                         d->w[k]);
                return 1;
            }
        }
        if (d->w) {
            double total = 0;
            for (int k = 0; k < d->n; k++) {
                total += d->w[k];
            }
            if (!(total > 0) || !isfinite(total)) {
                snprintf(err, size, "discrete: the weights must add up to a positive number");
                return 1;
            }
        }
        return 0;
    }
    if (d->n != want) {
        snprintf(err, size, "%s needs %d numbers, got %d", lb_mc_dist_form(d->kind), want, d->n);
        return 2;
    }
    switch (d->kind) {
    case LB_MC_DIST_NORMAL:
    case LB_MC_DIST_LOGNORMAL:
        if (d->v[1] < 0) {
            snprintf(err, size, "sigma must not be negative, got %.17g", d->v[1]);
            return 1;
        }
        return 0;
    case LB_MC_DIST_UNIFORM:
        if (d->v[0] > d->v[1]) {
            snprintf(err, size, "uniform(a,b) needs a <= b, got a = %.17g, b = %.17g", d->v[0],
                     d->v[1]);
            return 1;
        }
        return 0;
    case LB_MC_DIST_TRUNCNORMAL:
        if (!(d->v[1] > 0)) {
            snprintf(err, size, "truncnormal: sigma must be positive, got %.17g", d->v[1]);
            return 1;
        }
        if (!(d->v[2] < d->v[3])) {
            snprintf(err, size, "truncnormal(mu,sigma,a,b) needs a < b, got a = %.17g, b = %.17g",
                     d->v[2], d->v[3]);
            return 1;
        }
        if (normal_mass((d->v[2] - d->v[0]) / d->v[1], (d->v[3] - d->v[0]) / d->v[1]) <
            TRUNC_MIN_MASS) {
            snprintf(err, size,
                     "truncnormal: [%.17g, %.17g] holds less than %g of normal(%.17g,%.17g)'s "
                     "probability; draw it some other way",
                     d->v[2], d->v[3], TRUNC_MIN_MASS, d->v[0], d->v[1]);
            return 1;
        }
        return 0;
    default:
        return 0;
    }
}

uint64_t lb_mc_stream_key(uint64_t seed, uint64_t run, const char *name)
{
    return lb_random_mix(lb_random_mix(seed) ^
                         lb_random_mix(run ^ lb_random_mix(lb_random_hash(name))));
}

/* Try j of a rejection draw has its own key, a function of the parameter's key and j. */
static double truncnormal_draw(const lb_mc_dist *d, uint64_t key)
{
    for (uint64_t j = 0; j < TRUNC_MAX_TRIES; j++) {
        double x = d->v[0] + d->v[1] * lb_random_normal(j == 0 ? key : key ^ lb_random_mix(j));
        if (x >= d->v[2] && x <= d->v[3]) {
            return x;
        }
    }
    return NAN;
}

static double discrete_draw(const lb_mc_dist *d, uint64_t key)
{
    double u = lb_random_uniform(key), total = 0, acc = 0;
    int k;
    if (!d->w) {
        k = (int)(u * (double)d->n); /* u < 1, so k < n */
        return d->v[k < d->n ? k : d->n - 1];
    }
    for (k = 0; k < d->n; k++) {
        total += d->w[k];
    }
    u *= total;
    for (k = 0; k < d->n - 1; k++) {
        acc += d->w[k];
        if (u < acc) {
            break;
        }
    }
    while (k > 0 && d->w[k] == 0) {
        k--; /* rounding in the sums must not pick a weight-0 value */
    }
    return d->v[k];
}

double lb_mc_dist_at_normal(const lb_mc_dist *d, double z)
{
    double x = d->v[0] + d->v[1] * z;
    return d->kind == LB_MC_DIST_LOGNORMAL ? exp(x) : x;
}

double lb_mc_dist_draw(const lb_mc_dist *d, uint64_t key, uint64_t run)
{
    switch (d->kind) {
    case LB_MC_DIST_NORMAL:
    case LB_MC_DIST_LOGNORMAL:
        /* Box-Muller, as the engine's noise sources (limber/random.h). */
        return lb_mc_dist_at_normal(d, lb_random_normal(key));
    case LB_MC_DIST_UNIFORM:
        return d->v[0] + (d->v[1] - d->v[0]) * lb_random_uniform(key);
    case LB_MC_DIST_TRUNCNORMAL:
        return truncnormal_draw(d, key);
    case LB_MC_DIST_DISCRETE:
        return discrete_draw(d, key);
    case LB_MC_DIST_LIST:
        break;
    }
    return d->v[run % (uint64_t)d->n];
}

int lb_mc_corr_factor(int n, const double *c, double *L, char *err, size_t size)
{
    lapack_int info;
    if (n < 1 || n > LB_MC_CORR_MAX) {
        snprintf(err, size, "a correlation needs 1 to %d parameters, got %d", LB_MC_CORR_MAX, n);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double x = c[i * n + j];
            if (i == j && x != 1.0) {
                snprintf(err, size,
                         "the correlation matrix's diagonal must be 1, got %.17g in row %d", x,
                         i + 1);
                return 1;
            }
            if (!(x >= -1.0 && x <= 1.0)) {
                snprintf(err, size,
                         "a correlation must lie in [-1, 1], got %.17g in row %d, column %d", x,
                         i + 1, j + 1);
                return 1;
            }
            if (x != c[j * n + i]) {
                snprintf(err, size,
                         "the correlation matrix is not symmetric: row %d, column %d is %.17g but "
                         "row %d, column %d is %.17g",
                         i + 1, j + 1, x, j + 1, i + 1, c[j * n + i]);
                return 1;
            }
        }
    }
    memcpy(L, c, (size_t)n * (size_t)n * sizeof *L);
    info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', n, L, n);
    if (info > 0) {
        snprintf(err, size,
                 "the correlation matrix is not positive definite (its leading %d x %d minor "
                 "is not); a correlation of 1 or -1, or a row that is a combination of others, "
                 "makes it singular",
                 (int)info, (int)info);
        return 1;
    }
    if (info < 0) {
        snprintf(err, size, "LAPACK dpotrf refused argument %d", (int)-info);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        for (int j = i + 1; j < n; j++) {
            L[i * n + j] = 0.0; /* dpotrf leaves the upper triangle as it was */
        }
    }
    return 0;
}

void lb_mc_draw_run(const lb_mc_param *p, int n, const lb_mc_corr *corr, uint64_t seed,
                    uint64_t run, double *out)
{
    double z[LB_MC_CORR_MAX];
    int m = corr ? corr->n : 0;
    for (int k = 0; k < n; k++) {
        out[k] = lb_mc_dist_draw(&p[k].d, lb_mc_stream_key(seed, run, p[k].name), run);
    }
    /* The correlated parameters' own standard normals (the streams an uncorrelated normal of
     * the same name draws), mixed by L: y = L z has the correlation L L^T. With L = I the
     * values are those of the independent draws, bit for bit. */
    for (int j = 0; j < m; j++) {
        z[j] = lb_random_normal(lb_mc_stream_key(seed, run, p[corr->idx[j]].name));
    }
    for (int j = 0; j < m; j++) {
        double y = 0.0;
        for (int k = 0; k <= j; k++) {
            y += corr->L[j * m + k] * z[k];
        }
        out[corr->idx[j]] = lb_mc_dist_at_normal(&p[corr->idx[j]].d, y);
    }
}

void lb_mc_dist_free(lb_mc_dist *d)
{
    free(d->v);
    free(d->w);
    d->v = d->w = NULL;
    d->n = 0;
}
