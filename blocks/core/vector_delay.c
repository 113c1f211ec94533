/*
 * VectorDelay: one scalar input seen at N taps, tap i delayed by tau_i. This is the "vector
 * scheme of delay" of the flexible-vehicles paper (section 2.4): a disturbance born at the nose
 * glides along the body with the flow and reaches station x_i after (x_i - x_0) / V. The taus
 * are given directly (mode "taus") or computed from stations and the speed input V (mode
 * "stations"). All taps read one shared history (delay_history.h).
 */
#include "blocks/core/core.h"
#include "blocks/core/delay_history.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_MODE = 0, P_TAUS, P_STATIONS, P_ORIGIN, P_MAX_DELAY, P_INITIAL };
enum { IN_SIGNAL = 0, IN_SPEED };

/* Every element of a vector parameter finite and >= lower. */
static lb_status check_at_least(const lb_setup *s, int index, double lower, const char *what)
{
    const lb_param *p = &s->params[index];
    if (lb__core_check_vector(s, index) != LB_OK) {
        return LB_ERROR;
    }
    for (int k = 0; k < lb__core_numel(p); k++) {
        if (!isfinite(p->v[k]) || !(p->v[k] >= lower)) {
            return lb__core_fail(s->host, "parameter '%s' must be %s (element %d is %g)",
                                 s->type->params[index].name, what, k + 1, p->v[k]);
        }
    }
    return LB_OK;
}

/* The smallest positive element, 0 when there is none. */
static double min_positive(const lb_param *p)
{
    double m = 0.0;
    for (int k = 0; k < lb__core_numel(p); k++) {
        if (p->v[k] > 0 && (m == 0.0 || p->v[k] < m)) {
            m = p->v[k];
        }
    }
    return m;
}

static double max_of(const lb_param *p)
{
    double m = 0.0;
    for (int k = 0; k < lb__core_numel(p); k++) {
        m = p->v[k] > m ? p->v[k] : m;
    }
    return m;
}

/* The reference station: 'origin' when given, else the first station. */
static double origin_of(const lb_param *params)
{
    const lb_param *o = &params[P_ORIGIN];
    return lb__core_numel(o) == 1 ? o->v[0] : params[P_STATIONS].v[0];
}

static lb_status setup_taus(lb_setup *s)
{
    const lb_param *taus = &s->params[P_TAUS], *mx = &s->params[P_MAX_DELAY];
    int any_zero = 0;
    if (lb__core_numel(&s->params[P_STATIONS]) != 0 || lb__core_numel(&s->params[P_ORIGIN]) != 0) {
        return lb__core_fail(s->host, "parameters 'stations' and 'origin' are used only with "
                                      "mode=\"stations\"");
    }
    if (lb__core_numel(taus) == 0) {
        return lb__core_fail(s->host, "parameter 'taus' must be given with mode=\"taus\"");
    }
    if (check_at_least(s, P_TAUS, 0.0, ">= 0 and finite") != LB_OK) {
        return LB_ERROR;
    }
    if (lb__core_numel(mx) != 0 && !(lb__core_numel(mx) == 1 && mx->v[0] >= max_of(taus))) {
        return lb__core_fail(s->host, "parameter 'max_delay' must be a scalar >= max(taus) = %g",
                             max_of(taus));
    }
    for (int k = 0; k < lb__core_numel(taus); k++) {
        any_zero |= taus->v[k] == 0.0;
    }
    s->n_in = 1;
    s->feedthrough[IN_SIGNAL] = (unsigned char)any_zero;
    /* No step longer than the shortest positive delay keeps every read inside the history. */
    s->max_step = min_positive(taus);
    s->out_width[0] = lb__core_numel(taus);
    return LB_OK;
}

