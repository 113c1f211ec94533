/*
 * The run loop.
 *
 * A run owns one signal arena (every output port's buffer), one continuous-state vector with a
 * slice per block, and the discrete states, modes and work memory of every block. The solver
 * calls rhs(t, x): continuous blocks' outputs in sorted order, then derivatives. After each
 * accepted step comes a major step: outputs of continuous blocks and of discrete blocks with a
 * sample hit, logging, then updates. Output instants inside a step are filled from the solver's
 * dense output, so the output grid never changes the solution; the solver never steps over a
 * discrete sample hit (it is given the next hit as its limit).
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/plan.h"
#include "engine/core/run.h"
#include "engine/core/size.h"
#include "solver/newton.h"
#include "solver/solver.h"

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void lb_sim_options_init(lb_sim_options *o)
{
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
    o->start_time = NAN;
    o->stop_time = NAN;
    o->step = NAN;
    o->rtol = NAN;
    o->atol = NAN;
    o->max_step = NAN;
    o->output_step = NAN;
    o->zero_crossings = -1;
    o->seed = -1;
    o->max_abs = NAN;
}

/* ---- setting up a run ------------------------------------------------------------------- */

void lb__run_free(run *r)
{
    lb_context *ctx = r->sys->ctx;
    for (int b = 0; r->views && b < r->sys->n_insts; b++) {
        lb__free(ctx, r->views[b].aux);
    }
    for (int k = 0; r->newton && k < r->sys->n_loops; k++) {
        lb__newton_destroy(r->newton[k]);
    }
    lb__schedule_free(r);
    for (int p = 0; p < r->n_progs; p++) {
        lb__expr_prog_free(r->progs[p]);
    }
    lb__free(ctx, r->progs);
    lb__run_jacobian_free(r);
    lb__free(ctx, r->arena); /* every array below lives in it */
}

void *lb__carve(lb_carve *c, size_t count, size_t size, size_t align)
{
    size_t off = (c->used + align - 1) & ~(align - 1);
    size_t bytes = (count + 1) * size; /* one spare element: no zero-size slice */
    if (count > (SIZE_MAX / 2) / (size ? size : 1) || off > SIZE_MAX / 2 - bytes) {
        c->overflow = 1;
        return NULL;
    }
    c->used = off + bytes;
    return c->base ? c->base + off : NULL;
}

/* Where every array of a run lives in its arena; with c->base NULL it only measures. */
static void run_layout(run *r, lb_carve *c, size_t n_ports_in, size_t n_ports_out, int zw)
{
    const lb_system *sys = r->sys;
    size_t ni = (size_t)sys->n_insts, no = (size_t)sys->n_order, nd = sizeof(double);
    /* Views start on a cache line: each view's hot fields then sit in one line. */
    r->views = lb__carve(c, ni, sizeof(lb_block), 64);
    r->sig = lb__carve(c, sys->n_signals, nd, 64);
    r->x = lb__carve(c, sys->n_x, nd, 64);
    r->dx = lb__carve(c, sys->n_x, nd, 64);
    r->z = lb__carve(c, sys->n_z, nd, nd);
    r->zc = lb__carve(c, sys->n_zc, nd, nd);
    r->work = lb__carve(c, sys->work_bytes + 16, 1, 64);
    r->uptr = lb__carve(c, n_ports_in, sizeof(double *), 64);
    r->yptr = lb__carve(c, n_ports_out, sizeof(double *), 64);
    r->cont = lb__carve(c, no, sizeof(call), 64);
    r->batch_views = lb__carve(c, no, sizeof(lb_block *), 64);
    r->deriv = lb__carve(c, ni, sizeof(call), 64);
    r->deriv_all = lb__carve(c, ni, sizeof(call), 64);
    r->major = lb__carve(c, no, sizeof(call), 64);
    r->upd = lb__carve(c, ni, sizeof(call), 64);
    r->zcs = lb__carve(c, ni, sizeof(call), 64);
    r->hosts = lb__carve(c, ni, sizeof(lb_host), 64);
    r->hctx = lb__carve(c, ni, sizeof(lb_hostctx), 64);
    r->row = lb__carve(c, (size_t)r->row_width, nd, 64);
    r->rate_k = lb__carve(c, (size_t)sys->n_rates, sizeof(long), sizeof(long));
    r->newton = lb__carve(c, (size_t)sys->n_loops, sizeof *r->newton, sizeof(void *));
    r->loop_zoff = lb__carve(c, (size_t)sys->n_loops, sizeof(int), sizeof(int));
    r->loop_z = lb__carve(c, (size_t)zw, nd, nd);
    r->loop_guess = lb__carve(c, (size_t)zw, nd, nd);
    r->late = lb__carve(c, ni, sizeof(int), sizeof(int));
    r->mode = lb__carve(c, sys->n_mode, sizeof(int), sizeof(int));
    r->mode_prev = lb__carve(c, sys->n_mode, sizeof(int), sizeof(int));
    r->zcdir = lb__carve(c, sys->n_zc, sizeof(int), sizeof(int));
    r->roots = lb__carve(c, sys->n_zc, sizeof(int), sizeof(int));
    r->event_here = lb__carve(c, no, 1, 1);
    r->hit = lb__carve(c, (size_t)sys->n_rates, 1, 1);
    lb__run_discont_layout(r, c);
}

/* One allocation holds every array of the run (the arena); the aux buffers of blocks (which
 * grow while running), the loops' Newton memory and run-time expression programs are the only
 * other ones. */
