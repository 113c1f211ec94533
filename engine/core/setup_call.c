/*
 * One block setup call, the way the engine makes every one: fresh scratch port arrays holding
 * the widths known so far, the feedthrough matrix pre-filled with 1, and a repeat with larger
 * arrays when the block asks for more ports than they hold. Shared by the compiler and the
 * conformance suite, so a block meets the same protocol in both.
 */
#include <string.h>

#include "engine/core/engine.h"

#define SETUP_PORT_CAP 64

void lb__setup_free(const lb_allocator *alloc, lb_setup *s)
{
    const lb_allocator *a = alloc ? alloc : lb__std_allocator();
    lb__free_with(a, s->in_width);
    lb__free_with(a, s->out_width);
    lb__free_with(a, s->feedthrough);
    s->in_width = s->out_width = NULL;
    s->feedthrough = NULL;
}

lb_status lb__setup_call(const lb_allocator *alloc, const lb_block_type *t, const lb_host *host,
                         const lb_param *params, int final, int n_in, int n_out, const int *in_w,
                         const int *out_w, lb_setup *s)
{
    const lb_allocator *a = alloc ? alloc : lb__std_allocator();
    int cap_in = n_in > SETUP_PORT_CAP ? n_in : SETUP_PORT_CAP;
    int cap_out = n_out > SETUP_PORT_CAP ? n_out : SETUP_PORT_CAP;
    for (int attempt = 0; attempt < 3; attempt++) {
        lb_status st;
        memset(s, 0, sizeof *s);
        s->in_width = lb__alloc_with(a, (size_t)cap_in * sizeof *s->in_width);
        s->out_width = lb__alloc_with(a, (size_t)cap_out * sizeof *s->out_width);
        s->feedthrough = lb__alloc_with(a, (size_t)cap_in * (size_t)cap_out);
        if (!s->in_width || !s->out_width || !s->feedthrough) {
            lb__setup_free(a, s);
            return LB_ERR_NOMEM;
        }
        memset(s->feedthrough, 1, (size_t)cap_in * (size_t)cap_out);
        for (int i = 0; in_w && i < n_in; i++) {
            s->in_width[i] = in_w[i];
        }
        for (int o = 0; out_w && o < n_out; o++) {
            s->out_width[o] = out_w[o];
        }
        s->struct_size = sizeof *s;
        s->type = t;
        s->host = host;
        s->params = params;
        s->n_params = t->n_params;
        s->final = final;
        s->n_in = n_in;
        s->n_out = n_out;
        s->in_cap = cap_in;
        s->out_cap = cap_out;
        s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
        st = t->setup(s);
        if (st != LB_OK) {
            lb__setup_free(a, s);
            return st;
        }
        if (s->n_in <= cap_in && s->n_out <= cap_out) {
            return LB_OK;
        }
        /* The block needs more ports than the arrays hold: grow them and ask again. */
        cap_in = s->n_in > cap_in ? s->n_in : cap_in;
        cap_out = s->n_out > cap_out ? s->n_out : cap_out;
        n_in = s->n_in;
        n_out = s->n_out;
        lb__setup_free(a, s);
    }
    return LB_ERR_USAGE;
}
