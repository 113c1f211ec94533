/*
 * Calls: name(args) is indexing when the name resolves to a value (a variable wins over a
 * builtin function of the same name, as in MATLAB; expr_index.c), otherwise a builtin function
 * call: the elementwise functions, atan2, numel, length, size and zeros/ones/eye here, the
 * reductions in expr_reduce.c, the constructors in expr_build.c, interp1 in expr_interp.c.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

#define MAX_ARGS 3

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

/* A size argument of zeros/ones/eye: an integer, negative meaning 0 as in MATLAB. */
static lb_status size_arg(const lb_expr_ctx *c, int node, const lb_value *v, int *out)
{
    double d;
    if (numel(v) != 1) {
        lb__expr_set_error(c->err, c->e->nodes[node].offset,
                           "size argument must be a scalar (got %dx%d)", v->rows, v->cols);
        return LB_ERR_MODEL;
    }
    d = v->v[0];
    if (d != floor(d) || isinf(d)) {
        lb__expr_set_error(c->err, c->e->nodes[node].offset,
                           "size argument must be an integer (got %.17g)", d);
        return LB_ERR_MODEL;
    }
    *out = d < 0 ? 0 : d > LB_EXPR_MAX_ELEMENTS ? LB_EXPR_MAX_ELEMENTS + 1 : (int)d;
    return LB_OK;
}

static lb_status fill_matrix(const lb_expr_ctx *c, const lb_expr_node *n, const lb_value *args,
                             lb_value *out)
{
    int rows = 1, cols = 1, i;
    int a0 = n->child, a1 = a0 >= 0 ? c->e->nodes[a0].next : -1;
    lb_status rc = LB_OK;
    if (n->n_child == 1 && numel(&args[0]) == 2) {
        /* zeros([m n]) */
        lb_value m = {1, 1, args[0].v, NULL}, k = {1, 1, args[0].v + 1, NULL}; /* borrowed */
        rc = size_arg(c, a0, &m, &rows);
        if (rc == LB_OK) {
            rc = size_arg(c, a0, &k, &cols);
        }
    } else if (n->n_child >= 1) {
        rc = size_arg(c, a0, &args[0], &rows);
        cols = rows;
        if (rc == LB_OK && n->n_child == 2) {
            rc = size_arg(c, a1, &args[1], &cols);
        }
    }
    if (rc == LB_OK) {
        rc = lb__expr_value_new(out, c->e->alloc, rows, cols, n->offset, c->err);
    }
    if (rc != LB_OK) {
        return rc;
    }
    for (i = 0; i < rows * cols; i++) {
        out->v[i] = n->fn == LB_FN_ONES ? 1.0 : n->fn == LB_FN_EYE ? (i / cols == i % cols) : 0.0;
    }
    return LB_OK;
}

static lb_status size_of(const lb_expr_ctx *c, const lb_expr_node *n, const lb_value *args,
                         lb_value *out)
{
    lb_status rc;
    if (n->n_child == 2) {
        double d = numel(&args[1]) == 1 ? args[1].v[0] : 0.0;
        if (!(d >= 1.0) || d != floor(d)) {
            lb__expr_set_error(c->err, c->e->nodes[c->e->nodes[n->child].next].offset,
                               "dimension argument of size must be a positive integer");
            return LB_ERR_MODEL;
        }
        rc = lb__value_alloc(out, c->e->alloc, 1, 1);
        if (rc == LB_OK) {
            out->v[0] = d == 1.0 ? args[0].rows : d == 2.0 ? args[0].cols : 1;
        }
        return rc;
    }
    rc = lb__value_alloc(out, c->e->alloc, 1, 2);
    if (rc == LB_OK) {
        out->v[0] = args[0].rows;
        out->v[1] = args[0].cols;
    }
    return rc;
}