lb_status lb__run_alloc(run *r)
{
    const lb_system *sys = r->sys;
    lb_context *ctx = sys->ctx;
    size_t n_ports_in = 0, n_ports_out = 0, width = 0, loop_w = 0;
    int zw = 0;
    lb_carve c = {NULL, 0, 0};
    for (int b = 0; b < sys->n_insts; b++) {
        n_ports_in += (size_t)sys->insts[b].n_in;
        n_ports_out += (size_t)sys->insts[b].n_out;
    }
    for (int l = 0; l < sys->n_logs; l++) {
        lb__size_add(width, (size_t)sys->logs[l].width, &width);
    }
    for (int k = 0; k < sys->n_loops; k++) {
        lb__size_add(loop_w, (size_t)sys->loops[k].width, &loop_w);
    }
    /* The compiler refused rows and loops wider than an int (check_memory); this guards the
     * arena against a system built some other way. */
    if (lb__size_to_int(width, &r->row_width) != 0 || lb__size_to_int(loop_w, &zw) != 0) {
        return LB_ERR_NOMEM;
    }
    run_layout(r, &c, n_ports_in, n_ports_out, zw);
    if (c.overflow) {
        return LB_ERR_NOMEM;
    }
    {
        lb_limits lim;
        lb__limits_of(ctx, &lim);
        r->mem_limit = lb__limit_size(lim.memory);
        r->mem_used = sys->mem_bytes;
    }
    r->arena = lb__alloc(ctx, c.used + 64);
    if (!r->arena) {
        return LB_ERR_NOMEM;
    }
    /* The arena's own start is aligned to 64 (carve offsets assume it). */
    c.base = (unsigned char *)(((uintptr_t)r->arena + 63) & ~(uintptr_t)63);
    c.used = 0;
    run_layout(r, &c, n_ports_in, n_ports_out, zw);
    zw = 0;
    for (int k = 0; k < sys->n_loops; k++) {
        r->loop_zoff[k] = zw;
        zw += sys->loops[k].width;
        r->newton[k] = lb__newton_create(&sys->ctx->alloc, sys->loops[k].width);
        if (!r->newton[k]) {
            return LB_ERR_NOMEM;
        }
    }
    lb__run_discont_lists(r);
    return LB_OK;
}

void lb__run_views(run *r)
{
    const lb_system *sys = r->sys;
    size_t ui = 0, yi = 0;
    for (int b = 0; b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b];
        lb_block *v = &r->views[b];
        v->struct_size = sizeof *v;
        v->type = in->type;
        r->hctx[b] = (lb_hostctx){in, r, b};
        lb__host_init(&r->hosts[b], &r->hctx[b]);
        v->host = &r->hosts[b];
        v->path = in->path;
        v->params = in->params;
        v->n_params = in->type->n_params;
        v->n_in = in->n_in;
        v->n_out = in->n_out;
        v->in_width = in->in_width;
        v->out_width = in->out_width;
        for (int i = 0; i < in->n_in; i++) {
            const lb_inst *src = &sys->insts[in->in_src[i].blk];
            r->uptr[ui + (size_t)i] = r->sig + src->y_off[in->in_src[i].port];
        }
        for (int o = 0; o < in->n_out; o++) {
            r->yptr[yi + (size_t)o] = r->sig + in->y_off[o];
        }
        v->u = r->uptr + ui;
        v->y = r->yptr + yi;
        ui += (size_t)in->n_in;
        yi += (size_t)in->n_out;
        v->x = r->x + in->x_off;
        v->dx = r->dx + in->x_off;
        v->z = r->z + in->z_off;
        v->mode = r->mode + in->mode_off;
        v->zc = r->zc + in->zc_off;
        v->zc_dir = r->zcdir + in->zc_off;
        v->work = r->work + in->work_off;
        v->n_x = in->n_x;
        v->n_z = in->n_z;
        v->n_zc = in->n_zc;
        v->n_mode = in->n_mode;
        v->work_size = in->work_size;
        v->zc_index = -1;
    }
    lb__run_redirect_tears(r);
    lb__run_build_calls(r);
}

uint64_t lb__run_seed(const struct lb_run *r)
{
    return r->seed;
}

lb_diag *lb__run_diag(const struct lb_run *r)
{
    return r->diag;
}

lb_status lb__run_keep_prog(struct lb_run *r, lb_expr_prog *prog)
{
    if (r->n_progs == r->cap_progs) {
        int cap = r->cap_progs ? 2 * r->cap_progs : 8;
        lb_expr_prog **a = lb__realloc(r->sys->ctx, r->progs, (size_t)cap * sizeof *a);
        if (!a) {
            r->nomem = 1;
            return LB_ERR_NOMEM;
        }
        r->progs = a;
        r->cap_progs = cap;
    }
    r->progs[r->n_progs++] = prog;
    return LB_OK;
}

/* A block's aux buffer grows while running (a delay history): each growth is charged to the
 * memory limit before it is made, and one that would pass it stops the run (LB_ERR_MODEL) with
 * the limit's message, naming the block and the time. */
static int aux_over_budget(run *r, int blk, size_t bytes)
{
    const lb_block *v = &r->views[blk];
    const lb_inst *in = &r->sys->insts[blk];
    size_t used = r->mem_used - v->aux_size, after;
    char what[400];
    if (lb__size_add(used, bytes, &after) == 0 && after <= r->mem_limit) {
        return 0;
    }
    snprintf(what, sizeof what,
             "block '%s' (%s): at t = %.17g its buffer would grow from %.4g to %.4g bytes, the "
             "run's memory to %.4g bytes",
             in->path, in->type->name, v->t, (double)v->aux_size, (double)bytes, (double)after);
    r->over_budget = 1;
    if (r->diag && r->diag->status == LB_OK) {
        lb_limits lim;
        lb__limits_of(r->sys->ctx, &lim);
        lb__budget_refuse(r->diag, in->mb ? &in->mb->loc : NULL, in->path, "memory", lim.memory,
                          what);
    }
    return 1;
}

void *lb__run_aux_resize(struct lb_run *r, int blk, size_t bytes)
{
    lb_block *v = &r->views[blk];
    unsigned char *p;
    if (bytes > v->aux_size && aux_over_budget(r, blk, bytes)) {
        return NULL;
    }
    p = lb__realloc(r->sys->ctx, v->aux, bytes ? bytes : 1);
    if (!p) {
        r->nomem = 1;
        return NULL;
    }
    if (bytes > v->aux_size) {
        memset(p + v->aux_size, 0, bytes - v->aux_size);
    }
    r->mem_used = r->mem_used - v->aux_size + bytes;
    v->aux = p;
    v->aux_size = bytes;
    return p;
}

