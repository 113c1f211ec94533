/*
 * Compiling a model into a system: flatten (flatten.c), then propagate widths through every
 * block's setup, resolve inherited sample times, sort by port-level feedthrough (sort.c), lay
 * out the arenas and read the simulation settings.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/plan.h"
#include "engine/core/size.h"
#include "solver/solver.h"

#define PORT_CAP 64

void lb__inst_error(const lb_inst *in, lb_diag *diag, lb_status st, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(diag, st, in->mb ? &in->mb->loc : NULL, in->path, "%s", msg);
}

/* ---- setup ---------------------------------------------------------------------------- */

static void copy_setup(lb_inst *in, const lb_setup *s)
{
    for (int o = 0; o < s->n_out; o++) {
        in->out_width[o] = s->out_width[o];
        for (int i = 0; i < s->n_in; i++) {
            in->ft[o * s->n_in + i] = s->feedthrough[o * s->in_cap + i] ? 1 : 0;
        }
    }
    for (int i = 0; i < s->n_in; i++) {
        in->in_width[i] = s->in_width[i];
    }
    in->n_x = s->n_cstates;
    in->n_z = s->n_dstates;
    in->n_zc = s->n_zc;
    in->n_mode = s->n_modes;
    in->work_size = s->work_size;
    in->st = s->sample_time;
    in->max_step = s->max_step > 0 ? s->max_step : 0;
}

static lb_status alloc_ports(lb_system *sys, lb_inst *in, int n_in, int n_out)
{
    lb_context *ctx = sys->ctx;
    lb__free(ctx, in->in_width);
    lb__free(ctx, in->out_width);
    lb__free(ctx, in->ft);
    in->n_in = n_in;
    in->n_out = n_out;
    in->in_width = lb__alloc(ctx, (size_t)(n_in ? n_in : 1) * sizeof(int));
    in->out_width = lb__alloc(ctx, (size_t)(n_out ? n_out : 1) * sizeof(int));
    in->ft = lb__alloc(ctx, (size_t)(n_in > 0 && n_out > 0 ? n_in * n_out : 1));
    return in->in_width && in->out_width && in->ft ? LB_OK : LB_ERR_NOMEM;
}

static lb_status check_setup(const lb_inst *in, const lb_setup *s, lb_diag *diag)
{
    const lb_block_type *t = in->type;
    if ((t->n_inputs != LB_PORTS_VARIADIC && s->n_in != t->n_inputs) ||
        (t->n_outputs != LB_PORTS_VARIADIC && s->n_out != t->n_outputs) || s->n_in < 0 ||
        s->n_out < 0 || s->n_cstates < 0 || s->n_dstates < 0 || s->n_zc < 0 || s->n_modes < 0) {
        lb__inst_error(in, diag, LB_ERR_MODEL,
                       "block '%s' (%s): setup returned inconsistent port or state counts",
                       in->path, t->name);
        return LB_ERR_MODEL;
    }
    if (s->n_cstates > 0 && !t->derivatives) {
        lb__inst_error(in, diag, LB_ERR_MODEL,
                       "block '%s' (%s) declares continuous states but has no derivatives",
                       in->path, t->name);
        return LB_ERR_MODEL;
    }
    if (s->sample_time.kind == LB_SAMPLE_DISCRETE &&
        !(s->sample_time.period > 0 && s->sample_time.offset >= 0 &&
          s->sample_time.offset < s->sample_time.period)) {
        lb__inst_error(in, diag, LB_ERR_MODEL,
                       "block '%s' (%s): a discrete sample time needs period > 0 and 0 <= offset "
                       "< period",
                       in->path, t->name);
        return LB_ERR_MODEL;
    }
    return LB_OK;
}

lb_status lb__inst_setup(lb_system *sys, int idx, int final, lb_diag *diag)
{
    lb_inst *in = &sys->insts[idx];
    const lb_block_type *t = in->type;
    int probe = in->in_width == NULL;
    int n_in = probe ? (t->n_inputs == LB_PORTS_VARIADIC ? 1 : t->n_inputs) : in->n_in;
    int n_out = probe ? (t->n_outputs == LB_PORTS_VARIADIC ? 1 : t->n_outputs) : in->n_out;
    lb_setup s;
    lb_status st;
    in->hctx.in = in; /* the instance array may have moved since the last call */
    st = lb__setup_call(&sys->ctx->alloc, t, &in->host, in->params, final, n_in, n_out,
                        probe ? NULL : in->in_width, probe ? NULL : in->out_width, &s);
    if (st == LB_ERR_NOMEM || (st != LB_OK && diag && diag->status == LB_ERR_NOMEM)) {
        return LB_ERR_NOMEM; /* the block failed because a host service ran out of memory */
    }
    if (st != LB_OK) {
        lb__inst_error(in, diag, LB_ERR_MODEL,
                       st == LB_ERR_USAGE ? "block '%s' (%s): setup keeps asking for more ports"
                                          : "block '%s' (%s): setup failed",
                       in->path, t->name);
        return LB_ERR_MODEL;
    }
    st = check_setup(in, &s, diag);
    if (st == LB_OK && (probe || s.n_in != in->n_in || s.n_out != in->n_out)) {
        if (!probe) {
            lb__inst_error(in, diag, LB_ERR_MODEL, "block '%s' (%s): setup changed its port counts",
                           in->path, t->name);
            st = LB_ERR_MODEL;
        } else {
            st = alloc_ports(sys, in, s.n_in, s.n_out);
        }
    }
    if (st == LB_OK) {
        copy_setup(in, &s);
    }
    lb__setup_free(&sys->ctx->alloc, &s);
    return st;
}

