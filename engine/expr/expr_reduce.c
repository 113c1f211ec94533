/*
 * Reductions along a dimension, as MATLAB's: sum, prod, cumsum, min, max, any and all of a
 * vector reduce it (cumsum keeps its shape); of a matrix they work along the first
 * non-singleton dimension, so each column reduces to one element of a row. A dimension argument
 * (sum(A, 2), min(A, [], 2)) picks the dimension; one beyond the second is a singleton, along
 * which a reduction is the value itself (any and all: whether each element is non-zero).
 *
 * Empty values: sum([]) is 0, prod([]) is 1, any([]) is 0 and all([]) is 1 (MATLAB's special
 * case of the 0x0 matrix); otherwise an empty dimension reduces to the identity of the
 * operation (zeros(0,3) sums to [0 0 0]), except for min and max, whose result along an empty
 * dimension is empty. NaN: min and max skip it (NaN only when every element is NaN), any
 * ignores it, all counts it as non-zero, sum and prod propagate it.
 *
 * Each costs one operation per element of its argument, counted before the work.
 */
#include <math.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

static double identity(int fn)
{
    return fn == LB_FN_PROD || fn == LB_FN_ALL ? 1.0 : 0.0;
}

static double combine(int fn, double acc, double x)
{
    switch (fn) {
    case LB_FN_PROD:
        return acc * x;
    case LB_FN_MIN:
        return fmin(acc, x);
    case LB_FN_MAX:
        return fmax(acc, x);
    case LB_FN_ANY:
        return acc != 0 || (x != 0 && !isnan(x)) ? 1.0 : 0.0;
    case LB_FN_ALL:
        return acc != 0 && x != 0 ? 1.0 : 0.0;
    default: /* sum, cumsum */
        return acc + x;
    }
}

/* The dimension argument at position k (a positive integer scalar) into *dim. */
static lb_status dim_arg(const lb_expr_ctx *c, int node, int k, const lb_value *v, int *dim)
{
    int a = c->e->nodes[node].child;
    double d = numel(v) == 1 ? v->v[0] : 0.0;
    while (k-- > 0) {
        a = c->e->nodes[a].next;
    }
    if (!(d >= 1.0) || d != floor(d)) {
        lb__expr_set_error(c->err, c->e->nodes[a].offset,
                           "the dimension argument of %s must be a positive integer",
                           lb__expr_fn_name(c->e->nodes[node].fn));
        return LB_ERR_MODEL;
    }
    *dim = d > 3.0 ? 3 : (int)d;
    return LB_OK;
}

/* Along a dimension beyond the second: the value itself, or whether each element is true. */
static lb_status along_singleton(const lb_expr_ctx *c, int fn, int offset, const lb_value *x,
                                 lb_value *out)
{
    int i;
    lb_status rc = lb__expr_value_make(c, (size_t)x->rows, (size_t)x->cols, offset, out);
    for (i = 0; rc == LB_OK && i < numel(x); i++) {
        out->v[i] =
            fn == LB_FN_ANY || fn == LB_FN_ALL ? combine(fn, identity(fn), x->v[i]) : x->v[i];
    }
    return rc;
}

lb_status lb__expr_reduce(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    const lb_value *x = &args[0];
    int fn = n->fn, dim = 0, lines, len, line, i, minmax = fn == LB_FN_MIN || fn == LB_FN_MAX;
    int explicit_dim = n->n_child >= 2;
    lb_status rc = LB_OK;
    if (minmax && n->n_child == 3 && numel(&args[1]) != 0) {
        lb__expr_set_error(c->err, c->e->nodes[c->e->nodes[n->child].next].offset,
                           "the second argument of %s(A, [], dim) must be []",
                           lb__expr_fn_name(fn));
        return LB_ERR_MODEL;
    }
    if (explicit_dim) {
        rc = dim_arg(c, node, n->n_child - 1, &args[n->n_child - 1], &dim);
    } else {
        dim = x->rows != 1 ? 1 : 2; /* the first non-singleton dimension (1 for a scalar) */
    }
    if (rc == LB_OK) {
        rc = lb__expr_charge(c, (double)numel(x), n->offset);
    }
    if (rc != LB_OK) {
        return rc;
    }
    if (!explicit_dim && x->rows == 0 && x->cols == 0 && !minmax && fn != LB_FN_CUMSUM) {
        rc = lb__expr_value_make(c, 1, 1, n->offset, out); /* sum([]) is 0, prod([]) is 1 */
        if (rc == LB_OK) {
            out->v[0] = identity(fn);
        }
        return rc;
    }
    if (dim == 3) {
        return along_singleton(c, fn, n->offset, x, out);
    }
    lines = dim == 1 ? x->cols : x->rows;
    len = dim == 1 ? x->rows : x->cols;
    if (fn == LB_FN_CUMSUM) {
        rc = lb__expr_value_make(c, (size_t)x->rows, (size_t)x->cols, n->offset, out);
    } else if (minmax && len == 0) {
        rc = lb__expr_value_make(c, dim == 1 ? 0 : (size_t)x->rows, dim == 1 ? (size_t)x->cols : 0,
                                 n->offset, out);
    } else {
        rc = lb__expr_value_make(c, dim == 1 ? 1 : (size_t)lines, dim == 1 ? (size_t)lines : 1,
                                 n->offset, out);
    }
    for (line = 0; rc == LB_OK && line < lines && (len > 0 || !minmax); line++) {
        double acc = minmax ? NAN : identity(fn);
        for (i = 0; i < len; i++) {
            int at = dim == 1 ? i * x->cols + line : line * x->cols + i;
            acc = combine(fn, acc, x->v[at]);
            if (fn == LB_FN_CUMSUM) {
                out->v[at] = acc;
            }
        }
        if (fn != LB_FN_CUMSUM) {
            out->v[line] = acc;
        }
    }
    return rc;
}
