/*
 * Tree-walking evaluator for parameter expressions. Every intermediate is an owned lb_value;
 * parameters are evaluated once per compile, so clarity wins over speed here (the run-time path
 * is the compiled scalar program of expr_prog.c). The recursion is bounded by the tree height
 * the parser accepts.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/size.h"
#include "engine/expr/expr_ast.h"

static void value_clear(lb_value *v)
{
    v->rows = v->cols = 0;
    v->v = NULL;
    v->alloc = NULL;
}

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

int lb__expr_resolve(const lb_expr_ctx *c, const char *name, const lb_value **found, lb_value *tmp,
                     double *tmp_storage)
{
    if (c->lookup && c->lookup(c->user, name, found) && *found) {
        return 1;
    }
    if (lb__expr_constant(name, tmp_storage)) {
        tmp->rows = tmp->cols = 1;
        tmp->v = tmp_storage;
        tmp->alloc = NULL; /* borrowed storage: never freed */
        *found = tmp;
        return 1;
    }
    return 0;
}

static lb_status eval_name(const lb_expr_ctx *c, const lb_expr_node *n, lb_value *out)
{
    const char *name = c->e->strs + n->name;
    const lb_value *v;
    lb_value tmp;
    double storage;
    lb_status rc;
    if (!lb__expr_resolve(c, name, &v, &tmp, &storage)) {
        lb__expr_set_error(c->err, n->offset, "unknown name '%s'", name);
        return LB_ERR_MODEL;
    }
    rc = lb__value_copy(out, c->e->alloc, v);
    if (rc != LB_OK) {
        lb__expr_set_error(c->err, n->offset, "out of memory");
    }
    return rc;
}

static lb_status eval_unary(const lb_expr_ctx *c, const lb_expr_node *n, lb_value *out)
{
    int i;
    lb_status rc = lb__expr_eval_node(c, n->child, out);
    if (rc != LB_OK) {
        return rc;
    }
    for (i = 0; i < numel(out); i++) {
        out->v[i] = lb__expr_scalar_unop(n->op, out->v[i]);
    }
    return LB_OK;
}

static lb_status apply_binary(const lb_expr_ctx *c, const lb_expr_node *n, const lb_value *a,
                              const lb_value *b, lb_value *out)
{
    switch (n->op) {
    case LB_OP_MUL:
        if (lb__expr_charge(c, lb__expr_matmul_cost(a, b), n->offset) != LB_OK) {
            value_clear(out);
            return LB_ERR_MODEL;
        }
        return lb__expr_matmul(c->e->alloc, a, b, out, n->offset, c->err);
    case LB_OP_POW:
        if (lb__expr_charge(c, lb__expr_mpower_cost(a, b), n->offset) != LB_OK) {
            value_clear(out);
            return LB_ERR_MODEL;
        }
        return lb__expr_mpower(c->e->alloc, a, b, out, n->offset, c->err);
    case LB_OP_DIV:
        if (numel(b) != 1) {
            lb__expr_set_error(c->err, n->offset,
                               "/ needs a scalar divisor (%dx%d / %dx%d); use ./ for elementwise "
                               "division",
                               a->rows, a->cols, b->rows, b->cols);
            return LB_ERR_MODEL;
        }
        return lb__expr_elementwise(c->e->alloc, n->op, a, b, out, n->offset, c->err);
    case LB_OP_AND:
    case LB_OP_OR:
        if (numel(a) != 1 || numel(b) != 1) {
            const lb_value *bad = numel(a) != 1 ? a : b;
            lb__expr_set_error(c->err, n->offset, "operands of %s must be scalars (got %dx%d)",
                               lb__expr_op_text(n->op), bad->rows, bad->cols);
            return LB_ERR_MODEL;
        }
        return lb__expr_elementwise(c->e->alloc, n->op, a, b, out, n->offset, c->err);
    default:
        return lb__expr_elementwise(c->e->alloc, n->op, a, b, out, n->offset, c->err);
    }
}

static lb_status eval_binary(const lb_expr_ctx *c, const lb_expr_node *n, lb_value *out)
{
    lb_value a, b;
    lb_status rc = lb__expr_eval_node(c, n->child, &a);
    if (rc != LB_OK) {
        return rc;
    }
    rc = lb__expr_eval_node(c, c->e->nodes[n->child].next, &b);
    if (rc == LB_OK) {
        rc = apply_binary(c, n, &a, &b, out);
        lb__value_free(&b);
    }
    lb__value_free(&a);
    return rc;
}