/* ---- widths --------------------------------------------------------------------------- */

/* Give each input the width of its driver; returns 1 when something changed. */
static int pull_widths(lb_system *sys, lb_inst *in)
{
    int changed = 0;
    for (int i = 0; i < in->n_in; i++) {
        int w = sys->insts[in->in_src[i].blk].out_width[in->in_src[i].port];
        if (in->in_width[i] != w) {
            in->in_width[i] = w;
            changed = 1;
        }
    }
    return changed;
}

/* The blocks that read each block's outputs: blk[off[b] .. off[b + 1]) (a block reading b
 * through several inputs appears once per input). Widths and sample times propagate along
 * these, so a change is passed on only to whom it concerns instead of sweeping every block
 * again (a sweep per step of a chain written against the data flow is quadratic). */
typedef struct consumers {
    int *off, *blk;
} consumers;

static lb_status consumers_build(const lb_system *sys, consumers *c)
{
    lb_context *ctx = sys->ctx;
    int n = sys->n_insts, m = 0, *fill;
    c->off = lb__alloc(ctx, (size_t)(n + 2) * sizeof(int));
    c->blk = NULL;
    fill = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    if (!c->off || !fill) {
        lb__free(ctx, fill);
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < n; b++) {
        for (int i = 0; i < sys->insts[b].n_in; i++) {
            c->off[sys->insts[b].in_src[i].blk + 1]++;
            m++;
        }
    }
    for (int b = 0; b < n; b++) {
        c->off[b + 1] += c->off[b];
    }
    c->blk = lb__alloc(ctx, (size_t)(m + 1) * sizeof(int));
    if (!c->blk) {
        lb__free(ctx, fill);
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < n; b++) {
        for (int i = 0; i < sys->insts[b].n_in; i++) {
            int src = sys->insts[b].in_src[i].blk;
            c->blk[c->off[src] + fill[src]++] = b;
        }
    }
    lb__free(ctx, fill);
    return LB_OK;
}

static void consumers_free(lb_context *ctx, consumers *c)
{
    lb__free(ctx, c->off);
    lb__free(ctx, c->blk);
}

/* A FIFO of blocks in which each block waits at most once. */
typedef struct worklist {
    int *q;
    unsigned char *queued;
    int head, count, cap;
} worklist;

static lb_status worklist_init(lb_context *ctx, worklist *w, int n)
{
    w->cap = n + 1;
    w->head = w->count = 0;
    w->q = lb__alloc(ctx, (size_t)w->cap * sizeof(int));
    w->queued = lb__alloc(ctx, (size_t)w->cap);
    return w->q && w->queued ? LB_OK : LB_ERR_NOMEM;
}

static void worklist_free(lb_context *ctx, worklist *w)
{
    lb__free(ctx, w->q);
    lb__free(ctx, w->queued);
}

static void worklist_push(worklist *w, int b)
{
    if (!w->queued[b]) {
        w->queued[b] = 1;
        w->q[(w->head + w->count++) % w->cap] = b;
    }
}

static int worklist_pop(worklist *w, int *b)
{
    if (w->count == 0) {
        return 0;
    }
    *b = w->q[w->head];
    w->head = (w->head + 1) % w->cap;
    w->count--;
    w->queued[*b] = 0;
    return 1;
}

static void push_consumers(worklist *w, const consumers *c, int b)
{
    for (int k = c->off[b]; k < c->off[b + 1]; k++) {
        worklist_push(w, c->blk[k]);
    }
}