/* ---- block calls ------------------------------------------------------------------------ */

/* Report a failed callback (unless the block logged its own error) and map the status for the
 * solver: 1 retry smaller, -1 give up. */
static int call_failed(run *r, int b, lb_status st, const char *what, double t)
{
    const lb_inst *in = &r->sys->insts[b];
    if (st == LB_DISCARD) {
        return 1;
    }
    r->t_fail = t;
    lb__inst_error(in, r->diag, LB_ERR_SOLVER, "block '%s' (%s) failed in %s at t = %.17g",
                   in->path, in->type->name, what, t);
    return -1;
}

/* ---- injection ---------------------------------------------------------------------------- */

void lb__run_add_injection(run *r)
{
    const lb_inst *in = &r->sys->insts[r->inject_blk];
    double *y = r->sig + in->y_off[r->inject_port];
    for (int e = 0; e < in->out_width[r->inject_port]; e++) {
        y[e] += r->inject_value;
    }
}

/* A batch failed: find the block by calling them one by one (the calls are pure). */
static int batch_failed(run *r, const call *c, lb_status st, double t)
{
    for (int j = 0; j < c->n_batch; j++) {
        lb_status sj;
        c->batch[j]->t = t;
        sj = c->fn(c->batch[j]);
        if (sj != LB_OK) {
            return call_failed(r, (int)(c->batch[j] - r->views), sj, "outputs", t);
        }
    }
    return call_failed(r, c->blk, st, "outputs", t);
}

int lb__run_call_failed(run *r, int b, lb_status st, const char *what, double t)
{
    return call_failed(r, b, st, what, t);
}

int lb__run_batch_failed(run *r, const call *c, lb_status st, double t)
{
    return batch_failed(r, c, st, t);
}

int lb__run_eval_minor(run *r, double t)
{
    if (r->live) {
        return lb__run_eval_live(r, t); /* mode functions at every trial point (discont.c) */
    }
    r->valid = 0;
    if (r->sched) {
        return lb__schedule_minor(r, t);
    }
    return lb__run_walk_cont(r, t, 0);
}

/* Remember the first non-finite derivative (block, state, time) of the step being tried. */
static void note_nonfinite(run *r, double t)
{
    const lb_system *sys = r->sys;
    if (r->bad_blk >= 0) {
        return;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int k = 0; k < in->n_x; k++) {
            double v = r->dx[in->x_off + (size_t)k];
            if (!isfinite(v)) {
                r->bad_blk = b;
                r->bad_state = k;
                r->bad_t = t;
                r->bad_value = v;
                return;
            }
        }
    }
}

static int rhs(void *user, double t, const double *x, double *dx)
{
    run *r = user;
    size_t n = r->sys->n_x;
    /* x == r->x means the solver built a stage state in our buffer: never the stored point. */
    int reuse = r->valid && t == r->valid_t && x != r->x && memcmp(x, r->x, n * sizeof *x) == 0;
    const call *dc = r->deriv;
    int nd = r->n_deriv;
    if (r->sched && !r->live) { /* live: mode functions at trial points walk cont */
        int rc;
        if (!reuse && x != r->x) {
            memcpy(r->x, x, n * sizeof *x);
        }
        r->valid &= reuse;
        rc = lb__schedule_rhs(r, t, reuse);
        if (rc != 0) {
            return rc;
        }
        nd = 0;
    } else if (reuse) {
        /* The outputs are those of the last major step: only derivatives are due, all of them. */
        dc = r->deriv_all;
        nd = r->n_deriv_all;
    } else {
        int rc;
        if (x != r->x) {
            memcpy(r->x, x, n * sizeof *x);
        }
        rc = lb__run_eval_minor(r, t);
        if (rc != 0) {
            return rc;
        }
    }
    for (int k = 0; k < nd; k++) {
        const call *c = &dc[k];
        lb_status st;
        c->v->t = t;
        st = c->fn(c->v);
        if (st != LB_OK) {
            return call_failed(r, c->blk, st, "derivatives", t);
        }
    }
    if (r->check_dx) {
        /* An infinity or NaN would make an adaptive solver shrink its step without end. */
        double sum = 0;
        for (size_t i = 0; i < n; i++) {
            sum += r->dx[i];
        }
        if (!isfinite(sum)) {
            note_nonfinite(r, t);
            return 1;
        }
    }
    if (dx != r->dx) {
        memcpy(dx, r->dx, n * sizeof *dx);
    }
    return 0;
}

/* Outputs at a major step: continuous blocks and discrete blocks with a hit now. */
static lb_status call_event(run *r, int b, double t);

/* One pass over the major-step order; with_events: run the blocks' early events. */
static int major_pass(run *r, double t, int with_events)
{
    for (int k = 0; k < r->n_major; k++) {
        const call *c = &r->major[k];
        lb_status st;
        if (c->rate >= 0 && !r->hit[c->rate]) {
            continue;
        }
        if (c->loop1) {
            const lb_loop *L = &r->sys->loops[c->loop1 - 1];
            for (int j = 0; with_events && r->event_here[k] && j < L->n_blocks; j++) {
                lb_block *v = &r->views[L->blocks[j]];
                if (v->type->event) {
                    v->t = t;
                    v->zc_index = -1;
                    v->x_changed = 0;
                    if (v->type->event(v) != LB_OK) {
                        return call_failed(r, L->blocks[j], LB_ERROR, "event", t);
                    }
                    r->event_x_changed |= v->x_changed;
                }
            }
            if (lb__run_solve_loop(r, c->loop1 - 1, t) != 0) {
                return -1; /* an accepted step cannot be retried */
            }
            continue;
        }
        c->v->t = t;
        if (with_events && r->event_here[k]) {
            st = call_event(r, c->blk, t);
            if (st != LB_OK) {
                return -1;
            }
        }
        st = c->fn(c->v);
        if (st != LB_OK) {
            return call_failed(r, c->blk, st, "outputs", t);
        }
        if (c->inject) {
            lb__run_add_injection(r);
        }
    }
    return 0;
}