static lb_status eval_transpose(const lb_expr_ctx *c, const lb_expr_node *n, lb_value *out)
{
    lb_value a;
    lb_status rc = lb__expr_eval_node(c, n->child, &a);
    if (rc != LB_OK) {
        return rc;
    }
    rc = lb__expr_transpose(c->e->alloc, &a, out);
    if (rc != LB_OK) {
        lb__expr_set_error(c->err, n->offset, "out of memory");
    }
    lb__value_free(&a);
    return rc;
}

/* Evaluate the children of node into parts[] (n_child of them) and concatenate them along dim:
 * the elements of a row side by side (dim 2), the rows of a matrix one above the other (dim 1). */
static lb_status eval_concat(const lb_expr_ctx *c, const lb_expr_node *n, int dim, lb_value *out)
{
    int count = n->n_child, i = 0, k;
    lb_value *parts = lb__expr_malloc(c->e->alloc, ((size_t)count + 1) * sizeof *parts);
    int *offsets = lb__expr_malloc(c->e->alloc, ((size_t)count + 1) * sizeof *offsets);
    lb_status rc = LB_OK;
    if (!parts || !offsets) {
        lb__expr_set_error(c->err, n->offset, "out of memory");
        rc = LB_ERR_NOMEM;
        goto done;
    }
    memset(parts, 0, ((size_t)count + 1) * sizeof *parts);
    for (k = n->child; k >= 0; k = c->e->nodes[k].next, i++) {
        offsets[i] = c->e->nodes[k].offset;
        rc = lb__expr_eval_node(c, k, &parts[i]);
        if (rc != LB_OK) {
            goto done;
        }
    }
    rc = lb__expr_concat(c->e->alloc, dim, parts, offsets, count, out, c->err);
done:
    if (parts) {
        for (k = 0; k < i; k++) {
            lb__value_free(&parts[k]);
        }
    }
    lb__expr_mfree(c->e->alloc, parts);
    lb__expr_mfree(c->e->alloc, offsets);
    return rc;
}

/* The refusal when work (this evaluation's) or total (every evaluation's) exceeds its limit. */
static lb_status check_limits(const lb_expr_ctx *c, double work, double total, int offset)
{
    const lb_expr_budget *b = c->budget;
    if (b->flops > 0 && !(work <= b->flops)) {
        lb__expr_set_error(c->err, offset,
                           "evaluating it takes more than the limit expr_flops = %.4g "
                           "operations (raise it with --limit expr_flops=N)",
                           b->flops);
        return LB_ERR_MODEL;
    }
    if (b->flops_total > 0 && b->total && !(total <= b->flops_total)) {
        lb__expr_set_error(c->err, offset,
                           "the diagram's expressions together take more than the limit "
                           "expr_flops_total = %.4g operations (raise it with --limit "
                           "expr_flops_total=N)",
                           b->flops_total);
        return LB_ERR_MODEL;
    }
    return LB_OK;
}

lb_status lb__expr_charge(const lb_expr_ctx *c, double ops, int offset)
{
    lb_expr_budget *b = c->budget;
    if (!b) {
        return LB_OK;
    }
    *c->work += ops;
    if (b->total) {
        *b->total += ops;
    }
    return check_limits(c, *c->work, b->total ? *b->total : 0.0, offset);
}

lb_status lb__expr_afford(const lb_expr_ctx *c, double ops, int offset)
{
    const lb_expr_budget *b = c->budget;
    if (!b) {
        return LB_OK;
    }
    return check_limits(c, *c->work + ops, b->total ? *b->total + ops : 0.0, offset);
}

lb_status lb__expr_value_make(const lb_expr_ctx *c, size_t rows, size_t cols, int offset,
                              lb_value *out)
{
    size_t n;
    int overflow = lb__size_mul(rows, cols, &n) != 0;
    value_clear(out);
    if (lb__expr_afford(c, overflow ? INFINITY : (double)n, offset) != LB_OK) {
        return LB_ERR_MODEL;
    }
    if (rows == SIZE_MAX || cols == SIZE_MAX) { /* a saturated count: its size is unknown */
        lb__expr_set_error(c->err, offset, "matrix too large (more than %d elements)",
                           LB_EXPR_MAX_ELEMENTS);
        return LB_ERR_MODEL;
    }
    if (overflow || n > LB_EXPR_MAX_ELEMENTS) {
        lb__expr_set_error(c->err, offset, "matrix too large (%zux%zu, at most %d elements)", rows,
                           cols, LB_EXPR_MAX_ELEMENTS);
        return LB_ERR_MODEL;
    }
    return lb__expr_value_new(out, c->e->alloc, (int)rows, (int)cols, offset, c->err);
}

static lb_status eval_node(const lb_expr_ctx *c, int node, lb_value *out);