static lb_status apply_builtin(const lb_expr_ctx *c, int node, lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    int i, fn = n->fn;
    lb_status rc;
    if (fn <= LB_FN_ROUND) {
        *out = args[0]; /* take ownership and map in place */
        args[0].v = NULL;
        args[0].alloc = NULL;
        args[0].rows = args[0].cols = 0;
        for (i = 0; i < numel(out); i++) {
            out->v[i] = lb__expr_fn1(fn, out->v[i]);
        }
        return LB_OK;
    }
    switch (fn) {
    case LB_FN_ATAN2:
        return lb__expr_elementwise(c->e->alloc, LB_OP_ATAN2, &args[0], &args[1], out, n->offset,
                                    c->err);
    case LB_FN_MIN:
    case LB_FN_MAX:
        if (n->n_child == 2) {
            return lb__expr_elementwise(c->e->alloc, fn == LB_FN_MIN ? LB_OP_MIN : LB_OP_MAX,
                                        &args[0], &args[1], out, n->offset, c->err);
        }
        return lb__expr_reduce(c, node, args, out);
    case LB_FN_SUM:
    case LB_FN_PROD:
    case LB_FN_CUMSUM:
    case LB_FN_ANY:
    case LB_FN_ALL:
        return lb__expr_reduce(c, node, args, out);
    case LB_FN_NUMEL:
    case LB_FN_LENGTH:
        rc = lb__value_alloc(out, c->e->alloc, 1, 1);
        if (rc == LB_OK) {
            /* length: the largest dimension, 0 for an empty value (MATLAB) */
            int longest = args[0].rows > args[0].cols ? args[0].rows : args[0].cols;
            out->v[0] = fn == LB_FN_NUMEL ? numel(&args[0]) : numel(&args[0]) ? longest : 0;
        }
        return rc;
    case LB_FN_SIZE:
        return size_of(c, n, args, out);
    case LB_FN_DIAG:
    case LB_FN_LINSPACE:
    case LB_FN_REPMAT:
    case LB_FN_KRON:
        return lb__expr_build(c, node, args, out);
    case LB_FN_INTERP1:
        return lb__expr_interp1(c, node, args, out);
    default:
        return fill_matrix(c, n, args, out);
    }
}

static lb_status eval_builtin(const lb_expr_ctx *c, int node, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    lb_value args[MAX_ARGS];
    const char *expected;
    int i = 0, k;
    lb_status rc = LB_OK;
    if (!lb__expr_fn_arity_ok(n->fn, n->n_child, &expected)) {
        lb__expr_set_error(c->err, n->offset,
                           "wrong number of arguments for '%s' (expected %s, got %d)",
                           lb__expr_fn_name(n->fn), expected, n->n_child);
        return LB_ERR_MODEL;
    }
    for (k = n->child; k >= 0 && rc == LB_OK; k = c->e->nodes[k].next, i++) {
        rc = lb__expr_eval_node(c, k, &args[i]);
    }
    if (rc == LB_OK) {
        rc = apply_builtin(c, node, args, out);
    }
    for (k = 0; k < i; k++) {
        lb__value_free(&args[k]);
    }
    if (rc == LB_ERR_NOMEM) {
        lb__expr_set_error(c->err, n->offset, "out of memory");
    }
    return rc;
}

lb_status lb__expr_eval_call(const lb_expr_ctx *c, int node, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    const char *name = c->e->strs + n->name;
    const lb_value *x;
    lb_value tmp;
    double storage;
    if (lb__expr_resolve(c, name, &x, &tmp, &storage)) {
        lb_status rc = lb__expr_eval_index(c, node, x, out);
        if (rc == LB_ERR_NOMEM) {
            lb__expr_set_error(c->err, n->offset, "out of memory");
        }
        return rc;
    }
    if (n->fn < 0) {
        lb__expr_set_error(c->err, n->offset, "unknown function '%s'", name);
        return LB_ERR_MODEL;
    }
    return eval_builtin(c, node, out);
}