static int eval_major(run *r, double t)
{
    int moved = 0, any_hit = 0;
    size_t nm = r->sys->n_mode;
    r->valid = 0;
    r->event_x_changed = 0;
    for (int k = 0; k < r->sys->n_rates; k++) {
        any_hit |= r->hit[k];
    }
    /* Without events and sample hits a major step's outputs are exactly a minor evaluation's
     * (same blocks, same order, no modes to move): take the compiled schedule's path. */
    if (r->n_event == 0 && !any_hit && !r->live) {
        return lb__run_eval_minor(r, t);
    }
    memcpy(r->mode_prev, r->mode, nm * sizeof *r->mode);
    if (major_pass(r, t, 1) != 0) {
        return -1;
    }
    for (int j = 0; j < r->n_late; j++) {
        int before = r->event_x_changed;
        r->event_x_changed = 0;
        if (call_event(r, r->late[j], t) != LB_OK) {
            return -1;
        }
        moved |= r->event_x_changed;
        r->event_x_changed |= before;
    }
    /* A mode that changed here is a discontinuity of the right-hand side: the solver restarts
     * (with root finding it restarts after the located crossing anyway). */
    if (nm > 0 && memcmp(r->mode_prev, r->mode, nm * sizeof *r->mode) != 0) {
        r->event_x_changed = 1;
    }
    /* A late event that moved a state makes the outputs computed from it stale. */
    return moved ? major_pass(r, t, 0) : 0;
}

static void mark_hits(run *r, double t);

int lb__run_eval_major(run *r, double t)
{
    lb__run_set_t_major(r, t);
    mark_hits(r, t);
    return eval_major(r, t);
}

/* Run block b's event with the located crossing directions. */
static lb_status call_event(run *r, int b, double t)
{
    lb_block *v = &r->views[b];
    lb_status st;
    v->t = t;
    v->zc_index = -1;
    for (int i = 0; i < v->n_zc; i++) {
        if (v->zc_dir[i] != 0) {
            v->zc_index = i;
            break;
        }
    }
    v->x_changed = 0;
    st = v->type->event(v);
    if (st != LB_OK) {
        call_failed(r, b, st == LB_DISCARD ? LB_ERROR : st, "event", t);
        return LB_ERROR;
    }
    r->event_x_changed |= v->x_changed;
    return LB_OK;
}

/* Root functions for the solver: the surfaces of every block at (t, x). */
static int roots(void *user, double t, const double *x, double *g)
{
    run *r = user;
    int rc;
    if (x != r->x) {
        memcpy(r->x, x, r->sys->n_x * sizeof *x);
    }
    rc = lb__run_eval_minor(r, t);
    if (rc != 0) {
        return rc;
    }
    for (int k = 0; k < r->n_zcs; k++) {
        const call *c = &r->zcs[k];
        lb_status st;
        c->v->t = t;
        st = c->fn(c->v);
        if (st != LB_OK) {
            return call_failed(r, c->blk, st, "zero_crossings", t);
        }
    }
    memcpy(g, r->zc, r->sys->n_zc * sizeof *g);
    return 0;
}

/* Updates at a major step. Returns 1 when a state was reset or a discrete block ran, so a
 * solver restart is due; -1 on failure. */
static int do_updates(run *r, double t)
{
    int restart = 0;
    r->x_reset = 0;
    for (int k = 0; k < r->n_upd; k++) {
        const call *c = &r->upd[k];
        lb_status st;
        if (c->rate >= 0 && !r->hit[c->rate]) {
            continue;
        }
        c->v->t = t;
        c->v->x_changed = 0;
        st = c->fn(c->v);
        if (st != LB_OK) {
            /* A discarded update cannot be retried: the step is already accepted. */
            call_failed(r, c->blk, st == LB_DISCARD ? LB_ERROR : st, "update", t);
            return -1;
        }
        r->x_reset |= c->v->x_changed;
    }
    for (int k = 0; k < r->sys->n_rates; k++) {
        restart |= r->hit[k];
    }
    r->x_reset |= r->event_x_changed;
    return restart | r->x_reset;
}

lb_status lb__run_init_blocks(run *r, double t0, int restoring)
{
    const lb_system *sys = r->sys;
    lb__run_set_t_major(r, t0);
    for (int b = 0; b < sys->n_insts; b++) {
        lb_block *v = &r->views[b];
        lb_status st;
        v->t = t0;
        v->restoring = restoring;
        r->initialized = b + 1; /* terminate is called even after a failed init */
        st = sys->insts[b].type->init ? sys->insts[b].type->init(v) : LB_OK;
        if (st != LB_OK && r->nomem) {
            /* The engine's own service ran out of memory under the block (an aux buffer, an
             * expression program): not a model error. The block's message, if any, stays. */
            if (r->diag && r->diag->status != LB_OK) {
                r->diag->status = LB_ERR_NOMEM;
            } else {
                lb__inst_error(&sys->insts[b], r->diag, LB_ERR_NOMEM,
                               "block '%s' (%s): init failed: out of memory", sys->insts[b].path,
                               sys->insts[b].type->name);
            }
            return LB_ERR_NOMEM;
        }
        if (st != LB_OK) {
            lb_status why = r->nomem ? LB_ERR_NOMEM : LB_ERR_MODEL;
            lb__inst_error(&sys->insts[b], r->diag, why, "block '%s' (%s): init failed%s",
                           sys->insts[b].path, sys->insts[b].type->name,
                           r->nomem ? ": out of memory" : "");
            return why;
        }
    }
    /* Constant blocks and loops: once, in sorted order. */
    for (int k = 0; k < sys->n_order; k++) {
        int b = sys->order[k];
        if (b < 0) {
            if (sys->loops[-b - 1].rate == LB_RATE_CONST &&
                lb__run_solve_loop(r, -b - 1, t0) != 0) {
                return LB_ERR_SOLVER;
            }
            continue;
        }
        if (sys->insts[b].rate == LB_RATE_CONST && sys->insts[b].type->output) {
            lb_block *v = &r->views[b];
            v->t = t0;
            if (sys->insts[b].type->output(v) != LB_OK) {
                call_failed(r, b, LB_ERROR, "outputs", t0);
                return LB_ERR_MODEL;
            }
            if (b == r->inject_blk) {
                lb__run_add_injection(r);
            }
        }
    }
    return LB_OK;
}