/* Every value a node makes costs one operation per element (and the products and powers say
 * beforehand what they will cost, in expr_matrix.c's terms, through apply_binary). */
lb_status lb__expr_eval_node(const lb_expr_ctx *c, int node, lb_value *out)
{
    lb_status rc = eval_node(c, node, out);
    if (rc == LB_OK && c->budget) {
        rc = lb__expr_charge(c, (double)numel(out), c->e->nodes[node].offset);
        if (rc != LB_OK) {
            lb__value_free(out);
        }
    }
    return rc;
}

static lb_status eval_node(const lb_expr_ctx *c, int node, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    value_clear(out);
    switch (n->kind) {
    case LB_EXPR_NUM: {
        lb_status rc = lb__value_alloc(out, c->e->alloc, 1, 1);
        if (rc != LB_OK) {
            lb__expr_set_error(c->err, n->offset, "out of memory");
            return rc;
        }
        out->v[0] = n->num;
        return LB_OK;
    }
    case LB_EXPR_NAME:
        return eval_name(c, n, out);
    case LB_EXPR_CALL:
        return lb__expr_eval_call(c, node, out);
    case LB_EXPR_UNARY:
        return eval_unary(c, n, out);
    case LB_EXPR_BINARY:
        return eval_binary(c, n, out);
    case LB_EXPR_TRANSPOSE:
        return eval_transpose(c, n, out);
    case LB_EXPR_MATRIX:
        return eval_concat(c, n, 1, out);
    case LB_EXPR_ROW:
        return eval_concat(c, n, 2, out);
    case LB_EXPR_RANGE:
        return lb__expr_eval_range(c, node, out);
    case LB_EXPR_END: {
        lb_status rc;
        if (c->end < 0) {
            lb__expr_set_error(c->err, n->offset,
                               "'end' is only meaningful inside an index, as in v(end)");
            return LB_ERR_MODEL;
        }
        rc = lb__value_alloc(out, c->e->alloc, 1, 1);
        if (rc != LB_OK) {
            lb__expr_set_error(c->err, n->offset, "out of memory");
            return rc;
        }
        out->v[0] = c->end;
        return LB_OK;
    }
    case LB_EXPR_COLON:
        lb__expr_set_error(c->err, n->offset,
                           "a lone ':' is only meaningful as an index, as in A(:, 1)");
        return LB_ERR_MODEL;
    default:
        lb__expr_set_error(c->err, n->offset, "internal error: bad node kind %d", n->kind);
        return LB_ERR_MODEL;
    }
}

lb_status lb__expr_eval(const lb_expr *e, lb_expr_lookup lookup, void *user, lb_value *out,
                        lb_expr_error *err)
{
    return lb__expr_eval_budget(e, lookup, user, NULL, out, err);
}

/* The bytes of a returned value against the memory limit: what the caller keeps. */
static lb_status charge_bytes(lb_expr_budget *b, lb_value *out, lb_expr_error *err)
{
    size_t bytes, sum;
    if (!b || !b->bytes) {
        return LB_OK;
    }
    bytes = (size_t)numel(out) * sizeof(double);
    if (lb__size_add(*b->bytes, bytes, b->bytes) != 0 ||
        lb__size_add(*b->bytes, b->bytes_base, &sum) != 0 || sum > b->bytes_limit) {
        lb__expr_set_error(err, 0,
                           "its value (%dx%d) brings the parameters past the limit memory = "
                           "%.4g bytes (raise it with --limit memory=N)",
                           out->rows, out->cols, (double)b->bytes_limit);
        lb__value_free(out);
        return LB_ERR_MODEL;
    }
    return LB_OK;
}

lb_status lb__expr_eval_budget(const lb_expr *e, lb_expr_lookup lookup, void *user,
                               lb_expr_budget *budget, lb_value *out, lb_expr_error *err)
{
    lb_expr_ctx c;
    lb_status rc;
    double work = 0;
    if (err) {
        err->offset = 0;
        err->message[0] = '\0';
    }
    value_clear(out);
    if (!e) {
        lb__expr_set_error(err, 0, "no expression");
        return LB_ERR_USAGE;
    }
    c.e = e;
    c.lookup = lookup;
    c.user = user;
    c.err = err;
    c.budget = budget;
    c.work = &work;
    c.end = -1;
    rc = lb__expr_eval_node(&c, e->root, out);
    if (rc == LB_OK) {
        rc = charge_bytes(budget, out, err);
    }
    /* Out of memory is reported as such; everything else the user wrote is a model error. */
    if (rc != LB_OK && rc != LB_ERR_NOMEM) {
        rc = LB_ERR_MODEL;
    }
    return rc;
}
