/*
 * Discontinuities a run knows about: time events, mode functions and one-sided records.
 *
 * Three optional block interfaces (extensions.h) let the engine treat a discontinuity as an
 * event instead of smearing it over a step:
 *  - "lb.time_events": times known in advance where a block's output jumps or kinks. The run
 *    loop asks every such block for its next event after each major step and never lets a
 *    solver step across the earliest one (next_limit in sim.c), then restarts the solver there.
 *  - "lb.mode_function": when crossings are not located (fixed-step solvers, zero_crossings=
 *    "off"), a mode block's modes are chosen from its inputs at every trial point, on a scratch
 *    copy, so the block evaluates its true function; at output rows between steps too.
 *  - "lb.history": delay lines get the left limit of their input at instants where it may jump,
 *    so their record holds both one-sided values and is never interpolated across.
 * This file builds the lists of those blocks for a run and walks them; sim.c decides when.
 */
#include <math.h>
#include <string.h>

#include "engine/core/run.h"
#include "limber/extensions.h"

static const void *ext_of(const lb_inst *in, const char *name)
{
    return in->type->extension ? in->type->extension(name) : NULL;
}

void lb__run_discont_layout(run *r, lb_carve *c)
{
    const lb_system *sys = r->sys;
    size_t n = (size_t)sys->n_insts;
    r->tev_blk = lb__carve(c, n, sizeof *r->tev_blk, sizeof(int));
    r->tev_fn = lb__carve(c, n, sizeof *r->tev_fn, sizeof(void *));
    r->tev_next = lb__carve(c, n, sizeof *r->tev_next, sizeof(double));
    r->sel = lb__carve(c, n, sizeof *r->sel, sizeof(void *));
    r->sel_trial = lb__carve(c, n, 1, 1);
    r->hist_blk = lb__carve(c, n, sizeof *r->hist_blk, sizeof(int));
    r->hist_fn = lb__carve(c, n, sizeof *r->hist_fn, sizeof(void *));
    r->mode_save = lb__carve(c, sys->n_mode, sizeof *r->mode_save, sizeof(int));
}

void lb__run_discont_lists(run *r)
{
    const lb_system *sys = r->sys;
    r->n_tev = r->n_sel = r->n_sel_trial = r->n_hist = 0;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        const lb_ext_time_events *te = ext_of(in, LB_EXT_TIME_EVENTS);
        const lb_ext_mode_function *mf = ext_of(in, LB_EXT_MODE_FUNCTION);
        const lb_ext_history *hi = ext_of(in, LB_EXT_HISTORY);
        if (te && te->struct_size >= sizeof *te && te->next_event) {
            r->tev_blk[r->n_tev] = b;
            r->tev_fn[r->n_tev] = te->next_event;
            r->tev_next[r->n_tev] = INFINITY;
            r->n_tev++;
        }
        /* Only blocks that run at every evaluation can change their piece inside a step. */
        if (mf && mf->struct_size >= sizeof *mf && mf->select && in->n_mode > 0 &&
            in->rate == LB_RATE_CONT) {
            r->sel[b] = mf->select;
            r->sel_trial[b] = (unsigned char)(mf->continuous != 0);
            r->n_sel++;
            r->n_sel_trial += mf->continuous != 0;
        }
        if (hi && hi->struct_size >= sizeof *hi && hi->record) {
            r->hist_blk[r->n_hist] = b;
            r->hist_fn[r->n_hist] = hi->record;
            r->n_hist++;
        }
    }
}

void lb__run_set_t_major(run *r, double t)
{
    r->t_major = t;
    for (int b = 0; b < r->sys->n_insts; b++) {
        r->views[b].t_major = t;
    }
}

void lb__run_time_events(run *r, double t)
{
    for (int j = 0; j < r->n_tev; j++) {
        lb_block *v = &r->views[r->tev_blk[j]];
        double e = r->tev_fn[j](v, t);
        /* An answer not after t (a block's rounding) would stall the run: it is taken as done. */
        r->tev_next[j] = e > t && !lb__same_time(e, t) ? e : INFINITY;
    }
}

double lb__run_next_event(const run *r)
{
    double t = INFINITY;
    for (int j = 0; j < r->n_tev; j++) {
        if (r->tev_next[j] < t) {
            t = r->tev_next[j];
        }
    }
    return t;
}

int lb__run_event_at(const run *r, double t)
{
    for (int j = 0; j < r->n_tev; j++) {
        if (isfinite(r->tev_next[j]) && lb__same_time(r->tev_next[j], t)) {
            return 1;
        }
    }
    return 0;
}

/* The minor-step walk over the call list (what lb__run_eval_minor does when no compiled
 * schedule exists), with each mode function called before its block's output as sel asks: 0
 * none, 1 those of blocks with a continuous output (trial points), 2 all (an output row). Loops
 * are solved as usual (their blocks keep their committed modes). */
int lb__run_walk_cont(run *r, double t, int sel)
{
    const call *c = r->cont, *end = r->cont + r->n_cont;
    for (; c < end; c++) {
        lb_status st;
        if (c->loop1) {
            int rc = lb__run_solve_loop(r, c->loop1 - 1, t);
            if (rc != 0) {
                return rc;
            }
            continue;
        }
        if (c->fn_n) {
            st = c->fn_n(c->batch, c->n_batch, t);
            if (st != LB_OK) {
                return lb__run_batch_failed(r, c, st, t);
            }
            continue;
        }
        c->v->t = t;
        if (sel && r->sel[c->blk] && (sel == 2 || r->sel_trial[c->blk])) {
            st = r->sel[c->blk](c->v);
            if (st != LB_OK) {
                return lb__run_call_failed(r, c->blk, st, "mode selection", t);
            }
        }
        st = c->fn(c->v);
        if (st != LB_OK) {
            return lb__run_call_failed(r, c->blk, st, "outputs", t);
        }
        if (c->inject) {
            lb__run_add_injection(r);
        }
    }
    return 0;
}

static int eval_live(run *r, double t, int row)
{
    size_t nm = r->sys->n_mode * sizeof *r->mode;
    int rc;
    r->valid = 0;
    memcpy(r->mode_save, r->mode, nm);
    rc = lb__run_walk_cont(r, t, row ? 2 : 1);
    memcpy(r->mode, r->mode_save, nm);
    return rc;
}

int lb__run_eval_live(run *r, double t)
{
    return eval_live(r, t, 0);
}

int lb__run_eval_row(run *r, double t)
{
    return r->n_sel > 0 ? eval_live(r, t, 1) : lb__run_eval_minor(r, t);
}

int lb__run_record_side(run *r, double t, int side)
{
    int rc;
    if (r->n_hist == 0) {
        return 0;
    }
    /* The diagram at t from the side asked for: outputs of continuous blocks with the pieces of
     * the step before (side -1, t_major is still that step's start) or after (+1). */
    rc = lb__run_eval_minor(r, t);
    if (rc != 0) {
        return -1;
    }
    for (int j = 0; j < r->n_hist; j++) {
        lb_block *v = &r->views[r->hist_blk[j]];
        lb_status st;
        v->t = t;
        st = r->hist_fn[j](v, side);
        if (st != LB_OK) {
            lb__run_call_failed(r, r->hist_blk[j], st == LB_DISCARD ? LB_ERROR : st,
                                "history record", t);
            return -1;
        }
    }
    r->valid = 0;
    return 0;
}
