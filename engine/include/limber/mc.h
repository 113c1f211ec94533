/*
 * Monte Carlo campaigns (docs/montecarlo.md): what limber mc is built on, for programs that run
 * their own campaigns (in threads, over MPI or as batch jobs).
 *
 * - Distributions of dispersed parameters and their counter-based draws: parameter NAME in run
 *   i of the campaign with seed S draws from the key lb_mc_stream_key(S, i, NAME), a pure
 *   function with no generator state, so run i draws the same values whatever ran before it, in
 *   which thread, process or order. Correlated parameters draw the same independent standard
 *   normals from their own keys and mix them by the Cholesky factor of the correlation matrix
 *   (a Gaussian copula on the normal family).
 * - Exact statistics: sums kept without rounding (Shewchuk's expansions), so that statistics
 *   merged from any partition of the runs, in any order, are the same to the last bit.
 * - One run of a campaign: draw its values, set them on a model and compile it; simulate it
 *   with the noise seed S + i.
 *
 * Errors of the distribution checks are written to a caller's buffer (without a prefix), so
 * that a command line or a campaign file can place them.
 */
#ifndef LIMBER_MC_H
#define LIMBER_MC_H

#include <stddef.h>
#include <stdint.h>

#include "limber/limber.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- distributions and random streams (engine/mc/dist.c) ---------------------------------- */

typedef enum lb_mc_dist_kind {
    LB_MC_DIST_NORMAL,      /* normal(mu, sigma) */
    LB_MC_DIST_UNIFORM,     /* uniform(a, b) */
    LB_MC_DIST_LIST,        /* list(v1, ..., vn): run i takes v[i mod n]; not random */
    LB_MC_DIST_TRUNCNORMAL, /* truncnormal(mu, sigma, a, b): normal(mu, sigma) kept in [a, b] */
    LB_MC_DIST_LOGNORMAL,   /* lognormal(mu, sigma): exp of normal(mu, sigma) */
    LB_MC_DIST_DISCRETE     /* discrete(v1, ..., vn): v[k] with probability w[k] / sum(w) */
} lb_mc_dist_kind;

typedef struct lb_mc_dist {
    lb_mc_dist_kind kind;
    double *v; /* the numbers in the order above (list, discrete: the values) */
    int n;
    double *w; /* discrete: n weights, NULL for equal ones; unused otherwise */
} lb_mc_dist;

/* A dispersed parameter: its name and its distribution. */
typedef struct lb_mc_param {
    char *name;
    const char *text; /* the distribution as given ("normal(2,0.5)"), for run_<i>.json */
    lb_mc_dist d;
    char *where; /* "FILE:LINE:COL" of a campaign file's declaration, NULL for the command
                  * line; when set, text lies in the same allocation (freeing where frees it) */
} lb_mc_param;

/* Parameters drawn together: idx[0..n-1] index the campaign's lb_mc_param array, and L (n x n,
 * row-major, lower) is the Cholesky factor of their correlation matrix. */
typedef struct lb_mc_corr {
    int n;
    int *idx;
    double *L;
} lb_mc_corr;

enum { LB_MC_CORR_MAX = 256 }; /* parameters in one correlation */

/* The kind called name[0..len-1]; 0 when there is none of that name. */
int lb_mc_dist_kind_of(const char *name, size_t len, lb_mc_dist_kind *kind);
/* "normal(mu,sigma)", ..., the form the text takes. */
const char *lb_mc_dist_form(lb_mc_dist_kind kind);
/* Every form, as "normal(mu,sigma), uniform(a,b), ... or discrete(v1,v2,...)". */
const char *lb_mc_dist_forms(void);
/* Normal and log-normal: the kinds a correlation may mix. */
int lb_mc_dist_is_normal_family(lb_mc_dist_kind kind);

/* The numbers make sense for the kind: 0; else a message in err (without a prefix) and 2 when
 * the count is wrong, 1 when a value is. */
int lb_mc_dist_check(const lb_mc_dist *d, char *err, size_t size);

/* The key of a parameter's stream in one run: mix(mix(S) ^ mix(i ^ mix(hash(name)))). */
uint64_t lb_mc_stream_key(uint64_t seed, uint64_t run, const char *name);

/* One draw of d from the key (run is the run number, for list). */
double lb_mc_dist_draw(const lb_mc_dist *d, uint64_t key, uint64_t run);

/* A normal-family d at standard normal value z: mu + sigma z, or exp(mu + sigma z). */
double lb_mc_dist_at_normal(const lb_mc_dist *d, double z);

/* Factor the n x n correlation matrix c (row-major) into L (n x n, lower, zeros above) by
 * LAPACK's dpotrf. 0; or 1 with a message in err when c is not a correlation matrix: not
 * symmetric, a diagonal entry other than 1, an entry outside [-1, 1], or not positive
 * definite. */
int lb_mc_corr_factor(int n, const double *c, double *L, char *err, size_t size);

