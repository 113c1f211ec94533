/*
 * ScheduledGain: y = K(s) u elementwise, the gain interpolated linearly in a schedule over the
 * simulation time or over a scheduling input s, held beyond the ends. The schedule is given as
 * breakpoints with one gain (or one row of gains, one per element) each, or read from a CSV
 * table file: rows "breakpoint, gain[, gain ...]".
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_BREAK = 0, P_GAINS, P_SCHED, P_FILE };

static const char *const scheds[] = {"time", "input"};

typedef struct gain_work {
    int rows, cols, on_input;
    double table[]; /* rows x (1 + cols) */
} gain_work;

static int from_file(const lb_param *p)
{
    return p[P_FILE].str[0] != '\0';
}

/* The schedule's shape: rows breakpoints, cols gains per breakpoint (1: one gain for every
 * element). */
static lb_status shape(const lb_setup *s, int *rows, int *cols)
{
    const lb_param *p = s->params, *g = &p[P_GAINS];
    int n;
    if (from_file(p)) {
        if (p[P_BREAK].given || p[P_GAINS].given) {
            return lb__core_fail(s->host, "give the schedule either as 'breakpoints' and 'gains' "
                                          "or as 'table_file', not both");
        }
        *cols = 0;
        return lb__ctl_read_csv(s->host, p[P_FILE].str, rows, cols, NULL, 0);
    }
    if (lb__core_check_increasing(s, P_BREAK) != LB_OK) {
        return LB_ERROR;
    }
    n = lb__core_numel(&p[P_BREAK]);
    if (lb__core_is_vector(g) && lb__core_numel(g) == n) {
        *rows = n;
        *cols = 1;
    } else if (g->rows == n && g->cols > 1) {
        *rows = n;
        *cols = g->cols;
    } else {
        return lb__core_fail(s->host,
                             "parameter 'gains' must have one value per breakpoint (%d) or be a "
                             "%d x width matrix (a row of gains per breakpoint), got %d x %d",
                             n, n, g->rows, g->cols);
    }
    for (int k = 0; k < lb__core_numel(g); k++) {
        if (!isfinite(g->v[k])) {
            return lb__core_fail(s->host, "parameter 'gains' must be finite");
        }
    }
    return LB_OK;
}

static lb_status scheduled_gain_setup(lb_setup *s)
{
    int rows, cols, sched = lb__ctl_choice(s, P_SCHED, scheds, 2), width;
    if (sched < 0 || shape(s, &rows, &cols) != LB_OK) {
        return LB_ERROR;
    }
    width = cols > 1 ? cols : s->in_width[0];
    s->n_in = 1 + sched;
    if (s->n_in > s->in_cap) {
        return LB_OK;
    }
    if (s->final && s->in_width[0] != width) {
        s->in_width[0] = width;
    }
    if (sched && s->final && s->in_width[1] != 1) {
        s->in_width[1] = 1;
    }
    s->out_width[0] = width;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    s->work_size = sizeof(gain_work) + (size_t)rows * (1 + (size_t)cols) * sizeof(double);
    return LB_OK;
}

static lb_status scheduled_gain_init(lb_block *b)
{
    gain_work *w = b->work;
    const lb_param *p = b->params;
    w->on_input = strcmp(p[P_SCHED].str, "input") == 0;
    if (from_file(p)) {
        int rows = (int)((b->work_size - sizeof(gain_work)) / sizeof(double));
        int r = 0, c = 0;
        if (lb__ctl_read_csv(b->host, p[P_FILE].str, &r, &c, NULL, 0) != LB_OK) {
            return LB_ERROR;
        }
        if (r * (1 + c) != rows) {
            return lb_block_fail(b->host, "table file '%s' changed after the diagram was compiled",
                                 p[P_FILE].str);
        }
        w->rows = r;
        w->cols = c;
        return lb__ctl_read_csv(b->host, p[P_FILE].str, &r, &c, w->table, w->rows);
    }
    w->rows = lb__core_numel(&p[P_BREAK]);
    w->cols = lb__core_numel(&p[P_GAINS]) / w->rows;
    for (int r = 0; r < w->rows; r++) {
        double *row = w->table + (size_t)r * (1 + (size_t)w->cols);
        row[0] = p[P_BREAK].v[r];
        for (int j = 0; j < w->cols; j++) {
            row[1 + j] = p[P_GAINS].v[(size_t)r * (size_t)w->cols + (size_t)j];
        }
    }
    return LB_OK;
}

