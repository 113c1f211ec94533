/* Mux: concatenates its inputs into one vector. */
#include "blocks/core/core.h"

#include <limits.h>
#include <stddef.h>
#include <string.h>

enum { P_INPUTS = 0 };

static lb_status mux_setup(lb_setup *s)
{
    const lb_param *p = &s->params[P_INPUTS];
    int n = lb__core_port_count(p), unknown = 0;
    size_t total = 0; /* n widths of at most INT_MAX each: a size_t sum cannot wrap */
    if (n == 0) {
        return lb__core_fail(s->host, "parameter 'inputs' must be a count >= 1 or a vector of "
                                      "input widths (integers >= 1)");
    }
    s->n_in = n;
    if (n > s->in_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    for (int i = 0; i < n; i++) {
        int w = s->in_width[i];
        if (lb__core_numel(p) > 1) {
            w = (int)p->v[i];
            if (s->final && s->in_width[i] != w) {
                s->in_width[i] = w;
            }
        }
        if (w <= 0) {
            unknown = 1;
        } else {
            total += (size_t)w;
        }
    }
    if (!unknown && total > (size_t)INT_MAX) {
        return lb__core_fail(s->host,
                             "the inputs are %.4g values together: a signal holds at "
                             "most %d",
                             (double)total, INT_MAX);
    }
    s->out_width[0] = unknown ? 0 : (int)total;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status mux_outputs(lb_block *b)
{
    double *y = b->y[0];
    for (int i = 0; i < b->n_in; i++) {
        memcpy(y, b->u[i], (size_t)b->in_width[i] * sizeof(double));
        y += b->in_width[i];
    }
    return LB_OK;
}

static const lb_port_decl mux_in[] = {{"u", "Inputs u1..un, of any width unless given."}};
static const lb_port_decl mux_out[] = {{"y", "The inputs one after another, u1 first."}};

static const lb_param_decl mux_params[] = {
    {"inputs", LB_PARAM_REAL, "2",
     "Number of inputs (each of any width), or a vector giving the width of each input."},
};

const lb_block_type lb_block_Mux = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Mux",
    .version = 1,
    .doc = "Concatenates its inputs into one vector: y = [u1; u2; ...; un]. A scalar 'inputs' "
           "gives the number of inputs; a vector gives the width of each, and the connected "
           "signals are checked against it.",
    .inputs = mux_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = mux_out,
    .n_outputs = 1,
    .params = mux_params,
    .n_params = 1,
    .setup = mux_setup,
    .output = mux_outputs,
};
