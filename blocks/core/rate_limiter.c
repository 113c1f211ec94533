/*
 * RateLimiter: y follows u with its slope limited to [falling, rising].
 *
 * The continuous form of Simulink's rate limiter. Each element is in one of three modes: tracking
 * (y = u), rising (a continuous state with y' = rising while u is above it) or falling (y' =
 * falling while u is below it). Leaving a limited mode is the surface u - y crossing 0. Entering
 * one cannot be seen from u alone (it is u' passing a limit, and blocks do not see u'), so while
 * tracking the block watches the chord from the last major step instead: the surfaces
 * u - (y_k + rising (t - t_k)) and u - (y_k + falling (t - t_k)), where t_k and y_k are the time
 * and output of the last major step. At a major step this is exactly Simulink's rule,
 *   y = clamp(u, y_k + falling (t - t_k), y_k + rising (t - t_k)),
 * and with a variable-step solver the crossing of a chord is located within the step where u's
 * slope passed the limit. The output is that rule evaluated at every t (see rl_outputs). The
 * first-order alternative y' = clamp(K (u - y), falling, rising) was
 * rejected: it lags u by 1/K even when the slope is within the limits.
 */
#include "blocks/core/core.h"

#include <math.h>

enum { P_RISING = 0, P_FALLING };
/* The zeroed mode is tracking. */
enum { RL_TRACKING = 0, RL_RISING = 1, RL_FALLING = -1 };
/* Surfaces of element i: 2 i is u - (the rising bound), 2 i + 1 is u - (the falling bound). */
enum { ZC_RISE = 0, ZC_FALL, ZC_PER_ELEMENT };

/* What the last major step left behind (work memory, changed only in event). */
typedef struct rl_work {
    double t_last;   /* t_k */
    int started;     /* 0 until the first event */
    double y_last[]; /* y_k, one per element */
} rl_work;

static lb_status check_rate(const lb_setup *s, int index, int width, double sign)
{
    const lb_param *p = &s->params[index];
    if (lb__core_check_bcast(s, index, width) != LB_OK) {
        return LB_ERROR;
    }
    for (int i = 0; i < lb__core_numel(p); i++) {
        if (!isfinite(p->v[i]) || p->v[i] * sign < 0.0) {
            return lb__core_fail(s->host, "parameter '%s' must be finite and %s 0, got %g",
                                 s->type->params[index].name, sign > 0 ? ">=" : "<=", p->v[i]);
        }
    }
    return LB_OK;
}

static lb_status rl_setup(lb_setup *s)
{
    int width = s->in_width[0];
    if (check_rate(s, P_RISING, width, 1.0) != LB_OK ||
        check_rate(s, P_FALLING, width, -1.0) != LB_OK) {
        return LB_ERROR;
    }
    s->out_width[0] = width;
    s->n_cstates = width;
    s->n_modes = width;
    s->n_zc = ZC_PER_ELEMENT * width;
    s->work_size = sizeof(rl_work) + (size_t)width * sizeof(double);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status rl_init(lb_block *b)
{
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = 0.0; /* set to u(t0) by the first event */
        }
    }
    return LB_OK;
}

/* The rising bound of element i at time t: the state itself while rising, else the chord. */
static double rising_bound(const lb_block *b, int i)
{
    const rl_work *w = b->work;
    if (b->mode[i] == RL_RISING) {
        return b->x[i];
    }
    return w->y_last[i] + lb__core_bcast(&b->params[P_RISING], i) * (b->t - w->t_last);
}

static double falling_bound(const lb_block *b, int i)
{
    const rl_work *w = b->work;
    if (b->mode[i] == RL_FALLING) {
        return b->x[i];
    }
    return w->y_last[i] + lb__core_bcast(&b->params[P_FALLING], i) * (b->t - w->t_last);
}

static void set_state(lb_block *b, int i, double v)
{
    if (b->x[i] != v) {
        b->x[i] = v;
        b->x_changed = 1;
    }
}

/* The new mode of element i: above the rising bound it rises, below the falling bound it
 * falls, in between it tracks. A located crossing decides by its direction; a value exactly on a
 * bound keeps the present mode. */
static int mode_of(const lb_block *b, int i, double hi, double lo)
{
    double u = b->u[0][i];
    int m = b->mode[i];
    int above = lb__core_zc_side(b, ZC_PER_ELEMENT * i + ZC_RISE, u - hi);
    int below = lb__core_zc_side(b, ZC_PER_ELEMENT * i + ZC_FALL, u - lo);
    if (above > 0 || (above == 0 && m == RL_RISING)) {
        return RL_RISING;
    }
    if (below < 0 || (below == 0 && m == RL_FALLING)) {
        return RL_FALLING;
    }
    return RL_TRACKING;
}

