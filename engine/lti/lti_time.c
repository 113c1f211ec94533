/*
 * Step and impulse responses by the exact zero-order-hold map.
 *
 * On a uniform grid of step h, x(t + h) = Phi x(t) + Gamma u for an input held constant over
 * the step, with [Phi Gamma; 0 I] = expm([A b; 0 0] h) (Van Loan's augmented matrix). A unit step
 * is constant, so stepping that map is exact at the grid points; the only errors are the
 * exponential's (rounding level) and the rounding of the repeated products.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "engine/lti/lti_internal.h"

/* c = a b for n x n row-major matrices (c must not alias a or b). */
static void matmul(int n, const double *a, const double *b, double *c)
{
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) {
                s += a[(size_t)i * n + k] * b[(size_t)k * n + j];
            }
            c[(size_t)i * n + j] = s;
        }
    }
}

static double norm_inf(int n, const double *a)
{
    double best = 0.0;
    for (int i = 0; i < n; i++) {
        double s = 0.0;
        for (int j = 0; j < n; j++) {
            s += fabs(a[(size_t)i * n + j]);
        }
        best = fmax(best, s);
    }
    return best;
}

/* Golub & Van Loan, Matrix Computations (3rd ed.), Algorithm 11.3.1 with q = 6: scale so that
 * |A / 2^s| <= 1/2, where the [6/6] Pade approximant is accurate to about 1e-16, then square. */
lb_status lb__lti_expm(lb_context *ctx, int n, const double *a, double *e, lb_diag *diag)
{
    const int q = 6;
    size_t nn = (size_t)n * (size_t)n;
    double *buf, *A, *X, *T, *N, *D, c = 0.5, nrm;
    lapack_int *ipiv, info;
    int s = 0, sign = 1;

    if (n == 0) {
        return LB_OK;
    }
    buf = lb__mem_realloc(ctx, NULL, 5 * nn * sizeof *buf);
    ipiv = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof *ipiv);
    if (buf == NULL || ipiv == NULL) {
        lb__mem_free(ctx, buf);
        lb__mem_free(ctx, ipiv);
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    A = buf, X = A + nn, T = X + nn, N = T + nn, D = N + nn;
    nrm = norm_inf(n, a);
    if (!isfinite(nrm)) {
        lb__mem_free(ctx, buf);
        lb__mem_free(ctx, ipiv);
        return lb__lti_fail(diag, LB_ERR_MODEL, "matrix exponential of a non-finite matrix");
    }
    if (nrm > 0.5) {
        s = (int)ceil(log2(nrm / 0.5));
    }
    for (size_t i = 0; i < nn; i++) {
        A[i] = ldexp(a[i], -s);
        X[i] = A[i];
        N[i] = c * A[i];
        D[i] = -c * A[i];
    }
    for (int i = 0; i < n; i++) {
        N[(size_t)i * n + i] += 1.0;
        D[(size_t)i * n + i] += 1.0;
    }
    for (int k = 2; k <= q; k++) {
        c = c * (double)(q - k + 1) / (double)(k * (2 * q - k + 1));
        matmul(n, A, X, T);
        memcpy(X, T, nn * sizeof *X);
        for (size_t i = 0; i < nn; i++) {
            N[i] += c * X[i];
            D[i] += (sign > 0 ? c : -c) * X[i];
        }
        sign = -sign;
    }
    /* F = D^-1 N, then square s times. */
    info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, n, D, n, ipiv, N, n);
    if (info != 0) {
        lb__mem_free(ctx, buf);
        lb__mem_free(ctx, ipiv);
        return lb__lti_fail(diag, LB_ERR_SOLVER, "matrix exponential: singular Pade denominator");
    }
    for (int k = 0; k < s; k++) {
        matmul(n, N, N, T);
        memcpy(N, T, nn * sizeof *N);
    }
    memcpy(e, N, nn * sizeof *e);
    lb__mem_free(ctx, buf);
    lb__mem_free(ctx, ipiv);
    return LB_OK;
}