static double sched_var(const lb_block *b, const gain_work *w)
{
    return w->on_input ? b->u[1][0] : b->t;
}

static lb_status scheduled_gain_outputs(lb_block *b)
{
    const gain_work *w = b->work;
    lb__ctl_point pt = lb__ctl_locate(w->table, w->rows, w->cols, sched_var(b, w));
    for (int i = 0; i < b->out_width[0]; i++) {
        double k = lb__ctl_value(w->table, w->cols, &pt, w->cols > 1 ? i : 0, NULL);
        b->y[0][i] = k * b->u[0][i];
    }
    return LB_OK;
}

/* dy/du = K(s) (the frozen gain); dy/ds = K'(s) u when scheduled on an input. */
static lb_status scheduled_gain_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                         double *dydu)
{
    const gain_work *w = b->work;
    int n = b->out_width[0], m = n + (w->on_input ? 1 : 0);
    lb__ctl_point pt = lb__ctl_locate(w->table, w->rows, w->cols, sched_var(b, w));
    (void)dfdx;
    (void)dfdu;
    (void)dydx;
    for (int i = 0; dydu && i < n; i++) {
        double slope, k = lb__ctl_value(w->table, w->cols, &pt, w->cols > 1 ? i : 0, &slope);
        for (int j = 0; j < m; j++) {
            dydu[i * m + j] = j == i ? k : (j == n ? slope * b->u[0][i] : 0.0);
        }
    }
    return LB_OK;
}

static double scheduled_gain_next_event(const lb_block *b, double t)
{
    const gain_work *w = b->work;
    for (int r = 0; !w->on_input && r < w->rows; r++) {
        double x = w->table[(size_t)r * (1 + (size_t)w->cols)];
        if (x > t) {
            return x;
        }
    }
    return INFINITY;
}

static const lb_ext_jacobian scheduled_gain_jac = {sizeof scheduled_gain_jac,
                                                   scheduled_gain_jacobian};
static const lb_ext_time_events scheduled_gain_events = {sizeof scheduled_gain_events,
                                                         scheduled_gain_next_event};

static const void *scheduled_gain_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &scheduled_gain_events;
    }
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &scheduled_gain_jac : NULL;
}

static const lb_port_decl scheduled_gain_in[] = {
    {"u", "The signal (u1); with schedule=\"input\" the scalar scheduling variable is u2."},
};
static const lb_port_decl scheduled_gain_out[] = {{"y", "K(s) u, elementwise."}};

static const lb_param_decl scheduled_gain_params[] = {
    {"breakpoints", LB_PARAM_REAL, "[0 1]",
     "Values of the scheduling variable (strictly increasing) where the gains are given."},
    {"gains", LB_PARAM_REAL, "[1 2]",
     "One gain per breakpoint, or a matrix with a row of gains (one per element) per "
     "breakpoint."},
    {"schedule", LB_PARAM_STRING, "time",
     "\"time\": the gain follows the simulation time; \"input\": the second input."},
    {"table_file", LB_PARAM_STRING, "",
     "A CSV file (relative to the diagram's folder) with rows breakpoint, gain[, gain ...], "
     "instead of 'breakpoints' and 'gains'."},
};

const lb_block_type lb_block_ScheduledGain = {
    LB_BLOCK_TYPE_HEADER,
    .name = "ScheduledGain",
    .version = 1,
    .doc = "A gain scheduled over time or over a scheduling input: y = K(s) u elementwise, K "
           "interpolated linearly between breakpoints and held beyond the ends. At a breakpoint "
           "it is the fixed Gain of that row. The schedule is given in the diagram or read from "
           "a CSV table_file. Scheduled on time the breakpoints are time events; the Jacobian "
           "is the frozen gain (plus K'(s) u for the scheduling input). Inputs: u (with "
           "schedule=\"input\": u1 the signal, u2 the scheduling variable). See "
           "docs/control-blocks.md.",
    .inputs = scheduled_gain_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = scheduled_gain_out,
    .n_outputs = 1,
    .params = scheduled_gain_params,
    .n_params = 4,
    .setup = scheduled_gain_setup,
    .init = scheduled_gain_init,
    .output = scheduled_gain_outputs,
    .extension = scheduled_gain_extension,
};
