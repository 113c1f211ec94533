/*
 * The call lists of a run: which callbacks the hot paths make, in what order, fused and
 * batched where blocks allow it, with late events wired in. Built once per
 * run from the system's sorted order; the run loop (sim.c) only walks them.
 */
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"

/* The fused output-and-derivatives call of a block, when it offers one and every input is
 * final before the block's last place in the minor-step order; NULL otherwise. last[b] is
 * that place (-1 for blocks not evaluated at minor steps). */
static const lb_ext_output_derivatives *fused_ext(const lb_system *sys, int b, const int *last)
{
    const lb_inst *in = &sys->insts[b];
    const lb_ext_output_derivatives *ext;
    if (in->n_x == 0 || !in->type->extension) {
        return NULL;
    }
    ext = in->type->extension(LB_EXT_OUTPUT_DERIVATIVES);
    if (!ext || ext->struct_size < sizeof *ext || !ext->output_derivatives) {
        return NULL;
    }
    for (int i = 0; i < in->n_in; i++) {
        int src = in->in_src[i].blk;
        if (sys->insts[src].rate == LB_RATE_CONT && last[src] >= last[b]) {
            return NULL;
        }
    }
    return ext;
}

/* Merge runs of consecutive fused calls of one type that offers a batch entry point. */
static void make_batches(run *r, const lb_ext_output_derivatives *const *ext)
{
    int out = 0, used = 0;
    for (int k = 0; k < r->n_cont;) {
        const lb_ext_output_derivatives *e = ext[k];
        int len = 1;
        if (e && e->struct_size >= sizeof *e && e->output_derivatives_n) {
            while (k + len < r->n_cont && ext[k + len] == e) {
                len++;
            }
        }
        r->cont[out] = r->cont[k];
        if (len > 1) {
            r->cont[out].fn_n = e->output_derivatives_n;
            r->cont[out].batch = r->batch_views + used;
            r->cont[out].n_batch = len;
            for (int j = 0; j < len; j++) {
                r->batch_views[used++] = r->cont[k + j].v;
            }
        }
        out++;
        k += len;
    }
    r->n_cont = out;
}

/* A block's event reads its inputs, so it runs before the block's output only when every
 * input is computed earlier in the major-step order (always for blocks with direct
 * feedthrough). Otherwise (an Integrator with limits fed from further down the order) the
 * event runs after the whole pass, and the pass is repeated if it moved states. */
static void find_late_events(run *r)
{
    lb_context *ctx = r->sys->ctx;
    const lb_system *sys = r->sys;
    int *lastm = lb__alloc(ctx, (size_t)(sys->n_insts + 1) * sizeof *lastm);
    if (!lastm) {
        return; /* keep every event early: the old behaviour, not wrong for feedthrough blocks */
    }
    for (int b = 0; b < sys->n_insts; b++) {
        lastm[b] = -1;
    }
    for (int k = 0; k < r->n_major; k++) {
        const call *c = &r->major[k];
        if (c->loop1) {
            const lb_loop *L = &sys->loops[c->loop1 - 1];
            for (int j = 0; j < L->n_blocks; j++) {
                lastm[L->blocks[j]] = k;
            }
        } else {
            lastm[c->blk] = k;
        }
    }
    for (int k = 0; k < r->n_major; k++) {
        const call *c = &r->major[k];
        const lb_inst *in;
        int late = 0;
        if (!r->event_here[k] || c->loop1) {
            continue;
        }
        in = &sys->insts[c->blk];
        for (int i = 0; i < in->n_in; i++) {
            late |= lastm[in->in_src[i].blk] >= k;
        }
        if (late) {
            r->event_here[k] = 0;
            r->late[r->n_late++] = c->blk;
        }
    }
    lb__free(ctx, lastm);
}

