/*
 * Frequency response and stability margins of one input/output pair.
 *
 * G(jw) is evaluated directly, c (jwI - A)^-1 b + d, by a complex LU solve at each frequency:
 * accurate wherever the transfer function is, unlike evaluating num/den polynomials. Phase is
 * unwrapped along the grid; its branch at the first frequency follows the angles of the poles
 * and zeros, so an integrator chain starts where a textbook Bode plot does.
 */
#include <complex.h>
/* glibc defines CMPLX only for GCC >= 4.7; clang (which reports GCC 4.2) has the same builtin. */
#if !defined(CMPLX) && defined(__clang__)
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "engine/lti/lti_internal.h"

#define RAD2DEG (180.0 / 3.14159265358979323846)

/* Workspace for repeated evaluations of one pair. */
typedef struct evaluator {
    const lb_lti *md;
    int in, out;
    double complex *M, *x;
    lapack_int *ipiv;
} evaluator;

static lb_status evaluator_init(evaluator *ev, const lb_lti *md, int in, int out, lb_diag *diag)
{
    lb_context *ctx = md->ctx;
    size_t n = (size_t)md->n;
    memset(ev, 0, sizeof *ev);
    ev->md = md;
    ev->in = in;
    ev->out = out;
    if (n == 0) {
        return LB_OK;
    }
    ev->M = lb__mem_realloc(ctx, NULL, (n * n + n) * sizeof *ev->M);
    ev->ipiv = lb__mem_realloc(ctx, NULL, n * sizeof *ev->ipiv);
    if (ev->M == NULL || ev->ipiv == NULL) {
        lb__mem_free(ctx, ev->M);
        lb__mem_free(ctx, ev->ipiv);
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    ev->x = ev->M + n * n;
    return LB_OK;
}

static void evaluator_free(evaluator *ev)
{
    lb_context *ctx = ev->md->ctx;
    lb__mem_free(ctx, ev->M);
    lb__mem_free(ctx, ev->ipiv);
}

/* G(s); returns 0 when s is a pole (sI - A singular). */
static int evaluate(evaluator *ev, double complex s, double complex *g)
{
    const lb_lti *md = ev->md;
    int n = md->n;
    double complex acc = md->D[(size_t)ev->out * md->m + ev->in];
    lapack_int info;

    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            ev->M[(size_t)i * n + j] = (i == j ? s : 0.0) - md->A[(size_t)i * n + j];
        }
        ev->x[i] = md->B[(size_t)i * md->m + ev->in];
    }
    if (n > 0) {
        info = LAPACKE_zgesv(LAPACK_ROW_MAJOR, n, 1, ev->M, n, ev->ipiv, ev->x, 1);
        if (info != 0) {
            return 0;
        }
    }
    for (int j = 0; j < n; j++) {
        acc += md->C[(size_t)ev->out * n + j] * ev->x[j];
    }
    *g = acc;
    return 1;
}

lb_status lb_lti_eval(const lb_lti *model, int in, int out, double s_re, double s_im, double *g_re,
                      double *g_im, lb_diag *diag)
{
    evaluator ev;
    double complex g = 0.0;
    int ok;
    lb_status st = lb__lti_check_pair(model, in, out, diag);
    if (st == LB_OK) {
        st = evaluator_init(&ev, model, in, out, diag);
    }
    if (st != LB_OK) {
        return st;
    }
    ok = evaluate(&ev, CMPLX(s_re, s_im), &g);
    evaluator_free(&ev);
    if (!ok) {
        return lb__lti_fail(diag, LB_ERR_MODEL, "s = %g%+gj is a pole", s_re, s_im);
    }
    *g_re = creal(g);
    *g_im = cimag(g);
    return LB_OK;
}

/* The phase of g (degrees) on the branch nearest ref. */
static double phase_near(double complex g, double ref)
{
    double raw = carg(g) * RAD2DEG;
    return raw + 360.0 * nearbyint((ref - raw) / 360.0);
}

/* Sum of the pole and zero angles at jw (degrees) into *ref: continuous in w, a reference for
 * choosing the branch of the first phase. Leaves out poles or zeros LAPACK cannot compute; out
 * of memory is an error (0), not a silently different branch. */
