/*
 * Actuator: a first- or second-order servo (paper 2.8) with position and rate limits that act on
 * its states, and an optional dead band and backlash on the command. Outputs the position, rate
 * and acceleration computed from the same limited state equations, so a GimbaledEngine driven by
 * them sees a consistent delta''. docs/physics/actuator.md.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"

#include <math.h>

enum { P_ORDER = 0, P_TAU, P_WN, P_ZETA, P_LOWER, P_UPPER, P_RATE, P_DEADBAND, P_BACKLASH, P_X0 };
enum { Y_DELTA = 0, Y_RATE, Y_ACCEL };

/* The limits and coefficients, read once in init. */
typedef struct act_work {
    int order;
    double tau, wn, zeta;
    double lo, up;   /* -inf / +inf when not given */
    double rate;     /* +inf when not given */
    double deadband; /* total width, 0 = none */
    double backlash; /* total width, 0 = none */
    /* The backlash's engaged position: the one value that changes at major steps (update), kept
     * in work memory because a continuous block cannot own discrete states. */
    double engaged;
} act_work;

static double param_or(const lb_param *p, double dflt)
{
    return lb_param_numel(p) > 0 ? p->v[0] : dflt;
}

static double clamp(double v, double lo, double up)
{
    return v < lo ? lo : (v > up ? up : v);
}

/* The command after the dead band (a symmetric dead zone of total width d about zero). */
static double dead_band(const act_work *w, double u)
{
    double h = 0.5 * w->deadband;
    if (u > h) {
        return u - h;
    }
    if (u < -h) {
        return u + h;
    }
    return 0.0;
}

/* The command after the backlash: the engaged position moves only when the command pushes on
 * one side of the gap of total width b. A pure function of the engaged position and u: the
 * engaged position is only advanced at major steps, in update. */
static double back_lash(const act_work *w, double u)
{
    if (w->backlash <= 0.0) {
        return u;
    }
    return clamp(w->engaged, u - 0.5 * w->backlash, u + 0.5 * w->backlash);
}

static double command(const act_work *w, const lb_block *b)
{
    return back_lash(w, dead_band(w, b->u[0][0]));
}

/* The limited rate and acceleration of the state at (x, command c): the single place where the
 * limits act, shared by outputs and derivatives so the outputs are exactly the derivatives the
 * solver integrates. */
static void act_rates(const act_work *w, const double *x, double c, double *rate, double *acc)
{
    double d = x[0], v, a;
    int at_up = d >= w->up, at_lo = d <= w->lo;
    if (w->order == 1) {
        v = clamp((c - d) / w->tau, -w->rate, w->rate);
        if ((at_up && v > 0.0) || (at_lo && v < 0.0)) {
            v = 0.0;
        }
        /* delta'' of the first-order lag for a command held constant (the command's own rate is
         * not known to the block); zero while a limit holds the rate constant. */
        a = (v == 0.0 || fabs(v) >= w->rate) ? 0.0 : -v / w->tau;
        *rate = v;
        *acc = a;
        return;
    }
    v = clamp(x[1], -w->rate, w->rate);
    if ((at_up && v > 0.0) || (at_lo && v < 0.0)) {
        v = 0.0; /* the hard stop: the position state does not integrate past the limit */
    }
    a = w->wn * w->wn * (c - d) - 2.0 * w->zeta * w->wn * v;
    /* The rate state stops at the rate limit, and does not accelerate into a stop it rests on. */
    if ((x[1] >= w->rate && a > 0.0) || (x[1] <= -w->rate && a < 0.0)) {
        a = 0.0;
    }
    if ((at_up && v >= 0.0 && a > 0.0) || (at_lo && v <= 0.0 && a < 0.0)) {
        a = 0.0;
    }
    *rate = v;
    *acc = a;
}

static lb_status check_positive(const lb_setup *s, int index, int allow_zero)
{
    const lb_param *p = &s->params[index];
    double v = lb_param_numel(p) == 1 ? p->v[0] : NAN;
    if (!(allow_zero ? v >= 0.0 : v > 0.0) || !isfinite(v)) {
        return lb_block_fail(s->host, "parameter '%s' must be a %s scalar",
                             s->type->params[index].name, allow_zero ? "non-negative" : "positive");
    }
    return LB_OK;
}