void lb__run_terminate(run *r)
{
    for (int b = 0; b < r->initialized; b++) {
        if (r->sys->insts[b].type->terminate) {
            r->sys->insts[b].type->terminate(&r->views[b]);
        }
    }
}

/* ---- time bookkeeping ------------------------------------------------------------------- */

static double rate_time(const lb_rate *rt, long k)
{
    return rt->offset + (double)k * rt->period;
}

/* Next sample hit, time event or snapshot instant after the current ones, or stop. */
static double next_limit(const run *r, double stop)
{
    double t = stop, e = lb__run_next_event(r);
    if (e < t) {
        t = e;
    }
    if (r->stop_k < r->n_stops && r->stops[r->stop_k] < t) {
        t = r->stops[r->stop_k];
    }
    for (int k = 0; k < r->sys->n_rates; k++) {
        double h = rate_time(&r->sys->rates[k], r->rate_k[k]);
        if (h < t) {
            t = h;
        }
    }
    return t;
}

static void mark_hits(run *r, double t)
{
    for (int k = 0; k < r->sys->n_rates; k++) {
        r->hit[k] = lb__same_time(rate_time(&r->sys->rates[k], r->rate_k[k]), t);
    }
}

static void advance_hits(run *r)
{
    for (int k = 0; k < r->sys->n_rates; k++) {
        if (r->hit[k]) {
            r->rate_k[k]++;
        }
    }
}

/* ---- output ----------------------------------------------------------------------------- */

static int emit_row(run *r, const lb_sink *sink, double t, lb_sim_stats *stats)
{
    int pos = 0;
    const lb_system *sys = r->sys;
    for (int l = 0; l < sys->n_logs; l++) {
        const lb_logsig *g = &sys->logs[l];
        const double *src = r->sig + sys->insts[g->src.blk].y_off[g->src.port];
        memcpy(r->row + pos, src, (size_t)g->width * sizeof(double));
        pos += g->width;
    }
    stats->output_rows++;
    if (sink && sink->row && sink->row(sink->user, t, r->row, pos) != 0) {
        return -1;
    }
    return 0;
}

/* ---- the loop --------------------------------------------------------------------------- */

/* A diverging model must stop with a message, not integrate infinities: a NaN or an infinity
 * anywhere makes the sum non-finite, so one pass suffices on the good path. */
static int check_finite(run *r, double t)
{
    const lb_system *sys = r->sys;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0; /* four chains: this runs at every step */
    size_t i = 0, n = sys->n_x;
    for (; i + 4 <= n; i += 4) {
        s0 += r->x[i];
        s1 += r->x[i + 1];
        s2 += r->x[i + 2];
        s3 += r->x[i + 3];
    }
    for (; i < n; i++) {
        s0 += r->x[i];
    }
    for (i = 0; i < sys->n_z; i++) {
        s1 += r->z[i];
    }
    if (isfinite(s0 + s1 + s2 + s3)) {
        return 0;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int k = 0; k < in->n_x; k++) {
            if (!isfinite(r->x[in->x_off + (size_t)k])) {
                lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                               "simulation failed at t = %.17g: state %d of block '%s' (%s) is "
                               "%g (the model diverges)",
                               t, k + 1, in->path, in->type->name, r->x[in->x_off + (size_t)k]);
                return -1;
            }
        }
        for (int k = 0; k < in->n_z; k++) {
            if (!isfinite(r->z[in->z_off + (size_t)k])) {
                lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                               "simulation failed at t = %.17g: discrete state %d of block '%s' "
                               "(%s) is %g (the model diverges)",
                               t, k + 1, in->path, in->type->name, r->z[in->z_off + (size_t)k]);
                return -1;
            }
        }
    }
    /* Finite values whose sum overflows: large, but not a failure. */
    return 0;
}

/* Steps that stopped advancing: name the largest state, which is where a divergence shows (a
 * chattering switch has ordinary states and says so by its small values). */
static void report_stalled(run *r, const lb_loc *at, double t)
{
    const lb_system *sys = r->sys;
    int bb = -1, bk = 0;
    double big = -1;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int k = 0; k < in->n_x; k++) {
            double v = fabs(r->x[in->x_off + (size_t)k]);
            if (v > big) {
                big = v;
                bb = b;
                bk = k;
            }
        }
    }
    if (r->bad_blk >= 0) {
        const lb_inst *in = &sys->insts[r->bad_blk];
        lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                       "simulation failed at t = %.17g: the solver's steps stopped advancing: "
                       "the derivative of state %d of block '%s' (%s) is %g at t = %.17g (the "
                       "model diverges or leaves the domain of a function)",
                       t, r->bad_state + 1, in->path, in->type->name, r->bad_value, r->bad_t);
        return;
    }
    if (bb < 0) {
        lb__diag_at(r->diag, LB_ERR_SOLVER, at, "",
                    "simulation failed at t = %.17g: the solver's steps stopped advancing "
                    "(the model diverges or switches without end)",
                    t);
        return;
    }
    lb__inst_error(&sys->insts[bb], r->diag, LB_ERR_SOLVER,
                   "simulation failed at t = %.17g: the solver's steps stopped advancing (the "
                   "model diverges or switches without end); the largest state is state %d of "
                   "block '%s' (%s), %g",
                   t, bk + 1, sys->insts[bb].path, sys->insts[bb].type->name,
                   r->x[sys->insts[bb].x_off + (size_t)bk]);
}

/* The growth watchdog (max_abs): a model that blows up without overflowing (a fixed step too
 * large for a stiff mode gives 1e66 and exits 0 otherwise) stops, naming what grew. */
