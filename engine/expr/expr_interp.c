/*
 * interp1: linear interpolation in a table, MATLAB's interp1(x, v, xq) (method 'linear') and
 * interp1(v, xq) (x = 1:numel(v)).
 *
 * x is a vector of distinct finite values, increasing or decreasing; v a vector of as many
 * values, or a matrix with one row per x whose columns are interpolated side by side. With a
 * vector v the result has the shape of xq; with a matrix v it is numel(xq) x columns(v). On the
 * interval [x_k, x_k+1] the value is v_k + t (v_k+1 - v_k), t = (xq - x_k) / (x_k+1 - x_k), and
 * exactly v_k at a breakpoint. A NaN query gives NaN, as in MATLAB.
 *
 * Outside [min x, max x] MATLAB's interp1 returns NaN unless asked to extrapolate. A NaN station
 * value or table entry would only be refused later, far from its cause (or not at all, inside a
 * sum), so here a query outside the table is an error naming it and the table's range.
 *
 * Cost: numel(x) for the checks plus, per query, a binary search and the interpolation, counted
 * before the work.
 */
#include <math.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

static int numel(const lb_value *v)
{
    return v->rows * v->cols;
}

static int is_vector(const lb_value *v)
{
    return v->rows == 1 || v->cols == 1;
}

/* The interval k (x[k] .. x[k+1] in increasing order of position) holding q, x increasing
 * when dir > 0, decreasing when dir < 0; q is within the table. */
static int find_interval(const double *x, int n, double q, int dir)
{
    int lo = 0, hi = n - 1; /* x[lo] <= q <= x[hi] in the direction of the table */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (dir > 0 ? x[mid] <= q : x[mid] >= q) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

static lb_status check_table(const lb_expr_ctx *c, int offset, const lb_value *x, int *dir)
{
    int n = numel(x), k;
    if (!is_vector(x) || n < 2) {
        lb__expr_set_error(c->err, offset,
                           "interp1 needs a vector of at least 2 sample points (got %dx%d)",
                           x->rows, x->cols);
        return LB_ERR_MODEL;
    }
    *dir = x->v[1] > x->v[0] ? 1 : -1;
    for (k = 0; k < n; k++) {
        if (!isfinite(x->v[k])) {
            lb__expr_set_error(c->err, offset,
                               "the sample points of interp1 must be finite (element %d is %g)",
                               k + 1, x->v[k]);
            return LB_ERR_MODEL;
        }
        if (k > 0 && !(*dir > 0 ? x->v[k] > x->v[k - 1] : x->v[k] < x->v[k - 1])) {
            lb__expr_set_error(c->err, offset,
                               "the sample points of interp1 must be strictly monotonic "
                               "(element %d = %.17g follows %.17g)",
                               k + 1, x->v[k], x->v[k - 1]);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

lb_status lb__expr_interp1(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out)
{
    const lb_expr_node *n = &c->e->nodes[node];
    int a0 = n->child, a1 = c->e->nodes[a0].next;
    int aq = n->n_child == 3 ? c->e->nodes[a1].next : a1;
    const lb_value *v = n->n_child == 3 ? &args[1] : &args[0];
    const lb_value *xq = n->n_child == 3 ? &args[2] : &args[1];
    lb_value implicit = {0, 0, NULL, NULL};
    const lb_value *x = &args[0];
    int vec = is_vector(v), len = numel(x), cols, nq = numel(xq), dir = 1, q, j;
    double lo, hi;
    lb_status rc;
    if (n->n_child == 2) {
        /* interp1(v, xq): the sample points are 1:numel(v) (a column v: 1:rows). */
        int m = is_vector(v) ? numel(v) : v->rows;
        rc = lb__expr_value_make(c, 1, (size_t)m, n->offset, &implicit);
        for (j = 0; rc == LB_OK && j < m; j++) {
            implicit.v[j] = j + 1;
        }
        if (rc != LB_OK) {
            return rc;
        }
        x = &implicit;
        len = m;
    }
    rc = check_table(c, c->e->nodes[a0].offset, x, &dir);
    if (rc == LB_OK && (vec ? numel(v) != len : v->rows != len)) {
        lb__expr_set_error(c->err, c->e->nodes[n->n_child == 3 ? a1 : a0].offset,
                           "interp1 needs one value per sample point: %d points, values %dx%d", len,
                           v->rows, v->cols);
        rc = LB_ERR_MODEL;
    }
    cols = vec ? 1 : v->cols;
    if (rc == LB_OK) {
        /* log2(len) + 2 per query and column: the search and the interpolation */
        rc = lb__expr_charge(c, (double)len + (double)nq * (double)cols * (log2((double)len) + 2.0),
                             n->offset);
    }
    lo = rc == LB_OK ? fmin(x->v[0], x->v[len - 1]) : 0.0;
    hi = rc == LB_OK ? fmax(x->v[0], x->v[len - 1]) : 0.0;
    for (q = 0; rc == LB_OK && q < nq; q++) {
        if (xq->v[q] < lo || xq->v[q] > hi) {
            lb__expr_set_error(c->err, c->e->nodes[aq].offset,
                               "interp1: the query %.17g is outside the table [%.17g, %.17g] "
                               "(limber does not extrapolate; clamp the query with min and max "
                               "or extend the table)",
                               xq->v[q], lo, hi);
            rc = LB_ERR_MODEL;
        }
    }
    if (rc == LB_OK) {
        rc = vec ? lb__expr_value_make(c, (size_t)xq->rows, (size_t)xq->cols, n->offset, out)
                 : lb__expr_value_make(c, (size_t)nq, (size_t)cols, n->offset, out);
    }
    for (q = 0; rc == LB_OK && q < nq; q++) {
        /* queries in row-major storage order: for a vector v the result has xq's layout, for a
         * matrix v row q is the q-th query in column-major (MATLAB) order */
        int src = vec ? q : (q % xq->rows) * xq->cols + q / xq->rows;
        double s = xq->v[src];
        int k = isnan(s) ? 0 : find_interval(x->v, len, s, dir);
        double t = (s - x->v[k]) / (x->v[k + 1] - x->v[k]);
        for (j = 0; j < cols; j++) {
            double y0 = vec ? v->v[k] : v->v[k * cols + j];
            double y1 = vec ? v->v[k + 1] : v->v[(k + 1) * cols + j];
            double y = s == x->v[k + 1] ? y1 : s == x->v[k] ? y0 : y0 + t * (y1 - y0);
            out->v[vec ? q : q * cols + j] = isnan(s) ? NAN : y;
        }
    }
    lb__value_free(&implicit);
    return rc;
}