static lb_status actuator_setup(lb_setup *s)
{
    const lb_param *pr = s->params;
    int order = 0;
    double x0;
    if (lb_setup_int_param(s, P_ORDER, 1, &order) != LB_OK) {
        return LB_ERROR;
    }
    if (order > 2) {
        return lb_block_fail(s->host, "parameter 'order' must be 1 or 2, got %d", order);
    }
    if ((order == 1 && check_positive(s, P_TAU, 0) != LB_OK) ||
        (order == 2 &&
         (check_positive(s, P_WN, 0) != LB_OK || check_positive(s, P_ZETA, 1) != LB_OK)) ||
        check_positive(s, P_DEADBAND, 1) != LB_OK || check_positive(s, P_BACKLASH, 1) != LB_OK ||
        lb_setup_check_limits(s, P_LOWER, P_UPPER, 1, 1) != LB_OK) {
        return LB_ERROR;
    }
    if (lb_param_numel(&pr[P_RATE]) > 0 && check_positive(s, P_RATE, 0) != LB_OK) {
        return LB_ERROR;
    }
    if (lb_param_numel(&pr[P_X0]) != 1) {
        return lb_block_fail(s->host, "parameter 'delta0' must be a scalar");
    }
    x0 = pr[P_X0].v[0];
    if (x0 < param_or(&pr[P_LOWER], -INFINITY) || x0 > param_or(&pr[P_UPPER], INFINITY)) {
        return lb_block_fail(s->host, "parameter 'delta0' (%g) must lie within ['lower', 'upper']",
                             x0);
    }
    if (s->final && s->in_width[0] != 1) {
        s->in_width[0] = 1;
    }
    for (int o = 0; o < 3; o++) {
        s->out_width[o] = 1;
    }
    /* The position never depends directly on the command; the rate does only for order 1. */
    s->feedthrough[Y_DELTA * s->in_cap] = 0;
    s->feedthrough[Y_RATE * s->in_cap] = (unsigned char)(order == 1);
    s->n_cstates = order;
    s->work_size = sizeof(act_work);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status actuator_init(lb_block *b)
{
    act_work *w = b->work;
    const lb_param *pr = b->params;
    w->order = (int)pr[P_ORDER].v[0];
    w->tau = pr[P_TAU].v[0];
    w->wn = pr[P_WN].v[0];
    w->zeta = pr[P_ZETA].v[0];
    w->lo = param_or(&pr[P_LOWER], -INFINITY);
    w->up = param_or(&pr[P_UPPER], INFINITY);
    w->rate = param_or(&pr[P_RATE], INFINITY);
    w->deadband = pr[P_DEADBAND].v[0];
    w->backlash = pr[P_BACKLASH].v[0];
    if (!b->restoring) {
        w->engaged = pr[P_X0].v[0];
        b->x[0] = pr[P_X0].v[0];
        if (w->order == 2) {
            b->x[1] = 0.0;
        }
    }
    return LB_OK;
}

static lb_status actuator_outputs(lb_block *b)
{
    const act_work *w = b->work;
    double rate, acc;
    act_rates(w, b->x, command(w, b), &rate, &acc);
    b->y[Y_DELTA][0] = clamp(b->x[0], w->lo, w->up);
    b->y[Y_RATE][0] = rate;
    b->y[Y_ACCEL][0] = acc;
    return LB_OK;
}

static lb_status actuator_derivatives(lb_block *b)
{
    const act_work *w = b->work;
    double rate, acc;
    act_rates(w, b->x, command(w, b), &rate, &acc);
    b->dx[0] = rate;
    if (w->order == 2) {
        b->dx[1] = acc;
    }
    return LB_OK;
}

/* At a major step: put the states back inside the limits the last step may have crossed by a
 * fraction of a step, stop the rate at a position stop, and advance the backlash. */
static lb_status actuator_update(lb_block *b)
{
    act_work *w = b->work;
    double d = clamp(b->x[0], w->lo, w->up);
    if (d != b->x[0]) {
        b->x[0] = d;
        b->x_changed = 1;
    }
    if (w->order == 2) {
        double v = clamp(b->x[1], -w->rate, w->rate);
        if ((d >= w->up && v > 0.0) || (d <= w->lo && v < 0.0)) {
            v = 0.0;
        }
        if (v != b->x[1]) {
            b->x[1] = v;
            b->x_changed = 1;
        }
    }
    w->engaged = back_lash(w, dead_band(w, b->u[0][0]));
    return LB_OK;
}

static const lb_port_decl actuator_in[] = {{"u", "Commanded position delta_c (rad or m)."}};
static const lb_port_decl actuator_out[] = {
    {"delta", "Position delta, within ['lower', 'upper']."},
    {"delta_dot", "Rate delta' (the limited state rate)."},
    {"delta_ddot", "Acceleration delta'' (the limited derivative of the rate state; for order 1 "
                   "the value for a held command)."},
};
static const lb_param_decl actuator_params[] = {
    {"order", LB_PARAM_REAL, "2",
     "1: first-order lag tau delta' = c - delta; 2: second order "
     "delta'' = wn^2 (c - delta) - 2 zeta wn delta'."},
    {"tau", LB_PARAM_REAL, "0.05", "Time constant of the first-order model, s."},
    {"wn", LB_PARAM_REAL, "50", "Natural frequency of the second-order model, rad/s."},
    {"zeta", LB_PARAM_REAL, "0.7", "Damping ratio of the second-order model."},
    {"lower", LB_PARAM_REAL, "", "Lower position limit (empty: none)."},
    {"upper", LB_PARAM_REAL, "", "Upper position limit (empty: none)."},
    {"rate_limit", LB_PARAM_REAL, "", "Rate limit |delta'| <= rate_limit (empty: none)."},
    {"deadband", LB_PARAM_REAL, "0", "Total width of a dead band on the command about zero."},
    {"backlash", LB_PARAM_REAL, "0", "Total width of a backlash (play) on the command."},
    {"delta0", LB_PARAM_REAL, "0", "Initial position (the initial rate is zero)."},
};

const lb_block_type lb_block_Actuator = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Actuator",
    .version = 1,
    .doc = "A servo actuator (paper 2.8): first order (tau delta' = c - delta) or second order "
           "(delta'' = wn^2 (c - delta) - 2 zeta wn delta'), where c is the command u after an "
           "optional dead band and backlash. Position and rate limits act on the states: the "
           "position stops integrating at a limit (the rate state is zeroed there), the rate "
           "state stops at the rate limit, and both are clamped back at every major step. "
           "Outputs delta, delta' and delta'' from the same limited equations. "
           "See docs/physics/actuator.md.",
    .inputs = actuator_in,
    .n_inputs = 1,
    .outputs = actuator_out,
    .n_outputs = 3,
    .params = actuator_params,
    .n_params = 10,
    .setup = actuator_setup,
    .init = actuator_init,
    .output = actuator_outputs,
    .derivatives = actuator_derivatives,
    .update = actuator_update,
};
