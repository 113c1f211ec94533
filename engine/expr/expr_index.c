/*
 * Indexing x(k) and x(i, j), 1-based, as MATLAB's. Each index is a scalar, a vector of indices
 * (a range such as 2:end among them) or a lone ':' (every index of that dimension); 'end' inside
 * an index is the size of the dimension it indexes (numel(x) for a single index). A single index
 * is MATLAB's column-major linear index into x.
 *
 * The shape of the result is MATLAB's: x(i, j) is numel(i) x numel(j); x(:) is a column; x(k) of
 * a vector x with a vector k has x's orientation, otherwise the shape of k. An index that is not
 * a positive integer, or that exceeds its dimension, is an error naming it (MATLAB's "Index
 * exceeds the number of array elements"), never a clamped or wrapped value.
 */
#include <math.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

typedef struct index_list {
    lb_value v;   /* the evaluated index (nothing for ':') */
    int all;      /* ':' */
    size_t count; /* how many indices */
    int offset;   /* of the argument in the text */
} index_list;

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

static int is_vector(const lb_value *v)
{
    return v->rows == 1 || v->cols == 1;
}

/* Index k (0-based, column-major order of the index value), 1-based as written. */
static double index_at(const index_list *l, size_t k)
{
    const lb_value *v = &l->v;
    if (l->all) {
        return (double)k + 1.0;
    }
    return v->v[(k % (size_t)v->rows) * (size_t)v->cols + k / (size_t)v->rows];
}

/* Evaluate argument node into l, 'end' meaning dim; every index must be a positive integer. */
static lb_status eval_arg(const lb_expr_ctx *c, int node, int dim, index_list *l)
{
    const lb_expr_node *a = &c->e->nodes[node];
    lb_expr_ctx sub = *c;
    lb_status rc;
    size_t k;
    memset(l, 0, sizeof *l);
    l->offset = a->offset;
    if (a->kind == LB_EXPR_COLON) {
        l->all = 1;
        l->count = (size_t)dim;
        return LB_OK;
    }
    sub.end = dim;
    rc = lb__expr_eval_node(&sub, node, &l->v);
    if (rc != LB_OK) {
        return rc;
    }
    l->count = (size_t)numel(&l->v);
    for (k = 0; k < l->count; k++) {
        double d = l->v.v[k];
        if (!(d >= 1.0) || d != floor(d)) {
            lb__expr_set_error(c->err, a->offset, "index must be a positive integer (got %.17g)",
                               d);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

/* The first index of l beyond dim, or 0 when all are within. */
static double beyond(const index_list *l, int dim)
{
    size_t k;
    for (k = 0; !l->all && k < l->count; k++) {
        if (index_at(l, k) > dim) {
            return index_at(l, k);
        }
    }
    return 0;
}

static lb_status check_bounds(const lb_expr_ctx *c, const char *name, const lb_value *x,
                              const index_list *l, int n)
{
    double bad;
    if (n == 1) {
        bad = beyond(&l[0], numel(x));
        if (bad > 0) {
            lb__expr_set_error(c->err, l[0].offset, "index %.17g out of bounds for '%s' (%dx%d)",
                               bad, name, x->rows, x->cols);
            return LB_ERR_MODEL;
        }
        return LB_OK;
    }
    if (!l[0].all && !l[1].all && l[0].count == 1 && l[1].count == 1) {
        if (index_at(&l[0], 0) > x->rows || index_at(&l[1], 0) > x->cols) {
            lb__expr_set_error(c->err, l[0].offset,
                               "index (%.17g,%.17g) out of bounds for '%s' (%dx%d)",
                               index_at(&l[0], 0), index_at(&l[1], 0), name, x->rows, x->cols);
            return LB_ERR_MODEL;
        }
        return LB_OK;
    }
    for (int k = 0; k < 2; k++) {
        bad = beyond(&l[k], k == 0 ? x->rows : x->cols);
        if (bad > 0) {
            lb__expr_set_error(c->err, l[k].offset, "%s index %.17g out of bounds for '%s' (%dx%d)",
                               k == 0 ? "row" : "column", bad, name, x->rows, x->cols);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

static lb_status linear(const lb_expr_ctx *c, int offset, const lb_value *x, const index_list *l,
                        lb_value *out)
{
    size_t rows, cols, k;
    lb_status rc;
    if (l->all) {
        rows = l->count;
        cols = 1;
    } else if (is_vector(x) && numel(x) != 1 && is_vector(&l->v)) {
        rows = x->rows == 1 ? 1 : l->count;
        cols = x->rows == 1 ? l->count : 1;
    } else {
        rows = (size_t)l->v.rows;
        cols = (size_t)l->v.cols;
    }
    rc = lb__expr_value_make(c, rows, cols, offset, out);
    for (k = 0; rc == LB_OK && k < l->count; k++) {
        size_t i = (size_t)index_at(l, k) - 1;
        size_t r = i % (size_t)x->rows, col = i / (size_t)x->rows;
        out->v[(k % rows) * cols + k / rows] = x->v[r * (size_t)x->cols + col];
    }
    return rc;
}

static lb_status submatrix(const lb_expr_ctx *c, int offset, const lb_value *x, const index_list *l,
                           lb_value *out)
{
    size_t r, k;
    lb_status rc = lb__expr_value_make(c, l[0].count, l[1].count, offset, out);
    for (r = 0; rc == LB_OK && r < l[0].count; r++) {
        size_t i = (size_t)index_at(&l[0], r) - 1;
        for (k = 0; k < l[1].count; k++) {
            size_t j = (size_t)index_at(&l[1], k) - 1;
            out->v[r * l[1].count + k] = x->v[i * (size_t)x->cols + j];
        }
    }
    return rc;
}

lb_status lb__expr_eval_index(const lb_expr_ctx *c, int node, const lb_value *x, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    const char *name = c->e->strs + n->name;
    index_list l[2];
    int i = 0, a;
    lb_status rc = LB_OK;
    out->rows = out->cols = 0;
    out->v = NULL;
    if (n->n_child == 0) {
        return lb__value_copy(out, c->e->alloc, x);
    }
    if (n->n_child > 2) {
        lb__expr_set_error(c->err, n->offset, "too many indices for '%s' (%d, at most 2)", name,
                           n->n_child);
        return LB_ERR_MODEL;
    }
    memset(l, 0, sizeof l);
    for (a = n->child; a >= 0 && rc == LB_OK; a = c->e->nodes[a].next, i++) {
        int dim = n->n_child == 1 ? numel(x) : i == 0 ? x->rows : x->cols;
        rc = eval_arg(c, a, dim, &l[i]);
    }
    if (rc == LB_OK) {
        rc = check_bounds(c, name, x, l, n->n_child);
    }
    if (rc == LB_OK) {
        rc = n->n_child == 1 ? linear(c, n->offset, x, &l[0], out)
                             : submatrix(c, n->offset, x, l, out);
    }
    lb__value_free(&l[0].v);
    lb__value_free(&l[1].v);
    return rc;
}
