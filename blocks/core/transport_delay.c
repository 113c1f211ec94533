/*
 * TransportDelay: y(t) = u(t - delay), and the initial value while t - delay is before the start.
 * The input's history lives in the aux buffer (delay_history.h), recorded at accepted steps.
 */
#include "blocks/core/core.h"
#include "blocks/core/delay_history.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_DELAY = 0, P_INITIAL };

static lb_status transport_delay_setup(lb_setup *s)
{
    const lb_param *delay = &s->params[P_DELAY];
    int n0 = lb__core_numel(&s->params[P_INITIAL]);
    int width = n0 > 1 ? n0 : s->in_width[0];
    if (lb__core_numel(delay) != 1) {
        return lb__core_fail(s->host, "parameter 'delay' must be a scalar, got %d x %d",
                             delay->rows, delay->cols);
    }
    if (!(delay->v[0] > 0) || !isfinite(delay->v[0])) {
        return lb__core_fail(s->host, "parameter 'delay' must be positive and finite, got %g",
                             delay->v[0]);
    }
    if (n0 == 0) {
        return lb__core_fail(s->host, "parameter 'initial' must not be empty");
    }
    if (lb__core_check_bcast(s, P_INITIAL, 0) != LB_OK) {
        return LB_ERROR;
    }
    if (s->final && s->in_width[0] != width) {
        s->in_width[0] = width;
    }
    s->out_width[0] = width;
    /* The output reads only the past: a TransportDelay breaks algebraic loops. */
    s->feedthrough[0] = 0;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    /* No step longer than the delay, so every read falls inside the recorded history. */
    s->max_step = delay->v[0];
    return LB_OK;
}

static lb_status transport_delay_init(lb_block *b)
{
    double delay = b->params[P_DELAY].v[0];
    return lb__dhist_init(b, b->out_width[0], delay, delay);
}

/* The piece comes from the step's start (t_major): the arrival of a jump is a time event, so
 * inside the step before it the value before the jump is read, and from its major step on the
 * value after it. */
static lb_status transport_delay_output(lb_block *b)
{
    double tau = b->params[P_DELAY].v[0], q = b->t - tau, qm = b->t_major - tau;
    if (lb__dhist_before_start(b, qm, b->t)) {
        for (int i = 0; i < b->out_width[0]; i++) {
            b->y[0][i] = lb__core_bcast(&b->params[P_INITIAL], i);
        }
        return LB_OK;
    }
    /* No feedthrough: the current input may not be computed yet, so it is never read here. */
    lb__dhist_read_sided(b, q < lb__dhist_t0(b) ? lb__dhist_t0(b) : q, qm, NULL, b->t, b->y[0]);
    return LB_OK;
}

static double transport_delay_next_event(const lb_block *b, double t)
{
    return lb__dhist_next_arrival(b, t, b->params[P_DELAY].v[0]);
}

static const lb_ext_time_events transport_delay_events = {sizeof transport_delay_events,
                                                          transport_delay_next_event};

static lb_status transport_delay_update(lb_block *b)
{
    return lb__dhist_record(b, b->t, b->u[0]);
}

static const char *const transport_delay_example_params[] = {"delay", "0.5"};
static const lb_ext_example transport_delay_example = {sizeof transport_delay_example,
                                                       transport_delay_example_params, 1};

/* ---- the linearizer's model: a Pade approximant per channel --------------------------------
 * e^{-s tau} ~ N(s)/D(s) with D(s) = sum_j c_j (tau s)^j and N(s) = sum_j c_j (-tau s)^j,
 * c_j = (2k - j)! k! / ((2k)! j! (k - j)!), realized in controllable canonical form like
 * TransferFcn. */
static double fact(int n)
{
    double f = 1.0;
    for (int i = 2; i <= n; i++) {
        f *= i;
    }
    return f;
}

static int transport_delay_order(const lb_block *b, int pade)
{
    return pade * b->in_width[0];
}

