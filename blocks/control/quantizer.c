/*
 * Quantizer: y = q round(u / q) elementwise (halves away from zero, as C's round). The level is
 * an integer mode per element, set at major steps from the input; two surfaces per element,
 * u - (k + 1/2) q and u - (k - 1/2) q, locate the next change. The output jumps where the mode
 * changes, so between major steps the level is frozen (the mode function is not continuous).
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <limits.h>
#include <math.h>
#include <string.h>

enum { P_Q = 0 };

/* Levels beyond this do not fit an int mode. */
#define MAX_LEVEL 1.0e9

static lb_status quantizer_setup(lb_setup *s)
{
    const lb_param *q = &s->params[P_Q];
    if (lb__core_numel(q) != 1 || !(q->v[0] > 0.0) || !isfinite(q->v[0])) {
        return lb__core_fail(s->host, "parameter 'q' (the quantization interval) must be a "
                                      "positive finite scalar");
    }
    s->out_width[0] = s->in_width[0];
    s->n_modes = s->in_width[0];
    s->n_zc = 2 * s->in_width[0];
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status level_of(lb_block *b, int i, int *level)
{
    double q = b->params[P_Q].v[0], u = b->u[0][i], k = round(u / q);
    int dir_up = lb__core_zc_dir(b, 2 * i), dir_dn = lb__core_zc_dir(b, 2 * i + 1);
    if (!(fabs(k) <= MAX_LEVEL)) {
        return lb_block_fail(b->host, "input element %d (%g) is more than %g intervals from 0",
                             i + 1, u, MAX_LEVEL);
    }
    *level = (int)k;
    /* At a located crossing u sits on the half-way point to rounding: the direction decides. */
    if (dir_up > 0) {
        *level = b->mode[i] + 1;
    } else if (dir_dn < 0) {
        *level = b->mode[i] - 1;
    }
    return LB_OK;
}

static lb_status quantizer_event(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        int k = 0;
        if (level_of(b, i, &k) != LB_OK) {
            return LB_ERROR;
        }
        b->mode[i] = k;
    }
    return LB_OK;
}

static lb_status quantizer_zero_crossings(lb_block *b)
{
    double q = b->params[P_Q].v[0];
    for (int i = 0; i < b->in_width[0]; i++) {
        double u = b->u[0][i], k = b->mode[i];
        b->zc[2 * i] = u - (k + 0.5) * q;
        b->zc[2 * i + 1] = u - (k - 0.5) * q;
    }
    return LB_OK;
}

static lb_status quantizer_outputs(lb_block *b)
{
    double q = b->params[P_Q].v[0];
    for (int i = 0; i < b->in_width[0]; i++) {
        b->y[0][i] = q * b->mode[i];
    }
    return LB_OK;
}

static const lb_ext_mode_function quantizer_modes = {sizeof quantizer_modes, quantizer_event, 0};

static const void *quantizer_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &quantizer_modes : NULL;
}

static const lb_port_decl quantizer_in[] = {{"u", "Input of any width."}};
static const lb_port_decl quantizer_out[] = {{"y", "q round(u/q), elementwise."}};

static const lb_param_decl quantizer_params[] = {
    {"q", LB_PARAM_REAL, "0.5", "Quantization interval, > 0."},
};

const lb_block_type lb_block_Quantizer = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Quantizer",
    .version = 1,
    .doc = "Quantization to multiples of q, elementwise: y = q round(u/q), halves rounded away "
           "from zero. Each element's level is an integer mode set at major steps (a mode "
           "function of the input); two surfaces per element, u - (k + 1/2) q and "
           "u - (k - 1/2) q, locate the next level change. The output jumps there, so between "
           "major steps the level is frozen. Inputs more than 1e9 intervals from 0 are a "
           "run-time error.",
    .inputs = quantizer_in,
    .n_inputs = 1,
    .outputs = quantizer_out,
    .n_outputs = 1,
    .params = quantizer_params,
    .n_params = 1,
    .setup = quantizer_setup,
    .output = quantizer_outputs,
    .zero_crossings = quantizer_zero_crossings,
    .event = quantizer_event,
    .extension = quantizer_extension,
};