static int angle_reference(const lb_lti *md, int in, int out, double w, double *ref)
{
    lb_context *ctx = md->ctx;
    int n = md->n, nz = 0;
    double *buf = lb__mem_realloc(ctx, NULL, ((size_t)n + 1) * 4 * sizeof *buf);
    double sum = 0.0;
    lb_diag quiet, quiet2; /* first error kept: one each */

    if (buf == NULL) {
        return 0;
    }
    lb_diag_clear(&quiet);
    lb_diag_clear(&quiet2);
    if (lb__lti_eig(md->ctx, n, md->A, buf, buf + n + 1, &quiet) == LB_OK) {
        for (int k = 0; k < n; k++) {
            sum -= carg(CMPLX(-buf[k], w - buf[n + 1 + k])) * RAD2DEG;
        }
    }
    if (lb_lti_zeros(md, in, out, buf + 2 * (n + 1), buf + 3 * (n + 1), &nz, &quiet2) == LB_OK) {
        for (int k = 0; k < nz; k++) {
            sum += carg(CMPLX(-buf[2 * (n + 1) + k], w - buf[3 * (n + 1) + k])) * RAD2DEG;
        }
    }
    lb__mem_free(ctx, buf);
    *ref = sum;
    return quiet.status != LB_ERR_NOMEM && quiet2.status != LB_ERR_NOMEM;
}

lb_status lb_lti_freqresp(const lb_lti *model, int in, int out, const double *w, int nw,
                          double *mag_db, double *phase_deg, lb_diag *diag)
{
    evaluator ev;
    double ref;
    lb_status st = lb__lti_check_pair(model, in, out, diag);

    if (st != LB_OK) {
        return st;
    }
    for (int i = 0; i < nw; i++) {
        if (!(w[i] > 0.0) || !isfinite(w[i]) || (i > 0 && !(w[i] > w[i - 1]))) {
            return lb__lti_fail(diag, LB_ERR_USAGE,
                                "frequencies must be positive, finite and increasing");
        }
    }
    st = evaluator_init(&ev, model, in, out, diag);
    if (st != LB_OK) {
        return st;
    }
    ref = 0.0;
    if (nw > 0 && !angle_reference(model, in, out, w[0], &ref)) {
        evaluator_free(&ev);
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < nw; i++) {
        double complex g;
        if (!evaluate(&ev, CMPLX(0.0, w[i]), &g)) {
            mag_db[i] = INFINITY;
            phase_deg[i] = NAN;
            continue;
        }
        mag_db[i] = 20.0 * log10(cabs(g));
        phase_deg[i] = phase_near(g, ref);
        ref = phase_deg[i];
    }
    evaluator_free(&ev);
    return LB_OK;
}

/* ---- margins ----------------------------------------------------------------------------- */

typedef struct crossings {
    lb_context *ctx; /* the model's */
    int n, cap;
    double *w, *v;
} crossings;

static int crossings_add(crossings *c, double w, double v)
{
    lb_context *ctx = c->ctx;
    if (c->n == c->cap) {
        int cap = c->cap > 0 ? 2 * c->cap : 8;
        double *nw = lb__mem_realloc(ctx, c->w, (size_t)cap * sizeof *nw);
        double *nv;
        if (nw == NULL) {
            return 0;
        }
        c->w = nw;
        nv = lb__mem_realloc(ctx, c->v, (size_t)cap * sizeof *nv);
        if (nv == NULL) {
            return 0;
        }
        c->v = nv;
        c->cap = cap;
    }
    c->w[c->n] = w;
    c->v[c->n] = v;
    c->n++;
    return 1;
}