/* Run `run`'s values of the n parameters p (campaign seed `seed`) into out; corr may be
 * NULL. The parameters in corr must be of the normal family. */
void lb_mc_draw_run(const lb_mc_param *p, int n, const lb_mc_corr *corr, uint64_t seed,
                    uint64_t run, double *out);

void lb_mc_dist_free(lb_mc_dist *d);

/* ---- exact statistics (engine/mc/stat.c) ---------------------------------------------------- */

/* Non-overlapping partials never number more than a few unless the terms span about 2000
 * binary orders of magnitude; past this count the two smallest are folded (inexact). */
enum { LB_MC_SUM_PARTS = 40 };

/* A sum kept exactly: part[0..n-1] are non-overlapping, of increasing magnitude, and their
 * exact total is the sum; special is the sum of the non-finite terms (and of overflows), 0 when
 * none. Zero-filled is the empty sum. */
typedef struct lb_mc_sum {
    int n;
    double part[LB_MC_SUM_PARTS];
    double special;
} lb_mc_sum;

/* Add x without rounding (Shewchuk's grow-expansion, the msum of Python's math.fsum). */
void lb_mc_sum_add(lb_mc_sum *e, double x);
/* Add a * b without rounding: the product and its error (fma). */
void lb_mc_sum_add_product(lb_mc_sum *e, double a, double b);
/* Add every part of from (and its special) into e. */
void lb_mc_sum_merge(lb_mc_sum *e, const lb_mc_sum *from);
/* The exact sum rounded once to the nearest double (ties to even), as math.fsum. */
double lb_mc_sum_round(const lb_mc_sum *e);
/* The exact sum minus hi, rounded: with hi = lb_mc_sum_round(e), the low half of the sum as a
 * double-double. */
double lb_mc_sum_rest(const lb_mc_sum *e, double hi);

/* The same exact sum as its canonical partials, into out: the sum rounded to the nearest
 * double, what remains rounded, and so on (stored in increasing magnitude, as every sum). Two
 * sums of the same exact value have the same canonical partials, whatever order or grouping of
 * terms built them; so written out they are the same text. */
void lb_mc_sum_canonical(const lb_mc_sum *e, lb_mc_sum *out);

/* The statistics of one quantity over runs: count, exact sum and sum of squares, extremes. */
typedef struct lb_mc_stat {
    long count;
    lb_mc_sum sum, sumsq;
    double min, max; /* NAN once a NAN was seen; +inf and -inf while count = 0 */
} lb_mc_stat;

void lb_mc_stat_init(lb_mc_stat *s);
void lb_mc_stat_add(lb_mc_stat *s, double x);
/* into gets the statistics of both sets of runs: exact, so any grouping gives the same. */
void lb_mc_stat_merge(lb_mc_stat *into, const lb_mc_stat *from);
/* sum / count from the exact sum (NAN when count = 0). */
double lb_mc_stat_mean(const lb_mc_stat *s);
/* The sample standard deviation (divisor count - 1; NAN when count < 2 or a term was not
 * finite): count * sumsq - sum^2 is formed exactly and rounded once, so a large mean with a
 * small spread loses nothing to cancellation. */
double lb_mc_stat_std(const lb_mc_stat *s);

/* ---- one run of a campaign (engine/mc/run.c) -------------------------------------------------- */

/* What every run of a campaign shares. Borrowed pointers: they must outlive the runs. */
typedef struct lb_mc_campaign {
    double seed;             /* S: a whole number; run i's noise seed is S + i (<= 2^53) */
    const lb_mc_param *vary; /* the dispersed top-level parameters */
    int n_vary;
    const lb_mc_corr *corr; /* NULL: none correlated */
    lb_sim_options opts;    /* every run's settings; the seed is replaced by S + i */
} lb_mc_campaign;

/* Run i's drawn values, one per c->vary, into values. */
void lb_mc_campaign_draw(const lb_mc_campaign *c, long i, double *values);

/* Draw run i's values into values (c->n_vary of them), set them on m (as %.17g text, which
 * reads back as the same double) and compile m in ctx into *sys (the caller destroys it). m
 * keeps the values until the next call. LB_OK, or the status and diag of the step that failed
 * (setting a value or compiling); *sys is NULL then. */
lb_status lb_mc_run_compile(const lb_mc_campaign *c, lb_context *ctx, lb_model *m, long i,
                            double *values, lb_system **sys, lb_diag *diag);

/* Simulate run i of sys (compiled by lb_mc_run_compile, or once for every run when nothing is
 * dispersed: a compiled system is immutable, so threads may share it) into sink, with the
 * campaign's settings and the noise seed S + i. As lb_system_simulate. */
lb_status lb_mc_run_simulate(const lb_mc_campaign *c, const lb_system *sys, long i,
                             const lb_sink *sink, lb_sim_stats *stats, lb_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_MC_H */