static lb_status rl_event(lb_block *b)
{
    rl_work *w = b->work;
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i];
        int m = RL_TRACKING;
        double hi = u, lo = u;
        if (w->started) {
            hi = rising_bound(b, i);
            lo = falling_bound(b, i);
            m = mode_of(b, i, hi, lo);
        }
        b->mode[i] = m;
        /* A limited mode starts from the bound it follows; while tracking, the state is not
         * used and is left alone (no needless solver restarts). */
        if (m == RL_RISING) {
            set_state(b, i, hi);
        } else if (m == RL_FALLING) {
            set_state(b, i, lo);
        } else if (!w->started) {
            set_state(b, i, u);
        }
        w->y_last[i] = m == RL_TRACKING ? u : b->x[i];
    }
    w->t_last = b->t;
    w->started = 1;
    return LB_OK;
}

static lb_status rl_zero_crossings(lb_block *b)
{
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i];
        b->zc[ZC_PER_ELEMENT * i + ZC_RISE] = u - rising_bound(b, i);
        b->zc[ZC_PER_ELEMENT * i + ZC_FALL] = u - falling_bound(b, i);
    }
    return LB_OK;
}

/* y = clamp(u, falling bound, rising bound): the state while limited, u while tracking, and
 * never past a bound. The clamp matters where a limit is passed just after a major step: the
 * chord surface starts at 0 there and goes straight through, so the root finder sees no sign
 * change, and a bare "y = u" piece would outrun the limit for the whole step and jump back at
 * its end. With the clamp the only kinks inside a step lie on the surfaces. */
static lb_status rl_outputs(lb_block *b)
{
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i], hi = rising_bound(b, i), lo = falling_bound(b, i);
        b->y[0][i] = u > hi ? hi : (u < lo ? lo : u);
    }
    return LB_OK;
}

static lb_status rl_derivatives(lb_block *b)
{
    for (int i = 0; i < b->n_x; i++) {
        int m = b->mode[i];
        b->dx[i] = m == RL_RISING    ? lb__core_bcast(&b->params[P_RISING], i)
                   : m == RL_FALLING ? lb__core_bcast(&b->params[P_FALLING], i)
                                     : 0.0;
    }
    return LB_OK;
}

static const lb_port_decl rl_in[] = {{"u", "Input of any width."}};
static const lb_port_decl rl_out[] = {{"y", "u with its slope limited to [falling, rising]."}};

static const lb_param_decl rl_params[] = {
    {"rising", LB_PARAM_REAL, "1",
     "Largest slope dy/dt (finite, >= 0): a scalar or one per element."},
    {"falling", LB_PARAM_REAL, "-1",
     "Smallest slope dy/dt (finite, <= 0): a scalar or one per element."},
};

const lb_block_type lb_block_RateLimiter = {
    LB_BLOCK_TYPE_HEADER,
    .name = "RateLimiter",
    .version = 1,
    .doc = "Rate limiter, elementwise: y follows u with falling <= dy/dt <= rising. Each element "
           "is tracking (y = u), rising (a continuous state with y' = rising, while u is above "
           "it) or falling (y' = falling, while u is below it); it starts tracking, y(t0) = "
           "u(t0). The output is Simulink's rule y = clamp(u, y_k + falling (t - t_k), y_k + "
           "rising (t - t_k)), y_k being the output at the last major step t_k, with the state "
           "standing in for the bound it follows while limited; at every major step the mode is "
           "set by which bound is active, so a step in u is followed at the limited slope. Zero "
           "crossings: two surfaces per element, u minus the rising bound and u minus the falling "
           "bound. While rising (falling) the surface is u - y and the solver locates where u "
           "meets y again; while tracking the bounds are the chords from the last major step, "
           "which u crosses within the step where its slope passes a limit: a block sees u but "
           "not u', so the slope change itself is located only to within a step, and a limit "
           "passed just after a major step is taken up there. While tracking the state is not "
           "used. See docs/zero-crossings.md.",
    .inputs = rl_in,
    .n_inputs = 1,
    .outputs = rl_out,
    .n_outputs = 1,
    .params = rl_params,
    .n_params = 2,
    .setup = rl_setup,
    .init = rl_init,
    .output = rl_outputs,
    .derivatives = rl_derivatives,
    .zero_crossings = rl_zero_crossings,
    .event = rl_event,
};
