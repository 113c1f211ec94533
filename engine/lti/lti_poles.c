/*
 * Poles (eigenvalues of A) and transmission zeros (finite eigenvalues of the Rosenbrock pencil),
 * with the small root utilities the other analysis files share.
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

lb_status lb__lti_eig(lb_context *ctx, int n, const double *a, double *re, double *im,
                      lb_diag *diag)
{
    double *work;
    lapack_int info;

    if (n == 0) {
        return LB_OK;
    }
    work = lb__mem_realloc(ctx, NULL, (size_t)n * (size_t)n * sizeof *work);
    if (work == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    memcpy(work, a, (size_t)n * (size_t)n * sizeof *work);
    /* dgeev balances (permutes and scales) the matrix itself before the QR iteration. */
    info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, work, n, re, im, NULL, 1, NULL, 1);
    lb__mem_free(ctx, work);
    if (info != 0) {
        return lb__lti_fail(diag, LB_ERR_SOLVER, "eigenvalue computation failed (dgeev info %d)",
                            (int)info);
    }
    return LB_OK;
}

lb_status lb__lti_poly_from_roots(lb_context *ctx, int n, const double *re, const double *im,
                                  double *coef, lb_diag *diag)
{
    /* Multiply out in complex arithmetic: the roots come in conjugate pairs, so the imaginary
     * parts of the coefficients are rounding noise and are dropped at the end. */
    double complex *c = lb__mem_realloc(ctx, NULL, ((size_t)n + 1) * sizeof *c);
    if (c == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    c[0] = 1.0;
    for (int k = 1; k <= n; k++) {
        c[k] = 0.0;
    }
    for (int k = 0; k < n; k++) {
        double complex r = CMPLX(re[k], im[k]);
        for (int j = k + 1; j >= 1; j--) {
            c[j] -= r * c[j - 1];
        }
    }
    for (int k = 0; k <= n; k++) {
        coef[k] = creal(c[k]);
    }
    lb__mem_free(ctx, c);
    return LB_OK;
}

/* Root order: modulus, then real part, then imaginary part. Conjugates have equal modulus and
 * real part, so a pair is never split. */
static int root_before(double ar, double ai, double br, double bi)
{
    double ma = hypot(ar, ai), mb = hypot(br, bi);
    if (ma != mb) {
        return ma < mb;
    }
    if (ar != br) {
        return ar < br;
    }
    return ai < bi;
}

void lb__lti_sort_roots(int n, double *re, double *im, int *perm)
{
    if (perm != NULL) {
        for (int i = 0; i < n; i++) {
            perm[i] = i;
        }
    }
    /* Insertion sort: n is a model's state count and the sort runs once per analysis. */
    for (int i = 1; i < n; i++) {
        double r = re[i], q = im[i];
        int p = perm != NULL ? perm[i] : 0;
        int j = i - 1;
        while (j >= 0 && root_before(r, q, re[j], im[j])) {
            re[j + 1] = re[j];
            im[j + 1] = im[j];
            if (perm != NULL) {
                perm[j + 1] = perm[j];
            }
            j--;
        }
        re[j + 1] = r;
        im[j + 1] = q;
        if (perm != NULL) {
            perm[j + 1] = p;
        }
    }
}

lb_status lb_lti_poles(const lb_lti *model, double *re, double *im, lb_diag *diag)
{
    lb_status st;
    if (model == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no model");
    }
    st = lb__lti_eig(model->ctx, model->n, model->A, re, im, diag);
    if (st == LB_OK) {
        lb__lti_sort_roots(model->n, re, im, NULL);
    }
    return st;
}

/* Fill the Rosenbrock pencil (M, E) of size N = n + k: M = [A B; C D] restricted to the chosen
 * inputs and outputs, E = diag(I_n, 0). Row-major. */
static void build_pencil(const lb_lti *md, int in, int out, int k, double *M, double *E)
{
    int n = md->n, N = md->n + k;
    memset(M, 0, (size_t)N * (size_t)N * sizeof *M);
    memset(E, 0, (size_t)N * (size_t)N * sizeof *E);
    for (int i = 0; i < n; i++) {
        memcpy(M + (size_t)i * N, md->A + (size_t)i * n, (size_t)n * sizeof *M);
        E[(size_t)i * N + i] = 1.0;
        for (int j = 0; j < k; j++) {
            int col = in >= 0 ? in : j;
            M[(size_t)i * N + n + j] = md->B[(size_t)i * md->m + col];
        }
    }
    for (int r = 0; r < k; r++) {
        int row = out >= 0 ? out : r;
        for (int j = 0; j < n; j++) {
            M[(size_t)(n + r) * N + j] = md->C[(size_t)row * n + j];
        }
        for (int j = 0; j < k; j++) {
            int col = in >= 0 ? in : j;
            M[(size_t)(n + r) * N + n + j] = md->D[(size_t)row * md->m + col];
        }
    }
}

static double frobenius(const double *a, size_t count)
{
    double s = 0.0;
    for (size_t i = 0; i < count; i++) {
        s += a[i] * a[i];
    }
    return sqrt(s);
}

lb_status lb_lti_zeros(const lb_lti *model, int in, int out, double *re, double *im, int *n_zeros,
                       lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    double *M = NULL, *E = NULL, *ar = NULL, *ai = NULL, *be = NULL, limit;
    lapack_int info;
    lb_status st = LB_OK;
    int k, N, nz = 0;

    *n_zeros = 0;
    if (model == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no model");
    }
    if (in < 0 && out < 0) {
        if (model->m != model->p || model->m == 0) {
            return lb__lti_fail(diag, LB_ERR_USAGE,
                                "transmission zeros of the whole system need as many inputs as "
                                "outputs (it has %d and %d); pick one pair",
                                model->m, model->p);
        }
        k = model->m;
    } else {
        st = lb__lti_check_pair(model, in, out, diag);
        if (st != LB_OK) {
            return st;
        }
        k = 1;
    }
    if (model->n == 0) {
        return LB_OK; /* a static gain has no finite zeros */
    }
    N = model->n + k;
    M = lb__mem_realloc(ctx, NULL, (size_t)N * (size_t)N * sizeof *M);
    E = lb__mem_realloc(ctx, NULL, (size_t)N * (size_t)N * sizeof *E);
    ar = lb__mem_realloc(ctx, NULL, (size_t)N * 3 * sizeof *ar);
    if (M == NULL || E == NULL || ar == NULL) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        goto done;
    }
    ai = ar + N;
    be = ai + N;
    build_pencil(model, in, out, k, M, E);
    limit = 1e10 * fmax(1.0, frobenius(M, (size_t)N * (size_t)N));
    info = LAPACKE_dggev(LAPACK_ROW_MAJOR, 'N', 'N', N, M, N, E, N, ar, ai, be, NULL, 1, NULL, 1);
    if (info != 0) {
        st =
            lb__lti_fail(diag, LB_ERR_SOLVER, "zero computation failed (dggev info %d)", (int)info);
        goto done;
    }
    for (int i = 0; i < N; i++) {
        /* An infinite eigenvalue shows as beta at rounding level. */
        if (fabs(be[i]) > 0.0 && hypot(ar[i], ai[i]) <= limit * fabs(be[i])) {
            re[nz] = ar[i] / be[i];
            im[nz] = ai[i] / be[i];
            nz++;
        }
    }
    lb__lti_sort_roots(nz, re, im, NULL);
    *n_zeros = nz;
done:
    lb__mem_free(ctx, M);
    lb__mem_free(ctx, E);
    lb__mem_free(ctx, ar);
    return st;
}