static lb_status setup_stations(lb_setup *s)
{
    const lb_param *st = &s->params[P_STATIONS], *mx = &s->params[P_MAX_DELAY];
    const lb_param *org = &s->params[P_ORIGIN];
    if (lb__core_numel(&s->params[P_TAUS]) != 0) {
        return lb__core_fail(s->host, "parameter 'taus' is used only with mode=\"taus\"");
    }
    if (lb__core_check_vector(s, P_STATIONS) != LB_OK) {
        return LB_ERROR;
    }
    if (lb__core_numel(org) > 1 || (lb__core_numel(org) == 1 && !isfinite(org->v[0]))) {
        return lb__core_fail(s->host, "parameter 'origin' must be a finite scalar");
    }
    if (check_at_least(s, P_STATIONS, origin_of(s->params),
                       "finite and not before 'origin' (the first station by default)") != LB_OK) {
        return LB_ERROR;
    }
    if (lb__core_numel(mx) != 1 || !(mx->v[0] > 0) || !isfinite(mx->v[0])) {
        return lb__core_fail(s->host,
                             "parameter 'max_delay' must be a positive finite scalar with "
                             "mode=\"stations\" (the longest (x_i - origin) / V to remember)");
    }
    s->n_in = 2;
    if (s->final && s->in_width[IN_SPEED] != 1) {
        s->in_width[IN_SPEED] = 1;
    }
    /* The delays depend on V at the same instant, and the signal is read directly for a tap at
     * the origin and to close the gap after the newest record; both are feedthrough. */
    s->feedthrough[IN_SIGNAL] = 1;
    s->feedthrough[IN_SPEED] = 1;
    s->out_width[0] = lb__core_numel(st);
    return LB_OK;
}

static lb_status vector_delay_setup(lb_setup *s)
{
    const char *mode = s->params[P_MODE].str;
    lb_status st;
    if (strcmp(mode, "taus") == 0) {
        st = setup_taus(s);
    } else if (strcmp(mode, "stations") == 0) {
        st = setup_stations(s);
    } else {
        return lb__core_fail(s->host,
                             "parameter 'mode' must be \"taus\" or \"stations\", got \"%s\"", mode);
    }
    if (st != LB_OK) {
        return LB_ERROR;
    }
    if (lb__core_check_bcast(s, P_INITIAL, s->out_width[0]) != LB_OK) {
        return LB_ERROR;
    }
    if (s->final && s->in_width[IN_SIGNAL] != 1) {
        s->in_width[IN_SIGNAL] = 1;
    }
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static double keep_of(const lb_block *b)
{
    const lb_param *mx = &b->params[P_MAX_DELAY];
    return lb__core_numel(mx) == 1 ? mx->v[0] : max_of(&b->params[P_TAUS]);
}

static lb_status vector_delay_init(lb_block *b)
{
    /* In mode "taus", warn when steps exceed the shortest delay (fixed-step solvers). */
    double gap = b->n_in == 1 ? min_positive(&b->params[P_TAUS]) : 0.0;
    return lb__dhist_init(b, 1, keep_of(b), gap);
}

/* Tap i at delay tau >= 0 (already checked against max_delay); the side of a jump comes from
 * the step's start (t_major), as in TransportDelay. */
static double tap(const lb_block *b, int i, double tau, const double *u_now)
{
    double q = b->t - tau, qm = b->t_major - tau;
    if (tau == 0.0) {
        return b->u[IN_SIGNAL][0];
    }
    if (lb__dhist_before_start(b, qm, b->t)) {
        return lb__core_bcast(&b->params[P_INITIAL], i);
    }
    return lb__dhist_read1_sided(b, q < lb__dhist_t0(b) ? lb__dhist_t0(b) : q, qm, 0, u_now, b->t);
}

/* In mode "taus" the arrivals are known: each tap's next one. (In mode "stations" the delays
 * follow the speed input, so arrivals are not known ahead; the side is still chosen from the
 * step's start, and a jump shows from the first major step after it arrives.) */
static double vector_delay_next_event(const lb_block *b, double t)
{
    const lb_param *taus = &b->params[P_TAUS];
    double e = INFINITY;
    if (b->n_in != 1) {
        return e;
    }
    for (int i = 0; i < lb__core_numel(taus); i++) {
        if (taus->v[i] > 0) {
            double a = lb__dhist_next_arrival(b, t, taus->v[i]);
            e = a < e ? a : e;
        }
    }
    return e;
}

static const lb_ext_time_events vector_delay_events = {sizeof vector_delay_events,
                                                       vector_delay_next_event};

static lb_status output_taus(lb_block *b)
{
    const lb_param *taus = &b->params[P_TAUS];
    /* Without a zero tau the signal is not feedthrough and must not be read. */
    int direct = 0;
    for (int i = 0; i < b->out_width[0]; i++) {
        direct |= taus->v[i] == 0.0;
    }
    for (int i = 0; i < b->out_width[0]; i++) {
        b->y[0][i] = tap(b, i, taus->v[i], direct ? b->u[IN_SIGNAL] : NULL);
    }
    return LB_OK;
}

static lb_status output_stations(lb_block *b)
{
    const lb_param *st = &b->params[P_STATIONS];
    double v = b->u[IN_SPEED][0], x0 = origin_of(b->params), mx = b->params[P_MAX_DELAY].v[0];
    if (!(v > 0)) {
        b->host->log(b->host->data, LB_LOG_ERROR,
                     "speed input u2 = %g at t = %.17g must be positive", v, b->t);
        return LB_ERROR;
    }
    for (int i = 0; i < b->out_width[0]; i++) {
        double tau = (st->v[i] - x0) / v;
        if (tau > mx) {
            b->host->log(b->host->data, LB_LOG_ERROR,
                         "tap %d: delay (x - origin) / V = %g at t = %.17g exceeds max_delay (%g)",
                         i + 1, tau, b->t, mx);
            return LB_ERROR;
        }
        b->y[0][i] = tap(b, i, tau, b->u[IN_SIGNAL]);
    }
    return LB_OK;
}

static lb_status vector_delay_output(lb_block *b)
{
    return b->n_in == 1 ? output_taus(b) : output_stations(b);
}

static lb_status vector_delay_update(lb_block *b)
{
    return lb__dhist_record(b, b->t, b->u[IN_SIGNAL]);
}

static const char *const vector_delay_example_params[] = {"taus", "[0 0.25 0.5]"};
static const lb_ext_example vector_delay_example = {sizeof vector_delay_example,
                                                    vector_delay_example_params, 1};

static const void *vector_delay_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &vector_delay_events;
    }
    if (strcmp(name, LB_EXT_HISTORY) == 0) {
        return &lb__dhist_history;
    }
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &vector_delay_example : NULL;
}

