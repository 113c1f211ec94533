/* Step: before until the step time, after from then on; before and after broadcast. The step
 * time is a time event: every solver lands on it, and the piece comes from t_major, so no trial
 * point of the step before it sees the value after it. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_TIME = 0, P_BEFORE, P_AFTER };

static lb_status step_setup(lb_setup *s)
{
    int nb = lb__core_numel(&s->params[P_BEFORE]), na = lb__core_numel(&s->params[P_AFTER]);
    int width = nb > na ? nb : na;
    if (lb__core_numel(&s->params[P_TIME]) != 1) {
        return lb__core_fail(s->host, "parameter 'time' must be a scalar");
    }
    if (width == 0) {
        return lb__core_fail(s->host, "parameters 'before' and 'after' must not be empty");
    }
    if (lb__core_check_bcast(s, P_BEFORE, width) != LB_OK ||
        lb__core_check_bcast(s, P_AFTER, width) != LB_OK) {
        return LB_ERROR;
    }
    s->out_width[0] = width;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status step_outputs(lb_block *b)
{
    const lb_param *level =
        b->t_major < b->params[P_TIME].v[0] ? &b->params[P_BEFORE] : &b->params[P_AFTER];
    for (int i = 0; i < b->out_width[0]; i++) {
        b->y[0][i] = lb__core_bcast(level, i);
    }
    return LB_OK;
}

static double step_next_event(const lb_block *b, double t)
{
    double at = b->params[P_TIME].v[0];
    return at > t ? at : INFINITY;
}

static const lb_ext_time_events step_events = {sizeof step_events, step_next_event};

static const void *step_extension(const char *name)
{
    return strcmp(name, LB_EXT_TIME_EVENTS) == 0 ? &step_events : NULL;
}

static const lb_port_decl step_out[] = {
    {"y", "'before' for t < time, 'after' for t >= time."},
};

static const lb_param_decl step_params[] = {
    {"time", LB_PARAM_REAL, "0", "Step time (s)."},
    {"before", LB_PARAM_REAL, "0", "Output before the step: a scalar or a vector."},
    {"after", LB_PARAM_REAL, "1", "Output from the step time on: a scalar or a vector."},
};

const lb_block_type lb_block_Step = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Step",
    .version = 1,
    .doc = "A step in time: y = before for t < time and y = after for t >= time. before and after "
           "may be vectors; a scalar broadcasts to the width of the other. The step time is a "
           "time event: every solver, fixed-step ones included, ends a step exactly there, and "
           "the new value is seen from that major step on, never by a stage of the step before "
           "(docs/design.md, \"Time events\").",
    .n_inputs = 0,
    .outputs = step_out,
    .n_outputs = 1,
    .params = step_params,
    .n_params = 3,
    .setup = step_setup,
    .output = step_outputs,
    .extension = step_extension,
};