/* Range from the pole and zero moduli: three decades beyond both ends. 0 when out of memory. */
static int auto_range(const lb_lti *md, int in, int out, double *w_min, double *w_max)
{
    lb_context *ctx = md->ctx;
    int n = md->n, nz = 0;
    double lo = INFINITY, hi = 0.0;
    double *buf = lb__mem_realloc(ctx, NULL, ((size_t)n + 1) * 2 * sizeof *buf);
    lb_diag quiet, quiet2; /* first error kept: one each */

    lb_diag_clear(&quiet);
    lb_diag_clear(&quiet2);
    if (buf == NULL) {
        return 0;
    }
    if (lb__lti_eig(md->ctx, n, md->A, buf, buf + n + 1, &quiet) == LB_OK) {
        for (int k = 0; k < n; k++) {
            double r = hypot(buf[k], buf[n + 1 + k]);
            if (r > 0.0) {
                lo = fmin(lo, r);
                hi = fmax(hi, r);
            }
        }
    }
    if (lb_lti_zeros(md, in, out, buf, buf + n + 1, &nz, &quiet2) == LB_OK) {
        for (int k = 0; k < nz; k++) {
            double r = hypot(buf[k], buf[n + 1 + k]);
            if (r > 0.0) {
                lo = fmin(lo, r);
                hi = fmax(hi, r);
            }
        }
    }
    lb__mem_free(ctx, buf);
    if (!(hi > 0.0)) {
        lo = hi = 1.0;
    }
    *w_min = lo * 1e-3;
    *w_max = hi * 1e3;
    return quiet.status != LB_ERR_NOMEM && quiet2.status != LB_ERR_NOMEM;
}

/* State of the margin search along the grid. */
typedef struct msearch {
    evaluator ev;
    crossings pc, gc; /* phase crossovers (w, gm dB), gain crossovers (w, pm deg) */
} msearch;

/* log |L(jw)| and the phase nearest ref; 0 at a pole. */
static int sample(msearch *S, double w, double ref, double *logmag, double *phase)
{
    double complex g;
    if (!evaluate(&S->ev, CMPLX(0.0, w), &g) || cabs(g) == 0.0) {
        return 0;
    }
    *logmag = log(cabs(g));
    *phase = phase_near(g, ref);
    return 1;
}

/* Bisect in log w for the gain crossover between wa and wb (log|L| changes sign). */
static void refine_gain(msearch *S, double wa, double wb, double fa, double pa, double pb,
                        double *wc, double *phase)
{
    double ph = pa;
    for (int it = 0; it < 200 && wb - wa > 1e-13 * wb; it++) {
        double wm = sqrt(wa * wb), fm, pm;
        if (!sample(S, wm, 0.5 * (pa + pb), &fm, &pm)) {
            break;
        }
        if ((fm < 0.0) == (fa < 0.0)) {
            wa = wm, fa = fm, pa = pm;
        } else {
            wb = wm, pb = pm;
        }
        ph = pm;
    }
    *wc = sqrt(wa * wb);
    {
        double f;
        if (!sample(S, *wc, ph, &f, phase)) {
            *phase = ph;
        }
    }
}

/* Bisect for the phase crossover of level target between wa and wb. */
static void refine_phase(msearch *S, double wa, double wb, double pa, double pb, double target,
                         double *wc, double *logmag)
{
    double fm = 0.0, lm = 0.0;
    for (int it = 0; it < 200 && wb - wa > 1e-13 * wb; it++) {
        double wm = sqrt(wa * wb), pm;
        if (!sample(S, wm, 0.5 * (pa + pb), &lm, &pm)) {
            break;
        }
        if ((pm < target) == (pa < target)) {
            wa = wm, pa = pm;
        } else {
            wb = wm, pb = pm;
        }
        fm = lm;
    }
    *wc = sqrt(wa * wb);
    {
        double p;
        if (!sample(S, *wc, 0.5 * (pa + pb), logmag, &p)) {
            *logmag = fm;
        }
    }
}

/* PM = 180 + phase, reduced to (-180, 180]. */
static double reduce_pm(double phase)
{
    double pm = fmod(180.0 + phase, 360.0);
    if (pm > 180.0) {
        pm -= 360.0;
    } else if (pm <= -180.0) {
        pm += 360.0;
    }
    return pm;
}