static lb_status propagate_widths(lb_system *sys, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    int n = sys->n_insts, max_out = 1, b;
    long budget = 64;
    unsigned char *forced = lb__alloc(ctx, (size_t)(n > 0 ? n : 1));
    int *saved;
    consumers c = {NULL, NULL};
    worklist w = {NULL, NULL, 0, 0, 0};
    lb_status st;
    for (b = 0; b < n; b++) {
        max_out = sys->insts[b].n_out > max_out ? sys->insts[b].n_out : max_out;
        budget += 8L * (1 + sys->insts[b].n_in);
    }
    saved = lb__alloc(ctx, (size_t)(max_out > 0 ? max_out : 1) * sizeof *saved);
    st = forced && saved ? consumers_build(sys, &c) : LB_ERR_NOMEM;
    if (st == LB_OK) {
        st = worklist_init(ctx, &w, n);
    }
    for (b = 0; st == LB_OK && b < n; b++) {
        for (int i = 0; i < sys->insts[b].n_in; i++) {
            sys->insts[b].in_width[i] = -1; /* forces the first call */
        }
        worklist_push(&w, b);
    }
    while (st == LB_OK) {
        while (st == LB_OK && budget > 0 && worklist_pop(&w, &b)) {
            lb_inst *in = &sys->insts[b];
            int changed = 0;
            if (!pull_widths(sys, in)) {
                continue;
            }
            budget--;
            if (in->n_out > 0) {
                memcpy(saved, in->out_width, (size_t)in->n_out * sizeof *saved);
            }
            st = lb__inst_setup(sys, b, 0, diag);
            for (int o = 0; st == LB_OK && o < in->n_out; o++) {
                /* A width the engine defaulted stays until the block knows better. */
                if (forced[b] && in->out_width[o] == 0) {
                    in->out_width[o] = saved[o];
                }
                changed |= in->out_width[o] != saved[o];
            }
            if (changed) {
                push_consumers(&w, &c, b);
            }
        }
        if (st != LB_OK || budget <= 0) {
            break; /* final_setup reports what is still unknown */
        }
        /* Nothing more can be inferred (a loop of width-inheriting blocks): default the first
         * unknown output to a scalar, as other tools do, and go on from there. */
        for (b = 0; b < n; b++) {
            lb_inst *in = &sys->insts[b];
            int o = 0;
            while (o < in->n_out && in->out_width[o] != 0) {
                o++;
            }
            if (o < in->n_out) {
                in->out_width[o] = 1;
                forced[b] = 1;
                push_consumers(&w, &c, b);
                break;
            }
        }
        if (b == n) {
            break; /* every width is known */
        }
    }
    worklist_free(ctx, &w);
    consumers_free(ctx, &c);
    lb__free(ctx, saved);
    lb__free(ctx, forced);
    return st;
}

static lb_status final_setup(lb_system *sys, lb_diag *diag)
{
    lb_status st = LB_OK;
    for (int pass = 0; pass < 4; pass++) {
        int changed = 0;
        for (int b = 0; b < sys->n_insts && st == LB_OK; b++) {
            lb_inst *in = &sys->insts[b];
            int before[PORT_CAP];
            int n = in->n_out < PORT_CAP ? in->n_out : PORT_CAP;
            memcpy(before, in->out_width, (size_t)n * sizeof *before);
            pull_widths(sys, in);
            st = lb__inst_setup(sys, b, 1, diag);
            for (int o = 0; st == LB_OK && o < n; o++) {
                changed |= before[o] != in->out_width[o];
            }
        }
        if (st != LB_OK || !changed) {
            break;
        }
    }
    for (int b = 0; b < sys->n_insts && st == LB_OK; b++) {
        lb_inst *in = &sys->insts[b];
        char pa[64], pb[64];
        for (int o = 0; o < in->n_out; o++) {
            if (in->out_width[o] <= 0) {
                lb__inst_error(in, diag, LB_ERR_MODEL,
                               "block '%s' (%s): the width of output '%s' cannot be determined",
                               in->path, in->type->name, lb__port_name(in, 0, o, pa, sizeof pa));
                return LB_ERR_MODEL;
            }
        }
        for (int i = 0; i < in->n_in; i++) {
            const lb_inst *src = &sys->insts[in->in_src[i].blk];
            int have = src->out_width[in->in_src[i].port];
            if (in->in_width[i] != have) {
                lb__inst_error(in, diag, LB_ERR_MODEL,
                               "width mismatch: '%s.%s' has width %d but '%s.%s' (%s) needs "
                               "width %d",
                               src->path, lb__port_name(src, 0, in->in_src[i].port, pa, sizeof pa),
                               have, in->path, lb__port_name(in, 1, i, pb, sizeof pb),
                               in->type->name, in->in_width[i]);
                return LB_ERR_MODEL;
            }
        }
    }
    return st;
}

/* ---- sample times --------------------------------------------------------------------- */

