/* Demux: splits its input vector into several outputs. */
#include "blocks/core/core.h"

#include <limits.h>
#include <stddef.h>
#include <string.h>

enum { P_OUTPUTS = 0 };

static lb_status demux_setup(lb_setup *s)
{
    const lb_param *p = &s->params[P_OUTPUTS];
    int n = lb__core_port_count(p), width = s->in_width[0];
    if (n == 0) {
        return lb__core_fail(s->host, "parameter 'outputs' must be a count >= 1 or a vector of "
                                      "output widths (integers >= 1)");
    }
    s->n_out = n;
    if (n > s->out_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    if (lb__core_numel(p) > 1) {
        size_t total = 0; /* n widths of at most INT_MAX each: a size_t sum cannot wrap */
        for (int o = 0; o < n; o++) {
            s->out_width[o] = (int)p->v[o];
            total += (size_t)s->out_width[o];
        }
        if (total > (size_t)INT_MAX) {
            return lb__core_fail(s->host,
                                 "the outputs are %.4g values together: a signal holds "
                                 "at most %d",
                                 (double)total, INT_MAX);
        }
        if (s->final && (size_t)width != total) {
            s->in_width[0] = (int)total;
        }
    } else if (width > 0) {
        if (width % n != 0) {
            return lb__core_fail(s->host, "input width %d cannot be split evenly into %d outputs",
                                 width, n);
        }
        for (int o = 0; o < n; o++) {
            s->out_width[o] = width / n;
        }
    }
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status demux_outputs(lb_block *b)
{
    const double *u = b->u[0];
    for (int o = 0; o < b->n_out; o++) {
        memcpy(b->y[o], u, (size_t)b->out_width[o] * sizeof(double));
        u += b->out_width[o];
    }
    return LB_OK;
}

static const lb_port_decl demux_in[] = {{"u", "The vector to split."}};
static const lb_port_decl demux_out[] = {{"y", "Outputs y1..yn, consecutive slices of u."}};

static const lb_param_decl demux_params[] = {
    {"outputs", LB_PARAM_REAL, "2",
     "Number of outputs (the input is split evenly), or a vector of output widths summing to "
     "the input width."},
};

const lb_block_type lb_block_Demux = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Demux",
    .version = 1,
    .doc = "Splits its input into consecutive slices y1..yn. A scalar 'outputs' splits the input "
           "evenly (its width must be divisible by the count); a vector gives the width of each "
           "output, and they must sum to the input width.",
    .inputs = demux_in,
    .n_inputs = 1,
    .outputs = demux_out,
    .n_outputs = LB_PORTS_VARIADIC,
    .params = demux_params,
    .n_params = 1,
    .setup = demux_setup,
    .output = demux_outputs,
};
