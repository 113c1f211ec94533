/*
 * Pulse: a periodic rectangular wave. y = amplitude during the first width of every period from
 * delay on, 0 otherwise (and 0 before delay). Both edges of every pulse are time events, and the
 * level comes from t_major, so every solver integrates the wave exactly.
 */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_AMPLITUDE = 0, P_PERIOD, P_WIDTH, P_DELAY };

static double scalar(const lb_param *p)
{
    return p->v[0];
}

static lb_status pulse_setup(lb_setup *s)
{
    const lb_param *p = s->params;
    for (int k = P_PERIOD; k <= P_DELAY; k++) {
        if (lb__core_numel(&p[k]) != 1 || !isfinite(p[k].v[0])) {
            return lb__core_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[k].name);
        }
    }
    if (!(scalar(&p[P_PERIOD]) > 0)) {
        return lb__core_fail(s->host, "parameter 'period' must be positive, got %g",
                             scalar(&p[P_PERIOD]));
    }
    if (!(scalar(&p[P_WIDTH]) > 0 && scalar(&p[P_WIDTH]) < scalar(&p[P_PERIOD]))) {
        return lb__core_fail(s->host,
                             "parameter 'width' must lie strictly between 0 and the period %g, "
                             "got %g",
                             scalar(&p[P_PERIOD]), scalar(&p[P_WIDTH]));
    }
    if (lb__core_numel(&p[P_AMPLITUDE]) == 0) {
        return lb__core_fail(s->host, "parameter 'amplitude' must not be empty");
    }
    s->out_width[0] = lb__core_numel(&p[P_AMPLITUDE]);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

/* Index of the period containing t (t >= delay), from an integer count so that edges do not
 * drift over many periods. */
static double period_index(const lb_block *b, double t)
{
    return floor((t - scalar(&b->params[P_DELAY])) / scalar(&b->params[P_PERIOD]));
}

static double edge(const lb_block *b, double k, int falling)
{
    return scalar(&b->params[P_DELAY]) + k * scalar(&b->params[P_PERIOD]) +
           (falling ? scalar(&b->params[P_WIDTH]) : 0.0);
}

/* On at t: from a rising edge (included) to the next falling edge (excluded). */
static int pulse_on(const lb_block *b, double t)
{
    double k;
    if (t < scalar(&b->params[P_DELAY])) {
        return 0;
    }
    k = period_index(b, t);
    /* Rounding may put t a hair before the edge it was landed on: take the edge times as they
     * are computed for next_event. */
    if (t >= edge(b, k + 1, 0)) {
        k += 1;
    } else if (t < edge(b, k, 0)) {
        k -= 1;
    }
    return t < edge(b, k, 1);
}

static lb_status pulse_outputs(lb_block *b)
{
    int on = pulse_on(b, b->t_major); /* the piece of the step's start: no edge lies inside */
    for (int i = 0; i < b->out_width[0]; i++) {
        b->y[0][i] = on ? b->params[P_AMPLITUDE].v[i] : 0.0;
    }
    return LB_OK;
}

static double pulse_next_event(const lb_block *b, double t)
{
    double k, e;
    if (t < scalar(&b->params[P_DELAY])) {
        return scalar(&b->params[P_DELAY]);
    }
    /* The edges of the periods around t in order (k - 1 covers rounding in k). */
    k = period_index(b, t);
    for (int j = 0; j < 6; j++) {
        e = edge(b, k - 1 + (double)(j / 2), j % 2);
        if (e > t) {
            return e;
        }
    }
    return INFINITY; /* not reached: edge(k + 1, rising) > t */
}

static const lb_ext_time_events pulse_events = {sizeof pulse_events, pulse_next_event};

static const void *pulse_extension(const char *name)
{
    return strcmp(name, LB_EXT_TIME_EVENTS) == 0 ? &pulse_events : NULL;
}

static const lb_port_decl pulse_out[] = {
    {"y", "amplitude during the first 'width' seconds of every period from 'delay' on, else 0."},
};

static const lb_param_decl pulse_params[] = {
    {"amplitude", LB_PARAM_REAL, "1", "Level while on: a scalar or a vector (sets the width)."},
    {"period", LB_PARAM_REAL, "1", "Period (s), positive."},
    {"width", LB_PARAM_REAL, "0.5", "Time on in each period (s), strictly between 0 and period."},
    {"delay", LB_PARAM_REAL, "0", "Time of the first rising edge (s)."},
};

const lb_block_type lb_block_Pulse = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Pulse",
    .version = 1,
    .doc = "A periodic rectangular pulse: y = amplitude from delay + k period to delay + k period "
           "+ width (k = 0, 1, ...), 0 otherwise. Both edges of every pulse are time events: "
           "every solver ends a step exactly on them and sees the new level from that major step "
           "on, so the area of every pulse is integrated exactly.",
    .n_inputs = 0,
    .outputs = pulse_out,
    .n_outputs = 1,
    .params = pulse_params,
    .n_params = 4,
    .setup = pulse_setup,
    .output = pulse_outputs,
    .extension = pulse_extension,
};
