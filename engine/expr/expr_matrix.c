/*
 * Matrix arithmetic of the expression language: broadcasting elementwise operators, the matrix
 * product, integer powers of square matrices, transpose and concatenation. Values are
 * row-major. Every function fills out (owned by the caller) or leaves it empty on failure.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

static int is_scalar(const lb_value *v)
{
    return v->rows == 1 && v->cols == 1;
}

lb_status lb__expr_elementwise(const lb_allocator *alloc, int op, const lb_value *a,
                               const lb_value *b, lb_value *out, int offset, lb_expr_error *err)
{
    const lb_value *shape = is_scalar(a) ? b : a;
    int i, n, sa, sb;
    lb_status rc;
    if (!is_scalar(a) && !is_scalar(b) && (a->rows != b->rows || a->cols != b->cols)) {
        out->rows = out->cols = 0;
        out->v = NULL;
        lb__expr_set_error(err, offset, "dimensions do not agree for %s (%dx%d and %dx%d)",
                           lb__expr_op_text(op), a->rows, a->cols, b->rows, b->cols);
        return LB_ERR_MODEL;
    }
    rc = lb__expr_value_new(out, alloc, shape->rows, shape->cols, offset, err);
    if (rc != LB_OK) {
        return rc;
    }
    n = numel(out);
    sa = is_scalar(a) ? 0 : 1;
    sb = is_scalar(b) ? 0 : 1;
    for (i = 0; i < n; i++) {
        out->v[i] = lb__expr_scalar_binop(op, a->v[i * sa], b->v[i * sb]);
    }
    return LB_OK;
}

/* c (n x m) = a (n x k) * b (k x m); c does not alias a or b. */
static void mul_raw(const double *a, const double *b, double *c, int n, int k, int m)
{
    int i, j, l;
    for (i = 0; i < n; i++) {
        for (j = 0; j < m; j++) {
            double s = 0.0;
            for (l = 0; l < k; l++) {
                s += a[i * k + l] * b[l * m + j];
            }
            c[i * m + j] = s;
        }
    }
}

double lb__expr_matmul_cost(const lb_value *a, const lb_value *b)
{
    if (is_scalar(a) || is_scalar(b) || a->cols != b->rows) {
        return 0;
    }
    return (double)a->rows * (double)a->cols * (double)b->cols;
}

/* Repeated squaring: a product per bit of |p| and one per set bit, and an inversion (about
 * 2 n^3) for a negative p. */
double lb__expr_mpower_cost(const lb_value *a, const lb_value *b)
{
    double n = a->rows, p, products = 0;
    if (is_scalar(a) || !is_scalar(b) || a->rows != a->cols || !isfinite(b->v[0])) {
        return 0;
    }
    p = fabs(b->v[0]);
    if (p >= 1) {
        products = 2.0 * (floor(log2(p)) + 1.0);
    }
    return n * n * n * (products + (b->v[0] < 0 ? 2.0 : 0.0));
}

lb_status lb__expr_matmul(const lb_allocator *alloc, const lb_value *a, const lb_value *b,
                          lb_value *out, int offset, lb_expr_error *err)
{
    lb_status rc;
    if (is_scalar(a) || is_scalar(b)) {
        return lb__expr_elementwise(alloc, LB_OP_MUL, a, b, out, offset, err);
    }
    if (a->cols != b->rows) {
        out->rows = out->cols = 0;
        out->v = NULL;
        lb__expr_set_error(err, offset, "inner dimensions do not agree for * (%dx%d times %dx%d)",
                           a->rows, a->cols, b->rows, b->cols);
        return LB_ERR_MODEL;
    }
    rc = lb__expr_value_new(out, alloc, a->rows, b->cols, offset, err);
    if (rc != LB_OK) {
        return rc;
    }
    mul_raw(a->v, b->v, out->v, a->rows, a->cols, b->cols);
    return LB_OK;
}

/* Invert the n x n matrix m in place by Gauss-Jordan elimination with partial pivoting. A
 * singular matrix gives Inf everywhere: a domain problem, like 1/0, not an error. */
