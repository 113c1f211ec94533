/*
 * The constructors a MATLAB user builds station lists and block matrices with: ranges a:b and
 * a:s:b, linspace, repmat, kron and diag. Each is MATLAB's (docs/format.md, "Ranges and
 * constructors"); each sizes its result through lb__expr_value_make, so a result as large as
 * 1:1e12 is refused by the budget (or the element limit) before anything is allocated.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "engine/core/size.h"
#include "engine/expr/expr_ast.h"

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

static int is_vector(const lb_value *v)
{
    return v->rows == 1 || v->cols == 1;
}

static int arg_offset(const lb_expr_ctx *c, int node, int k)
{
    int a = c->e->nodes[node].child;
    while (k-- > 0 && a >= 0 && c->e->nodes[a].next >= 0) {
        a = c->e->nodes[a].next;
    }
    return a >= 0 ? c->e->nodes[a].offset : c->e->nodes[node].offset;
}

/* A count (a repetition factor, a number of points) as a size: negative is 0, as in MATLAB;
 * one too large for size_t saturates, and the size checks then refuse it. */
static size_t count_of(double d)
{
    if (!(d > 0)) {
        return 0;
    }
    return d >= (double)SIZE_MAX ? SIZE_MAX : (size_t)d;
}

/* An integer scalar argument (a count, a diagonal number); what names it in the error. */
static lb_status integer_arg(const lb_expr_ctx *c, int offset, const lb_value *v, const char *what,
                             double *out)
{
    if (numel(v) != 1) {
        lb__expr_set_error(c->err, offset, "%s must be a scalar (got %dx%d)", what, v->rows,
                           v->cols);
        return LB_ERR_MODEL;
    }
    if (v->v[0] != floor(v->v[0]) || isinf(v->v[0])) {
        lb__expr_set_error(c->err, offset, "%s must be an integer (got %.17g)", what, v->v[0]);
        return LB_ERR_MODEL;
    }
    *out = v->v[0];
    return LB_OK;
}

/* ---- ranges ------------------------------------------------------------------------------ */

/* The number of intervals of a:s:b and its last element, by the algorithm of MathWorks'
 * colonop.m (the documented model of MATLAB's colon): consecutive integers and integer steps
 * are counted exactly; otherwise n = round((b - a) / s), less one when a + n s overshoots b by
 * more than tol = 2 eps max(|a|, |b|), so that 0:0.1:1 has 11 elements although 10 * 0.1 is not
 * exactly 1. A last element within tol of b is b itself. */
static double range_intervals(double a, double s, double b, double *last)
{
    double tol = 2.0 * DBL_EPSILON * fmax(fabs(a), fabs(b));
    double sig = s > 0 ? 1.0 : -1.0, n;
    if (a == floor(a) && s == 1.0) {
        n = floor(b) - a;
    } else if (a == floor(a) && s == floor(s)) {
        double q = floor(a / s), r = a - q * s;
        n = floor((b - r) / s) - floor((a - r) / s);
    } else {
        n = round((b - a) / s);
        if (sig * (a + n * s - b) > tol) {
            n -= 1.0;
        }
    }
    *last = a + n * s;
    if (sig * (*last - b) > -tol) {
        *last = b;
    }
    return n;
}

/* Fill the n + 1 elements from both ends, as colonop.m does: the first half a + i s, the second
 * last - i s, and for an even n the middle (a + last) / 2. The error does not grow along the
 * range, and the last element is exactly b when b is reached. */
static void range_fill(double a, double s, double last, size_t n, double *out)
{
    size_t k = n / 2, i;
    out[0] = a;
    out[n] = last;
    for (i = 1; i <= k; i++) {
        out[i] = a + (double)i * s;
        out[n - i] = last - (double)i * s;
    }
    if (n % 2 == 0) {
        double mid = (a + last) / 2.0;
        out[k] = isinf(mid) ? a / 2.0 + last / 2.0 : mid;
    }
}

