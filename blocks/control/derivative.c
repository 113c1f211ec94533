/*
 * Derivative: the filtered derivative s/(tau s + 1), elementwise. A pure derivative is refused
 * (tau must be > 0): it is improper, has no state-space realization, and turns every step of
 * its input into an impulse that no solver can follow; tau is the time constant below which the
 * derivative is not wanted (a tenth of the fastest time constant of interest is the usual
 * choice). Realized as x' = (u - x)/tau, y = (u - x)/tau (x is u lagged by tau).
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_TAU = 0 };

static lb_status derivative_setup(lb_setup *s)
{
    const lb_param *tau = &s->params[P_TAU];
    if (lb__core_numel(tau) != 1 || !(tau->v[0] > 0.0) || !isfinite(tau->v[0])) {
        return lb__core_fail(s->host,
                             "parameter 'tau' must be a positive finite scalar: a pure "
                             "derivative (tau = 0) is improper; give the filter time constant");
    }
    s->out_width[0] = s->in_width[0];
    s->n_cstates = s->in_width[0];
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status derivative_init(lb_block *b)
{
    /* x = 0: the input is taken as 0 before the start, so a nonzero u(0) is a step whose
     * derivative decays with tau (as s/(tau s + 1) from rest). */
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = 0.0;
        }
    }
    return LB_OK;
}

static lb_status derivative_outputs(lb_block *b)
{
    double k = 1.0 / b->params[P_TAU].v[0];
    for (int i = 0; i < b->n_x; i++) {
        b->y[0][i] = k * (b->u[0][i] - b->x[i]);
    }
    return LB_OK;
}

static lb_status derivative_derivatives(lb_block *b)
{
    double k = 1.0 / b->params[P_TAU].v[0];
    for (int i = 0; i < b->n_x; i++) {
        b->dx[i] = k * (b->u[0][i] - b->x[i]);
    }
    return LB_OK;
}

static lb_status derivative_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                     double *dydu)
{
    double k = 1.0 / b->params[P_TAU].v[0];
    int n = b->n_x;
    for (int i = 0; i < n * n; i++) {
        double d = i / n == i % n ? k : 0.0;
        if (dfdx) {
            dfdx[i] = -d;
        }
        if (dfdu) {
            dfdu[i] = d;
        }
        if (dydx) {
            dydx[i] = -d;
        }
        if (dydu) {
            dydu[i] = d;
        }
    }
    return LB_OK;
}

static const lb_ext_jacobian derivative_jac = {sizeof derivative_jac, derivative_jacobian};

static const void *derivative_extension(const char *name)
{
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &derivative_jac : NULL;
}

static const lb_port_decl derivative_in[] = {{"u", "Input of any width."}};
static const lb_port_decl derivative_out[] = {{"y", "The filtered derivative of each element."}};

static const lb_param_decl derivative_params[] = {
    {"tau", LB_PARAM_REAL, "0.01", "Filter time constant (s), > 0."},
};

const lb_block_type lb_block_Derivative = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Derivative",
    .version = 1,
    .doc = "The filtered derivative s/(tau s + 1), elementwise, from rest: x' = (u - x)/tau, "
           "y = (u - x)/tau. A pure derivative (tau = 0) is refused: it is improper and turns "
           "every step of its input into an impulse; tau is the time constant below which the "
           "derivative is not wanted. Exact Jacobian.",
    .inputs = derivative_in,
    .n_inputs = 1,
    .outputs = derivative_out,
    .n_outputs = 1,
    .params = derivative_params,
    .n_params = 1,
    .setup = derivative_setup,
    .init = derivative_init,
    .output = derivative_outputs,
    .derivatives = derivative_derivatives,
    .extension = derivative_extension,
};
