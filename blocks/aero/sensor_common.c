/*
 * The reading chain shared by the sensors: dynamics, scale factor, bias, noise, quantization.
 * See sensor_common.h and docs/physics/sensors.md.
 */
#include "blocks/aero/sensor_common.h"
#include "limber/blockutil.h"

#include <math.h>

static double pval(const lb_param *params, int base, int which)
{
    return params[base + which].v[0];
}

/* Bias and scale factor may be given per axis; every other common parameter is a scalar. */
static int per_axis(int which)
{
    return which == LB__AERO_SENSOR_BIAS || which == LB__AERO_SENSOR_SCALE;
}

static double axis_val(const lb_param *params, int base, int which, int axis)
{
    return lb_param_bcast(&params[base + which], axis);
}

static lb_status check_params(const lb_setup *s, int base, int n_axes)
{
    for (int k = 0; k < LB__AERO_SENSOR_N_PARAMS; k++) {
        const lb_param *p = &s->params[base + k];
        int n = lb_param_numel(p);
        if (n_axes > 1 && per_axis(k)) {
            if (n != 1 && !(n == n_axes && lb_param_is_vector(p))) {
                return lb_block_fail(s->host, "parameter '%s' must be a scalar or have %d values",
                                     s->type->params[base + k].name, n_axes);
            }
        } else if (n != 1) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[base + k].name);
        }
        for (int i = 0; i < n; i++) {
            if (!isfinite(p->v[i])) {
                return lb_block_fail(s->host, "parameter '%s' must be finite",
                                     s->type->params[base + k].name);
            }
        }
        if (!per_axis(k) && p->v[0] < 0.0) {
            return lb_block_fail(s->host, "parameter '%s' must be >= 0",
                                 s->type->params[base + k].name);
        }
    }
    if (pval(s->params, base, LB__AERO_SENSOR_NOISE) > 0.0 &&
        !(pval(s->params, base, LB__AERO_SENSOR_NOISE_TS) > 0.0)) {
        return lb_block_fail(s->host, "parameter 'noise_sample_time' must be > 0 with noise on");
    }
    return LB_OK;
}

lb_status lb__aero_sensor_setup_axes(lb_setup *s, int base, int n_axes, const int *width)
{
    int channel, order;
    if (check_params(s, base, n_axes) != LB_OK ||
        lb_setup_int_param(s, base + LB__AERO_SENSOR_CHANNEL, 1, &channel) != LB_OK) {
        return LB_ERROR;
    }
    order = pval(s->params, base, LB__AERO_SENSOR_BANDWIDTH) == 0.0
                ? 0
                : (pval(s->params, base, LB__AERO_SENSOR_DAMPING) > 0.0 ? 2 : 1);
    for (int i = 0; i < s->n_in; i++) {
        int elastic = width[i] == 0;
        int need = elastic ? channel : width[i];
        if (s->final && (elastic ? s->in_width[i] < need : s->in_width[i] != need)) {
            s->in_width[i] = need;
        }
        s->feedthrough[i] = (unsigned char)(order == 0);
    }
    s->out_width[0] = n_axes;
    s->n_cstates = order * n_axes;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

lb_status lb__aero_sensor_setup(lb_setup *s, int base, int elastic_input)
{
    int width[8];
    if (s->n_in > 8) {
        return lb_block_fail(s->host, "a sensor has at most 8 inputs");
    }
    for (int i = 0; i < s->n_in; i++) {
        width[i] = i == elastic_input ? 0 : 1;
    }
    return lb__aero_sensor_setup_axes(s, base, 1, width);
}

lb_status lb__aero_sensor_init(lb_block *b)
{
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = 0.0;
        }
    }
    return LB_OK;
}

double lb__aero_sensor_elastic(const lb_block *b, int base, int elastic_input)
{
    int channel = (int)pval(b->params, base, LB__AERO_SENSOR_CHANNEL);
    return b->u[elastic_input][channel - 1];
}

/* Band-limited white noise: one N(0,1) draw per hold period, index = the period number, scaled so
 * the held samples have variance sigma_d^2 / h (VALIDATION.md, disturbances). Each axis draws from
 * its own stream, so the axes of a 3-axis sensor are independent. */
static double noise(const lb_block *b, int base, int axis)
{
    double sd = pval(b->params, base, LB__AERO_SENSOR_NOISE);
    double h = pval(b->params, base, LB__AERO_SENSOR_NOISE_TS);
    double k;
    if (sd == 0.0) {
        return 0.0;
    }
    /* The tiny offset keeps a sample hit that rounding puts just below k h in period k. */
    k = floor(b->t / h + 1e-9);
    if (k < 0.0) {
        k = 0.0;
    }
    return sd / sqrt(h) * b->host->randn(b->host->data, (uint64_t)axis, (uint64_t)k);
}

void lb__aero_sensor_outputs_axes(lb_block *b, int base, int n_axes, const double *truth)
{
    int order = b->n_x / n_axes;
    double q = pval(b->params, base, LB__AERO_SENSOR_QUANT);
    for (int a = 0; a < n_axes; a++) {
        double filtered = order > 0 ? b->x[a * order] : truth[a];
        double y = axis_val(b->params, base, LB__AERO_SENSOR_SCALE, a) * filtered +
                   axis_val(b->params, base, LB__AERO_SENSOR_BIAS, a) + noise(b, base, a);
        b->y[0][a] = q > 0.0 ? q * round(y / q) : y;
    }
}

void lb__aero_sensor_derivatives_axes(lb_block *b, int base, int n_axes, const double *truth)
{
    double wn = pval(b->params, base, LB__AERO_SENSOR_BANDWIDTH);
    double zeta = pval(b->params, base, LB__AERO_SENSOR_DAMPING);
    int order = b->n_x / n_axes;
    for (int a = 0; a < n_axes; a++) {
        const double *x = b->x + a * order;
        double *dx = b->dx + a * order;
        if (order == 1) {
            dx[0] = wn * (truth[a] - x[0]);
        } else if (order == 2) {
            dx[0] = x[1];
            dx[1] = wn * wn * (truth[a] - x[0]) - 2.0 * zeta * wn * x[1];
        }
    }
}

void lb__aero_sensor_outputs(lb_block *b, int base, double truth)
{
    lb__aero_sensor_outputs_axes(b, base, 1, &truth);
}

void lb__aero_sensor_derivatives(lb_block *b, int base, double truth)
{
    lb__aero_sensor_derivatives_axes(b, base, 1, &truth);
}