static int same_rate(double p1, double o1, double p2, double o2)
{
    double tol = 1e-12 * fmax(fabs(p1), fabs(p2));
    return fabs(p1 - p2) <= tol && fabs(o1 - o2) <= tol + 1e-15;
}

/* Combine the rates of a block's drivers: all constant -> constant, one discrete rate -> that
 * rate, anything else -> continuous. unknown inputs are skipped. Returns 0 when every input is
 * still unknown. */
static int inherit(const lb_system *sys, const lb_inst *in, const unsigned char *known,
                   lb_sample_time *out)
{
    int any = 0;
    lb_sample_time r = {LB_SAMPLE_CONSTANT, 0, 0};
    for (int i = 0; i < in->n_in; i++) {
        int b = in->in_src[i].blk;
        const lb_sample_time *s = &sys->insts[b].st;
        if (!known[b]) {
            continue;
        }
        any = 1;
        if (s->kind == LB_SAMPLE_CONSTANT) {
            continue;
        }
        if (s->kind == LB_SAMPLE_CONTINUOUS) {
            r.kind = LB_SAMPLE_CONTINUOUS;
        } else if (r.kind == LB_SAMPLE_CONSTANT) {
            r = *s;
        } else if (r.kind == LB_SAMPLE_DISCRETE &&
                   !same_rate(r.period, r.offset, s->period, s->offset)) {
            r.kind = LB_SAMPLE_CONTINUOUS;
        }
    }
    *out = r;
    return any;
}

static lb_status resolve_sample_times(lb_system *sys, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    int n = sys->n_insts;
    unsigned char *known = lb__alloc(ctx, (size_t)(n ? n : 1));
    if (!known) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < n; b++) {
        known[b] = sys->insts[b].st.kind != LB_SAMPLE_INHERITED;
        if (sys->insts[b].n_in == 0 && !known[b]) {
            sys->insts[b].st.kind = LB_SAMPLE_CONSTANT;
            known[b] = 1;
        }
    }
    /* Propagate to a fixed point; a rate only ever moves constant -> discrete -> continuous,
     * so a block changes at most a few times and passes each change to its readers. */
    {
        consumers c = {NULL, NULL};
        worklist w = {NULL, NULL, 0, 0, 0};
        lb_status st = consumers_build(sys, &c);
        int b;
        if (st == LB_OK) {
            st = worklist_init(ctx, &w, n);
        }
        for (b = 0; st == LB_OK && b < n; b++) {
            worklist_push(&w, b);
        }
        while (st == LB_OK && worklist_pop(&w, &b)) {
            lb_inst *in = &sys->insts[b];
            lb_sample_time r;
            if (in->type && in->st.kind != LB_SAMPLE_INHERITED && known[b] == 1) {
                continue;
            }
            if (inherit(sys, in, known, &r)) {
                if (!known[b] || r.kind != in->st.kind ||
                    (r.kind == LB_SAMPLE_DISCRETE &&
                     !same_rate(r.period, r.offset, in->st.period, in->st.offset))) {
                    in->st = r;
                    known[b] = 2; /* inherited, may still change */
                    push_consumers(&w, &c, b);
                }
            }
        }
        worklist_free(ctx, &w);
        consumers_free(ctx, &c);
        if (st != LB_OK) {
            lb__free(ctx, known);
            return st;
        }
    }
    for (int b = 0; b < n; b++) {
        lb_inst *in = &sys->insts[b];
        if (!known[b]) {
            in->st.kind = LB_SAMPLE_CONTINUOUS;
        }
        if (in->st.kind == LB_SAMPLE_CONTINUOUS && in->n_z > 0) {
            lb__inst_error(in, diag, LB_ERR_MODEL,
                           "block '%s' (%s) has discrete states but no discrete sample time: set "
                           "its sample_time parameter or drive it from a discrete block",
                           in->path, in->type->name);
            lb__free(ctx, known);
            return LB_ERR_MODEL;
        }
    }
    lb__free(ctx, known);
    return LB_OK;
}

static lb_status assign_rates(lb_system *sys)
{
    for (int b = 0; b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b];
        int r;
        if (in->st.kind == LB_SAMPLE_CONTINUOUS) {
            in->rate = LB_RATE_CONT;
            continue;
        }
        if (in->st.kind == LB_SAMPLE_CONSTANT) {
            in->rate = LB_RATE_CONST;
            continue;
        }
        for (r = 0; r < sys->n_rates; r++) {
            if (same_rate(sys->rates[r].period, sys->rates[r].offset, in->st.period,
                          in->st.offset)) {
                break;
            }
        }
        if (r == sys->n_rates) {
            lb_rate *a = lb__realloc(sys->ctx, sys->rates, (size_t)(r + 1) * sizeof *a);
            if (!a) {
                return LB_ERR_NOMEM;
            }
            sys->rates = a;
            sys->rates[r].period = in->st.period;
            sys->rates[r].offset = in->st.offset;
            sys->n_rates++;
        }
        in->rate = r;
    }
    return LB_OK;
}