static int check_states_bound(run *r, const plan *p, double t)
{
    const lb_system *sys = r->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int k = 0; k < in->n_x + in->n_z; k++) {
            int cont = k < in->n_x;
            double v = cont ? r->x[in->x_off + (size_t)k] : r->z[in->z_off + (size_t)(k - in->n_x)];
            if (fabs(v) > p->max_abs) {
                lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                               "simulation stopped at t = %.17g: %s state %d of block '%s' (%s) "
                               "is %g, beyond max_abs = %g",
                               t, cont ? "continuous" : "discrete", cont ? k + 1 : k - in->n_x + 1,
                               in->path, in->type->name, v, p->max_abs);
                return -1;
            }
        }
    }
    return 0;
}

static int check_outputs_bound(run *r, const plan *p, double t)
{
    const lb_system *sys = r->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int o = 0; o < in->n_out; o++) {
            const double *y = r->sig + in->y_off[o];
            for (int e = 0; e < in->out_width[o]; e++) {
                if (fabs(y[e]) > p->max_abs) {
                    char port[64];
                    lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                                   "simulation stopped at t = %.17g: output '%s' (element %d) of "
                                   "block '%s' (%s) is %g, beyond max_abs = %g",
                                   t, lb__port_name(in, 0, o, port, sizeof port), e + 1, in->path,
                                   in->type->name, y[e], p->max_abs);
                    return -1;
                }
            }
        }
    }
    return 0;
}

double lb__run_grid_origin(const run *r)
{
    if (r->solver && r->sops->grid_origin) {
        return r->sops->grid_origin(r->solver);
    }
    return r->sops && !r->sops->variable_step ? r->grid_origin : NAN;
}

/* Hand a snapshot to the caller when the run stands at the next snapshot instant. */
static lb_status maybe_snapshot(run *r, double t)
{
    lb_snapshot *snap;
    int rc;
    if (r->stop_k >= r->n_stops || !lb__same_time(r->stops[r->stop_k], t)) {
        return LB_OK;
    }
    r->stop_k++;
    /* A resumed run starts without the loops' Jacobians: forget them here too, so both go on
     * identically. */
    for (int k = 0; k < r->sys->n_loops; k++) {
        lb__newton_reset(r->newton[k]);
    }
    if (!r->opts->on_snapshot) {
        return LB_OK;
    }
    snap = lb__snapshot_take(r, t);
    if (!snap) {
        lb__diag_at(r->diag, LB_ERR_NOMEM, NULL, "", "out of memory for the snapshot at t = %g", t);
        return LB_ERR_NOMEM;
    }
    rc = r->opts->on_snapshot(r->opts->snapshot_user, snap);
    lb_snapshot_destroy(snap);
    return rc == 0 ? LB_OK : LB_ERR_ABORTED;
}

/* A major step is outputs (major_step), logging, then updates (finish_major). The outputs are
 * computed only when something consumes them at this instant (a row, a sample hit, an update);
 * otherwise the next right-hand side computes them anyway. */
static lb_status major_step(run *r, double t, int row_due)
{
    int any_hit = 0;
    lb__run_set_t_major(r, t);
    mark_hits(r, t);
    for (int k = 0; k < r->sys->n_rates; k++) {
        any_hit |= r->hit[k];
    }
    r->evaluated = row_due || any_hit || r->n_upd > 0 || r->n_event > 0;
    if (!r->evaluated) {
        r->valid = 0;
        return LB_OK;
    }
    return eval_major(r, t) != 0 ? LB_ERR_SOLVER : LB_OK;
}

static lb_status finish_major(run *r, double t, int *restart, lb_sim_stats *stats)
{
    int rc = do_updates(r, t);
    if (rc < 0) {
        return LB_ERR_SOLVER;
    }
    /* Updates change discrete states, not the outputs computed at this step; only a reset of
     * continuous states makes the arena stale. */
    r->valid = r->evaluated && !r->x_reset;
    r->valid_t = t;
    *restart = rc;
    for (int k = 0; k < r->sys->n_rates; k++) {
        stats->sample_hits += r->hit[k];
    }
    advance_hits(r);
    return LB_OK;
}

