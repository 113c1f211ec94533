/*
 * Model reduction by balanced truncation (Moore 1981), computed by the square-root method
 * (Tombs and Postlethwaite 1987; Laub, Heath, Paige and Ward 1987): Gramians from the Lyapunov
 * equations by Bartels-Stewart, factors P = Lp Lp' and Q = Lq Lq', the SVD Lq' Lp = U S V', and
 * the projections Tl = S^-1/2 U' Lq', Tr = Lp V S^-1/2 restricted to the kept states. The
 * balanced realization itself is never formed, so the states that are nearly uncontrollable or
 * unobservable (tiny singular values) are never divided by.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "engine/lti/lti_internal.h"

/* Kept Hankel singular values must exceed this fraction of the largest: below it the state is
 * numerically uncontrollable or unobservable and its S^-1/2 scaling would amplify rounding. */
#define HSV_REL_TOL 1e-12

/* c (r x s) = op(a) op(b) with op(a) r x k and op(b) k x s; ta, tb non-zero to transpose. */
static void mul(int r, int s, int k, const double *a, int ta, const double *b, int tb, double *c)
{
    for (int i = 0; i < r; i++) {
        for (int j = 0; j < s; j++) {
            double sum = 0.0;
            for (int l = 0; l < k; l++) {
                double ail = ta ? a[(size_t)l * r + i] : a[(size_t)i * k + l];
                double blj = tb ? b[(size_t)j * k + l] : b[(size_t)l * s + j];
                sum += ail * blj;
            }
            c[(size_t)i * s + j] = sum;
        }
    }
}

static void symmetrize(int n, double *x)
{
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < i; j++) {
            double v = 0.5 * (x[(size_t)i * n + j] + x[(size_t)j * n + i]);
            x[(size_t)i * n + j] = x[(size_t)j * n + i] = v;
        }
    }
}

static lapack_logical no_select(const double *re, const double *im)
{
    (void)re;
    (void)im;
    return 0;
}

/* Solve A X + X A' = -W (dual = 0) or A' X + X A = -W (dual = 1) for X, given the real Schur
 * form A = U T U'. In Schur coordinates Xt = U' X U the equation is quasi-triangular and dtrsyl
 * solves it directly (Bartels and Stewart 1972). */
static lb_status lyap(lb_context *ctx, int n, const double *T, const double *U, const double *W,
                      int dual, double *X, lb_diag *diag)
{
    size_t nn = (size_t)n * n;
    double *tmp = lb__mem_realloc(ctx, NULL, 2 * nn * sizeof *tmp), *Xt, scale = 1.0;
    lapack_int info;

    if (tmp == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    Xt = tmp + nn;
    mul(n, n, n, U, 1, W, 0, tmp);  /* U' W */
    mul(n, n, n, tmp, 0, U, 0, Xt); /* U' W U */
    for (size_t i = 0; i < nn; i++) {
        Xt[i] = -Xt[i];
    }
    info = LAPACKE_dtrsyl(LAPACK_ROW_MAJOR, dual ? 'T' : 'N', dual ? 'N' : 'T', 1, n, n, T, n, T, n,
                          Xt, n, &scale);
    if (info < 0 || scale == 0.0) {
        lb__mem_free(ctx, tmp);
        return lb__lti_fail(diag, LB_ERR_SOLVER, "Lyapunov solve failed (dtrsyl info %d)",
                            (int)info);
    }
    /* info = 1 (eigenvalues of T and -T' close) cannot happen for a stable A, and dtrsyl still
     * returns its perturbed solution then; the scale guards against overflow. */
    mul(n, n, n, U, 0, Xt, 0, tmp);
    mul(n, n, n, tmp, 0, U, 1, X);
    for (size_t i = 0; i < nn; i++) {
        X[i] /= scale;
    }
    symmetrize(n, X);
    lb__mem_free(ctx, tmp);
    return LB_OK;
}

/* A factor L with X = L L'. Cholesky when X is positive definite; otherwise (a semidefinite
 * Gramian: an uncontrollable or unobservable mode) from the symmetric eigendecomposition
 * X = V diag(w) V', L = V diag(sqrt(max(w, 0))), which exists for every semidefinite X. */
static lb_status factor(lb_context *ctx, int n, const double *X, double *L, lb_diag *diag)
{
    size_t nn = (size_t)n * n;
    double *w;
    lapack_int info;

    memcpy(L, X, nn * sizeof *L);
    info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', n, L, n);
    if (info == 0) {
        for (int i = 0; i < n; i++) {
            for (int j = i + 1; j < n; j++) {
                L[(size_t)i * n + j] = 0.0;
            }
        }
        return LB_OK;
    }
    w = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof *w);
    if (w == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    memcpy(L, X, nn * sizeof *L);
    info = LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'L', n, L, n, w);
    if (info != 0) {
        lb__mem_free(ctx, w);
        return lb__lti_fail(diag, LB_ERR_SOLVER, "Gramian eigendecomposition failed (dsyev %d)",
                            (int)info);
    }
    for (int j = 0; j < n; j++) {
        double r = w[j] > 0.0 ? sqrt(w[j]) : 0.0;
        for (int i = 0; i < n; i++) {
            L[(size_t)i * n + j] *= r;
        }
    }
    lb__mem_free(ctx, w);
    return LB_OK;
}

