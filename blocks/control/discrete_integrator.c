/*
 * DiscreteIntegrator: y = K Ts sum u by forward Euler, backward Euler or the trapezoidal rule,
 * with optional limits and a rising reset. With a = 0, 1, 1/2 for the three methods:
 *   y[k] = clamp(x[k] + a K Ts u[k]),   x[k+1] = clamp(y[k] + (1 - a) K Ts u[k]),
 * that is K Ts/(z - 1), K Ts z/(z - 1) and K Ts (z + 1)/(2 (z - 1)) while inside the limits. A
 * state held at a limit does not wind up: the next sample starts from the limit.
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_K = 0, P_METHOD, P_X0, P_LOWER, P_UPPER, P_RESET, P_SAMPLE };

static const char *const methods[] = {"forward", "backward", "trapezoidal"};
static const char *const resets[] = {"none", "rising"};

static double method_a(const lb_param *p)
{
    return strcmp(p[P_METHOD].str, "backward") == 0      ? 1.0
           : strcmp(p[P_METHOD].str, "trapezoidal") == 0 ? 0.5
                                                         : 0.0;
}

static int has_reset(const lb_param *p)
{
    return strcmp(p[P_RESET].str, "rising") == 0;
}

static lb_status discrete_integrator_setup(lb_setup *s)
{
    const lb_param *p = s->params, *x0 = &p[P_X0];
    int n0 = lb__core_numel(x0), width = n0 > 1 ? n0 : s->in_width[0], reset;
    if (lb__ctl_choice(s, P_METHOD, methods, 3) < 0 ||
        (reset = lb__ctl_choice(s, P_RESET, resets, 2)) < 0) {
        return LB_ERROR;
    }
    if (n0 == 0) {
        return lb__core_fail(s->host, "parameter 'x0' must not be empty");
    }
    if (lb__core_numel(&p[P_K]) != 1 || !isfinite(p[P_K].v[0])) {
        return lb__core_fail(s->host, "parameter 'K' must be a finite scalar");
    }
    if (lb__core_check_bcast(s, P_X0, 0) != LB_OK ||
        lb__core_check_limits(s, P_LOWER, P_UPPER, width, 1) != LB_OK ||
        lb__core_sample_time(s, P_SAMPLE) != LB_OK) {
        return LB_ERROR;
    }
    if (s->sample_time.kind != LB_SAMPLE_DISCRETE) {
        return lb__core_fail(s->host, "parameter 'sample_time' must be a period > 0 (or [period "
                                      "offset]): the integral needs its period");
    }
    for (int i = 0; i < width; i++) {
        double v = lb__core_bcast(x0, i);
        if ((lb__core_numel(&p[P_LOWER]) > 0 && v < lb__core_bcast(&p[P_LOWER], i)) ||
            (lb__core_numel(&p[P_UPPER]) > 0 && v > lb__core_bcast(&p[P_UPPER], i))) {
            return lb__core_fail(s->host,
                                 "parameter 'x0' (element %d = %g) must lie within "
                                 "['lower', 'upper']",
                                 i + 1, v);
        }
    }
    s->n_in = 1 + reset;
    if (s->n_in > s->in_cap) {
        return LB_OK;
    }
    if (s->final && s->in_width[0] != width) {
        s->in_width[0] = width;
    }
    if (reset && s->final && s->in_width[1] != 1) {
        s->in_width[1] = 1;
    }
    s->out_width[0] = width;
    s->n_dstates = width + reset;
    s->feedthrough[0] = method_a(p) > 0.0;
    if (reset) {
        s->feedthrough[1] = 1;
    }
    return LB_OK;
}

static lb_status discrete_integrator_init(lb_block *b)
{
    if (!b->restoring) {
        int w = b->out_width[0];
        for (int i = 0; i < w; i++) {
            b->z[i] = lb__core_bcast(&b->params[P_X0], i);
        }
        if (b->n_z > w) {
            b->z[w] = 0.0;
        }
    }
    return LB_OK;
}

static double clamp_i(const lb_param *p, int i, double v)
{
    if (lb__core_numel(&p[P_UPPER]) > 0 && v > lb__core_bcast(&p[P_UPPER], i)) {
        return lb__core_bcast(&p[P_UPPER], i);
    }
    if (lb__core_numel(&p[P_LOWER]) > 0 && v < lb__core_bcast(&p[P_LOWER], i)) {
        return lb__core_bcast(&p[P_LOWER], i);
    }
    return v;
}

/* A rise of the reset input through 0 at this sample: the sum starts again from x0. */
static int reset_now(const lb_block *b)
{
    int w = b->out_width[0];
    return has_reset(b->params) && b->u[1][0] > 0.0 && b->z[w] <= 0.0;
}

static double state_i(const lb_block *b, int i, int reset)
{
    return reset ? lb__core_bcast(&b->params[P_X0], i) : b->z[i];
}