lb_status lb__expr_eval_range(const lb_expr_ctx *c, int node, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    lb_value ops[3];
    int count = 0, k, empty = 0;
    double a, s, b, last, intervals;
    lb_status rc = LB_OK;
    memset(ops, 0, sizeof ops);
    for (k = n->child; k >= 0 && rc == LB_OK; k = c->e->nodes[k].next, count++) {
        rc = lb__expr_eval_node(c, k, &ops[count]);
        if (rc == LB_OK && numel(&ops[count]) > 1) {
            lb__expr_set_error(c->err, c->e->nodes[k].offset,
                               "the operands of ':' must be scalars (got %dx%d)", ops[count].rows,
                               ops[count].cols);
            rc = LB_ERR_MODEL;
        }
        if (rc == LB_OK && numel(&ops[count]) == 0) {
            empty = 1; /* MATLAB: an empty operand gives an empty range */
        }
    }
    if (rc != LB_OK || empty) {
        goto done;
    }
    a = ops[0].v[0];
    s = count == 3 ? ops[1].v[0] : 1.0;
    b = ops[count - 1].v[0];
    if (!isfinite(a) || !isfinite(s) || !isfinite(b)) {
        lb__expr_set_error(c->err, n->offset, "the operands of ':' must be finite (got %g:%g:%g)",
                           a, s, b);
        rc = LB_ERR_MODEL;
        goto done;
    }
    if (s == 0 || (a < b && s < 0) || (a > b && s > 0)) {
        empty = 1;
        goto done;
    }
    intervals = range_intervals(a, s, b, &last);
    if (intervals < 0) {
        empty = 1;
        goto done;
    }
    if (!(intervals + 1.0 <= LB_EXPR_MAX_ELEMENTS)) {
        /* Refused before anything is allocated: by the budget, naming its flag, else by the
         * element limit, with the count (which no size_t may hold: 0:1e-300:1). */
        rc = lb__expr_afford(c, intervals + 1.0, n->offset);
        if (rc == LB_OK) {
            lb__expr_set_error(c->err, n->offset,
                               "the range %g:%g:%g has %.15g elements, more than the %d of one "
                               "matrix",
                               a, s, b, intervals + 1.0, LB_EXPR_MAX_ELEMENTS);
            rc = LB_ERR_MODEL;
        }
        goto done;
    }
    rc = lb__expr_value_make(c, 1, count_of(intervals + 1.0), n->offset, out);
    if (rc == LB_OK) {
        range_fill(a, s, last, (size_t)out->cols - 1, out->v);
    }
done:
    if (rc == LB_OK && empty) {
        rc = lb__expr_value_make(c, 1, 0, n->offset, out);
    }
    for (k = 0; k < 3; k++) {
        lb__value_free(&ops[k]);
    }
    return rc;
}

/* ---- linspace, repmat, kron, diag -------------------------------------------------------- */

/* linspace(a, b) (100 points) and linspace(a, b, n): MATLAB's linspace.m, y_i = a + (i (b - a))
 * / (n - 1) for i = 0 .. n-1 with the ends exactly a and b; n < 1 gives 1x0 and n = 1 gives b.
 * When (b - a) (n - 2) overflows, the other orders of linspace.m avoid the infinity. */
static lb_status linspace(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    double a, b, points = 100.0, n1, d;
    size_t i, count;
    lb_status rc;
    for (int k = 0; k < n->n_child; k++) {
        if (numel(&args[k]) != 1) {
            lb__expr_set_error(c->err, arg_offset(c, node, k),
                               "the arguments of linspace must be scalars (got %dx%d)",
                               args[k].rows, args[k].cols);
            return LB_ERR_MODEL;
        }
        if (!isfinite(args[k].v[0])) {
            lb__expr_set_error(c->err, arg_offset(c, node, k),
                               "the arguments of linspace must be finite (got %g)", args[k].v[0]);
            return LB_ERR_MODEL;
        }
    }
    a = args[0].v[0];
    b = args[1].v[0];
    if (n->n_child == 3) {
        points = floor(args[2].v[0]);
    }
    count = count_of(points);
    rc = lb__expr_value_make(c, 1, count, n->offset, out);
    if (rc != LB_OK || count == 0) {
        return rc;
    }
    n1 = (double)(count - 1);
    d = b - a;
    for (i = 0; i + 1 < count; i++) {
        double k = (double)i;
        if (!isinf(d * (n1 - 1.0))) {
            out->v[i] = a + k * d / n1;
        } else if (isinf(d)) {
            out->v[i] = a + (b / n1) * k - (a / n1) * k;
        } else {
            out->v[i] = a + k * (d / n1);
        }
    }
    out->v[0] = a;
    out->v[count - 1] = b;
    return LB_OK;
}