/* ---- layout --------------------------------------------------------------------------- */

static size_t align16(size_t n)
{
    return (n + 15) & ~(size_t)15;
}

static lb_status layout(lb_system *sys)
{
    for (int b = 0; b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b];
        in->y_off = lb__alloc(sys->ctx, (size_t)(in->n_out ? in->n_out : 1) * sizeof(size_t));
        if (!in->y_off) {
            return LB_ERR_NOMEM;
        }
        /* Checked sums: a diagram may ask for any widths; an overflow leaves SIZE_MAX, which
         * check_memory refuses. */
        for (int o = 0; o < in->n_out; o++) {
            in->y_off[o] = sys->n_signals;
            lb__size_add(sys->n_signals, (size_t)in->out_width[o], &sys->n_signals);
        }
        in->x_off = sys->n_x;
        lb__size_add(sys->n_x, (size_t)in->n_x, &sys->n_x);
        in->z_off = sys->n_z;
        lb__size_add(sys->n_z, (size_t)in->n_z, &sys->n_z);
        in->zc_off = sys->n_zc;
        lb__size_add(sys->n_zc, (size_t)in->n_zc, &sys->n_zc);
        in->mode_off = sys->n_mode;
        lb__size_add(sys->n_mode, (size_t)in->n_mode, &sys->n_mode);
        in->work_off = sys->work_bytes;
        lb__size_add(sys->work_bytes, align16(in->work_size), &sys->work_bytes);
    }
    for (int l = 0; l < sys->n_logs; l++) {
        lb_logsig *g = &sys->logs[l];
        g->width = sys->insts[g->src.blk].out_width[g->src.port];
    }
    return LB_OK;
}

/* The values of one output row, or SIZE_MAX when the sum does not fit a size. */
static size_t row_values(const lb_system *sys)
{
    size_t w = 0;
    for (int l = 0; l < sys->n_logs; l++) {
        if (lb__size_add(w, (size_t)sys->logs[l].width, &w) != 0) {
            return SIZE_MAX;
        }
    }
    return w;
}

/* The buffers of one run (every signal, state, derivative, surface, mode, the work memory and
 * the output row, in bytes) and the parameter values together against the memory limit, and
 * the output row against what lb_sink can carry: a few hundred bytes of diagram can ask for
 * terabytes (a Mux of 500 inputs of 4M values, one signal logged a thousand times). */
static lb_status check_memory(lb_system *sys, const lb_budget *b, lb_diag *diag)
{
    size_t row = row_values(sys), doubles = 0, bytes = 0, limit = lb__limit_size(b->lim.memory);
    int row_int;
    char what[400];
    lb_loc at = lb__run_loc(sys);
    int over = lb__size_add(doubles, sys->n_signals, &doubles) != 0 ||
               lb__size_add_mul(&doubles, sys->n_x, 2) != 0 ||
               lb__size_add(doubles, sys->n_z, &doubles) != 0 ||
               lb__size_add(doubles, sys->n_zc, &doubles) != 0 ||
               lb__size_add(doubles, sys->n_mode, &doubles) != 0 ||
               lb__size_add(doubles, row, &doubles) != 0 ||
               lb__size_add_mul(&bytes, doubles, sizeof(double)) != 0 ||
               lb__size_add(bytes, sys->work_bytes, &bytes) != 0 ||
               lb__size_add(bytes, b->param_bytes, &bytes) != 0;
    size_t loops = lb__budget_loops_bytes(sys);
    over = over || lb__size_add(bytes, loops, &bytes) != 0;
    if (over || bytes > limit) {
        snprintf(what, sizeof what,
                 "the run would need %s%.4g bytes (%.4g signal values, %.4g states, an output "
                 "row of %.4g values, %.4g bytes of work memory, %.4g bytes of parameters and "
                 "%.4g bytes for the algebraic loops' Newton iterations)",
                 over ? "more than " : "", (double)bytes, (double)sys->n_signals,
                 (double)sys->n_x + (double)sys->n_z, (double)row, (double)sys->work_bytes,
                 (double)b->param_bytes, (double)loops);
        return lb__budget_refuse(diag, &at, "", "memory", b->lim.memory, what);
    }
    /* Where each run's count starts. The solver's memory depends on the solver a run uses
     * (--solver may change it, a linearization from a trajectory uses none) and the structure
     * of its Jacobian: lb_system_check_output and the run check it (budget.c, sim.c). */
    sys->mem_bytes = bytes;
    if (lb__size_to_int(row, &row_int) != 0) {
        lb__diag_at(diag, LB_ERR_MODEL, &at, "",
                    "the logged signals are %.4g values wide: an output row holds at most %d",
                    (double)row, INT_MAX);
        return LB_ERR_MODEL;
    }
    return LB_OK;
}