/* K Ts, from the parameters (the period is the first element of sample_time). */
static double k_ts(const lb_param *p)
{
    return p[P_K].v[0] * p[P_SAMPLE].v[0];
}

static lb_status discrete_integrator_outputs(lb_block *b)
{
    const lb_param *p = b->params;
    double c = method_a(p) * k_ts(p);
    int reset = reset_now(b);
    /* Read u only with feedthrough (a > 0): otherwise it may not be computed yet. */
    for (int i = 0; i < b->out_width[0]; i++) {
        double x = state_i(b, i, reset);
        b->y[0][i] = c > 0.0 || c < 0.0 ? clamp_i(p, i, x + c * b->u[0][i]) : x;
    }
    return LB_OK;
}

static lb_status discrete_integrator_update(lb_block *b)
{
    const lb_param *p = b->params;
    double a = method_a(p), kts = k_ts(p);
    int reset = reset_now(b), w = b->out_width[0];
    for (int i = 0; i < w; i++) {
        double u = b->u[0][i];
        double y =
            a > 0.0 ? clamp_i(p, i, state_i(b, i, reset) + a * kts * u) : state_i(b, i, reset);
        b->z[i] = clamp_i(p, i, y + (1.0 - a) * kts * u);
    }
    if (has_reset(p)) {
        b->z[w] = b->u[1][0];
    }
    return LB_OK;
}

/* The output's derivatives in the inputs (no continuous states): a K Ts inside the limits. */
static lb_status discrete_integrator_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                              double *dydu)
{
    const lb_param *p = b->params;
    int w = b->out_width[0], m = w + (has_reset(p) ? 1 : 0), reset = reset_now(b);
    double c = method_a(p) * k_ts(p);
    (void)dfdx;
    (void)dfdu;
    (void)dydx;
    for (int i = 0; dydu && i < w; i++) {
        double v = state_i(b, i, reset) + c * b->u[0][i];
        for (int j = 0; j < m; j++) {
            dydu[i * m + j] = j == i && clamp_i(p, i, v) == v ? c : 0.0;
        }
    }
    return LB_OK;
}

static const lb_ext_jacobian discrete_integrator_jac = {sizeof discrete_integrator_jac,
                                                        discrete_integrator_jacobian};

static const void *discrete_integrator_extension(const char *name)
{
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &discrete_integrator_jac : NULL;
}

static const lb_port_decl discrete_integrator_in[] = {
    {"u", "The integrand (u1, the width of the state); with reset=\"rising\" the scalar reset "
          "signal is u2."},
};
static const lb_port_decl discrete_integrator_out[] = {{"y", "The integral, within the limits."}};

static const lb_param_decl discrete_integrator_params[] = {
    {"K", LB_PARAM_REAL, "1", "Gain: y integrates K u."},
    {"method", LB_PARAM_STRING, "forward",
     "\"forward\" (K Ts/(z-1)), \"backward\" (K Ts z/(z-1)) or \"trapezoidal\" "
     "(K Ts (z+1)/(2(z-1)))."},
    {"x0", LB_PARAM_REAL, "0",
     "Initial state: a scalar (broadcast to the input width) or a vector that sets the width."},
    {"lower", LB_PARAM_REAL, "", "Lower limit: empty (none), a scalar, or one per element."},
    {"upper", LB_PARAM_REAL, "", "Upper limit: empty (none), a scalar, or one per element."},
    {"reset", LB_PARAM_STRING, "none",
     "\"rising\": a second input whose rise through 0 restarts the sum from x0 at that sample."},
    {"sample_time", LB_PARAM_REAL, "0.1", "Sample period Ts > 0, or [period offset]."},
};

const lb_block_type lb_block_DiscreteIntegrator = {
    LB_BLOCK_TYPE_HEADER,
    .name = "DiscreteIntegrator",
    .version = 1,
    .doc = "A discrete-time integrator of K u with period Ts: forward Euler K Ts/(z - 1), "
           "backward Euler K Ts z/(z - 1) or trapezoidal K Ts (z + 1)/(2 (z - 1)). With a = 0, "
           "1, 1/2: y[k] = clamp(x[k] + a K Ts u[k]), x[k+1] = clamp(y[k] + (1 - a) K Ts u[k]), "
           "so a state at a limit does not wind up. A rising reset (second input from <= 0 to "
           "> 0) restarts from x0 at that sample. The output depends directly on u except with "
           "forward Euler. Inputs: u (u1 with a reset, the reset signal u2). See "
           "docs/control-blocks.md.",
    .inputs = discrete_integrator_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = discrete_integrator_out,
    .n_outputs = 1,
    .params = discrete_integrator_params,
    .n_params = 7,
    .setup = discrete_integrator_setup,
    .init = discrete_integrator_init,
    .output = discrete_integrator_outputs,
    .update = discrete_integrator_update,
    .extension = discrete_integrator_extension,
};
