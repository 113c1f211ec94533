/*
 * ScheduledTransferFcn: num(s; sigma) / den(s; sigma), a transfer function whose coefficients
 * are interpolated linearly between breakpoints of time or of a scheduling input and held
 * beyond the ends. Row r of num and den is the transfer function at breakpoint r.
 *
 * The realization is one controllable canonical form for every sigma (docs/control-blocks.md):
 *   x0' = u - a1(sigma) x0 - ... - an(sigma) x(n-1),  xk' = x(k-1),
 *   y   = c(sigma) x + d(sigma) u,
 * with a = den(2..)/den(1), d = num(1)/den(1) (when deg num = deg den), c = num(2..)/den(1) - a d,
 * computed from the interpolated num and den rows. The state x is the same vector whatever the
 * coefficients, so it stays continuous while they change and the output only moves as fast as
 * the coefficients do; at a breakpoint the block is exactly TransferFcn with that row. Another
 * realization (modal, observable) would give the same transfer function at each frozen sigma but
 * a different time-varying system, and realizations computed separately at each sigma (a
 * balanced one, say) can flip signs of states between neighbouring sigmas.
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_BREAK = 0, P_NUM, P_DEN, P_SCHED };
enum { MAX_ORDER = 32 };

static const char *const scheds[] = {"time", "input"};

/* The frozen canonical coefficients at sigma, and their derivatives in sigma. */
typedef struct frozen {
    int n, has_d;
    double a[MAX_ORDER], c[MAX_ORDER], d;
    double da[MAX_ORDER], dc[MAX_ORDER], dd;
} frozen;

static int on_input(const lb_param *p)
{
    return strcmp(p[P_SCHED].str, "input") == 0;
}

/* Numerator padded on the left to the denominator's length. */
static double num_at(const lb_param *num, int nd, int r, int i)
{
    int j = i - (nd - num->cols);
    return j >= 0 ? num->v[(size_t)r * (size_t)num->cols + (size_t)j] : 0.0;
}

static int has_feedthrough(const lb_param *num, const lb_param *den)
{
    if (num->cols != den->cols) {
        return 0;
    }
    for (int r = 0; r < num->rows; r++) {
        if (num->v[(size_t)r * (size_t)num->cols] != 0.0) {
            return 1;
        }
    }
    return 0;
}

static lb_status scheduled_tf_setup(lb_setup *s)
{
    const lb_param *p = s->params, *num = &p[P_NUM], *den = &p[P_DEN];
    int n, sched = lb__ctl_choice(s, P_SCHED, scheds, 2);
    if (sched < 0 || lb__core_check_increasing(s, P_BREAK) != LB_OK) {
        return LB_ERROR;
    }
    n = lb__core_numel(&p[P_BREAK]);
    if (num->rows != n || den->rows != n || num->cols < 1 || den->cols < 1) {
        return lb__core_fail(s->host,
                             "parameters 'num' and 'den' must have one row per breakpoint (%d), "
                             "got %d x %d and %d x %d",
                             n, num->rows, num->cols, den->rows, den->cols);
    }
    if (num->cols > den->cols) {
        return lb__core_fail(s->host,
                             "improper transfer function: 'num' has more columns (%d) "
                             "than 'den' (%d)",
                             num->cols, den->cols);
    }
    if (den->cols - 1 > MAX_ORDER) {
        return lb__core_fail(s->host, "order %d exceeds the largest scheduled order %d",
                             den->cols - 1, MAX_ORDER);
    }
    for (int r = 0; r < n; r++) {
        double lead = den->v[(size_t)r * (size_t)den->cols];
        /* Interpolation must never pass through a zero leading coefficient. */
        if (!(lead * den->v[0] > 0.0)) {
            return lb__core_fail(s->host,
                                 "the leading coefficient of 'den' must be nonzero and of "
                                 "one sign in every row (row %d has %g)",
                                 r + 1, lead);
        }
    }
    for (int k = 0; k < lb__core_numel(num) + lb__core_numel(den); k++) {
        double v = k < lb__core_numel(num) ? num->v[k] : den->v[k - lb__core_numel(num)];
        if (!isfinite(v)) {
            return lb__core_fail(s->host, "parameters 'num' and 'den' must be finite");
        }
    }
    s->n_in = 1 + sched;
    if (s->n_in > s->in_cap) {
        return LB_OK;
    }
    for (int i = 0; i < s->n_in; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    s->out_width[0] = 1;
    s->feedthrough[0] = (unsigned char)has_feedthrough(num, den);
    if (sched) {
        s->feedthrough[1] = 1;
    }
    s->n_cstates = den->cols - 1;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status scheduled_tf_init(lb_block *b)
{
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = 0.0;
        }
    }
    return LB_OK;
}