static lb_status invert(const lb_allocator *alloc, double *m, int n)
{
    double *w = lb__expr_malloc(alloc, (size_t)n * (size_t)(2 * n) * sizeof *w + 1);
    int i, j, r, c;
    if (!w) {
        return LB_ERR_NOMEM;
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            w[i * 2 * n + j] = m[i * n + j];
            w[i * 2 * n + n + j] = i == j;
        }
    }
    for (c = 0; c < n; c++) {
        int piv = c;
        double pv;
        for (r = c + 1; r < n; r++) {
            if (fabs(w[r * 2 * n + c]) > fabs(w[piv * 2 * n + c])) {
                piv = r;
            }
        }
        if (w[piv * 2 * n + c] == 0.0) {
            for (i = 0; i < n * n; i++) {
                m[i] = INFINITY;
            }
            lb__expr_mfree(alloc, w);
            return LB_OK;
        }
        for (j = 0; j < 2 * n; j++) {
            double tmp = w[c * 2 * n + j];
            w[c * 2 * n + j] = w[piv * 2 * n + j];
            w[piv * 2 * n + j] = tmp;
        }
        pv = w[c * 2 * n + c];
        for (j = 0; j < 2 * n; j++) {
            w[c * 2 * n + j] /= pv;
        }
        for (r = 0; r < n; r++) {
            double f = w[r * 2 * n + c];
            if (r == c || f == 0.0) {
                continue;
            }
            for (j = 0; j < 2 * n; j++) {
                w[r * 2 * n + j] -= f * w[c * 2 * n + j];
            }
        }
    }
    for (i = 0; i < n; i++) {
        memcpy(m + i * n, w + i * 2 * n + n, (size_t)n * sizeof *m);
    }
    lb__expr_mfree(alloc, w);
    return LB_OK;
}

/* out = base^p for a square n x n base and an integer p >= 0, by repeated squaring. */
static lb_status power_raw(const lb_allocator *alloc, const double *base_in, int n, double p,
                           double *out)
{
    size_t nn = (size_t)n * (size_t)n;
    double *base = lb__expr_malloc(alloc, nn * sizeof *base + 1);
    double *tmp = lb__expr_malloc(alloc, nn * sizeof *tmp + 1);
    int i;
    if (!base || !tmp) {
        lb__expr_mfree(alloc, base);
        lb__expr_mfree(alloc, tmp);
        return LB_ERR_NOMEM;
    }
    memcpy(base, base_in, nn * sizeof *base);
    memset(out, 0, nn * sizeof *out);
    for (i = 0; i < n; i++) {
        out[i * n + i] = 1.0;
    }
    while (p >= 1.0) {
        if (fmod(p, 2.0) == 1.0) {
            mul_raw(out, base, tmp, n, n, n);
            memcpy(out, tmp, nn * sizeof *out);
        }
        p = floor(p / 2.0);
        if (p >= 1.0) {
            mul_raw(base, base, tmp, n, n, n);
            memcpy(base, tmp, nn * sizeof *base);
        }
    }
    lb__expr_mfree(alloc, base);
    lb__expr_mfree(alloc, tmp);
    return LB_OK;
}

static lb_status mpower_error(lb_value *out, lb_expr_error *err, int offset, const char *msg,
                              const lb_value *a, const lb_value *b)
{
    out->rows = out->cols = 0;
    out->v = NULL;
    lb__expr_set_error(err, offset, "%s (%dx%d ^ %dx%d)", msg, a->rows, a->cols, b->rows, b->cols);
    return LB_ERR_MODEL;
}