/* ---- settings ------------------------------------------------------------------------- */

static lb_status read_settings(lb_system *sys, lb_diag *diag)
{
    const lb_model *m = sys->model;
    lb_settings *s = &sys->settings;
    memset(s, 0, sizeof *s);
    s->stop_time = 10.0;
    s->rtol = 1e-6;
    s->atol = 1e-9;
    snprintf(s->solver, sizeof s->solver, "dopri5");
    s->zero_crossings = 1;
    s->loops_allowed = 1;
    s->loop_rtol = 1e-10;
    s->loop_atol = 1e-12;
    s->loop_max_iter = 50;
    s->seed = 1;
    for (int i = 0; i < m->n_settings; i++) {
        const lb_mparam *p = &m->settings[i];
        struct {
            const char *name;
            double *dst;
        } num[] = {{"start_time", &s->start_time},
                   {"stop_time", &s->stop_time},
                   {"step", &s->step},
                   {"rtol", &s->rtol},
                   {"atol", &s->atol},
                   {"max_step", &s->max_step},
                   {"output_step", &s->output_step},
                   {"loop_rtol", &s->loop_rtol},
                   {"loop_atol", &s->loop_atol},
                   {"max_abs", &s->max_abs}};
        int done = 0;
        if (strcmp(p->name, "solver") == 0) {
            /* Checked with the other settings (lb__plan_check). */
            snprintf(s->solver, sizeof s->solver, "%s", p->value);
            continue;
        }
        if (strcmp(p->name, "zero_crossings") == 0 || strcmp(p->name, "algebraic_loops") == 0) {
            int zc = p->name[0] == 'z';
            const char *on = zc ? "on" : "solve", *off = zc ? "off" : "error";
            if (strcmp(p->value, on) != 0 && strcmp(p->value, off) != 0) {
                lb__diag_at(diag, LB_ERR_MODEL, &p->loc, "", "setting '%s' must be '%s' or '%s'",
                            p->name, on, off);
                return LB_ERR_MODEL;
            }
            *(zc ? &s->zero_crossings : &s->loops_allowed) = strcmp(p->value, on) == 0;
            continue;
        }
        if (strcmp(p->name, "seed") == 0) {
            lb_value v = {0, 0, NULL, NULL};
            lb_status st = lb__scope_eval_text(sys->scopes[0], p->value, &p->loc, "",
                                               "setting 'seed'", &v, diag);
            if (st != LB_OK) {
                return st;
            }
            s->seed = v.rows * v.cols == 1 ? v.v[0] : -1;
            lb__value_free(&v);
            if (!(s->seed >= 0 && s->seed <= 9007199254740992.0 && s->seed == floor(s->seed))) {
                lb__diag_at(diag, LB_ERR_MODEL, &p->loc, "",
                            "setting 'seed' must be a whole number from 0 to 2^53");
                return LB_ERR_MODEL;
            }
            continue;
        }
        for (size_t k = 0; k < sizeof num / sizeof num[0]; k++) {
            lb_value v = {0, 0, NULL, NULL};
            char what[64];
            lb_status st;
            if (strcmp(p->name, num[k].name) != 0) {
                continue;
            }
            snprintf(what, sizeof what, "setting '%s'", p->name);
            st = lb__scope_eval_text(sys->scopes[0], p->value, &p->loc, "", what, &v, diag);
            if (st != LB_OK) {
                return st;
            }
            if (v.rows * v.cols != 1) {
                lb__diag_at(diag, LB_ERR_MODEL, &p->loc, "", "setting '%s' must be a scalar",
                            p->name);
                lb__value_free(&v);
                return LB_ERR_MODEL;
            }
            *num[k].dst = v.v[0];
            lb__value_free(&v);
            done = 1;
        }
        if (!done && strcmp(p->name, "loop_max_iter") == 0) {
            lb_value v = {0, 0, NULL, NULL};
            lb_status st = lb__scope_eval_text(sys->scopes[0], p->value, &p->loc, "",
                                               "setting 'loop_max_iter'", &v, diag);
            if (st != LB_OK) {
                return st;
            }
            s->loop_max_iter =
                v.rows * v.cols == 1 && v.v[0] >= 1 && v.v[0] <= 1e6 && v.v[0] == floor(v.v[0])
                    ? (int)v.v[0]
                    : -1;
            lb__value_free(&v);
            if (s->loop_max_iter < 1) {
                lb__diag_at(diag, LB_ERR_MODEL, &p->loc, "",
                            "setting 'loop_max_iter' must be a whole number from 1 to 1e6");
                return LB_ERR_MODEL;
            }
        }
    }
    /* The file's settings must make a run possible on their own (limber check promises
     * that); the run checks again after the caller's overrides. */
    return lb__plan_check(sys, diag);
}