/* Refuse a model with a pole on or right of the imaginary axis: its Gramians do not exist. */
static lb_status check_stable(const lb_lti *model, lb_diag *diag)
{
    lb_context *ctx = model->ctx;
    int n = model->n;
    double *re = lb__mem_realloc(ctx, NULL, 2 * (size_t)n * sizeof *re);
    lb_status st;

    if (re == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    st = lb__lti_eig(model->ctx, n, model->A, re, re + n, diag);
    for (int i = 0; i < n && st == LB_OK; i++) {
        if (!(re[i] < 0.0)) {
            st = lb__lti_fail(diag, LB_ERR_MODEL,
                              "balanced truncation needs a stable model, but A has the unstable "
                              "pole %.6g%+.6gj (real part >= 0)",
                              re[i], re[n + i] == 0.0 ? 0.0 : re[n + i]); /* no "-0j" */
        }
    }
    lb__mem_free(ctx, re);
    return st;
}

/* The reduced model's frame: sizes, D, operating point, names and methods. */
static lb_status reduced_frame(const lb_lti *model, int k, lb_lti **out, lb_diag *diag)
{
    lb_lti *r = lb_lti_model_create(model->ctx, k, model->m, model->p);
    lb_status st = r == NULL ? LB_ERR_NOMEM : LB_OK;
    char name[32];

    if (st == LB_OK) {
        r->t = model->t;
        memcpy(r->D, model->D, (size_t)model->p * model->m * sizeof *r->D);
        memcpy(r->u0, model->u0, (size_t)model->m * sizeof *r->u0);
        memcpy(r->y0, model->y0, (size_t)model->p * sizeof *r->y0);
    }
    for (int i = 0; i < k && st == LB_OK; i++) {
        snprintf(name, sizeof name, "red%d", i + 1);
        st = lb_lti_model_set_name(r, LB_LTI_STATE, i, name);
    }
    for (int i = 0; i < model->m && st == LB_OK; i++) {
        st = lb_lti_model_set_name(r, LB_LTI_INPUT, i, model->inputs[i]);
    }
    for (int i = 0; i < model->p && st == LB_OK; i++) {
        st = lb_lti_model_set_name(r, LB_LTI_OUTPUT, i, model->outputs[i]);
    }
    for (int i = 0; i < model->n_methods && st == LB_OK; i++) {
        st = lb_lti_model_add_method(r, model->method_blocks[i], model->method_names[i]);
    }
    if (st == LB_OK) {
        st = lb_lti_model_add_method(r, "reduced", "balanced truncation");
    }
    if (st != LB_OK) {
        lb_lti_model_destroy(r);
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    *out = r;
    return LB_OK;
}

/* Gramian factors Lp, Lq of the stable model (n x n each). */
static lb_status gramian_factors(const lb_lti *md, double *Lp, double *Lq, lb_diag *diag)
{
    lb_context *ctx = md->ctx;
    int n = md->n;
    size_t nn = (size_t)n * n;
    double *buf = lb__mem_realloc(ctx, NULL, (3 * nn + 2 * (size_t)n) * sizeof *buf);
    double *T, *U, *W, *wr;
    lapack_int sdim = 0, info;
    lb_status st;

    if (buf == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    T = buf, U = T + nn, W = U + nn, wr = W + nn;
    memcpy(T, md->A, nn * sizeof *T);
    info = LAPACKE_dgees(LAPACK_ROW_MAJOR, 'V', 'N', no_select, n, T, n, &sdim, wr, wr + n, U, n);
    if (info != 0) {
        lb__mem_free(ctx, buf);
        return lb__lti_fail(diag, LB_ERR_SOLVER, "Schur form of A failed (dgees info %d)",
                            (int)info);
    }
    /* P from A P + P A' + B B' = 0, then Q from A' Q + Q A + C' C = 0 (Lq holds P, Q on the way). */
    mul(n, n, md->m, md->B, 0, md->B, 1, W);
    st = lyap(ctx, n, T, U, W, 0, Lq, diag);
    if (st == LB_OK) {
        st = factor(ctx, n, Lq, Lp, diag);
    }
    if (st == LB_OK) {
        mul(n, n, md->p, md->C, 1, md->C, 0, W);
        st = lyap(ctx, n, T, U, W, 1, W, diag);
    }
    if (st == LB_OK) {
        st = factor(ctx, n, W, Lq, diag);
    }
    lb__mem_free(ctx, buf);
    return st;
}

/* Project onto the k kept balanced states: Ar = Tl A Tr, Br = Tl B, Cr = C Tr. */
static lb_status project(const lb_lti *md, const double *Lp, const double *Lq, const double *Us,
                         const double *VT, const double *s, lb_lti *r, lb_diag *diag)
{
    lb_context *ctx = md->ctx;
    int n = md->n, k = r->n;
    double *Tl = lb__mem_realloc(ctx, NULL, (3 * (size_t)k * n + 1) * sizeof *Tl), *Tr, *tmp;

    if (Tl == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    Tr = Tl + (size_t)k * n, tmp = Tr + (size_t)k * n;
    for (int i = 0; i < k; i++) {
        double f = 1.0 / sqrt(s[i]);
        for (int j = 0; j < n; j++) {
            double a = 0.0, b = 0.0;
            for (int l = 0; l < n; l++) {
                a += Us[(size_t)l * n + i] * Lq[(size_t)j * n + l]; /* (U' Lq')_ij */
                b += Lp[(size_t)j * n + l] * VT[(size_t)i * n + l]; /* (Lp V)_ji */
            }
            Tl[(size_t)i * n + j] = f * a;
            Tr[(size_t)j * k + i] = f * b;
        }
    }
    mul(k, n, n, Tl, 0, md->A, 0, tmp);
    mul(k, k, n, tmp, 0, Tr, 0, r->A);
    mul(k, md->m, n, Tl, 0, md->B, 0, r->B);
    mul(md->p, k, n, md->C, 0, Tr, 0, r->C);
    lb__mem_free(ctx, Tl);
    return LB_OK;
}

/* Hankel singular values s (descending) and the SVD Lq' Lp = Us diag(s) VT. */
static lb_status hankel_svd(lb_context *ctx, int n, const double *Lp, const double *Lq, double *Us,
                            double *s, double *VT, lb_diag *diag)
{
    double *M = lb__mem_realloc(ctx, NULL, (size_t)n * (n + 1) * sizeof *M);
    lapack_int info;

    if (M == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    mul(n, n, n, Lq, 1, Lp, 0, M);
    info =
        LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', n, n, M, n, s, Us, n, VT, n, M + (size_t)n * n);
    lb__mem_free(ctx, M);
    if (info != 0) {
        return lb__lti_fail(diag, LB_ERR_SOLVER, "SVD of the Gramian factors failed (dgesvd %d)",
                            (int)info);
    }
    return LB_OK;
}

lb_status lb_lti_reduce(const lb_lti *model, int order, lb_lti **out, double *hsv, lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    int n;
    size_t nn;
    double *buf = NULL, *Lp, *Lq, *Us, *VT, *s;
    lb_lti *r = NULL;
    lb_status st;

    if (out == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no output model");
    }
    *out = NULL;
    if (model == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no model");
    }
    n = model->n, nn = (size_t)n * n;
    if (order < 0 || order > n) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "reduced order %d out of range 0..%d", order, n);
    }
    st = check_stable(model, diag);
    if (st != LB_OK) {
        return st;
    }
    buf = lb__mem_realloc(ctx, NULL, (4 * nn + (size_t)n + 1) * sizeof *buf);
    if (buf == NULL) {
        return lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
    }
    Lp = buf, Lq = Lp + nn, Us = Lq + nn, VT = Us + nn, s = VT + nn;
    st = n > 0 ? gramian_factors(model, Lp, Lq, diag) : LB_OK;
    if (st == LB_OK && n > 0) {
        st = hankel_svd(ctx, n, Lp, Lq, Us, s, VT, diag);
    }
    if (st != LB_OK) {
        goto fail;
    }
    if (order > 0 && !(s[order - 1] > HSV_REL_TOL * s[0])) {
        st = lb__lti_fail(diag, LB_ERR_MODEL,
                          "order %d keeps a Hankel singular value of %.3g (largest %.3g): the "
                          "model has fewer than %d controllable and observable states; choose a "
                          "lower order",
                          order, s[order - 1], s[0], order);
        goto fail;
    }
    st = reduced_frame(model, order, &r, diag);
    if (st == LB_OK && order > 0) {
        st = project(model, Lp, Lq, Us, VT, s, r, diag);
    }
    if (st != LB_OK) {
        goto fail;
    }
    if (hsv != NULL && n > 0) {
        memcpy(hsv, s, (size_t)n * sizeof *hsv);
    }
    lb__mem_free(ctx, buf);
    *out = r;
    return LB_OK;
fail:
    lb_lti_model_destroy(r);
    lb__mem_free(ctx, buf);
    return st;
}