static lb_status loop(run *r, const plan *p, const lb_sink *sink, lb_sim_stats *stats)
{
    const lb_system *sys = r->sys;
    char msg[512] = "";
    lb_solver *solver;
    double t = p->t_begin, t_prev = p->t_begin;
    long k_out = 0, tiny = 0;
    int restart = 0, tev_here = 0;
    lb_status st;
    const lb_loc where = lb__run_loc(sys), *at = &where;
    lb_ode ode = {(int)sys->n_x, 0, rhs, NULL, r, r->x, r->dx, NULL, NULL};
    if (r->roots_on) {
        ode.n_roots = (int)sys->n_zc;
        ode.roots = roots;
    }
    if (p->ops->wants_jacobian && (st = lb__run_jacobian_attach(r, &ode)) != LB_OK) {
        return st;
    }
    /* The solver's memory, now that its structure is known, before it is created. */
    if (p->ops->memory) {
        lb_solver_memory m;
        size_t jac = lb__run_jacobian_bytes(r);
        p->ops->memory(sys->n_x, (size_t)ode.n_roots, ode.jac_pattern, p->set.linear_solver, &m);
        if (lb__budget_check_solver(sys->ctx, at, r->mem_used, jac, p->ops->name, sys->n_x, &m,
                                    r->diag) != LB_OK) {
            return LB_ERR_MODEL;
        }
        r->mem_used += jac + m.bytes; /* fits: checked against the limit just now */
    }

    for (int k = 0; k < sys->n_rates; k++) {
        const lb_rate *rt = &sys->rates[k];
        r->rate_k[k] = (long)ceil((t - rt->offset) / rt->period - 1e-9);
        if (r->rate_k[k] < 0) {
            r->rate_k[k] = 0;
        }
    }
    r->stops = p->stops;
    r->n_stops = p->n_stops;
    r->stop_k = 0;
    r->sops = p->ops;
    r->grid_origin = isnan(p->set.grid_origin) ? t : p->set.grid_origin;
    st = maybe_snapshot(r, t);
    if (st != LB_OK) {
        return st;
    }
    /* The first row: at the start, or at a resumed instant that is on the output grid. */
    k_out = (long)ceil((t - p->t0) / p->dt_out - 1e-9);
    {
        double to = p->t0 + (double)k_out * p->dt_out;
        int row = lb__same_time(to, t);
        st = major_step(r, t, row);
        if (st == LB_OK && row) {
            if (emit_row(r, sink, to, stats) != 0) {
                return LB_ERR_ABORTED;
            }
            k_out++;
        }
    }
    if (st == LB_OK) {
        st = finish_major(r, t, &restart, stats);
    }
    if (st != LB_OK) {
        return st;
    }
    lb__run_time_events(r, t);
    r->grid_origin = isnan(p->set.grid_origin) ? t : p->set.grid_origin;
    solver = p->ops->create(&ode, &p->set, t, r->x, msg, sizeof msg);
    r->solver = solver;
    r->sops = p->ops;
    if (!solver) {
        lb_status why = p->nomem ? LB_ERR_NOMEM : LB_ERR_SOLVER;
        lb__diag_at(r->diag, why, at, "", "cannot start solver %s: %s", p->ops->name, msg);
        return why;
    }
    while (st == LB_OK && t < p->stop && !lb__same_time(t, p->stop)) {
        double t_new, limit = next_limit(r, p->stop);
        lb_step_result res = p->ops->step(solver, limit, &t_new);
        const double *xs;
        if (res == LB_STEP_FAIL) {
            if (r->bad_blk >= 0 && !r->loop_msg[0]) {
                /* The solver gave up shrinking a step whose derivatives were not finite: the
                 * model diverges, and the block it shows in first is named. */
                const lb_inst *in = &sys->insts[r->bad_blk];
                lb__inst_error(in, r->diag, LB_ERR_SOLVER,
                               "simulation failed at t = %.17g: the derivative of state %d of "
                               "block '%s' (%s) is %g (the model diverges); the solver says: %s",
                               r->bad_t, r->bad_state + 1, in->path, in->type->name, r->bad_value,
                               p->ops->message(solver));
            } else if (!r->loop_msg[0]) {
                lb__diag_at(r->diag, LB_ERR_SOLVER, at, "", "simulation failed: %s",
                            p->ops->message(solver));
            }
            st = LB_ERR_SOLVER;
            break;
        }
        if (lb__same_time(t_new, limit)) {
            t_new = limit;
        }
        if (res == LB_STEP_ROOT) {
            p->ops->roots_found(solver, r->roots);
            stats->events++;
        }
        /* Output instants strictly inside the step come from dense output, at the grid time
         * itself (t0 + k * output_step from the integer k); one on the step's end (to rounding)
         * is the major step's. Mode blocks give their true function there (discont.c). */
        for (;;) {
            double to = p->t0 + (double)k_out * p->dt_out;
            if (to > t_new || lb__same_time(to, t_new) || to > p->stop) {
                break;
            }
            if (p->ops->dense(solver, to, r->x) != 0 || lb__run_eval_row(r, to) != 0) {
                st = LB_ERR_SOLVER;
                break;
            }
            if (emit_row(r, sink, to, stats) != 0) {
                st = LB_ERR_ABORTED;
                break;
            }
            k_out++;
        }
        if (st != LB_OK) {
            break;
        }
        /* The located directions only now: the rows inside the step lie before the crossing. */
        if (res == LB_STEP_ROOT) {
            memcpy(r->zcdir, r->roots, sys->n_zc * sizeof *r->zcdir);
        }
        t = t_new;
        r->loop_msg[0] = 0; /* loop failures at rejected trial points are forgotten */
        xs = p->ops->state(solver);
        memcpy(r->x, xs, sys->n_x * sizeof *xs);
        if (check_finite(r, t) != 0 || (p->max_abs > 0 && check_states_bound(r, p, t) != 0)) {
            st = LB_ERR_SOLVER;
            break;
        }
        /* Steps that no longer move time (a state racing to overflow, a chattering switch)
         * would go on for ever: stop after a long run of them. */
        tiny = t - t_prev <= 1e-13 * fmax(1.0, fabs(t)) ? tiny + 1 : 0;
        if (tiny == 0) {
            r->bad_blk = -1; /* time advanced: the trial points before are forgotten */
        }
        if (tiny > 1000) {
            report_stalled(r, at, t);
            st = LB_ERR_SOLVER;
            break;
        }
        t_prev = t;
        tev_here = lb__run_event_at(r, t);
        /* Where the inputs of delay lines may jump, they record the left limit first: the
         * outputs from the pieces of the step that just ended (t_major is still its start). */
        if (r->n_hist > 0) {
            int jump = tev_here || res == LB_STEP_ROOT;
            mark_hits(r, t);
            for (int k = 0; k < sys->n_rates; k++) {
                jump |= r->hit[k];
            }
            if (jump && lb__run_record_side(r, t, -1) != 0) {
                st = LB_ERR_SOLVER;
                break;
            }
        }
        st = maybe_snapshot(r, t);
        if (st != LB_OK) {
            break;
        }
        {
            double to = p->t0 + (double)k_out * p->dt_out;
            int at_out = lb__same_time(to, t);
            /* The stop time gets a row even off the output grid. */
            int at_end = lb__same_time(t, p->stop) &&
                         !lb__same_time(p->t0 + (double)(k_out - 1) * p->dt_out, t);
            int row = at_out || at_end;
            st = major_step(r, t, row);
            if (st == LB_OK && p->max_abs > 0 && r->evaluated &&
                check_outputs_bound(r, p, t) != 0) {
                st = LB_ERR_SOLVER;
            }
            if (st != LB_OK) {
                break;
            }
            /* A row on the grid carries the grid time; the value is the one from the event on
             * when an event falls on it. */
            if (row) {
                if (emit_row(r, sink, at_out ? to : t, stats) != 0) {
                    st = LB_ERR_ABORTED;
                    break;
                }
                k_out++;
            }
        }
        st = finish_major(r, t, &restart, stats);
        if (st == LB_OK && r->n_hist > 0 && r->x_reset && lb__run_record_side(r, t, +1) != 0) {
            st = LB_ERR_SOLVER;
        }
        lb__run_time_events(r, t);
        /* A time event is a discontinuity of the right-hand side: the solver starts afresh. */
        restart |= tev_here;
        if (res == LB_STEP_ROOT) {
            /* The crossing has been acted on; the right-hand side changed piece. */
            memset(r->zcdir, 0, sys->n_zc * sizeof *r->zcdir);
            restart = 1;
        }
        for (int k = 0; restart && k < sys->n_loops; k++) {
            lb__newton_reset(r->newton[k]); /* the loops' Jacobians are stale after a jump */
        }
        if (st == LB_OK && restart && p->ops->reset(solver, t, r->x) != 0) {
            lb__diag_at(r->diag, LB_ERR_SOLVER, at, "", "cannot restart the solver at t = %.17g",
                        t);
            st = LB_ERR_SOLVER;
        }
    }
    {
        lb_solver_stats ss;
        p->ops->stats(solver, &ss);
        stats->steps = ss.steps;
        stats->rejected_steps = ss.rejected;
        stats->rhs_evals = ss.rhs_evals;
    }
    p->ops->destroy(solver);
    r->solver = NULL;
    return st;
}