/* Shared body of step (impulse == 0) and impulse responses. */
static lb_status response(const lb_lti *md, int in, double t_end, int n_points, double *y,
                          int impulse, lb_diag *diag)
{
    lb_context *ctx = md != NULL ? md->ctx : NULL;
    int n, m, p, N;
    double h, *buf, *M, *E, *x, *xn;
    lb_status st;

    if (md == NULL || in < 0 || in >= md->m) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "input index %d out of range", in);
    }
    if (n_points < 2 || !(t_end > 0.0) || !isfinite(t_end)) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "time responses need t_end > 0 and 2 points");
    }
    n = md->n, m = md->m, p = md->p, N = n + 1;
    h = t_end / (n_points - 1);
    buf = lb__mem_realloc(ctx, NULL, (2 * (size_t)N * N + 2 * (size_t)n + 2) * sizeof *buf);
    if (buf == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    M = buf, E = M + (size_t)N * N, x = E + (size_t)N * N, xn = x + n + 1;
    memset(M, 0, (size_t)N * N * sizeof *M);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            M[(size_t)i * N + j] = md->A[(size_t)i * n + j] * h;
        }
        M[(size_t)i * N + n] = md->B[(size_t)i * m + in] * h;
    }
    st = lb__lti_expm(ctx, N, M, E, diag);
    if (st != LB_OK) {
        lb__mem_free(ctx, buf);
        return st;
    }
    /* Step: x_0 = 0, u = 1. Impulse: x(0+) = b, u = 0. */
    for (int i = 0; i < n; i++) {
        x[i] = impulse ? md->B[(size_t)i * m + in] : 0.0;
    }
    for (int k = 0; k < n_points; k++) {
        for (int r = 0; r < p; r++) {
            double s = impulse ? 0.0 : md->D[(size_t)r * m + in];
            for (int j = 0; j < n; j++) {
                s += md->C[(size_t)r * n + j] * x[j];
            }
            y[(size_t)k * p + r] = s;
        }
        for (int i = 0; i < n; i++) {
            double s = impulse ? 0.0 : E[(size_t)i * N + n];
            for (int j = 0; j < n; j++) {
                s += E[(size_t)i * N + j] * x[j];
            }
            xn[i] = s;
        }
        if (n > 0) {
            memcpy(x, xn, (size_t)n * sizeof *x);
        }
    }
    lb__mem_free(ctx, buf);
    return LB_OK;
}

lb_status lb_lti_step(const lb_lti *model, int in, double t_end, int n_points, double *y,
                      lb_diag *diag)
{
    return response(model, in, t_end, n_points, y, 0, diag);
}

lb_status lb_lti_impulse(const lb_lti *model, int in, double t_end, int n_points, double *y,
                         lb_diag *diag)
{
    return response(model, in, t_end, n_points, y, 1, diag);
}

double lb_lti_default_t_end(const lb_lti *model)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    double *re, *im, t = 0.0;
    lb_diag quiet;

    if (model == NULL || model->n == 0) {
        return 10.0;
    }
    re = lb__mem_realloc(ctx, NULL, 2 * (size_t)model->n * sizeof *re);
    if (re == NULL) {
        return 10.0;
    }
    im = re + model->n;
    lb_diag_clear(&quiet);
    if (lb__lti_eig(model->ctx, model->n, model->A, re, im, &quiet) == LB_OK) {
        for (int k = 0; k < model->n; k++) {
            if (re[k] < 0.0) {
                t = fmax(t, 8.0 / -re[k]);
            }
            if (im[k] > 0.0) {
                t = fmax(t, 4.0 * 2.0 * 3.14159265358979323846 / im[k]);
            }
        }
    }
    lb__mem_free(ctx, re);
    if (!(t > 0.0)) {
        return 10.0;
    }
    return fmin(fmax(t, 1e-6), 1e6);
}