void lb__run_build_calls(run *r)
{
    lb_context *ctx = r->sys->ctx;
    const lb_system *sys = r->sys;
    int *last = lb__alloc(ctx, (size_t)(sys->n_insts + 1) * sizeof *last);
    unsigned char *fused = lb__alloc(ctx, (size_t)(sys->n_insts + 1));
    const lb_ext_output_derivatives **ext =
        lb__alloc(ctx, (size_t)(sys->n_order + 1) * sizeof *ext);
    unsigned char *seen = lb__alloc(ctx, (size_t)(sys->n_insts + 1));
    if (!seen) {
        /* Without it every output call would be preceded by the event: still correct. */
        seen = NULL;
    }
    for (int b = 0; last && b < sys->n_insts; b++) {
        last[b] = -1;
    }
    for (int k = 0; k < sys->n_order; k++) {
        int b = sys->order[k];
        const lb_inst *in;
        call c;
        if (b < 0) {
            const lb_loop *L = &sys->loops[-b - 1];
            c = (call){.loop1 = -b, .blk = L->blocks[0], .rate = L->rate};
            r->event_here[r->n_major] = 0;
            for (int j = 0; j < L->n_blocks; j++) {
                int lb = L->blocks[j];
                r->event_here[r->n_major] |= sys->insts[lb].type->event && !(seen && seen[lb]);
                if (seen) {
                    seen[lb] = 1;
                }
                if (last && L->rate == LB_RATE_CONT) {
                    last[lb] = r->n_cont;
                }
            }
            r->major[r->n_major++] = c;
            if (L->rate == LB_RATE_CONT) {
                r->cont[r->n_cont++] = c;
            }
            continue;
        }
        in = &sys->insts[b];
        c = (call){.fn = in->type->output,
                   .v = &r->views[b],
                   .blk = b,
                   .rate = in->rate,
                   .inject = b == r->inject_blk};
        if (!c.fn || in->rate == LB_RATE_CONST) {
            continue;
        }
        /* A block's event runs once per major step, before its first output call. */
        r->event_here[r->n_major] = in->type->event && !(seen && seen[b]);
        if (seen) {
            seen[b] = 1;
        }
        r->major[r->n_major++] = c;
        if (in->rate == LB_RATE_CONT) {
            if (last) {
                last[b] = r->n_cont;
            }
            r->cont[r->n_cont++] = c;
        }
    }
    find_late_events(r);
    /* Fusing is an optimization: without memory for the bookkeeping, do without it. */
    for (int k = 0; last && fused && ext && k < r->n_cont; k++) {
        int b = r->cont[k].blk;
        ext[k] = !r->cont[k].loop1 && !r->cont[k].inject && last[b] == k ? fused_ext(sys, b, last)
                                                                         : NULL;
        if (ext[k]) {
            r->cont[k].fn = ext[k]->output_derivatives;
            fused[b] = 1;
        }
    }
    if (ext && last && fused) {
        lb__schedule_build(r, ext); /* reads cont before the batches below */
    }
    if (ext) {
        make_batches(r, ext);
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        call c = {.fn = in->type->derivatives, .v = &r->views[b], .blk = b, .rate = in->rate};
        if (in->n_x > 0) {
            r->deriv_all[r->n_deriv_all++] = c;
            if (!fused || !fused[b]) {
                r->deriv[r->n_deriv++] = c;
            }
        }
        if (in->n_zc > 0 && in->type->zero_crossings) {
            r->zcs[r->n_zcs++] = (call){
                .fn = in->type->zero_crossings, .v = &r->views[b], .blk = b, .rate = in->rate};
        }
        r->n_event += in->type->event != NULL && in->rate != LB_RATE_CONST;
        if (in->type->update && in->rate != LB_RATE_CONST) {
            r->upd[r->n_upd++] =
                (call){.fn = in->type->update, .v = &r->views[b], .blk = b, .rate = in->rate};
        }
    }
    lb__free(ctx, last);
    lb__free(ctx, fused);
    lb__free(ctx, ext);
    lb__free(ctx, seen);
}