lb_status lb_system_effective_options(const lb_system *sys, const lb_sim_options *opts,
                                      lb_sim_options *out, lb_diag *diag)
{
    plan p;
    lb_status st;
    memset(&p, 0, sizeof p);
    st = lb__make_plan(sys, opts, &p, diag);
    lb__free(sys->ctx, p.stops);
    if (st != LB_OK) {
        return st;
    }
    if (opts) {
        *out = *opts;
    } else {
        lb_sim_options_init(out);
    }
    out->solver = p.ops->name;
    out->start_time = p.t0;
    out->stop_time = p.stop;
    out->step = p.ops->variable_step ? NAN : p.set.h;
    out->rtol = p.set.rtol;
    out->atol = p.set.atol;
    out->max_step = p.set.max_step;
    out->output_step = p.dt_out;
    out->zero_crossings = p.zero_crossings;
    out->seed = opts && opts->seed >= 0 ? opts->seed : sys->settings.seed;
    out->max_abs = p.max_abs > 0 ? p.max_abs : NAN;
    return LB_OK;
}

lb_status lb_system_simulate(const lb_system *sys, const lb_sim_options *opts, const lb_sink *sink,
                             lb_sim_stats *stats, lb_diag *diag)
{
    run r;
    plan p;
    lb_sim_stats local;
    lb_sim_options none_opts;
    lb_status st;
    double wall = now_seconds();
    lb_sim_options_init(&none_opts);
    memset(&p, 0, sizeof p);
    if (!stats) {
        stats = &local;
    }
    memset(stats, 0, sizeof *stats);
    memset(&r, 0, sizeof r);
    r.sys = sys;
    r.diag = diag;
    st = lb__make_plan(sys, opts, &p, diag);
    if (st != LB_OK) {
        lb__free(sys->ctx, p.stops);
        return st;
    }
    r.roots_on = p.zero_crossings && p.ops->variable_step && sys->n_zc > 0;
    r.inject_blk = -1;
    if (opts && opts->inject_signal) {
        lb_src src;
        if (lb__find_signal(sys, opts->inject_signal, &src) != 0) {
            lb_loc where = lb__run_loc(sys);
            lb__diag_at(diag, LB_ERR_USAGE, &where, "", "'%s' names no signal of the diagram",
                        opts->inject_signal);
            lb__free(sys->ctx, p.stops);
            return LB_ERR_USAGE;
        }
        r.inject_blk = src.blk;
        r.inject_port = src.port;
        r.inject_value = opts->inject_value;
    }
    r.check_dx = p.ops->variable_step;
    r.bad_blk = -1;
    r.stats = stats;
    r.opts = opts ? opts : &none_opts;
    r.seed = (uint64_t)(r.opts->seed >= 0 ? r.opts->seed : sys->settings.seed);
    st = lb__run_alloc(&r);
    /* Crossings not located: mode blocks evaluate their true function at trial points. */
    r.live = !r.roots_on && r.n_sel_trial > 0;
    if (st == LB_OK) {
        const char **names = lb__alloc(sys->ctx, (size_t)(sys->n_logs + 1) * sizeof *names);
        int *widths = lb__alloc(sys->ctx, (size_t)(sys->n_logs + 1) * sizeof *widths);
        lb__run_views(&r);
        if (!names || !widths) {
            st = LB_ERR_NOMEM;
        }
        for (int l = 0; st == LB_OK && l < sys->n_logs; l++) {
            names[l] = sys->logs[l].name;
            widths[l] = sys->logs[l].width;
        }
        if (st == LB_OK && sink && sink->begin &&
            sink->begin(sink->user, sys->n_logs, names, widths) != 0) {
            st = LB_ERR_ABORTED;
        }
        lb__free(sys->ctx, (void *)names);
        lb__free(sys->ctx, widths);
    }
    if (st == LB_OK && r.opts->resume) {
        st = lb__snapshot_restore(&r, r.opts->resume, diag);
    }
    if (st == LB_OK) {
        st = lb__run_init_blocks(&r, p.t_begin, r.opts->resume != NULL);
    }
    if (st == LB_OK) {
        st = loop(&r, &p, sink, stats);
    }
    lb__run_terminate(&r);
    if (st != LB_OK && r.over_budget) {
        st = LB_ERR_MODEL; /* a buffer's growth passed the memory limit: diag says which */
    }
    if (st != LB_OK && r.loop_msg[0]) {
        /* Point at the first block of the loop that failed. */
        const lb_inst *in = &sys->insts[r.loop_fail_blk];
        lb__diag_at(diag, st, &in->mb->loc, in->path, "simulation failed: %s", r.loop_msg);
    }
    if (st != LB_OK && diag && diag->status == LB_OK) {
        lb_loc where = lb__run_loc(sys);
        lb__diag_at(diag, st, &where, "", "%s", lb_status_str(st));
    }
    if (sink && sink->end) {
        sink->end(sink->user, st);
    }
    lb__run_free(&r);
    lb__free(sys->ctx, p.stops);
    stats->wall_time = now_seconds() - wall;
    return st;
}
