/*
 * Modes: natural frequency, damping and the states that take part in each eigenvalue.
 *
 * The ranking uses participation factors (Perez-Arriaga, Verghese and Schweppe, 1982):
 * p_k = |w_k| |v_k| with v the right and w the left eigenvector, normalized to sum 1. Unlike the
 * right eigenvector alone they do not change when a state is rescaled (metres vs millimetres),
 * so a rigid, bending or slosh mode is attributed to its own states whatever the units. The right
 * eigenvector's magnitudes are returned too (shape), normalized to a largest entry of 1.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "engine/lti/lti_internal.h"

/* |component k| of eigenvector j (complex when wi[j] != 0, stored as columns j, j+1). */
static double vec_abs(const double *v, int n, int j, int k, int is_complex)
{
    double re = v[(size_t)k * n + j];
    double im = is_complex ? v[(size_t)k * n + j + 1] : 0.0;
    return hypot(re, im);
}

static void fill_mode(lb_lti_mode *md, int n, const double *vl, const double *vr, int j,
                      int is_complex)
{
    double sum = 0.0, big = 0.0;
    for (int k = 0; k < n; k++) {
        double a = vec_abs(vr, n, j, k, is_complex);
        md->shape[k] = a;
        md->participation[k] = a * vec_abs(vl, n, j, k, is_complex);
        sum += md->participation[k];
        big = fmax(big, a);
    }
    for (int k = 0; k < n; k++) {
        md->participation[k] = sum > 0.0 ? md->participation[k] / sum : 0.0;
        md->shape[k] = big > 0.0 ? md->shape[k] / big : 0.0;
    }
    /* States by decreasing participation; insertion sort keeps ties in state order. */
    for (int k = 0; k < n; k++) {
        int i = k - 1, idx = k;
        while (i >= 0 && md->participation[md->order[i]] < md->participation[idx]) {
            md->order[i + 1] = md->order[i];
            i--;
        }
        md->order[i + 1] = idx;
    }
    md->wn = hypot(md->re, md->im);
    md->zeta = md->wn > 0.0 ? -md->re / md->wn : -1.0;
}

void lb_lti_modes_free(lb_context *ctx, lb_lti_mode *modes, int n_modes)
{
    if (modes == NULL) {
        return;
    }
    for (int i = 0; i < n_modes; i++) {
        lb__mem_free(ctx, modes[i].participation);
        lb__mem_free(ctx, modes[i].shape);
        lb__mem_free(ctx, modes[i].order);
    }
    lb__mem_free(ctx, modes);
}

/* Put the modes in root order (modulus, then real part). */
static lb_status sort_modes(lb_context *ctx, lb_lti_mode *modes, int count)
{
    double *re = lb__mem_realloc(ctx, NULL, 2 * (size_t)count * sizeof *re);
    int *perm = lb__mem_realloc(ctx, NULL, (size_t)count * sizeof *perm);
    lb_lti_mode *tmp = lb__mem_realloc(ctx, NULL, (size_t)count * sizeof *tmp);
    if (re == NULL || perm == NULL || tmp == NULL) {
        lb__mem_free(ctx, re);
        lb__mem_free(ctx, perm);
        lb__mem_free(ctx, tmp);
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < count; i++) {
        re[i] = modes[i].re;
        re[count + i] = modes[i].im;
    }
    lb__lti_sort_roots(count, re, re + count, perm);
    for (int i = 0; i < count; i++) {
        tmp[i] = modes[perm[i]];
    }
    memcpy(modes, tmp, (size_t)count * sizeof *tmp);
    lb__mem_free(ctx, re);
    lb__mem_free(ctx, perm);
    lb__mem_free(ctx, tmp);
    return LB_OK;
}

lb_status lb_lti_modes(const lb_lti *model, lb_lti_mode **modes, int *n_modes, lb_diag *diag)
{
    lb_context *ctx = model != NULL ? model->ctx : NULL;
    int n, count = 0;
    size_t nn;
    double *a = NULL, *vl = NULL, *vr = NULL, *wr = NULL, *wi = NULL;
    lb_lti_mode *out = NULL;
    lapack_int info;
    lb_status st = LB_OK;

    *modes = NULL;
    *n_modes = 0;
    if (model == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no model");
    }
    n = model->n;
    if (n == 0) {
        return LB_OK;
    }
    nn = (size_t)n * (size_t)n;
    a = lb__mem_realloc(ctx, NULL, (3 * nn + 2 * (size_t)n) * sizeof *a);
    out = lb__mem_calloc(ctx, (size_t)n, sizeof *out);
    if (a == NULL || out == NULL) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        goto fail;
    }
    vl = a + nn, vr = vl + nn, wr = vr + nn, wi = wr + n;
    memcpy(a, model->A, nn * sizeof *a);
    info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'V', 'V', n, a, n, wr, wi, vl, n, vr, n);
    if (info != 0) {
        st = lb__lti_fail(diag, LB_ERR_SOLVER, "eigenvectors failed (dgeev info %d)", (int)info);
        goto fail;
    }
    for (int j = 0; j < n; j++) {
        int is_complex = wi[j] != 0.0;
        lb_lti_mode *md = &out[count++];
        md->re = wr[j];
        md->im = fabs(wi[j]);
        md->participation = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof(double));
        md->shape = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof(double));
        md->order = lb__mem_realloc(ctx, NULL, (size_t)n * sizeof(int));
        if (md->participation == NULL || md->shape == NULL || md->order == NULL) {
            st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
            goto fail;
        }
        fill_mode(md, n, vl, vr, j, is_complex);
        if (is_complex) {
            j++; /* the conjugate has the same frequency, damping and participation */
        }
    }
    if (sort_modes(ctx, out, count) != LB_OK) {
        st = lb__lti_fail(diag, LB_ERR_NOMEM, "out of memory");
        goto fail;
    }
    lb__mem_free(ctx, a);
    *modes = out;
    *n_modes = count;
    return LB_OK;
fail:
    lb__mem_free(ctx, a);
    lb_lti_modes_free(ctx, out, count);
    return st;
}