/* Look at one grid interval for both kinds of crossing. */
static int scan_interval(msearch *S, double wa, double wb, double fa, double fb, double pa,
                         double pb)
{
    if ((fa < 0.0) != (fb < 0.0)) {
        double wc, ph;
        refine_gain(S, wa, wb, fa, pa, pb, &wc, &ph);
        if (!crossings_add(&S->gc, wc, reduce_pm(ph))) {
            return 0;
        }
    }
    {
        double lo = fmin(pa, pb), hi = fmax(pa, pb);
        long k0 = (long)ceil((lo + 180.0) / 360.0), k1 = (long)floor((hi + 180.0) / 360.0);
        for (long k = k0; k <= k1; k++) {
            double target = -180.0 + 360.0 * (double)k, wc, lm;
            if ((pa < target) == (pb < target)) {
                continue;
            }
            refine_phase(S, wa, wb, pa, pb, target, &wc, &lm);
            if (!crossings_add(&S->pc, wc, -20.0 * lm / log(10.0))) {
                return 0;
            }
        }
    }
    return 1;
}

static void pick_minimum(lb_lti_margins *mg)
{
    for (int i = 0; i < mg->n_phase_cross; i++) {
        if (i == 0 || fabs(mg->phase_cross_gm_db[i]) < fabs(mg->gain_margin_db)) {
            mg->gain_margin_db = mg->phase_cross_gm_db[i];
            mg->gain_margin = pow(10.0, mg->gain_margin_db / 20.0);
            mg->w_phase_cross = mg->phase_cross_w[i];
        }
    }
    for (int i = 0; i < mg->n_gain_cross; i++) {
        if (i == 0 || fabs(mg->gain_cross_pm_deg[i]) < fabs(mg->phase_margin_deg)) {
            mg->phase_margin_deg = mg->gain_cross_pm_deg[i];
            mg->w_gain_cross = mg->gain_cross_w[i];
        }
    }
}

/* The phase crossovers at the two ends of the axis, which no grid reaches: w = 0 when L(0) is
 * finite and negative (a real model has a real L(0)), and w = INFINITY when d = L(inf) < 0.
 * An L(0) that cannot be evaluated (a pole at s = 0, even an uncontrollable one) has none. */