/* Interpolate the rows at sigma, then normalize as lb__core_tf_realize does, with the quotient
 * rule for the derivatives (zero on a time schedule). */
static frozen frozen_at(const lb_block *b)
{
    const lb_param *p = b->params, *num = &p[P_NUM], *den = &p[P_DEN];
    const int nd = den->cols, rows = den->rows;
    const double *x = p[P_BREAK].v;
    double s = on_input(p) ? b->u[1][0] : b->t, frac;
    int k = lb__core_locate(x, rows, s, &frac);
    int inside = k < rows - 1 && s > x[0];
    double dfrac = inside ? 1.0 / (x[k + 1] - x[k]) : 0.0;
    double nv[MAX_ORDER + 1], dv[MAX_ORDER + 1], dnv[MAX_ORDER + 1], ddv[MAX_ORDER + 1];
    frozen f;
    if (!on_input(p)) {
        dfrac = 0.0;
    }
    for (int i = 0; i < nd; i++) {
        double n0 = num_at(num, nd, k, i), d0 = den->v[(size_t)k * (size_t)nd + (size_t)i];
        double n1 = inside ? num_at(num, nd, k + 1, i) : n0;
        double d1 = inside ? den->v[(size_t)(k + 1) * (size_t)nd + (size_t)i] : d0;
        nv[i] = frac > 0.0 ? n0 + frac * (n1 - n0) : n0;
        dv[i] = frac > 0.0 ? d0 + frac * (d1 - d0) : d0;
        dnv[i] = (n1 - n0) * dfrac;
        ddv[i] = (d1 - d0) * dfrac;
    }
    f.n = nd - 1;
    f.has_d = has_feedthrough(num, den);
    f.d = f.has_d ? nv[0] / dv[0] : 0.0;
    f.dd = f.has_d ? (dnv[0] * dv[0] - nv[0] * ddv[0]) / (dv[0] * dv[0]) : 0.0;
    for (int i = 0; i < f.n; i++) {
        double bi = nv[i + 1] / dv[0];
        double dbi = (dnv[i + 1] * dv[0] - nv[i + 1] * ddv[0]) / (dv[0] * dv[0]);
        f.a[i] = dv[i + 1] / dv[0];
        f.da[i] = (ddv[i + 1] * dv[0] - dv[i + 1] * ddv[0]) / (dv[0] * dv[0]);
        f.c[i] = bi - f.a[i] * f.d;
        f.dc[i] = dbi - f.da[i] * f.d - f.a[i] * f.dd;
    }
    return f;
}

static lb_status scheduled_tf_outputs(lb_block *b)
{
    frozen f = frozen_at(b);
    double y = 0.0;
    for (int i = 0; i < f.n; i++) {
        y += f.c[i] * b->x[i];
    }
    if (f.has_d) {
        y += f.d * b->u[0][0];
    }
    b->y[0][0] = y;
    return LB_OK;
}

static lb_status scheduled_tf_derivatives(lb_block *b)
{
    frozen f = frozen_at(b);
    double d0 = b->u[0][0];
    for (int i = 0; i < f.n; i++) {
        d0 -= f.a[i] * b->x[i];
    }
    for (int i = f.n - 1; i > 0; i--) {
        b->dx[i] = b->x[i - 1];
    }
    if (f.n > 0) {
        b->dx[0] = d0;
    }
    return LB_OK;
}

