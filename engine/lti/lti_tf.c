/*
 * Transfer functions of single input/output pairs.
 *
 * The denominator is det(sI - A), multiplied out from the eigenvalues of A. The numerator uses
 * the matrix determinant lemma: for a column b, a row c and a scale a,
 *     det(sI - A + a b c) = det(sI - A) (1 + a c (sI - A)^-1 b),
 * so num(s) = (det(sI - (A - a b c)) - det(sI - A)) / a + d det(sI - A). Both determinants come
 * from eigenvalues (backward stable), which avoids the Leverrier/Faddeev recursion whose error
 * grows with n. The scale a makes a b c as large as A, so the difference is neither swamped by
 * rounding (a too small) nor dominated by the perturbation (a too large).
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/lti/lti_internal.h"

/* Coefficients of prod (s + |r_k|): a bound on the size of every partial product that went into
 * a coefficient, hence on its rounding error. */
static void abs_poly(int n, const double *re, const double *im, double *coef)
{
    memset(coef, 0, ((size_t)n + 1) * sizeof *coef);
    coef[0] = 1.0;
    for (int k = 0; k < n; k++) {
        double r = hypot(re[k], im[k]);
        for (int j = k + 1; j >= 1; j--) {
            coef[j] += r * coef[j - 1];
        }
    }
}

/* Characteristic polynomial of a (n x n) into poly[n + 1] and its error bound into bound. */
static lb_status charpoly(lb_context *ctx, int n, const double *a, double *poly, double *bound,
                          double *re, double *im, lb_diag *diag)
{
    lb_status st = lb__lti_eig(ctx, n, a, re, im, diag);
    if (st != LB_OK) {
        return st;
    }
    st = lb__lti_poly_from_roots(ctx, n, re, im, poly, diag);
    if (st != LB_OK) {
        return st;
    }
    abs_poly(n, re, im, bound);
    return LB_OK;
}

static double norm2(const double *v, int count, int stride)
{
    double s = 0.0;
    for (int i = 0; i < count; i++) {
        s += v[(size_t)i * stride] * v[(size_t)i * stride];
    }
    return sqrt(s);
}

lb_status lb_lti_tf(const lb_lti *model, int in, int out, double *num, double *den, lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    const double noise = 100.0 * DBL_EPSILON;
    double *work = NULL, *a2, *den2, *bd, *bd2, *re, *im;
    double d, nb, nc, na, alpha;
    int n;
    lb_status st = lb__lti_check_pair(model, in, out, diag);

    if (st != LB_OK) {
        return st;
    }
    n = model->n;
    d = model->D[(size_t)out * model->m + in];
    work = lb__mem_realloc(
        ctx, NULL, ((size_t)n * n + 3 * ((size_t)n + 1) + 2 * (size_t)n + 1) * sizeof *work);
    if (work == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    a2 = work;
    den2 = a2 + (size_t)n * n;
    bd = den2 + n + 1;
    bd2 = bd + n + 1;
    re = bd2 + n + 1;
    im = re + n;
    st = charpoly(model->ctx, n, model->A, den, bd, re, im, diag);
    if (st != LB_OK) {
        goto done;
    }
    for (int k = 0; k <= n; k++) {
        if (fabs(den[k]) <= noise * bd[k]) {
            den[k] = 0.0;
        }
        num[k] = d * den[k];
    }
    nb = n > 0 ? norm2(model->B + in, n, model->m) : 0.0;
    nc = n > 0 ? norm2(model->C + (size_t)out * n, n, 1) : 0.0;
    if (nb == 0.0 || nc == 0.0) {
        goto done; /* the dynamics do not reach this pair: G = d */
    }
    na = norm2(model->A, n * n, 1);
    alpha = (na > 0.0 ? na : 1.0) / (nb * nc);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            a2[(size_t)i * n + j] =
                model->A[(size_t)i * n + j] -
                alpha * model->B[(size_t)i * model->m + in] * model->C[(size_t)out * n + j];
        }
    }
    st = charpoly(model->ctx, n, a2, den2, bd2, re, im, diag);
    if (st != LB_OK) {
        goto done;
    }
    /* The leading coefficients are both exactly 1, so num[0] stays d. */
    for (int k = 1; k <= n; k++) {
        double diff = den2[k] - den[k];
        if (fabs(diff) <= noise * (bd[k] + bd2[k])) {
            diff = 0.0;
        }
        num[k] += diff / alpha;
    }
done:
    lb__mem_free(ctx, work);
    return st;
}