static int end_crossing(msearch *S, int at_dc)
{
    double complex g;
    double v;
    if (at_dc) {
        if (!evaluate(&S->ev, 0.0, &g) || !isfinite(creal(g))) {
            return 1;
        }
        v = creal(g);
    } else {
        v = S->ev.md->D[(size_t)S->ev.out * S->ev.md->m + S->ev.in];
    }
    if (!(v < 0.0)) {
        return 1;
    }
    return crossings_add(&S->pc, at_dc ? 0.0 : INFINITY, 20.0 * log10(-1.0 / v));
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Points per lightly damped pole or zero, and the half-angle they span (degrees). */
#define LOCAL_POINTS 61
#define LOCAL_SPAN 88.5

/* The search grid: 100 points per decade over [w_min, w_max], plus, around every complex pole
 * and zero sigma + j wd inside the range, points wd + |sigma| tan(theta) for theta uniform in
 * (-88.5, 88.5) degrees, along which that root's own phase contribution moves by 3 degrees a
 * step. A bending mode with zeta = 0.005 is 1% wide; without these points a resonance that pokes
 * through 0 dB between two log points would hide both of its gain crossovers. Sorted, without
 * duplicates; *w is allocated. */
static int search_grid(const lb_lti *md, int in, int out, double w_min, double w_max, double **w,
                       int *nw)
{
    lb_context *ctx = md->ctx;
    int n = md->n, n_grid = (int)ceil(100.0 * log10(w_max / w_min)), nz = 0, count = 0;
    double *roots = lb__mem_realloc(ctx, NULL, ((size_t)n + 1) * 4 * sizeof *roots), *g;
    lb_diag quiet, quiet2;
    size_t cap;

    n_grid = n_grid < 200 ? 200 : n_grid;
    if (roots == NULL) {
        return 0;
    }
    lb_diag_clear(&quiet);
    lb_diag_clear(&quiet2);
    if (lb__lti_eig(md->ctx, n, md->A, roots, roots + n + 1, &quiet) != LB_OK) {
        n = 0;
    }
    if (lb_lti_zeros(md, in, out, roots + 2 * (md->n + 1), roots + 3 * (md->n + 1), &nz, &quiet2) !=
        LB_OK) {
        nz = 0;
    }
    /* Without the poles and zeros a resonance could be stepped over: out of memory is an error. */
    if (quiet.status == LB_ERR_NOMEM || quiet2.status == LB_ERR_NOMEM) {
        lb__mem_free(ctx, roots);
        return 0;
    }
    cap = (size_t)n_grid + 1 + ((size_t)n + (size_t)nz) * LOCAL_POINTS;
    g = lb__mem_realloc(ctx, NULL, cap * sizeof *g);
    if (g == NULL) {
        lb__mem_free(ctx, roots);
        return 0;
    }
    for (int i = 0; i <= n_grid; i++) {
        g[count++] = w_min * pow(w_max / w_min, (double)i / n_grid);
    }
    for (int r = 0; r < n + nz; r++) {
        /* poles at roots[0..], roots[N + 1..]; zeros at roots[2 (N + 1)..], roots[3 (N + 1)..] */
        size_t at = r < n ? (size_t)r : 2 * ((size_t)md->n + 1) + (size_t)(r - n);
        double re = roots[at], im = roots[at + (size_t)md->n + 1];
        double width = fmax(fabs(re), 1e-9 * im);
        if (!(im > 0.0) || im < w_min || im > w_max) {
            continue;
        }
        for (int k = 0; k < LOCAL_POINTS; k++) {
            double th = (-LOCAL_SPAN + 2.0 * LOCAL_SPAN * k / (LOCAL_POINTS - 1)) / RAD2DEG;
            double x = im + width * tan(th);
            if (x > w_min && x < w_max) {
                g[count++] = x;
            }
        }
    }
    lb__mem_free(ctx, roots);
    qsort(g, (size_t)count, sizeof *g, cmp_double);
    {
        int m = 0;
        for (int i = 0; i < count; i++) {
            if (m == 0 || g[i] > g[m - 1] * (1.0 + 1e-14)) {
                g[m++] = g[i];
            }
        }
        count = m;
    }
    *w = g;
    *nw = count;
    return 1;
}

/* Every crossing: the DC phase crossover, the grid search over [w_min, w_max], the
 * high-frequency one. S->pc and S->gc receive them by increasing w. */
static lb_status scan_crossings(const lb_lti *model, int in, int out, double w_min, double w_max,
                                msearch *S, lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    double fa = 0.0, pa = 0.0, wa = 0.0, ref = 0.0, *grid = NULL;
    int have_a = 0, n_grid = 0;
    lb_status st;

    memset(S, 0, sizeof *S);
    st = lb__lti_check_pair(model, in, out, diag);
    if (st != LB_OK) {
        return st;
    }
    S->pc.ctx = S->gc.ctx = ctx;
    if ((!(w_min > 0.0) || !(w_max > 0.0)) && !auto_range(model, in, out, &w_min, &w_max)) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    if (!(w_max > w_min) || !isfinite(w_max)) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "frequency range [%g, %g] is empty", w_min, w_max);
    }
    st = evaluator_init(&S->ev, model, in, out, diag);
    if (st != LB_OK) {
        return st;
    }
    if (!end_crossing(S, 1)) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    if (st == LB_OK && !search_grid(model, in, out, w_min, w_max, &grid, &n_grid)) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    if (st == LB_OK && !angle_reference(model, in, out, w_min, &ref)) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < n_grid && st == LB_OK; i++) {
        double w = grid[i], f, p;
        if (!sample(S, w, ref, &f, &p)) {
            have_a = 0; /* a pole on the axis: restart the scan past it */
            continue;
        }
        if (have_a && !scan_interval(S, wa, w, fa, f, pa, p)) {
            st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        }
        wa = w, fa = f, pa = p, ref = p, have_a = 1;
    }
    if (st == LB_OK && !end_crossing(S, 0)) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    lb__mem_free(ctx, grid);
    evaluator_free(&S->ev);
    if (st != LB_OK) {
        lb__mem_free(ctx, S->pc.w);
        lb__mem_free(ctx, S->pc.v);
        lb__mem_free(ctx, S->gc.w);
        lb__mem_free(ctx, S->gc.v);
        memset(S, 0, sizeof *S);
    }
    return st;
}