static lb_status transport_delay_model(lb_block *b, int k, double *A, double *B, double *C,
                                       double *D)
{
    double tau = b->params[0].v[0], den[12], num[12], a[11], c[11], d;
    int w = b->in_width[0], n = k * w;
    if (k < 1 || k > 10) {
        return LB_ERROR;
    }
    /* Coefficients in descending powers: den[0] s^k + ... + den[k]. */
    for (int j = 0; j <= k; j++) {
        double cj = fact(2 * k - j) * fact(k) / (fact(2 * k) * fact(j) * fact(k - j));
        den[k - j] = cj * pow(tau, j);
        num[k - j] = cj * pow(-tau, j);
    }
    d = num[0] / den[0];
    for (int i = 0; i < k; i++) {
        a[i] = den[i + 1] / den[0];
        c[i] = num[i + 1] / den[0] - a[i] * d;
    }
    memset(A, 0, (size_t)(n * n) * sizeof *A);
    memset(B, 0, (size_t)(n * w) * sizeof *B);
    memset(C, 0, (size_t)(w * n) * sizeof *C);
    memset(D, 0, (size_t)(w * w) * sizeof *D);
    for (int ch = 0; ch < w; ch++) {
        int o = ch * k;
        for (int j = 0; j < k; j++) {
            A[o * n + o + j] = -a[j];
            C[ch * n + o + j] = c[j];
        }
        for (int i = 1; i < k; i++) {
            A[(o + i) * n + o + i - 1] = 1.0;
        }
        B[o * w + ch] = 1.0;
        D[ch * w + ch] = d;
    }
    return LB_OK;
}

static const lb_ext_linear_model transport_delay_linear = {
    sizeof transport_delay_linear, transport_delay_order, transport_delay_model, "pade"};

static const void *transport_delay_extension(const char *name)
{
    if (strcmp(name, LB_EXT_LINEAR_MODEL) == 0) {
        return &transport_delay_linear;
    }
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &transport_delay_events;
    }
    if (strcmp(name, LB_EXT_HISTORY) == 0) {
        return &lb__dhist_history;
    }
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &transport_delay_example : NULL;
}

static const lb_port_decl transport_delay_in[] = {{"u", "Input signal (any width)."}};
static const lb_port_decl transport_delay_out[] = {
    {"y", "u(t - delay), or 'initial' while t - delay is before the start time."}};

static const lb_param_decl transport_delay_params[] = {
    {"delay", LB_PARAM_REAL, NULL, "Delay (s), a positive scalar."},
    {"initial", LB_PARAM_REAL, "0",
     "Output while t - delay is before the start time: a scalar (broadcast) or a vector that "
     "sets the width."},
};

const lb_block_type lb_block_TransportDelay = {
    LB_BLOCK_TYPE_HEADER,
    .name = "TransportDelay",
    .version = 1,
    .doc = "Delays a continuous signal by a fixed time: y(t) = u(t - delay) once t - delay has "
           "reached the start time, 'initial' before. The input is recorded at accepted steps "
           "only and read back by cubic Hermite interpolation; a jump of the input is recorded "
           "with both its one-sided values, never interpolated across, and its arrival at the "
           "output is a time event that every solver lands on, so a piecewise-constant input "
           "comes out piecewise constant, exactly. The output never depends directly "
           "on the input, so a TransportDelay breaks an algebraic loop. Variable-step solvers are "
           "limited to steps of at most 'delay'; with a fixed step longer than the delay the "
           "newest record is held (a warning says so). See docs/delays.md.",
    .inputs = transport_delay_in,
    .n_inputs = 1,
    .outputs = transport_delay_out,
    .n_outputs = 1,
    .params = transport_delay_params,
    .n_params = 2,
    .setup = transport_delay_setup,
    .init = transport_delay_init,
    .output = transport_delay_output,
    .update = transport_delay_update,
    .extension = transport_delay_extension,
};
