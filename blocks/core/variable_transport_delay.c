/*
 * VariableTransportDelay: y(t) = u1(t - u2(t)), the delay u2 a signal in [min_delay, max_delay].
 * The history of u1 covers max_delay (delay_history.h); a delay outside the declared range is a
 * run-time error naming the time.
 */
#include "blocks/core/core.h"
#include "blocks/core/delay_history.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_MAX_DELAY = 0, P_INITIAL, P_MIN_DELAY };
enum { IN_SIGNAL = 0, IN_DELAY };

static lb_status check_delays(const lb_setup *s)
{
    const lb_param *mx = &s->params[P_MAX_DELAY], *mn = &s->params[P_MIN_DELAY];
    if (lb__core_numel(mx) != 1 || !(mx->v[0] > 0) || !isfinite(mx->v[0])) {
        return lb__core_fail(s->host, "parameter 'max_delay' must be a positive finite scalar");
    }
    if (lb__core_numel(mn) != 1 || !(mn->v[0] >= 0) || !(mn->v[0] <= mx->v[0])) {
        return lb__core_fail(s->host,
                             "parameter 'min_delay' must be a scalar in [0, max_delay] = [0, %g]",
                             mx->v[0]);
    }
    return LB_OK;
}

static lb_status variable_transport_delay_setup(lb_setup *s)
{
    int n0 = lb__core_numel(&s->params[P_INITIAL]);
    int width = n0 > 1 ? n0 : s->in_width[IN_SIGNAL];
    double min_delay;
    if (check_delays(s) != LB_OK) {
        return LB_ERROR;
    }
    if (n0 == 0) {
        return lb__core_fail(s->host, "parameter 'initial' must not be empty");
    }
    if (lb__core_check_bcast(s, P_INITIAL, 0) != LB_OK) {
        return LB_ERROR;
    }
    min_delay = s->params[P_MIN_DELAY].v[0];
    if (s->final) {
        if (s->in_width[IN_SIGNAL] != width) {
            s->in_width[IN_SIGNAL] = width;
        }
        if (s->in_width[IN_DELAY] != 1) {
            s->in_width[IN_DELAY] = 1;
        }
    }
    s->out_width[0] = width;
    /* Feedthrough is fixed before any value is known: the signal path is direct unless a positive
     * min_delay promises that the output only ever reads the past. The delay input always is. */
    s->feedthrough[IN_SIGNAL] = min_delay > 0 ? 0 : 1;
    s->feedthrough[IN_DELAY] = 1;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    s->max_step = min_delay;
    return LB_OK;
}

static lb_status variable_transport_delay_init(lb_block *b)
{
    return lb__dhist_init(b, b->out_width[0], b->params[P_MAX_DELAY].v[0],
                          b->params[P_MIN_DELAY].v[0]);
}

static lb_status delay_out_of_range(const lb_block *b, double d)
{
    double mx = b->params[P_MAX_DELAY].v[0], mn = b->params[P_MIN_DELAY].v[0];
    const char *what = d > mx ? "exceeds max_delay" : "is below min_delay";
    b->host->log(b->host->data, LB_LOG_ERROR, "delay input u2 = %g at t = %.17g %s (%g)", d, b->t,
                 what, d > mx ? mx : mn);
    return LB_ERROR;
}

static lb_status variable_transport_delay_output(lb_block *b)
{
    double d = b->u[IN_DELAY][0], q;
    double mn = b->params[P_MIN_DELAY].v[0];
    if (!(d >= mn && d <= b->params[P_MAX_DELAY].v[0])) {
        return delay_out_of_range(b, d);
    }
    q = b->t - d;
    /* The side of a recorded jump comes from the step's start (t_major), with the delay of now:
     * the arrival of a jump through a varying delay is not known ahead, so it shows from the
     * first major step after it, never half-interpolated. */
    if (lb__dhist_before_start(b, b->t_major - d, b->t)) {
        for (int i = 0; i < b->out_width[0]; i++) {
            b->y[0][i] = lb__core_bcast(&b->params[P_INITIAL], i);
        }
        return LB_OK;
    }
    /* With feedthrough the current input closes the gap after the newest record (a delay
     * shorter than the step, down to 0); without it the input must not be read. */
    lb__dhist_read_sided(b, q < lb__dhist_t0(b) ? lb__dhist_t0(b) : q, b->t_major - d,
                         mn > 0 ? NULL : b->u[IN_SIGNAL], b->t, b->y[0]);
    return LB_OK;
}

static lb_status variable_transport_delay_update(lb_block *b)
{
    return lb__dhist_record(b, b->t, b->u[IN_SIGNAL]);
}

static const char *const vtd_example_params[] = {"max_delay", "1"};
static const lb_ext_example vtd_example = {sizeof vtd_example, vtd_example_params, 1};

static const void *variable_transport_delay_extension(const char *name)
{
    if (strcmp(name, LB_EXT_HISTORY) == 0) {
        return &lb__dhist_history;
    }
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &vtd_example : NULL;
}

static const lb_port_decl variable_transport_delay_in[] = {
    {"u1", "Input signal (any width)."},
    {"u2", "Delay (s), a scalar in [min_delay, max_delay]."},
};
static const lb_port_decl variable_transport_delay_out[] = {
    {"y", "u1(t - u2(t)), or 'initial' while t - u2(t) is before the start time."}};

static const lb_param_decl variable_transport_delay_params[] = {
    {"max_delay", LB_PARAM_REAL, NULL,
     "Largest delay (s) the input may ask for; the history covers this span."},
    {"initial", LB_PARAM_REAL, "0",
     "Output while t - u2 is before the start time: a scalar (broadcast) or a vector that sets "
     "the width."},
    {"min_delay", LB_PARAM_REAL, "0",
     "Smallest delay (s) the input may ask for. When positive, y does not depend directly on "
     "u1 (the block breaks a loop through u1) and variable-step solvers take steps of at most "
     "min_delay."},
};

const lb_block_type lb_block_VariableTransportDelay = {
    LB_BLOCK_TYPE_HEADER,
    .name = "VariableTransportDelay",
    .version = 1,
    .doc = "Delays u1 by a time given by the second input: y(t) = u1(t - u2(t)), 'initial' while "
           "t - u2 is before the start time. u2 must stay within [min_delay, max_delay]; outside "
           "it the run stops with an error naming the time. The history of u1 is recorded at "
           "accepted steps and read back by cubic Hermite interpolation. y depends directly on u2, "
           "and on u1 unless min_delay > 0. See docs/delays.md.",
    .inputs = variable_transport_delay_in,
    .n_inputs = 2,
    .outputs = variable_transport_delay_out,
    .n_outputs = 1,
    .params = variable_transport_delay_params,
    .n_params = 3,
    .setup = variable_transport_delay_setup,
    .init = variable_transport_delay_init,
    .output = variable_transport_delay_output,
    .update = variable_transport_delay_update,
    .extension = variable_transport_delay_extension,
};