lb_status lb_lti_margins_compute(const lb_lti *model, int in, int out, double w_min, double w_max,
                                 lb_lti_margins *mg, lb_diag *diag)
{
    msearch S;
    lb_status st;

    memset(mg, 0, sizeof *mg);
    mg->ctx = model != NULL ? model->ctx : NULL;
    mg->gain_margin = mg->gain_margin_db = mg->phase_margin_deg = INFINITY;
    mg->w_phase_cross = mg->w_gain_cross = NAN;
    st = scan_crossings(model, in, out, w_min, w_max, &S, diag);
    if (st != LB_OK) {
        return st;
    }
    mg->n_phase_cross = S.pc.n;
    mg->phase_cross_w = S.pc.w;
    mg->phase_cross_gm_db = S.pc.v;
    mg->n_gain_cross = S.gc.n;
    mg->gain_cross_w = S.gc.w;
    mg->gain_cross_pm_deg = S.gc.v;
    pick_minimum(mg);
    return LB_OK;
}

void lb_lti_margins_free(lb_lti_margins *mg)
{
    lb_context *ctx = mg != NULL ? mg->ctx : NULL;
    if (mg == NULL) {
        return;
    }
    lb__mem_free(ctx, mg->phase_cross_w);
    lb__mem_free(ctx, mg->phase_cross_gm_db);
    lb__mem_free(ctx, mg->gain_cross_w);
    lb__mem_free(ctx, mg->gain_cross_pm_deg);
    mg->phase_cross_w = mg->phase_cross_gm_db = mg->gain_cross_w = mg->gain_cross_pm_deg = NULL;
    mg->n_phase_cross = mg->n_gain_cross = 0;
}

/* ---- complete margins -------------------------------------------------------------------- */

#define PI_ 3.14159265358979323846

/* The smallest delay tau > 0 with w tau = pm (mod 2 pi): the lag that puts L(jw) on -1. */
static double delay_margin(double w, double pm_deg)
{
    double pm = (pm_deg < 0.0 ? pm_deg + 360.0 : pm_deg) * PI_ / 180.0;
    if (w == 0.0) {
        return INFINITY; /* no delay moves the phase at DC */
    }
    return pm / w;
}

/* Closed-loop poles of u = -y: A - b (1 + d)^-1 c. */
static lb_status closed_loop_poles(const lb_lti *md, int in, int out, lb_lti_allmargins *mg,
                                   lb_diag *diag)
{
    lb_context *ctx = md->ctx;
    int n = md->n;
    double d = md->D[(size_t)out * md->m + in], den = 1.0 + d;
    double *Acl;
    lb_status st;

    mg->max_re = -INFINITY;
    if (!(fabs(den) > 1e-12 * fmax(1.0, fabs(d)))) {
        return lb__lti_fail(diag, LB_ERR_MODEL,
                            "the loop's feedthrough d = %g makes 1 + d = 0: the closed loop is "
                            "not well posed",
                            d);
    }
    if (n == 0) {
        mg->stable = 1;
        return LB_OK;
    }
    Acl = lb__mem_realloc(ctx, NULL, (size_t)n * (size_t)n * sizeof *Acl);
    mg->pole_re = lb__mem_realloc(ctx, NULL, 2 * (size_t)n * sizeof *mg->pole_re);
    if (Acl == NULL || mg->pole_re == NULL) {
        lb__mem_free(ctx, Acl);
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    mg->pole_im = mg->pole_re + n;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            Acl[(size_t)i * n + j] = md->A[(size_t)i * n + j] - md->B[(size_t)i * md->m + in] *
                                                                    md->C[(size_t)out * n + j] /
                                                                    den;
        }
    }
    st = lb__lti_eig(md->ctx, n, Acl, mg->pole_re, mg->pole_im, diag);
    lb__mem_free(ctx, Acl);
    if (st != LB_OK) {
        return st;
    }
    lb__lti_sort_roots(n, mg->pole_re, mg->pole_im, NULL);
    mg->n_poles = n;
    for (int k = 0; k < n; k++) {
        mg->max_re = fmax(mg->max_re, mg->pole_re[k]);
        mg->n_unstable += mg->pole_re[k] >= 0.0;
    }
    mg->stable = mg->n_unstable == 0;
    return LB_OK;
}