/* ---- the model hash ---------------------------------------------------------------------- */

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) {
        h = (h ^ c[i]) * 1099511628211ULL;
    }
    return h;
}

/* Everything a snapshot depends on: blocks, types, parameters, wiring, sizes, rates, loops. */
static uint64_t hash_system(const lb_system *sys)
{
    uint64_t h = 1469598103934665603ULL;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        int counts[6] = {in->n_in, in->n_out, in->n_x, in->n_z, in->n_zc, in->n_mode};
        h = fnv(h, in->path, strlen(in->path) + 1);
        h = fnv(h, in->type->name, strlen(in->type->name) + 1);
        h = fnv(h, counts, sizeof counts);
        h = fnv(h, &in->work_size, sizeof in->work_size);
        h = fnv(h, in->in_width, (size_t)in->n_in * sizeof(int));
        h = fnv(h, in->out_width, (size_t)in->n_out * sizeof(int));
        h = fnv(h, in->in_src, (size_t)in->n_in * sizeof(lb_src));
        for (int k = 0; k < in->type->n_params; k++) {
            const lb_param *p = &in->params[k];
            if (p->kind == LB_PARAM_STRING) {
                h = fnv(h, p->str, strlen(p->str) + 1);
            } else {
                h = fnv(h, &p->rows, sizeof p->rows);
                h = fnv(h, &p->cols, sizeof p->cols);
                h = fnv(h, p->v, (size_t)(p->rows * p->cols) * sizeof(double));
            }
        }
    }
    h = fnv(h, sys->rates, (size_t)sys->n_rates * sizeof(lb_rate));
    for (int k = 0; k < sys->n_loops; k++) {
        h = fnv(h, sys->loops[k].tear, (size_t)sys->loops[k].n_tear * sizeof(lb_src));
    }
    return h;
}

unsigned long long lb_system_hash(const lb_system *sys)
{
    return (unsigned long long)sys->hash;
}

/* The sorted order without its loop entries (their blocks are listed by lb_system_loop_info),
 * kept so that lb_system_sorted_at answers in constant time. */
static lb_status list_sorted(lb_system *sys)
{
    sys->sorted = lb__alloc(sys->ctx, (size_t)(sys->n_order + 1) * sizeof *sys->sorted);
    if (!sys->sorted) {
        return LB_ERR_NOMEM;
    }
    sys->n_sorted = 0;
    for (int k = 0; k < sys->n_order; k++) {
        if (sys->order[k] >= 0) {
            sys->sorted[sys->n_sorted++] = sys->order[k];
        }
    }
    return LB_OK;
}

/* ---- public --------------------------------------------------------------------------- */

lb_status lb_system_compile(lb_context *ctx, const lb_model *m, lb_system **out, lb_diag *diag)
{
    lb_system *sys;
    lb_budget budget;
    lb_status st;
    *out = NULL;
    sys = lb__alloc(ctx, sizeof *sys);
    if (!sys) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, "", "%s", lb_status_str(LB_ERR_NOMEM));
        return LB_ERR_NOMEM;
    }
    sys->ctx = ctx;
    sys->model = m;
    sys->diag = diag;
    lb__budget_open(ctx, &budget);
    st = lb__flatten(sys, diag);
    for (int b = 0; st == LB_OK && b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b]; /* the instance array moved while it grew */
        in->hctx.in = in;
        lb__host_init(&in->host, &in->hctx);
    }
    if (st == LB_OK) {
        st = propagate_widths(sys, diag);
    }
    if (st == LB_OK) {
        st = final_setup(sys, diag);
    }
    if (st == LB_OK) {
        st = resolve_sample_times(sys, diag);
    }
    if (st == LB_OK) {
        st = assign_rates(sys);
    }
    if (st == LB_OK) {
        st = read_settings(sys, diag); /* before sorting: it says whether loops are allowed */
    }
    if (st == LB_OK) {
        st = lb__sort(sys, diag);
    }
    if (st == LB_OK) {
        st = list_sorted(sys);
    }
    if (st == LB_OK) {
        st = layout(sys);
    }
    if (st == LB_OK) {
        st = check_memory(sys, &budget, diag);
    }
    lb__budget_close(ctx);
    sys->diag = NULL;
    if (st == LB_OK) {
        sys->hash = hash_system(sys);
    }
    if (st != LB_OK) {
        if (diag && diag->status == LB_OK) {
            diag->status = st;
            snprintf(diag->message, sizeof diag->message, "%s", lb_status_str(st));
        }
        lb_system_destroy(sys);
        return st;
    }
    *out = sys;
    return LB_OK;
}

