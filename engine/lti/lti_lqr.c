/*
 * LQR and Kalman gains from the continuous algebraic Riccati equation, solved by the Schur
 * method: A. J. Laub, "A Schur method for solving algebraic Riccati equations", IEEE TAC 24(6),
 * 1979. The Kalman gain is the LQR gain of the dual system (A', C').
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "engine/lti/lti_internal.h"

static lapack_logical stable_first(const double *re, const double *im)
{
    (void)im;
    return *re < 0.0;
}

/* Solve A'X + XA - X G X + Q = 0 with G = B R^-1 B' (n x n, given), all row-major. */
static lb_status care(lb_context *ctx, int n, const double *A, const double *G, const double *Q,
                      double *X, lb_diag *diag)
{
    size_t N = 2 * (size_t)n;
    double *H = lb__mem_realloc(ctx, NULL, (2 * N * N + 2 * N + 2 * (size_t)n * n) * sizeof *H);
    double *U, *wr, *wi, *U11t, *U21t;
    lapack_int sdim = 0, info, *ipiv = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof *ipiv);
    lb_status st = LB_OK;

    if (H == NULL || ipiv == NULL) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        goto done;
    }
    U = H + N * N, wr = U + N * N, wi = wr + N, U11t = wi + N, U21t = U11t + (size_t)n * n;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            H[i * N + j] = A[(size_t)i * n + j];
            H[i * N + n + j] = -G[(size_t)i * n + j];
            H[(n + i) * N + j] = -Q[(size_t)i * n + j];
            H[(n + i) * N + n + j] = -A[(size_t)j * n + i];
        }
    }
    info = LAPACKE_dgees(LAPACK_ROW_MAJOR, 'V', 'S', stable_first, (lapack_int)N, H, (lapack_int)N,
                         &sdim, wr, wi, U, (lapack_int)N);
    if (info != 0 || sdim != n) {
        st = lb__lti_fail(diag, LB_ERR_MODEL,
                          "no stabilizing Riccati solution (%d of %d Hamiltonian eigenvalues "
                          "stable; is the pair stabilizable and detectable?)",
                          (int)sdim, n);
        goto done;
    }
    /* X = U21 U11^-1, i.e. U11' X' = U21'; X is symmetric. */
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            U11t[(size_t)j * n + i] = U[i * N + j];
            U21t[(size_t)j * n + i] = U[(n + i) * N + j];
        }
    }
    info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, n, U11t, n, ipiv, U21t, n);
    if (info != 0) {
        st = lb__lti_fail(diag, LB_ERR_MODEL, "no stabilizing Riccati solution (U11 singular)");
        goto done;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            X[(size_t)i * n + j] = 0.5 * (U21t[(size_t)i * n + j] + U21t[(size_t)j * n + i]);
        }
    }
done:
    lb__mem_free(ctx, H);
    lb__mem_free(ctx, ipiv);
    return st;
}

/* The shared body: gain K (k x n) = Rinv B' X for A (n x n), B (n x k), R (k x k). */
static lb_status regulator(lb_context *ctx, int n, int k, const double *A, const double *B,
                           const double *Q, const double *R, double *K, double *X, lb_diag *diag)
{
    size_t nn = (size_t)n * n, nk = (size_t)n * k;
    double *buf = lb__mem_realloc(ctx, NULL, (2 * nn + 2 * nk + (size_t)k * k) * sizeof *buf);
    double *G, *Xw, *RiBt, *Rc;
    lapack_int *ipiv = lb__mem_realloc(ctx, NULL, ((size_t)k + 1) * sizeof *ipiv), info;
    lb_status st = LB_OK;

    if (buf == NULL || ipiv == NULL) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        goto done;
    }
    G = buf, Xw = G + nn, RiBt = Xw + nn, Rc = RiBt + nk;
    /* RiBt = R^-1 B' (k x n). */
    memcpy(Rc, R, (size_t)k * k * sizeof *Rc);
    for (int i = 0; i < k; i++) {
        for (int j = 0; j < n; j++) {
            RiBt[(size_t)i * n + j] = B[(size_t)j * k + i];
        }
    }
    info = k > 0 ? LAPACKE_dgesv(LAPACK_ROW_MAJOR, k, n, Rc, k, ipiv, RiBt, n) : 0;
    if (info != 0) {
        st = lb__lti_fail(diag, LB_ERR_MODEL, "the input weight is singular");
        goto done;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int l = 0; l < k; l++) {
                s += B[(size_t)i * k + l] * RiBt[(size_t)l * n + j];
            }
            G[(size_t)i * n + j] = s;
        }
    }
    st = care(ctx, n, A, G, Q, Xw, diag);
    if (st != LB_OK) {
        goto done;
    }
    for (int i = 0; i < k; i++) {
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int l = 0; l < n; l++) {
                s += RiBt[(size_t)i * n + l] * Xw[(size_t)l * n + j];
            }
            K[(size_t)i * n + j] = s;
        }
    }
    if (X != NULL) {
        memcpy(X, Xw, nn * sizeof *X);
    }
done:
    lb__mem_free(ctx, buf);
    lb__mem_free(ctx, ipiv);
    return st;
}

lb_status lb_lti_lqr(const lb_lti *model, const double *Q, const double *R, double *K, double *X,
                     lb_diag *diag)
{
    if (model == NULL || model->n == 0 || model->m == 0) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "LQR needs states and inputs");
    }
    return regulator(model->ctx, model->n, model->m, model->A, model->B, Q, R, K, X, diag);
}

lb_status lb_lti_kalman(const lb_lti *model, const double *W, const double *V, double *L, double *P,
                        lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    int n, p;
    double *At, *Ct, *Lt;
    lb_status st;

    if (model == NULL || model->n == 0 || model->p == 0) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "a Kalman filter needs states and outputs");
    }
    n = model->n, p = model->p;
    /* calloc: GCC cannot see that the loops below fill every entry it reads. */
    At = lb__mem_calloc(ctx, 2 * (size_t)n * n + 2 * (size_t)n * p, sizeof *At);
    if (At == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    Ct = At + (size_t)n * n, Lt = Ct + (size_t)n * p;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            At[(size_t)i * n + j] = model->A[(size_t)j * n + i];
        }
        for (int j = 0; j < p; j++) {
            Ct[(size_t)i * p + j] = model->C[(size_t)j * n + i];
        }
    }
    /* Dual problem: gain L' (p x n) of (A', C') with weights W, V. */
    st = regulator(ctx, n, p, At, Ct, W, V, Lt, P, diag);
    if (st == LB_OK) {
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < p; j++) {
                L[(size_t)i * p + j] = Lt[(size_t)j * n + i];
            }
        }
    }
    lb__mem_free(ctx, At);
    return st;
}