/* Merge the phase and gain crossovers by frequency and pick the worst of each kind. */
static int merge_crossings(const msearch *S, lb_lti_allmargins *mg)
{
    lb_context *ctx = mg->ctx;
    int ip = 0, ig = 0;
    mg->cross =
        lb__mem_realloc(ctx, NULL, ((size_t)S->pc.n + (size_t)S->gc.n + 1) * sizeof *mg->cross);
    if (mg->cross == NULL) {
        return 0;
    }
    while (ip < S->pc.n || ig < S->gc.n) {
        lb_lti_crossing *c = &mg->cross[mg->n_cross++];
        if (ig >= S->gc.n || (ip < S->pc.n && S->pc.w[ip] <= S->gc.w[ig])) {
            c->kind = LB_LTI_CROSS_PHASE;
            c->w = S->pc.w[ip];
            c->gm_db = S->pc.v[ip++];
            c->gm = pow(10.0, c->gm_db / 20.0);
            c->pm_deg = c->delay_margin = NAN;
            if (c->gm < 1.0 && (isnan(mg->w_gm_low) || c->gm > mg->gm_low)) {
                mg->gm_low = c->gm, mg->gm_low_db = c->gm_db, mg->w_gm_low = c->w;
            } else if (c->gm >= 1.0 && (isnan(mg->w_gm_up) || c->gm < mg->gm_up)) {
                mg->gm_up = c->gm, mg->gm_up_db = c->gm_db, mg->w_gm_up = c->w;
            }
        } else {
            c->kind = LB_LTI_CROSS_GAIN;
            c->w = S->gc.w[ig];
            c->pm_deg = S->gc.v[ig++];
            c->gm = c->gm_db = NAN;
            c->delay_margin = delay_margin(c->w, c->pm_deg);
            if (isnan(mg->w_pm) || fabs(c->pm_deg) < fabs(mg->pm_deg)) {
                mg->pm_deg = c->pm_deg, mg->w_pm = c->w;
            }
            if (isnan(mg->w_dm) || c->delay_margin < mg->delay_margin) {
                mg->delay_margin = c->delay_margin, mg->w_dm = c->w;
            }
        }
    }
    return 1;
}

lb_status lb_lti_allmargins_compute(const lb_lti *model, int in, int out, double w_min,
                                    double w_max, lb_lti_allmargins *mg, lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    msearch S;
    lb_status st;

    memset(mg, 0, sizeof *mg);
    mg->ctx = ctx;
    mg->gm_low = 0.0;
    mg->gm_low_db = -INFINITY;
    mg->gm_up = mg->gm_up_db = mg->pm_deg = mg->delay_margin = INFINITY;
    mg->w_gm_low = mg->w_gm_up = mg->w_pm = mg->w_dm = NAN;
    mg->max_re = -INFINITY;
    st = scan_crossings(model, in, out, w_min, w_max, &S, diag);
    if (st != LB_OK) {
        return st;
    }
    if (!merge_crossings(&S, mg)) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    lb__mem_free(ctx, S.pc.w);
    lb__mem_free(ctx, S.pc.v);
    lb__mem_free(ctx, S.gc.w);
    lb__mem_free(ctx, S.gc.v);
    if (st == LB_OK) {
        st = closed_loop_poles(model, in, out, mg, diag);
    }
    if (st != LB_OK) {
        lb_lti_allmargins_free(mg);
    }
    return st;
}

void lb_lti_allmargins_free(lb_lti_allmargins *mg)
{
    lb_context *ctx = mg != NULL ? mg->ctx : NULL;
    if (mg == NULL) {
        return;
    }
    lb__mem_free(ctx, mg->cross);
    lb__mem_free(ctx, mg->pole_re);
    mg->cross = NULL;
    mg->pole_re = mg->pole_im = NULL;
    mg->n_cross = mg->n_poles = 0;
}