/* repmat(A, n) (n x n copies), repmat(A, m, n) and repmat(A, [m n]): the tiles side by side. */
static lb_status repmat(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    const lb_value *A = &args[0];
    double m = 0, k = 0;
    size_t rows, cols, i, j;
    lb_status rc;
    if (n->n_child == 2 && numel(&args[1]) == 2) {
        lb_value first = {1, 1, args[1].v, NULL}, second = {1, 1, args[1].v + 1, NULL};
        rc = integer_arg(c, arg_offset(c, node, 1), &first, "a replication factor of repmat", &m);
        if (rc == LB_OK) {
            rc = integer_arg(c, arg_offset(c, node, 1), &second, "a replication factor of repmat",
                             &k);
        }
    } else {
        rc = integer_arg(c, arg_offset(c, node, 1), &args[1], "a replication factor of repmat", &m);
        k = m;
        if (rc == LB_OK && n->n_child == 3) {
            rc = integer_arg(c, arg_offset(c, node, 2), &args[2], "a replication factor of repmat",
                             &k);
        }
    }
    if (rc != LB_OK) {
        return rc;
    }
    lb__size_mul((size_t)A->rows, count_of(m), &rows); /* SIZE_MAX on overflow: refused below */
    lb__size_mul((size_t)A->cols, count_of(k), &cols);
    rc = lb__expr_value_make(c, rows, cols, n->offset, out);
    for (i = 0; rc == LB_OK && i < rows; i++) {
        for (j = 0; j < cols; j++) {
            out->v[i * cols + j] =
                A->v[(i % (size_t)A->rows) * (size_t)A->cols + j % (size_t)A->cols];
        }
    }
    return rc;
}

/* kron(A, B): the block matrix of the blocks A(i, j) B. */
static lb_status kron(const lb_expr_ctx *c, int node, const lb_value *A, const lb_value *B,
                      lb_value *out)
{
    size_t rows, cols, i, j, k, l;
    size_t br = (size_t)B->rows, bc = (size_t)B->cols;
    lb_status rc;
    lb__size_mul((size_t)A->rows, br, &rows);
    lb__size_mul((size_t)A->cols, bc, &cols);
    rc = lb__expr_value_make(c, rows, cols, c->e->nodes[node].offset, out);
    for (i = 0; rc == LB_OK && i < (size_t)A->rows; i++) {
        for (j = 0; j < (size_t)A->cols; j++) {
            double a = A->v[i * (size_t)A->cols + j];
            for (k = 0; k < br; k++) {
                for (l = 0; l < bc; l++) {
                    out->v[(i * br + k) * cols + j * bc + l] = a * B->v[k * bc + l];
                }
            }
        }
    }
    return rc;
}

/* diag(v, k): a vector on the k-th diagonal of a square matrix of size numel(v) + |k|;
 * diag(A, k): the column of A's k-th diagonal (k > 0 above the main one, < 0 below). */
static lb_status diag(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    const lb_value *x = &args[0];
    double kd = 0;
    long k, i, len, rows = x->rows, cols = x->cols;
    lb_status rc = LB_OK;
    if (n->n_child == 2) {
        rc = integer_arg(c, arg_offset(c, node, 1), &args[1], "the diagonal number of diag", &kd);
    }
    if (rc != LB_OK) {
        return rc;
    }
    if (numel(x) == 0) {
        return lb__expr_value_make(c, 0, 0, n->offset, out);
    }
    if (is_vector(x)) {
        /* |k| beyond any size saturates: the size check refuses it */
        size_t size = count_of((double)numel(x) + fabs(kd));
        long shift = fabs(kd) < LB_EXPR_MAX_ELEMENTS ? (long)fabs(kd) : 0;
        len = numel(x);
        rc = lb__expr_value_make(c, size, size, n->offset, out);
        for (i = 0; rc == LB_OK && i < len; i++) {
            long r = kd >= 0 ? i : i + shift, col = kd >= 0 ? i + shift : i;
            out->v[(size_t)r * size + (size_t)col] = x->v[i];
        }
        return rc;
    }
    /* A matrix: rows and cols are at most 4M, so a k beyond them gives the empty column. */
    k = fabs(kd) > (double)(rows + cols) ? (kd > 0 ? cols : -rows) : (long)kd;
    len = k >= 0 ? (rows < cols - k ? rows : cols - k) : (rows + k < cols ? rows + k : cols);
    if (len < 0) {
        len = 0;
    }
    rc = lb__expr_value_make(c, (size_t)len, 1, n->offset, out);
    for (i = 0; rc == LB_OK && i < len; i++) {
        long r = k >= 0 ? i : i - k, col = k >= 0 ? i + k : i;
        out->v[i] = x->v[r * cols + col];
    }
    return rc;
}

lb_status lb__expr_build(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    switch (c->e->nodes[node].fn) {
    case LB_FN_LINSPACE:
        return linspace(c, node, args, out);
    case LB_FN_REPMAT:
        return repmat(c, node, args, out);
    case LB_FN_KRON:
        return kron(c, node, &args[0], &args[1], out);
    default:
        return diag(c, node, args, out);
    }
}
