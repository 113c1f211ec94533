/*
 * The distributions of a Monte Carlo campaign's dispersed parameters, and the per-run random
 * streams they draw from (docs/montecarlo.md, "The draw").
 *
 * Every draw is counter-based: parameter NAME in run i of the campaign with seed S draws from
 * the key mc_stream_key(S, i, NAME), a pure function with no generator state, so run i draws
 * the same values whatever ran before it, in which thread, shard or order. Correlated
 * parameters draw the same independent standard normals from their own keys and mix them by
 * the Cholesky factor of the correlation matrix (a Gaussian copula on the normal family).
 *
 * This file needs only the public limber/random.h and LAPACK: it has no CLI in it (errors are
 * written to a buffer, for the command line and the campaign file to place), so it can move
 * into the library with the campaign model unchanged.
 */
#ifndef LIMBER_TOOLS_MC_DIST_H
#define LIMBER_TOOLS_MC_DIST_H

#include <stddef.h>
#include <stdint.h>

typedef enum mc_dist_kind {
    MC_DIST_NORMAL,      /* normal(mu, sigma) */
    MC_DIST_UNIFORM,     /* uniform(a, b) */
    MC_DIST_LIST,        /* list(v1, ..., vn): run i takes v[i mod n]; not random */
    MC_DIST_TRUNCNORMAL, /* truncnormal(mu, sigma, a, b): normal(mu, sigma) kept in [a, b] */
    MC_DIST_LOGNORMAL,   /* lognormal(mu, sigma): exp of normal(mu, sigma) */
    MC_DIST_DISCRETE     /* discrete(v1, ..., vn): v[k] with probability w[k] / sum(w) */
} mc_dist_kind;

typedef struct mc_dist {
    mc_dist_kind kind;
    double *v; /* the numbers in the order above (list, discrete: the values) */
    int n;
    double *w; /* discrete: n weights, NULL for equal ones; unused otherwise */
} mc_dist;

/* A dispersed parameter: its name and its distribution. */
typedef struct mc_param {
    char *name;
    const char *text; /* the distribution as given ("normal(2,0.5)"), for run_<i>.json */
    mc_dist d;
    char *where; /* "FILE:LINE:COL" of a campaign file's declaration, NULL for the command
                  * line; when set, text lies in the same allocation (freeing where frees it) */
} mc_param;

/* Parameters drawn together: idx[0..n-1] index the campaign's mc_param array, and L (n x n,
 * row-major, lower) is the Cholesky factor of their correlation matrix. */
typedef struct mc_corr {
    int n;
    int *idx;
    double *L;
} mc_corr;

enum { MC_CORR_MAX = 256 }; /* parameters in one correlation */

/* The kind called name[0..len-1]; 0 when there is none of that name. */
int mc_dist_kind_of(const char *name, size_t len, mc_dist_kind *kind);
/* "normal(mu,sigma)", ..., the form the text takes. */
const char *mc_dist_form(mc_dist_kind kind);
/* Every form, as "normal(mu,sigma), uniform(a,b), ... or discrete(v1,v2,...)". */
const char *mc_dist_forms(void);
/* Normal and log-normal: the kinds a correlation may mix. */
int mc_dist_is_normal_family(mc_dist_kind kind);

/* The numbers make sense for the kind: 0; else a message in err (without a prefix) and 2 when
 * the count is wrong, 1 when a value is. */
int mc_dist_check(const mc_dist *d, char *err, size_t size);

/* The key of a parameter's stream in one run: mix(mix(S) ^ mix(i ^ mix(hash(name)))). */
uint64_t mc_stream_key(uint64_t seed, uint64_t run, const char *name);

/* One draw of d from the key (run is the run number, for list). */
double mc_dist_draw(const mc_dist *d, uint64_t key, uint64_t run);

/* A normal-family d at standard normal value z: mu + sigma z, or exp(mu + sigma z). */
double mc_dist_at_normal(const mc_dist *d, double z);

/* Factor the n x n correlation matrix c (row-major) into L (n x n, lower, zeros above) by
 * LAPACK's dpotrf. 0; or 1 with a message in err when c is not a correlation matrix: not
 * symmetric, a diagonal entry other than 1, an entry outside [-1, 1], or not positive
 * definite. */
int mc_corr_factor(int n, const double *c, double *L, char *err, size_t size);

/* Run `run`'s values of the n parameters p (campaign seed `seed`) into out; corr may be
 * NULL. The parameters in corr must be of the normal family. */
void mc_draw_run(const mc_param *p, int n, const mc_corr *corr, uint64_t seed, uint64_t run,
                 double *out);

void mc_dist_free(mc_dist *d);

#endif
