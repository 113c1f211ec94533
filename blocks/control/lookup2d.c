/*
 * Lookup2D: z = table(x, y), bilinear between breakpoints and clamped at the edges (no
 * extrapolation), elementwise over its two inputs (a scalar input broadcasts).
 */
#include "blocks/control/control.h"

enum { P_X = 0, P_Y, P_TABLE };

static lb_status lookup2d_setup(lb_setup *s)
{
    const lb_param *t = &s->params[P_TABLE];
    int nx, ny;
    if (lb__core_check_increasing(s, P_X) != LB_OK || lb__core_check_increasing(s, P_Y) != LB_OK) {
        return LB_ERROR;
    }
    nx = lb__core_numel(&s->params[P_X]);
    ny = lb__core_numel(&s->params[P_Y]);
    if (t->rows != nx || t->cols != ny) {
        return lb__core_fail(s->host,
                             "parameter 'table' must be %d x %d (a row per x breakpoint, a column "
                             "per y breakpoint), got %d x %d",
                             nx, ny, t->rows, t->cols);
    }
    for (int k = 0; k < nx * ny; k++) {
        if (!isfinite(t->v[k])) {
            return lb__core_fail(s->host, "parameter 'table' must be finite");
        }
    }
    s->out_width[0] = lb__core_broadcast_width(s);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status lookup2d_outputs(lb_block *b)
{
    const lb_param *x = &b->params[P_X], *y = &b->params[P_Y];
    const double *t = b->params[P_TABLE].v;
    int nx = lb__core_numel(x), ny = lb__core_numel(y);
    for (int i = 0; i < b->out_width[0]; i++) {
        double fx, fy;
        int kx = lb__core_locate(x->v, nx, b->u[0][b->in_width[0] > 1 ? i : 0], &fx);
        int ky = lb__core_locate(y->v, ny, b->u[1][b->in_width[1] > 1 ? i : 0], &fy);
        /* Along x in columns ky and ky + 1, then along y; a clamped or exact coordinate has
         * frac 0 and never reads past the table. */
        double z0 = lb__core_lerp(t + ky, ny, kx, fx);
        double z = z0;
        if (fy > 0.0) {
            double z1 = lb__core_lerp(t + ky + 1, ny, kx, fx);
            z = z0 + fy * (z1 - z0);
        }
        b->y[0][i] = z;
    }
    return LB_OK;
}

static const lb_port_decl lookup2d_in[] = {
    {"u1", "The first coordinate (the rows of the table)."},
    {"u2", "The second coordinate (the columns)."},
};
static const lb_port_decl lookup2d_out[] = {{"y", "The table value at (u1, u2), elementwise."}};

static const lb_param_decl lookup2d_params[] = {
    {"x", LB_PARAM_REAL, "[0 1]", "Breakpoints of u1: a strictly increasing vector (n)."},
    {"y", LB_PARAM_REAL, "[0 1 2]", "Breakpoints of u2: a strictly increasing vector (m)."},
    {"table", LB_PARAM_REAL, "[0 1 2; 1 2 4]", "Values, n x m: table(i, j) at (x(i), y(j))."},
};

const lb_block_type lb_block_Lookup2D = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Lookup2D",
    .version = 1,
    .doc = "Two-dimensional table lookup: bilinear interpolation of table (n x m) over the "
           "breakpoints x (for u1) and y (for u2), clamped to the table's edges outside them "
           "(no extrapolation). Elementwise over the inputs; a scalar input broadcasts.",
    .inputs = lookup2d_in,
    .n_inputs = 2,
    .outputs = lookup2d_out,
    .n_outputs = 1,
    .params = lookup2d_params,
    .n_params = 3,
    .setup = lookup2d_setup,
    .output = lookup2d_outputs,
};