/* The frozen canonical model; scheduled on an input, also the column of d/d(sigma). */
static lb_status scheduled_tf_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                       double *dydu)
{
    frozen f = frozen_at(b);
    const int n = f.n, m = b->n_in;
    double dfs = 0.0, dys = f.dd * b->u[0][0];
    for (int i = 0; i < n; i++) {
        dfs -= f.da[i] * b->x[i];
        dys += f.dc[i] * b->x[i];
    }
    for (int i = 0; dfdx && i < n; i++) {
        for (int j = 0; j < n; j++) {
            dfdx[i * n + j] = i == 0 ? -f.a[j] : (j == i - 1 ? 1.0 : 0.0);
        }
    }
    for (int i = 0; dfdu && i < n; i++) {
        dfdu[i * m] = i == 0 ? 1.0 : 0.0;
        if (m > 1) {
            dfdu[i * m + 1] = i == 0 ? dfs : 0.0;
        }
    }
    for (int j = 0; dydx && j < n; j++) {
        dydx[j] = f.c[j];
    }
    if (dydu) {
        dydu[0] = f.has_d ? f.d : 0.0;
        if (m > 1) {
            dydu[1] = dys;
        }
    }
    return LB_OK;
}

static double scheduled_tf_next_event(const lb_block *b, double t)
{
    const lb_param *x = &b->params[P_BREAK];
    if (on_input(b->params)) {
        return INFINITY;
    }
    for (int r = 0; r < lb__core_numel(x); r++) {
        if (x->v[r] > t) {
            return x->v[r];
        }
    }
    return INFINITY;
}

static const lb_ext_jacobian scheduled_tf_jac = {sizeof scheduled_tf_jac, scheduled_tf_jacobian};
static const lb_ext_time_events scheduled_tf_events = {sizeof scheduled_tf_events,
                                                       scheduled_tf_next_event};

static const void *scheduled_tf_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &scheduled_tf_events;
    }
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &scheduled_tf_jac : NULL;
}

static const lb_port_decl scheduled_tf_in[] = {
    {"u", "Scalar input (u1); with schedule=\"input\" the scalar scheduling variable is u2."},
};
static const lb_port_decl scheduled_tf_out[] = {{"y", "Scalar output."}};

static const lb_param_decl scheduled_tf_params[] = {
    {"breakpoints", LB_PARAM_REAL, "[0 1]",
     "Values of the scheduling variable (strictly increasing) where the coefficients are given."},
    {"num", LB_PARAM_REAL, "[1; 2]",
     "Numerator coefficients in descending powers of s, one row per breakpoint (shorter rows "
     "than den are padded on the left)."},
    {"den", LB_PARAM_REAL, "[1 1; 1 2]",
     "Denominator coefficients in descending powers of s, one row per breakpoint; the leading "
     "ones nonzero and of one sign."},
    {"schedule", LB_PARAM_STRING, "time",
     "\"time\": the coefficients follow the simulation time; \"input\": the second input."},
};

const lb_block_type lb_block_ScheduledTransferFcn = {
    LB_BLOCK_TYPE_HEADER,
    .name = "ScheduledTransferFcn",
    .version = 1,
    .doc = "A SISO transfer function num(s)/den(s) whose coefficients (one row per breakpoint) "
           "are interpolated linearly over time or over a scheduling input, held beyond the "
           "ends. Realized in one controllable canonical form whose state is kept as the "
           "coefficients change, so the state is continuous and at a breakpoint the block is "
           "exactly TransferFcn with that row. Order at most 32. Linearized at an instant of a "
           "time schedule it is the frozen transfer function; scheduled on an input the "
           "Jacobian also has the coefficients' slope. Inputs: u (with schedule=\"input\": u1 "
           "the signal, u2 the scheduling variable). See docs/control-blocks.md.",
    .inputs = scheduled_tf_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = scheduled_tf_out,
    .n_outputs = 1,
    .params = scheduled_tf_params,
    .n_params = 4,
    .setup = scheduled_tf_setup,
    .init = scheduled_tf_init,
    .output = scheduled_tf_outputs,
    .derivatives = scheduled_tf_derivatives,
    .extension = scheduled_tf_extension,
};
