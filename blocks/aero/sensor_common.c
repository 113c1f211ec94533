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

static lb_status check_scalars(const lb_setup *s, int base)
{
    for (int k = 0; k < LB__AERO_SENSOR_N_PARAMS; k++) {
        const lb_param *p = &s->params[base + k];
        if (lb_param_numel(p) != 1 || !isfinite(p->v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[base + k].name);
        }
        if (k != LB__AERO_SENSOR_BIAS && k != LB__AERO_SENSOR_SCALE && p->v[0] < 0.0) {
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

lb_status lb__aero_sensor_setup(lb_setup *s, int base, int elastic_input)
{
    int channel, order;
    if (check_scalars(s, base) != LB_OK ||
        lb_setup_int_param(s, base + LB__AERO_SENSOR_CHANNEL, 1, &channel) != LB_OK) {
        return LB_ERROR;
    }
    order = pval(s->params, base, LB__AERO_SENSOR_BANDWIDTH) == 0.0
                ? 0
                : (pval(s->params, base, LB__AERO_SENSOR_DAMPING) > 0.0 ? 2 : 1);
    for (int i = 0; i < s->n_in; i++) {
        int need = i == elastic_input ? channel : 1;
        if (s->final && (i == elastic_input ? s->in_width[i] < need : s->in_width[i] != 1)) {
            s->in_width[i] = need;
        }
        s->feedthrough[i] = (unsigned char)(order == 0);
    }
    s->out_width[0] = 1;
    s->n_cstates = order;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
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
 * the held samples have variance sigma_d^2 / h (VALIDATION.md, disturbances). */
static double noise(const lb_block *b, int base)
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
    return sd / sqrt(h) * b->host->randn(b->host->data, 0, (uint64_t)k);
}

void lb__aero_sensor_outputs(lb_block *b, int base, double truth)
{
    double filtered = b->n_x > 0 ? b->x[0] : truth;
    double q = pval(b->params, base, LB__AERO_SENSOR_QUANT);
    double y = pval(b->params, base, LB__AERO_SENSOR_SCALE) * filtered +
               pval(b->params, base, LB__AERO_SENSOR_BIAS) + noise(b, base);
    b->y[0][0] = q > 0.0 ? q * round(y / q) : y;
}

void lb__aero_sensor_derivatives(lb_block *b, int base, double truth)
{
    double wn = pval(b->params, base, LB__AERO_SENSOR_BANDWIDTH);
    double zeta = pval(b->params, base, LB__AERO_SENSOR_DAMPING);
    if (b->n_x == 1) {
        b->dx[0] = wn * (truth - b->x[0]);
    } else if (b->n_x == 2) {
        b->dx[0] = b->x[1];
        b->dx[1] = wn * wn * (truth - b->x[0]) - 2.0 * zeta * wn * b->x[1];
    }
}