static const lb_port_decl vector_delay_in[] = {
    {"u", "The scalar signal (u1), and with mode=\"stations\" the speed V > 0 as u2."},
};
static const lb_port_decl vector_delay_out[] = {
    {"y", "N taps: y(i) = u(t - tau_i), or initial(i) while t - tau_i is before the start."}};

static const lb_param_decl vector_delay_params[] = {
    {"mode", LB_PARAM_STRING, "taus",
     "\"taus\": the delays are the parameter 'taus'; \"stations\": tau_i = (stations(i) - "
     "origin) / V with V the second input."},
    {"taus", LB_PARAM_REAL, "", "Delay of each tap (s), all >= 0 (mode \"taus\")."},
    {"stations", LB_PARAM_REAL, "", "Position of each tap along the body (mode \"stations\")."},
    {"origin", LB_PARAM_REAL, "",
     "Where the signal enters (mode \"stations\"); default: the first station."},
    {"max_delay", LB_PARAM_REAL, "",
     "Longest delay to remember (s): required with mode \"stations\" (a tap beyond it is a "
     "run-time error), max(taus) by default with mode \"taus\"."},
    {"initial", LB_PARAM_REAL, "0",
     "Tap output while t - tau_i is before the start time: a scalar or one value per tap."},
};

const lb_block_type lb_block_VectorDelay = {
    LB_BLOCK_TYPE_HEADER,
    .name = "VectorDelay",
    .version = 1,
    .doc = "One scalar input seen at N taps with their own delays: y(i) = u(t - tau_i). The taus "
           "are given (mode \"taus\"), or computed as tau_i = (stations(i) - origin) / V from the "
           "speed input V (mode \"stations\"), the paper's vector scheme of delay for vortices "
           "gliding along the body from nose to tail. All taps share one history recorded at "
           "accepted steps and read back by cubic Hermite interpolation. In mode \"taus\" the "
           "output depends directly on u only when some tau is 0, and variable-step solvers are "
           "limited to the smallest positive tau. See docs/delays.md.",
    .inputs = vector_delay_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = vector_delay_out,
    .n_outputs = 1,
    .params = vector_delay_params,
    .n_params = 6,
    .setup = vector_delay_setup,
    .init = vector_delay_init,
    .output = vector_delay_output,
    .update = vector_delay_update,
    .extension = vector_delay_extension,
};
