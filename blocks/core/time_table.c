/* TimeTable: a signal given as samples in time, linearly interpolated and held beyond the ends. */
#include "blocks/core/core.h"
#include "blocks/core/time_events.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_TIMES = 0, P_VALUES };

/* Output width of a table of n samples: 1 for a vector of n values, m for an n x m matrix;
 * 0 when values fits neither. */
static int table_width(const lb_param *values, int n)
{
    if (lb__core_is_vector(values) && lb__core_numel(values) == n) {
        return 1;
    }
    return values->rows == n && values->cols > 0 ? values->cols : 0;
}

static lb_status time_table_setup(lb_setup *s)
{
    const lb_param *values = &s->params[P_VALUES];
    int n, width;
    if (lb__core_check_increasing(s, P_TIMES) != LB_OK) {
        return LB_ERROR;
    }
    n = lb__core_numel(&s->params[P_TIMES]);
    width = table_width(values, n);
    if (width == 0) {
        return lb__core_fail(s->host,
                             "parameter 'values' must be a vector of %d elements or a %d x m "
                             "matrix (one row per time), got %d x %d",
                             n, n, values->rows, values->cols);
    }
    s->out_width[0] = width;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status time_table_outputs(lb_block *b)
{
    const lb_param *times = &b->params[P_TIMES];
    const double *v = b->params[P_VALUES].v;
    int width = b->out_width[0];
    double frac;
    int k = lb__core_locate(times->v, lb__core_numel(times), b->t, &frac);
    for (int j = 0; j < width; j++) {
        b->y[0][j] = lb__core_lerp(v + j, width, k, frac);
    }
    return LB_OK;
}

/* The breakpoints are time events: no step straddles a change of slope. */
static double time_table_next_event(const lb_block *b, double t)
{
    const lb_param *times = &b->params[P_TIMES];
    return lb__core_next_sorted(times->v, lb__core_numel(times), t);
}

static const lb_ext_time_events time_table_events = {sizeof time_table_events,
                                                     time_table_next_event};

static const void *time_table_extension(const char *name)
{
    return strcmp(name, LB_EXT_TIME_EVENTS) == 0 ? &time_table_events : NULL;
}

static const lb_port_decl time_table_out[] = {
    {"y", "The table interpolated at t: a scalar, or a row of 'values' when it is a matrix."},
};

static const lb_param_decl time_table_params[] = {
    {"times", LB_PARAM_REAL, NULL, "Sample times (s): a strictly increasing vector of n values."},
    {"values", LB_PARAM_REAL, NULL,
     "Samples: a vector of n values (scalar output), or an n x m matrix whose row k is the output "
     "at times(k) (output width m)."},
};

const lb_block_type lb_block_TimeTable = {
    LB_BLOCK_TYPE_HEADER,
    .name = "TimeTable",
    .version = 1,
    .doc = "A signal given by samples in time: linear interpolation between the sample times, "
           "held at the first value before times(1) and at the last after times(n). The sample "
           "is found by binary search. The sample times are time events: every solver ends a step "
           "exactly on them.",
    .n_inputs = 0,
    .outputs = time_table_out,
    .n_outputs = 1,
    .params = time_table_params,
    .n_params = 2,
    .setup = time_table_setup,
    .output = time_table_outputs,
    .extension = time_table_extension,
};