void lb_system_destroy(lb_system *sys)
{
    lb_context *ctx;
    if (!sys) {
        return;
    }
    ctx = sys->ctx;
    for (int b = 0; b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b];
        lb__free(ctx, in->path);
        for (int k = 0; in->pvals && k < in->type->n_params; k++) {
            lb__value_free(&in->pvals[k]);
        }
        lb__free(ctx, in->pvals);
        lb__free(ctx, in->params);
        lb__free(ctx, in->in_width);
        lb__free(ctx, in->out_width);
        lb__free(ctx, in->ft);
        lb__free(ctx, in->in_src);
        lb__free(ctx, in->y_off);
    }
    lb__free(ctx, sys->insts);
    for (int s = 0; s < sys->n_scopes; s++) {
        lb__scope_destroy(ctx, sys->scopes[s]);
    }
    lb__free(ctx, sys->scopes);
    for (int l = 0; l < sys->n_logs; l++) {
        lb__free(ctx, sys->logs[l].name);
    }
    lb__free(ctx, sys->logs);
    for (int a = 0; a < sys->n_aliases; a++) {
        lb__free(ctx, sys->aliases[a].name);
    }
    lb__free(ctx, sys->aliases);
    for (int p = 0; p < sys->n_progs; p++) {
        lb__expr_prog_free(sys->progs[p]);
    }
    lb__free(ctx, sys->progs);
    lb__free(ctx, sys->order);
    lb__free(ctx, sys->sorted);
    lb__names_free(&sys->block_index);
    lb__names_free(&sys->alias_index);
    for (int k = 0; k < sys->n_loops; k++) {
        lb_loop *L = &sys->loops[k];
        lb__free(ctx, L->blocks);
        lb__free(ctx, L->step_blk);
        lb__free(ctx, L->tear);
        lb__free(ctx, L->tear_pos);
        lb__free(ctx, L->desc);
    }
    lb__free(ctx, sys->loops);
    lb__free(ctx, sys->rates);
    lb__free(ctx, sys);
}

int lb_system_block_count(const lb_system *sys)
{
    return sys->n_insts;
}

lb_status lb_system_block_info(const lb_system *sys, int index, lb_block_info *info)
{
    const lb_inst *in;
    if (index < 0 || index >= sys->n_insts) {
        return LB_ERR_USAGE;
    }
    in = &sys->insts[index];
    info->path = in->path;
    info->type = in->type->name;
    info->n_in = in->n_in;
    info->n_out = in->n_out;
    info->n_cstates = in->n_x;
    info->n_dstates = in->n_z;
    info->n_zc = in->n_zc;
    info->n_modes = in->n_mode;
    info->sample_time = in->st;
    return LB_OK;
}

int lb_system_sorted_at(const lb_system *sys, int i)
{
    return i >= 0 && i < sys->n_sorted ? sys->sorted[i] : -1;
}

int lb_system_loop_count(const lb_system *sys)
{
    return sys->n_loops;
}

lb_status lb_system_loop_info(const lb_system *sys, int k, lb_loop_info *info)
{
    const lb_loop *L;
    if (k < 0 || k >= sys->n_loops) {
        return LB_ERR_USAGE;
    }
    L = &sys->loops[k];
    info->n_blocks = L->n_blocks;
    info->n_tears = L->n_tear;
    info->n_unknowns = L->width;
    info->description = L->desc;
    return LB_OK;
}

const char *lb_system_loop_block(const lb_system *sys, int k, int i)
{
    if (k < 0 || k >= sys->n_loops || i < 0 || i >= sys->loops[k].n_blocks) {
        return NULL;
    }
    return sys->insts[sys->loops[k].blocks[i]].path;
}

int lb_system_loop_tear(const lb_system *sys, int k, int i, char *buf, size_t size)
{
    const lb_inst *in;
    char port[64];
    if (k < 0 || k >= sys->n_loops || i < 0 || i >= sys->loops[k].n_tear) {
        return -1;
    }
    in = &sys->insts[sys->loops[k].tear[i].blk];
    snprintf(buf, size, "%s.%s", in->path,
             lb__port_name(in, 0, sys->loops[k].tear[i].port, port, sizeof port));
    return in->out_width[sys->loops[k].tear[i].port];
}

int lb_system_logged_width(const lb_system *sys)
{
    int w;
    lb__size_to_int(row_values(sys), &w); /* the compiler refused a row that does not fit */
    return w;
}

int lb_system_state_count(const lb_system *sys)
{
    return (int)sys->n_x;
}
