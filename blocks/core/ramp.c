/* Ramp: y = initial + slope * max(0, t - start), elementwise with broadcast. The start times are
 * time events, so no step straddles the kink. */
#include "blocks/core/core.h"
#include "blocks/core/time_events.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_SLOPE = 0, P_START, P_INITIAL };

static lb_status ramp_setup(lb_setup *s)
{
    int width = 0;
    for (int k = P_SLOPE; k <= P_INITIAL; k++) {
        int n = lb__core_numel(&s->params[k]);
        if (n == 0) {
            return lb__core_fail(s->host, "parameter '%s' must not be empty",
                                 s->type->params[k].name);
        }
        width = n > width ? n : width;
    }
    for (int k = P_SLOPE; k <= P_INITIAL; k++) {
        if (lb__core_check_bcast(s, k, width) != LB_OK) {
            return LB_ERROR;
        }
    }
    s->out_width[0] = width;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status ramp_outputs(lb_block *b)
{
    const lb_param *p = b->params;
    for (int i = 0; i < b->out_width[0]; i++) {
        double elapsed = b->t - lb__core_bcast(&p[P_START], i);
        b->y[0][i] = lb__core_bcast(&p[P_INITIAL], i) +
                     (elapsed > 0.0 ? lb__core_bcast(&p[P_SLOPE], i) * elapsed : 0.0);
    }
    return LB_OK;
}

static double ramp_next_event(const lb_block *b, double t)
{
    return lb__core_next_any(&b->params[P_START], t);
}

static const lb_ext_time_events ramp_events = {sizeof ramp_events, ramp_next_event};

static const void *ramp_extension(const char *name)
{
    return strcmp(name, LB_EXT_TIME_EVENTS) == 0 ? &ramp_events : NULL;
}

static const lb_port_decl ramp_out[] = {
    {"y", "initial + slope * max(0, t - start)."},
};

static const lb_param_decl ramp_params[] = {
    {"slope", LB_PARAM_REAL, "1", "Rate of change after the start time (units/s)."},
    {"start", LB_PARAM_REAL, "0", "Time at which the ramp starts (s)."},
    {"initial", LB_PARAM_REAL, "0", "Output before the start time."},
};

const lb_block_type lb_block_Ramp = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Ramp",
    .version = 1,
    .doc = "A ramp in time: y = initial + slope * max(0, t - start). Every parameter may be a "
           "vector; scalars broadcast to the widest. The start times are time events: every solver "
           "ends a step exactly on them, so the kink is integrated exactly.",
    .n_inputs = 0,
    .outputs = ramp_out,
    .n_outputs = 1,
    .params = ramp_params,
    .n_params = 3,
    .setup = ramp_setup,
    .output = ramp_outputs,
    .extension = ramp_extension,
};