lb_status lb__expr_mpower(const lb_allocator *alloc, const lb_value *a, const lb_value *b,
                          lb_value *out, int offset, lb_expr_error *err)
{
    double p;
    lb_status rc;
    if (is_scalar(a) && is_scalar(b)) {
        return lb__expr_elementwise(alloc, LB_OP_POW, a, b, out, offset, err);
    }
    if (!is_scalar(b)) {
        return mpower_error(out, err, offset, "the exponent of ^ must be a scalar; use .^", a, b);
    }
    if (a->rows != a->cols) {
        return mpower_error(out, err, offset, "^ needs a square matrix; use .^", a, b);
    }
    p = b->v[0];
    if (!isfinite(p) || p != floor(p)) {
        return mpower_error(out, err, offset, "^ of a matrix needs an integer exponent", a, b);
    }
    rc = lb__expr_value_new(out, alloc, a->rows, a->cols, offset, err);
    if (rc == LB_OK) {
        rc = power_raw(alloc, a->v, a->rows, fabs(p), out->v);
    }
    if (rc == LB_OK && p < 0) {
        rc = invert(alloc, out->v, a->rows);
    }
    if (rc != LB_OK) {
        lb__value_free(out);
        lb__expr_set_error(err, offset, "out of memory");
    }
    return rc;
}

lb_status lb__expr_transpose(const lb_allocator *alloc, const lb_value *a, lb_value *out)
{
    int i, j;
    lb_status rc = lb__value_alloc(out, alloc, a->cols, a->rows);
    if (rc != LB_OK) {
        return rc;
    }
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < a->cols; j++) {
            out->v[j * a->rows + i] = a->v[i * a->cols + j];
        }
    }
    return LB_OK;
}

/* The shape of a concatenation: along (cols for dim 2, rows for dim 1) adds up, across must
 * agree. Returns the index of the first part that disagrees, or -1. */
static int concat_shape(int dim, const lb_value *parts, int n, int *across, double *along)
{
    int i;
    *across = -1;
    *along = 0.0;
    for (i = 0; i < n; i++) {
        int ac = dim == 2 ? parts[i].rows : parts[i].cols;
        int al = dim == 2 ? parts[i].cols : parts[i].rows;
        if (numel(&parts[i]) == 0) {
            continue;
        }
        if (*across >= 0 && ac != *across) {
            return i;
        }
        *across = ac;
        *along += al;
    }
    return -1;
}

static int first_nonempty(const lb_value *parts, int n)
{
    int i;
    for (i = 0; i < n && numel(&parts[i]) == 0; i++) {
    }
    return i;
}

lb_status lb__expr_concat(const lb_allocator *alloc, int dim, const lb_value *parts,
                          const int *offsets, int n, lb_value *out, lb_expr_error *err)
{
    int across, i, pos = 0;
    double along;
    int bad = concat_shape(dim, parts, n, &across, &along);
    lb_status rc;
    out->rows = out->cols = 0;
    out->v = NULL;
    if (bad >= 0) {
        int f = first_nonempty(parts, n);
        if (dim == 1) {
            lb__expr_set_error(err, offsets[bad], "matrix rows have different lengths (%d and %d)",
                               parts[f].cols, parts[bad].cols);
        } else {
            lb__expr_set_error(err, offsets[bad],
                               "cannot put side by side matrices with different numbers of rows "
                               "(%d and %d)",
                               parts[f].rows, parts[bad].rows);
        }
        return LB_ERR_MODEL;
    }
    if (across < 0) {
        return lb__value_alloc(out, alloc, 0, 0);
    }
    if (along * across > LB_EXPR_MAX_ELEMENTS) {
        lb__expr_set_error(err, offsets[0], "matrix too large (at most %d elements)",
                           LB_EXPR_MAX_ELEMENTS);
        return LB_ERR_MODEL;
    }
    rc = dim == 2 ? lb__expr_value_new(out, alloc, across, (int)along, offsets[0], err)
                  : lb__expr_value_new(out, alloc, (int)along, across, offsets[0], err);
    if (rc != LB_OK) {
        return rc;
    }
    for (i = 0; i < n; i++) {
        const lb_value *p = &parts[i];
        int r;
        if (numel(p) == 0) {
            continue;
        }
        if (dim == 1) {
            memcpy(out->v + (size_t)pos * (size_t)across, p->v, (size_t)numel(p) * sizeof *p->v);
            pos += p->rows;
        } else {
            for (r = 0; r < p->rows; r++) {
                memcpy(out->v + (size_t)r * (size_t)out->cols + (size_t)pos,
                       p->v + (size_t)r * (size_t)p->cols, (size_t)p->cols * sizeof *p->v);
            }
            pos += p->cols;
        }
    }
    return LB_OK;
}
